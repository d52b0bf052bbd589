// The plan builder: a form for every exercise kind and mode, built from the server's plan schema
// (web/js/plan_fields.js reads GET /api/schema/plan), edited in place on a plan object with the
// JSON field names of docs/api.md. Each field shows its label, unit and help; an empty number
// field means the server's default (shown as its placeholder). Every input's wrapper carries
// data-field, the path the server uses in its errors (plan.exercises[0].targets[1]), so
// showError() puts a server message beside the field it names, a range in the field's own units.
// The exercises' points (start, targets, …) can also be placed by clicking the preview's views
// (web/js/point_placer.js): placeablePoints() and placePoint().
import { $$, el, screenUnit } from './dom.js';
import { screenRangeMessage, toScreen } from './plan_fields.js';

const MAX_EXERCISES = 20;
const AXES = ['x', 'y', 'z'];

function numberOrUndefined(input) {
  const v = input.value.trim();
  if (v === '') return undefined;
  const n = Number(v);
  return Number.isFinite(n) ? n : v; // the server names a non-number as such
}

/** A field's help, in the therapist's words the schema gives. */
const help = (f) => (f.help ? el('p', { class: 'pb-help', dataset: { testid: 'pb-help' } }, f.help) : null);

/** The wrapper's data: the error path, and the default the server fills in (JSON). */
const fieldData = (path, f) => ({ field: path, ...(f.default !== undefined ? { default: JSON.stringify(f.default) } : {}) });

// Lengths and speeds are typed in cm and cm/s (screenUnit, toScreen); the plan keeps the API's SI units.

// An exercise's own point (start, from, to, target, new_target, targets[j]): a position in the
// workspace, which a click on the preview's views can place (a part's displacement and a ball's
// launch are not).
const PLACEABLE = /^plan\.exercises\[(\d+)\]\.[a-z_]+(\[\d+\])?$/;

// A place given relative to the patient's reach: {"reach_percent", "direction"} (docs/api.md
// "Plans relative to the patient").
const isRelative = (p) => p !== null && typeof p === 'object' && !Array.isArray(p);

// The directions a form offers, in the patient's frame.
const DIRECTIONS = [
  ['centre', 'the centre of their reach'], ['forward', 'forward'], ['forward-right', 'forward and right'],
  ['right', 'right'], ['back-right', 'back and right'], ['back', 'back'], ['back-left', 'back and left'],
  ['left', 'left'], ['forward-left', 'forward and left'], ['up', 'up'], ['down', 'down'],
  ['forward-up', 'forward and up'],
];

/** The "Advanced" section of a card: closed until opened, and opened when one of its fields is wrong. */
function advancedSection(path, inputs) {
  return el('details', { class: 'pb-advanced', dataset: { testid: 'pb-advanced', advancedFor: path } },
    el('summary', {}, 'Advanced'), el('div', { class: 'pb-advanced-fields' }, ...inputs));
}

export class PlanBuilder {
  /** root: the builder's element; onChange(plan) after every edit. */
  constructor(root, onChange) {
    this.root = root;
    this.onChange = onChange;
    this.fields = null; // a PlanFields (web/js/plan_fields.js), once the schema is loaded
    this.plan = { exercises: [] };
    this.placeable = []; // [{path, label, get(), set(point)}] of the points on the form, in its order
    this.onPointFocus = null; // (path) when a placeable point's field gets the focus
  }

  /** The fields to build the form from (PlanFields); starts with one new exercise. */
  useFields(fields) {
    this.fields = fields;
    if (!this.plan.exercises.length) this.plan = { exercises: [fields.newExercise()] };
    this.render();
  }

  /** Replaces the plan being edited (e.g. a saved plan, or the JSON editor's text). */
  setPlan(plan) {
    this.plan = plan && Array.isArray(plan.exercises) ? structuredClone(plan) : { exercises: [] };
    this.render();
  }

  getPlan() { return structuredClone(this.plan); }

  changed(structural) {
    if (structural) this.render();
    this.onChange?.(this.getPlan());
  }

  render() {
    if (!this.fields) return;
    this.placeable = [];
    const list = this.plan.exercises.map((ex, i) => this.exerciseCard(ex, i));
    const addKind = el('select', { class: 'pb-add-kind', 'aria-label': 'Kind of exercise to add', dataset: { testid: 'pb-add-kind' } },
      ...this.fields.kinds.map((k) => el('option', { value: k.name, title: k.help }, k.label)));
    const add = el('button', {
      type: 'button', class: 'btn', dataset: { testid: 'pb-add' },
      disabled: this.plan.exercises.length >= MAX_EXERCISES,
      onclick: () => { this.plan.exercises.push(this.fields.newExercise(addKind.value)); this.changed(true); this.focusExercise(this.plan.exercises.length - 1); },
    }, '+ Add exercise');
    const planInput = (f) => this.numberInput(f,
      this.plan[f.key], (v) => { if (v === undefined) delete this.plan[f.key]; else this.plan[f.key] = v; }, `plan.${f.key}`);
    const planChoice = (f) => this.choiceInput(f, this.plan[f.key], (v) => { if (v === undefined) delete this.plan[f.key]; else this.plan[f.key] = v; }, `plan.${f.key}`);
    const shown = this.fields.planFields().filter((f) => f.type === 'number' || f.type === 'integer' || f.type === 'choice');
    const input = (f) => (f.type === 'choice' ? planChoice(f) : planInput(f));
    const planAdvanced = shown.filter((f) => f.advanced);
    this.root.replaceChildren(
      el('div', { class: 'pb-plan-fields' }, ...shown.filter((f) => !f.advanced).map(input),
        ...(planAdvanced.length ? [advancedSection('plan', planAdvanced.map(input))] : [])),
      el('ol', { class: 'pb-exercises' }, ...list),
      el('div', { class: 'pb-add-row', dataset: { field: 'plan.exercises' } }, addKind, add,
        el('p', { class: 'field-error', hidden: true })));
  }

  focusExercise(i) {
    const card = this.root.querySelectorAll('.pb-exercise')[i];
    card?.querySelector('select')?.focus();
  }

  exerciseCard(ex, i) {
    const path = `plan.exercises[${i}]`;
    const n = this.plan.exercises.length;
    const move = (to) => {
      const [x] = this.plan.exercises.splice(i, 1);
      this.plan.exercises.splice(to, 0, x);
      this.changed(true);
      this.focusExercise(to);
    };
    const fields = this.fields;
    const kind = el('select', { 'aria-label': `Exercise ${i + 1} kind`, dataset: { testid: 'pb-kind' } },
      ...fields.kinds.map((k) => el('option', { value: k.name, title: k.help, selected: k.name === ex.kind }, k.label)));
    kind.addEventListener('change', () => {
      const modes = fields.modesFor(kind.value);
      const mode = modes.includes(ex.mode) ? ex.mode : modes[0];
      this.plan.exercises[i] = fields.conform(ex, kind.value, mode);
      this.changed(true);
      this.focusExercise(i);
    });
    const mode = el('select', { 'aria-label': `Exercise ${i + 1} mode`, dataset: { testid: 'pb-mode' } },
      ...fields.modesFor(ex.kind).map((m) => el('option', { value: m, title: fields.modes.find((x) => x.name === m)?.help, selected: m === (ex.mode || 'passive') }, fields.modeLabel(m))));
    mode.addEventListener('change', () => {
      this.plan.exercises[i] = fields.conform(ex, ex.kind, mode.value);
      this.changed(true);
      this.root.querySelectorAll('.pb-exercise')[i]?.querySelectorAll('select')[1]?.focus();
    });
    const tool = (label, text, onclick, disabled) => el('button', { type: 'button', class: 'btn btn-small btn-icon', title: label, 'aria-label': `${label} (exercise ${i + 1})`, disabled, onclick }, text);
    const head = el('div', { class: 'pb-head' },
      el('span', { class: 'pb-num' }, `${i + 1}`),
      el('div', { class: 'pb-kind-mode', dataset: { field: `${path}.kind` } }, kind, mode, el('p', { class: 'field-error', hidden: true })),
      el('div', { class: 'pb-tools' },
        tool('Move up', '↑', () => move(i - 1), i === 0),
        tool('Move down', '↓', () => move(i + 1), i === n - 1),
        tool('Copy', 'Copy', () => { this.plan.exercises.splice(i + 1, 0, structuredClone(ex)); this.changed(true); }, n >= MAX_EXERCISES),
        tool('Remove', '✕', () => { this.plan.exercises.splice(i, 1); this.changed(true); }, n <= 1)));
    // A target switch is edited with the later movements it replaces.
    const input = (f, g) => (f.type === 'parts' ? this.partsField(ex, `${path}.${f.key}`, f, g.fields) : this.fieldInput(ex, f, `${path}.${f.key}`));
    const shown = (g) => g.fields.filter((f) => f.key !== 'switch_at_s' && f.key !== 'new_target');
    const groups = fields.fieldGroups(ex.kind, ex.mode || 'passive')
      .filter((g) => shown(g).some((f) => !f.advanced))
      .map((g) => el('fieldset', { class: 'pb-group' },
        el('legend', {}, g.title), ...shown(g).filter((f) => !f.advanced).map((f) => input(f, g))));
    // Settings a therapist rarely changes (the guide's spring, the time map), folded away.
    const advanced = fields.fieldGroups(ex.kind, ex.mode || 'passive')
      .flatMap((g) => shown(g).filter((f) => f.advanced).map((f) => input(f, g)));
    return el('li', { class: 'pb-exercise', dataset: { testid: 'pb-exercise', field: path, kind: ex.kind } },
      head, el('p', { class: 'field-error pb-exercise-error', hidden: true }), el('div', { class: 'pb-groups' }, ...groups),
      ...(advanced.length ? [advancedSection(path, advanced)] : []));
  }

  fieldInput(ex, f, path) {
    const set = (v) => { if (v === undefined) delete ex[f.key]; else ex[f.key] = v; };
    switch (f.type) {
      case 'number':
      case 'integer':
        return this.numberInput(f, ex[f.key], set, path);
      case 'bool': {
        const box = el('input', { type: 'checkbox', checked: ex[f.key] ?? !!f.default });
        box.addEventListener('change', () => { set(box.checked === !!f.default ? undefined : box.checked); this.changed(false); });
        return el('div', { class: 'pb-field pb-bool', dataset: fieldData(path, f) }, el('label', {}, box, ` ${f.label}`), help(f), el('p', { class: 'field-error', hidden: true }));
      }
      case 'point':
        return this.pointField(f, ex[f.key] ?? f.default, (p) => set(p), path);
      case 'points':
        return this.pointsField(ex, f, path);
      case 'time_map':
        return this.timeMapField(ex, f, path);
      case 'launch':
        return this.launchField(ex, f, path);
      case 'adaptation':
        return this.adaptationField(ex, f, path);
      default:
        return el('p', {}, `unsupported field ${f.key}`);
    }
  }

  numberInput(f, value, set, path) {
    const { unit, scale } = screenUnit(f.unit);
    const input = el('input', {
      type: 'number', min: toScreen(f.min, scale), max: toScreen(f.max, scale),
      step: f.step !== undefined ? toScreen(f.step, scale) : (f.type === 'integer' ? 1 : 'any'),
      placeholder: f.default !== undefined ? String(toScreen(f.default, scale)) : '', value: toScreen(value, scale) ?? '', inputmode: 'decimal',
      'aria-label': f.label,
    });
    input.addEventListener('input', () => {
      const v = numberOrUndefined(input);
      set(v === undefined ? undefined : v / scale);
      this.changed(false);
    });
    return el('div', { class: 'pb-field', dataset: fieldData(path, f) },
      el('label', {}, el('span', { class: 'pb-label' }, f.label, unit ? el('span', { class: 'pb-unit' }, ` (${unit})`) : null), input),
      help(f), el('p', { class: 'field-error', hidden: true }));
  }

  /** A choice of the schema's values, or none ("not said": the field left out). */
  choiceInput(f, value, onSet, path) {
    const label = (c) => (f.key === 'arm' ? `${c} arm` : c);
    const select = el('select', { 'aria-label': f.label },
      el('option', { value: '' }, 'not said'),
      ...f.choices.map((c) => el('option', { value: c, selected: c === value }, label(c))));
    select.addEventListener('change', () => { onSet(select.value || undefined); this.changed(false); });
    return el('div', { class: 'pb-field', dataset: fieldData(path, f) },
      el('label', {}, el('span', { class: 'pb-label' }, f.label), select),
      help(f), el('p', { class: 'field-error', hidden: true }));
  }

  /**
   * Three number inputs (f.unit, metres by default, shown in cm); `onSet` gets the new point. An
   * exercise's own point is also listed in `placeable`, to be set by a click on the views.
   */
  pointField(f, point, onSet, path) {
    const place = PLACEABLE.exec(path);
    if (place && (f.unit || 'm') === 'm') {
      if (isRelative(point)) return this.reachField(f, point, onSet, path);
    }
    return this.metresField(f, point, onSet, path);
  }

  /**
   * A place given as a share of the patient's calibrated reach along a direction (resolved by the
   * server when the session is made); "In metres" turns it into a point, "Share of reach" back.
   */
  reachField(f, point, onSet, path) {
    const value = { reach_percent: point.reach_percent ?? 50, ...(point.direction !== undefined ? { direction: point.direction } : {}) };
    const percent = el('input', {
      type: 'number', min: 0, max: 150, step: 5, value: String(value.reach_percent), class: 'pb-percent',
      'aria-label': `${f.label}: share of the patient's reach (%)`,
    });
    const known = DIRECTIONS.some(([name]) => name === value.direction);
    const direction = el('select', { 'aria-label': `${f.label}: direction` },
      ...DIRECTIONS.map(([name, label]) => el('option', { value: name, selected: name === value.direction }, label)),
      ...(known || value.direction === undefined ? [] : [el('option', { value: JSON.stringify(value.direction), selected: true }, `as given (${JSON.stringify(value.direction)})`)]));
    if (value.direction === undefined) direction.value = 'centre';
    const emit = () => {
      const next = { reach_percent: Number(percent.value) };
      const d = direction.value;
      if (d === 'centre') next.reach_percent = 0;
      else next.direction = d.startsWith('[') ? JSON.parse(d) : d;
      if (d === 'centre') percent.value = '0';
      onSet(next);
      this.changed(false);
    };
    percent.addEventListener('input', emit);
    direction.addEventListener('change', emit);
    const toMetres = el('button', { type: 'button', class: 'btn btn-small', dataset: { testid: 'pb-to-metres' },
      onclick: () => { onSet([0, 0, 0]); this.changed(true); } }, 'In metres');
    return el('div', { class: 'pb-field pb-point pb-reach', dataset: fieldData(path, f) },
      el('span', { class: 'pb-label' }, f.label, el('span', { class: 'pb-unit' }, ' (share of the patient\u2019s reach)')),
      el('div', { class: 'pb-coords' },
        el('label', { class: 'pb-axis' }, el('span', {}, '%'), percent),
        el('label', { class: 'pb-axis' }, el('span', {}, 'toward'), direction), toMetres),
      el('p', { class: 'pb-help' }, 'Resolved against the patient\u2019s latest reach calibration when the session is made.'),
      el('p', { class: 'field-error', hidden: true }));
  }

  metresField(f, point, onSet, path) {
    const { label } = f;
    const { unit, scale } = screenUnit(f.unit || 'm');
    const placeholder = f.default;
    const p = Array.isArray(point) ? [...point] : [0, 0, 0];
    const place = PLACEABLE.exec(path);
    const inputs = AXES.map((a, k) => {
      const input = el('input', {
        type: 'number', step: scale === 1 ? 0.01 : 0.5, value: Array.isArray(point) ? toScreen(p[k], scale) : '',
        placeholder: placeholder ? toScreen(placeholder[k], scale) : '', 'aria-label': `${label} ${a} (${unit})`, class: 'pb-coord',
      });
      input.addEventListener('input', () => {
        const v = numberOrUndefined(input);
        p[k] = v === undefined ? 0 : v / scale;
        onSet([...p]);
        this.changed(false);
      });
      if (place) input.addEventListener('focus', () => this.onPointFocus?.(path));
      return input;
    });
    if (place && (f.unit || 'm') === 'm') {
      this.placeable.push({
        path, label: `Exercise ${Number(place[1]) + 1}: ${label}`, get: () => [...p],
        set: (q) => {
          q.forEach((v, k) => { p[k] = v; inputs[k].value = toScreen(v, scale); });
          onSet([...p]);
          this.changed(false);
        },
      });
    }
    const toReach = place && (f.unit || 'm') === 'm'
      ? el('button', { type: 'button', class: 'btn btn-small', dataset: { testid: 'pb-to-reach' }, title: 'Give this place as a share of the patient\u2019s calibrated reach',
        onclick: () => { onSet({ reach_percent: 70, direction: 'forward' }); this.changed(true); } }, 'Share of reach')
      : null;
    return el('div', { class: 'pb-field pb-point', dataset: fieldData(path, f) },
      el('span', { class: 'pb-label' }, label, el('span', { class: 'pb-unit' }, ` (${unit})`)),
      el('div', { class: 'pb-coords' }, ...inputs.map((input, k) => el('label', { class: 'pb-axis' }, el('span', {}, AXES[k]), input)), toReach),
      help(f), el('p', { class: 'field-error', hidden: true }));
  }

  /** The points a click on the views can place: [{path, label, point}] (metres), in the form's order. */
  placeablePoints() { return this.placeable.map(({ path, label, get }) => ({ path, label, point: get() })); }

  /** Sets the point at `path` (metres) as if typed: its fields, the plan, onChange. False if there is none. */
  placePoint(path, point) {
    const entry = this.placeable.find((x) => x.path === path);
    if (!entry) return false;
    entry.set(point);
    return true;
  }

  pointsField(ex, f, path) {
    const list = ex[f.key] || (ex[f.key] = []);
    const rows = list.map((pt, j) => el('div', { class: 'pb-list-row' },
      this.pointField({ label: `${f.key === 'targets' ? 'Target' : 'Point'} ${j + 1}`, unit: f.unit }, pt, (p) => { list[j] = p; }, `${path}[${j}]`),
      el('button', { type: 'button', class: 'btn btn-small btn-icon', 'aria-label': `Remove target ${j + 1}`, title: 'Remove', disabled: list.length <= f.min,
        onclick: () => { list.splice(j, 1); this.changed(true); } }, '✕')));
    const add = el('button', { type: 'button', class: 'btn btn-small', dataset: { testid: 'pb-add-target' }, disabled: list.length >= f.max,
      onclick: () => {
        const last = list[list.length - 1] || [0.1, 0, 0];
        list.push(isRelative(last) ? { ...last } : [last[0], Number((last[1] + 0.05).toFixed(3)), last[2]]);
        this.changed(true);
      } }, '+ Target');
    return el('div', { class: 'pb-field pb-list', dataset: fieldData(path, f) }, el('span', { class: 'pb-label' }, f.label), help(f), ...rows, add, el('p', { class: 'field-error', hidden: true }));
  }

  timeMapField(ex, f, path) {
    const kinds = this.fields.timeMapsFor(ex.mode || 'passive');
    const select = el('select', { 'aria-label': 'Time map' },
      el('option', { value: '' }, `Default (${kinds[0]})`),
      ...kinds.map((k) => el('option', { value: k, selected: ex.time_map?.kind === k }, k === 'quadratic' ? 'Quadratic (eqs 24–27)' : k === 'progress' ? 'Progress-driven' : 'Linear (eq 23)')));
    const b = el('input', { type: 'number', step: 0.1, min: 0, value: ex.time_map?.b_per_s ?? '', 'aria-label': 'Time map b (1/s)', placeholder: 'b', class: 'pb-coord' });
    const bBox = el('label', { class: 'pb-axis', hidden: ex.time_map?.kind !== 'quadratic', dataset: { field: `${path}.b_per_s` } }, el('span', {}, 'b (1/s)'), b);
    const update = () => {
      if (!select.value) delete ex.time_map;
      else if (select.value === 'quadratic') ex.time_map = { kind: 'quadratic', b_per_s: numberOrUndefined(b) ?? 1 };
      else ex.time_map = { kind: select.value };
      bBox.hidden = select.value !== 'quadratic';
      this.changed(false);
    };
    select.addEventListener('change', update);
    b.addEventListener('input', update);
    return el('div', { class: 'pb-field', dataset: fieldData(path, f) }, el('label', {}, el('span', { class: 'pb-label' }, f.label), select), bBox, help(f), el('p', { class: 'field-error', hidden: true }));
  }

  /**
   * A superposition's later movements, or the target switch that replaces them (switch_at_s
   * and new_target among `groupFields`): a choice between the two, then its fields.
   */
  partsField(ex, path, f, groupFields) {
    const base = path.slice(0, path.lastIndexOf('.'));
    const switchAt = groupFields.find((x) => x.key === 'switch_at_s');
    const newTarget = groupFields.find((x) => x.key === 'new_target');
    const switching = !Array.isArray(ex.parts) && (ex.switch_at_s !== undefined || ex.new_target !== undefined);
    const form = el('select', { 'aria-label': 'How the reach goes on', dataset: { testid: 'pb-superposition-form' } },
      el('option', { value: 'parts', selected: !switching }, f.label),
      el('option', { value: 'switch', selected: switching }, 'Target switch'));
    form.addEventListener('change', () => {
      if (form.value === 'switch') {
        delete ex.parts;
        ex.switch_at_s = ex.switch_at_s ?? Math.min(0.5, (ex.duration_s ?? 2) / 2);
        ex.new_target = ex.new_target ?? [0, 0.1, 0];
      } else {
        delete ex.switch_at_s;
        delete ex.new_target;
        ex.parts = structuredClone(f.initial);
      }
      this.changed(true);
    });
    const chooser = el('label', {}, el('span', { class: 'pb-label' }, 'The reach goes on by'), form);
    if (switching) {
      return el('div', { class: 'pb-field pb-list', dataset: { testid: 'pb-switch' } }, chooser,
        this.numberInput(switchAt, ex.switch_at_s, (v) => { if (v === undefined) delete ex.switch_at_s; else ex.switch_at_s = v; }, `${base}.switch_at_s`),
        this.pointField(newTarget, ex.new_target, (p) => { ex.new_target = p; }, `${base}.new_target`));
    }
    if (!Array.isArray(ex.parts)) ex.parts = structuredClone(f.initial);
    const parts = ex.parts;
    const [displacement, startS, durationS] = ['displacement', 'start_s', 'duration_s'].map((k) => this.fields.partFields().find((x) => x.key === k));
    const rows = parts.map((part, j) => {
      const p = `${path}[${j}]`;
      return el('div', { class: 'pb-part' },
        this.pointField({ ...displacement, label: `${displacement.label} ${j + 1}` }, part.displacement, (d) => { part.displacement = d; }, `${p}.displacement`),
        this.numberInput(startS, part.start_s, (v) => { part.start_s = v; }, `${p}.start_s`),
        this.numberInput({ ...durationS, default: ex.duration_s ?? this.fields.fields(ex.kind, ex.mode || 'passive').find((x) => x.key === 'duration_s')?.default }, part.duration_s,
          (v) => { if (v === undefined) delete part.duration_s; else part.duration_s = v; }, `${p}.duration_s`),
        el('button', { type: 'button', class: 'btn btn-small', disabled: parts.length <= (f.min ?? 1), onclick: () => { parts.splice(j, 1); this.changed(true); } }, 'Remove'));
    });
    const add = el('button', { type: 'button', class: 'btn btn-small', disabled: parts.length >= (f.max ?? 8),
      onclick: () => { parts.push({ displacement: [0, 0.05, 0], start_s: 0.5 }); this.changed(true); } }, '+ Movement');
    return el('div', { class: 'pb-field pb-list', dataset: fieldData(path, f) }, chooser, el('span', { class: 'pb-label' }, f.label), help(f), ...rows, add, el('p', { class: 'field-error', hidden: true }));
  }

  /** Assist-as-needed: off (no field), or on with its settings (each with the schema's default). */
  adaptationField(ex, f, path) {
    const on = el('input', { type: 'checkbox', checked: !!ex.adaptation });
    const settings = el('div', { class: 'pb-subfields', hidden: !ex.adaptation },
      ...this.fields.adaptationFields().map((sub) => this.numberInput(sub, ex.adaptation?.[sub.key],
        (v) => {
          if (!ex.adaptation) return;
          if (v === undefined) delete ex.adaptation[sub.key]; else ex.adaptation[sub.key] = v;
        }, `${path}.${sub.key}`)));
    on.addEventListener('change', () => {
      if (on.checked) ex.adaptation = { kind: this.fields.adaptationKind() };
      else delete ex.adaptation;
      settings.hidden = !on.checked;
      this.changed(false);
    });
    return el('div', { class: 'pb-field pb-list', dataset: fieldData(path, f) },
      el('label', {}, on, ` ${f.label}`), help(f), settings,
      el('p', { class: 'field-error', hidden: true }));
  }

  launchField(ex, f, path) {
    const launch = ex.launch || (ex.launch = structuredClone(f.initial));
    const [position, velocity] = this.fields.launchFields();
    return el('div', { class: 'pb-field pb-list', dataset: fieldData(path, f) },
      el('span', { class: 'pb-label' }, f.label), help(f),
      this.pointField(position, launch.position, (p) => { launch.position = p; }, `${path}.position`),
      this.pointField(velocity, launch.velocity, (v) => { launch.velocity = v; }, `${path}.velocity`),
      el('p', { class: 'field-error', hidden: true }));
  }

  /**
   * A server error as the form words it: a range of a field typed in cm or cm/s in those units,
   * with the field's label (the plan schema's range and unit); other messages as they are.
   */
  describeError(err) {
    if (!this.fields || !err?.field) return err?.message;
    return screenRangeMessage(this.fields.fieldAt(this.plan, err.field), err.message);
  }

  clearErrors() {
    for (const n of $$('.field-error', this.root)) { n.hidden = true; n.textContent = ''; }
    for (const n of $$('.invalid', this.root)) { n.classList.remove('invalid'); n.removeAttribute('aria-invalid'); }
  }

  /** Shows a server error beside the field it names (the longest data-field that prefixes it). */
  showError(err) {
    const field = err.field || '';
    let best = null;
    for (const n of $$('[data-field]', this.root)) {
      const k = n.dataset.field;
      if ((field === k || field.startsWith(`${k}.`) || field.startsWith(`${k}[`)) && (!best || k.length > best.dataset.field.length)) best = n;
    }
    // the nearest field (it or an enclosing one) with a message slot of its own
    while (best && !best.querySelector(':scope > .field-error')) best = best.parentElement?.closest('[data-field]') || null;
    if (!best) return false;
    const slot = best.querySelector(':scope > .field-error');
    slot.textContent = this.describeError(err);
    slot.hidden = false;
    slot.dataset.testid = 'pb-error';
    const folded = best.closest('details.pb-advanced');
    if (folded) folded.open = true; // a wrong advanced setting is not hidden
    if (best.classList.contains('pb-exercise')) return true; // about the whole exercise (e.g. its path)
    for (const input of best.querySelectorAll(':scope input, :scope select')) {
      input.classList.add('invalid');
      input.setAttribute('aria-invalid', 'true');
    }
    return true;
  }
}
