// The fields of a plan's exercises by kind and mode, read from the server's JSON Schema
// (GET /api/schema/plan, built from the server's one field table): what the plan builder shows,
// with each field's label, unit, help, default (as placeholder), range (as input limits) and a
// first value for the required ones. The server has the last word: every plan is validated by
// POST /api/plans/preview, whose errors name the field (plan.exercises[i].field).

import { screenUnit } from './dom.js';

const GROUPS = ['where', 'timing', 'mode', 'guidance'];
const GROUP_TITLES = { where: 'Where', timing: 'Timing', guidance: 'Guidance' };

const refName = (schema) => (schema && typeof schema.$ref === 'string' ? schema.$ref.replace('#/$defs/', '') : null);

/** The builder's type of a field schema: number | integer | bool | choice | point | points | time_map | parts | launch | adaptation. */
function fieldType(def) {
  const ref = refName(def);
  if (ref === 'point' || ref === 'position') return 'point';
  if (ref === 'time_map_spec') return 'time_map';
  if (ref === 'launch_spec') return 'launch';
  if (ref === 'adaptation_spec') return 'adaptation';
  if (def.type === 'boolean') return 'bool';
  if (Array.isArray(def.enum)) return 'choice';
  if (def.type === 'number' || def.type === 'integer') return def.type;
  if (def.type === 'array') {
    const item = refName(def.items);
    if (item === 'point' || item === 'position') return 'points';
    if (item === 'part') return 'parts';
  }
  return 'unknown';
}

/** A field as the builder uses it, from its schema (`key`: its JSON name). */
function fieldSpec(key, def, required) {
  const array = def.type === 'array';
  return {
    key,
    name: key,
    type: fieldType(def),
    label: def.title || key,
    unit: def['x-unit'] || '',
    help: def.description || '',
    group: def['x-group'] || null,
    advanced: def['x-advanced'] === true, // in the form's "Advanced" section
    step: def['x-step'],
    min: array ? def.minItems : def.minimum,
    max: array ? def.maxItems : def.maximum,
    default: def.default,
    required,
    initial: Array.isArray(def.examples) ? def.examples[0] : undefined,
    choices: Array.isArray(def.enum) ? def.enum : undefined,
  };
}

export class PlanFields {
  /** schema: the JSON Schema GET /api/schema/plan answers. */
  constructor(schema) {
    this.schema = schema;
    const defs = schema.$defs || {};
    this.defs = defs;
    const choices = (def) => (def?.oneOf || []).map((c) => ({ name: c.const, label: c.title || c.const, help: c.description || '' }));
    this.kinds = choices(defs.kind);
    this.modes = choices(defs.mode);
    this.variants = new Map();
    for (const v of defs.exercise?.oneOf || []) {
      this.variants.set(`${v.properties.kind.const}/${v.properties.mode.const}`, v);
    }
  }

  kindLabel(kind) { return this.kinds.find((k) => k.name === kind)?.label || kind; }
  modeLabel(mode) { return this.modes.find((m) => m.name === mode)?.label || mode; }

  /** The modes an exercise of `kind` may run in (a fork is never passive). */
  modesFor(kind) { return this.modes.map((m) => m.name).filter((m) => this.variants.has(`${kind}/${m}`)); }

  /** Every field an exercise of this kind and mode takes, in the server's order (kind and mode left out). */
  fields(kind, mode) {
    const v = this.variants.get(`${kind}/${mode}`);
    if (!v) return [];
    const required = new Set(v.required || []);
    const out = [];
    for (const [key, prop] of Object.entries(v.properties)) {
      if (key === 'kind' || key === 'mode') continue;
      // The field's definition, with the default of this mode where it has one (the time map).
      const def = { ...(this.defs[refName(prop)] || {}) };
      if (prop.default !== undefined) def.default = prop.default;
      const spec = fieldSpec(key, def, required.has(key));
      if (spec.type === 'time_map') spec.choices = prop.properties?.kind?.enum || [];
      out.push(spec);
    }
    return out;
  }

  /** The field groups an exercise of this kind and mode takes: [{title, fields: [...]}]. */
  fieldGroups(kind, mode) {
    const fields = this.fields(kind, mode);
    return GROUPS.map((g) => ({ title: g === 'mode' ? this.modeLabel(mode) : GROUP_TITLES[g], fields: fields.filter((f) => f.group === g) }))
      .filter((g) => g.fields.length);
  }

  /** The JSON keys an exercise of this kind and mode may have. */
  allowedKeys(kind, mode) { return new Set(['kind', 'mode', ...this.fields(kind, mode).map((f) => f.key)]); }

  /** The time maps a mode allows (its first is the default). */
  timeMapsFor(mode) {
    const kind = this.kinds[0]?.name;
    const field = this.fields(kind, mode).find((f) => f.type === 'time_map');
    const choices = field?.choices || [];
    const first = field?.default?.kind;
    return first ? [first, ...choices.filter((c) => c !== first)] : choices;
  }

  /** The plan's own fields (force_cap_n), exercises left out. */
  planFields() {
    const required = new Set(this.schema.required || []);
    return Object.entries(this.schema.properties || {}).filter(([k]) => k !== 'exercises')
      .map(([k, def]) => fieldSpec(k, def, required.has(k)));
  }

  /** The fields of a superposition's part and of an intercept's launch. */
  partFields() { return this.objectFields('part'); }
  launchFields() { return this.objectFields('launch_spec'); }
  /** An adaptation rule's settings (its `kind` left out: there is one kind). */
  adaptationFields() { return this.objectFields('adaptation_spec').filter((f) => f.key !== 'kind'); }
  adaptationKind() { return this.defs.adaptation_spec?.properties?.kind?.const ?? null; }

  objectFields(name) {
    const def = this.defs[name] || {};
    const required = new Set(def.required || []);
    return Object.entries(def.properties || {}).map(([k, d]) => fieldSpec(k, d, required.has(k)));
  }

  /** A new exercise of `kind`: its required fields filled with a first value. */
  newExercise(kind = this.kinds[0]?.name, mode) {
    const modes = this.modesFor(kind);
    const m = mode && modes.includes(mode) ? mode : modes[0];
    return this.conform({ kind, mode: m }, kind, m);
  }

  /**
   * The exercise changed to `kind` and `mode`: keeps the fields both share, drops the others, and
   * fills the new kind's required ones (a point list carries over when it has enough points).
   */
  conform(ex, kind, mode) {
    const fields = this.fields(kind, mode);
    const keep = this.allowedKeys(kind, mode);
    const out = { kind, mode };
    for (const [k, v] of Object.entries(ex)) if (keep.has(k) && k !== 'kind' && k !== 'mode') out[k] = v;
    const timeMap = fields.find((f) => f.type === 'time_map');
    if (out.time_map && !(timeMap?.choices || []).includes(out.time_map.kind)) delete out.time_map;
    for (const f of fields) {
      if (f.type === 'points' && Array.isArray(out[f.key]) && out[f.key].length < (f.min || 0)) delete out[f.key];
      if (f.required && out[f.key] === undefined && f.initial !== undefined) out[f.key] = structuredClone(f.initial);
    }
    // A superposition moves on by later parts or by a target switch: parts unless it switches.
    const parts = fields.find((f) => f.type === 'parts');
    if (parts && out.parts === undefined && out.switch_at_s === undefined && out.new_target === undefined) {
      out.parts = structuredClone(parts.initial);
    }
    return out;
  }

  /**
   * The field a server error's path names in `plan` (`plan.force_cap_n`,
   * `plan.exercises[1].height_m`, `plan.exercises[0].parts[2].start_s`,
   * `plan.exercises[3].launch.velocity`), as fields() gives it, or null.
   */
  fieldAt(plan, path) {
    const m = /^plan\.(?:exercises\[(\d+)\]\.)?([a-z_]+)(?:\[\d+\])?(?:\.([a-z_]+))?$/.exec(String(path || ''));
    if (!m) return null;
    const [, index, key, sub] = m;
    if (index === undefined) return sub ? null : this.planFields().find((f) => f.key === key) || null;
    const ex = plan?.exercises?.[Number(index)];
    if (!ex) return null;
    const f = this.fields(ex.kind, ex.mode || 'passive').find((x) => x.key === key);
    if (!f || !sub) return f || null;
    const inner = f.type === 'parts' ? this.partFields() : f.type === 'launch' ? this.launchFields() : [];
    return inner.find((x) => x.key === sub) || null;
  }
}

/** A value in SI shown in the unit on screen (`scale` from screenUnit), without float noise. */
export const toScreen = (v, scale) => (typeof v === 'number' ? Math.round(v * scale * 1e6) / 1e6 : v);

/**
 * A server's range message about field `f` ("plan.exercises[1].height_m must be between 0.01
 * and 0.3 (got 0.5)", "… must be greater than 0 m (got 0): …") in the unit the field is typed
 * in, with its label and the schema's range: "Lift height must be between 1 and 30 cm (it is
 * 50 cm)". Only for fields in metres or m/s (typed in cm, cm/s); any other message is returned
 * as it is.
 */
export function screenRangeMessage(f, message) {
  if (!f || (f.type !== 'number' && f.type !== 'integer') || typeof message !== 'string') return message;
  const { unit, scale } = screenUnit(f.unit);
  if (scale === 1 || !Number.isFinite(f.min) || !Number.isFinite(f.max)) return message;
  if (!/ must be (between \S+ and \S+|greater than 0\b)/.test(message)) return message;
  const got = /\(got (-?[\d.]+(?:e[-+]?\d+)?)\)/i.exec(message);
  const value = got && Number.isFinite(Number(got[1])) ? ` (it is ${toScreen(Number(got[1]), scale)} ${unit})` : '';
  return `${f.label} must be between ${toScreen(f.min, scale)} and ${toScreen(f.max, scale)} ${unit}${value}`;
}

/** Fetches the schema once (api.planSchema) and reads it. */
let loading = null;
export function loadPlanFields(api) {
  if (!loading) loading = api.planSchema().then((schema) => new PlanFields(schema)).catch((err) => { loading = null; throw err; });
  return loading;
}
