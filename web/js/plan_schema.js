// The fields of a plan's exercise by kind and mode, as docs/api.md "Plans" lists them: what the
// plan builder shows, with the server's defaults as placeholders and its ranges as input limits.
// The server has the last word: every plan is validated by POST /api/plans/preview, whose errors
// name the field (plan.exercises[i].field) and are shown beside it.

export const KINDS = {
  point_to_point: 'Point to point',
  up_and_over: 'Up and over',
  superposition: 'Superposition',
  fork: 'Fork (target choice)',
  intercept: 'Intercept (catch a ball)',
};

export const MODES = {
  passive: 'Passive',
  active_assisted: 'Active-assisted',
  active: 'Active',
};

// A fork needs the patient to choose, so not passive.
export function modesFor(kind) {
  return kind === 'fork' ? ['active_assisted', 'active'] : Object.keys(MODES);
}

// type: number | integer | bool | point | points | time_map | parts | launch
const F = {
  duration_s: { label: 'Movement duration', unit: 's', type: 'number', min: 0.2, max: 30, step: 0.1, default: 2 },
  repetitions: { label: 'Repetitions', type: 'integer', min: 1, max: 100, default: 1 },
  rest_s: { label: 'Rest before each movement', unit: 's', type: 'number', min: 0, max: 60, step: 0.1, default: 0.5 },
  return_to_start: { label: 'Return to the start after each target', type: 'bool', default: false },
  stiffness_n_per_m: { label: 'Bead stiffness', unit: 'N/m', type: 'number', min: 0, max: 5000, step: 50, default: 1000 },
  damping_ns_per_m: { label: 'Bead damping', unit: 'N·s/m', type: 'number', min: 0, max: 500, step: 5, default: 40 },
  assistance: { label: 'Assistance', unit: '0–1', type: 'number', min: 0, max: 1, step: 0.05, default: 1 },
  force_cap_n: { label: 'Force cap', unit: 'N', type: 'number', min: 1, max: 100, step: 1, default: 100 },
  target_radius_m: { label: 'Target radius', unit: 'm', type: 'number', min: 0.005, max: 0.1, step: 0.005, default: 0.02 },
  time_map: { label: 'Time map', type: 'time_map' },
  start: { label: 'Start', type: 'point', default: [0, 0, 0] },
  from: { label: 'From', type: 'point', default: [0, 0, 0] },
  to: { label: 'To', type: 'point', required: true, initial: [0.12, 0, 0] },
  target: { label: 'Target', type: 'point', required: true, initial: [0.12, 0, 0] },
  targets: { label: 'Targets', type: 'points', required: true, min: 1, max: 50, initial: [[0.12, 0, 0]] },
  fork_targets: { key: 'targets', label: 'Offered targets', type: 'points', required: true, min: 2, max: 8, initial: [[0.12, -0.08, 0], [0.12, 0.08, 0]] },
  height_m: { label: 'Lift height', unit: 'm', type: 'number', min: 0.01, max: 0.3, step: 0.01, required: true, initial: 0.06 },
  parts: { label: 'Later displacements', type: 'parts', required: true, initial: [{ displacement: [0, 0, 0.08], start_s: 1 }] },
  launch: { label: 'Ball launch', type: 'launch', required: true, initial: { position: [-1, 0, 0.1], velocity: [2, 0, 2.5] } },
  force_threshold_n: { label: 'Initiation force', unit: 'N', type: 'number', min: 0.5, max: 50, step: 0.5, default: 3 },
  initiation_timeout_s: { label: 'Robot starts after', unit: 's', type: 'number', min: 0.5, max: 120, step: 0.5, default: 10 },
  corridor_m: { label: 'Corridor', unit: 'm', type: 'number', min: 0.001, max: 0.2, step: 0.005, default: 0.02 },
  stall_s: { label: 'Stall after', unit: 's', type: 'number', min: 0.5, max: 60, step: 0.5, default: 3 },
  movement_timeout_s: { label: 'Movement time-out', unit: 's', type: 'number', min: 1, max: 3600, step: 1, default: 120 },
};

const KIND_FIELDS = {
  point_to_point: ['start', 'targets'],
  up_and_over: ['from', 'to', 'height_m'],
  superposition: ['start', 'target', 'parts'],
  fork: ['start', 'fork_targets'],
  intercept: ['start', 'launch'],
};

const COMMON = ['duration_s', 'repetitions', 'rest_s', 'return_to_start', 'time_map'];
const GUIDANCE = ['stiffness_n_per_m', 'damping_ns_per_m', 'assistance', 'force_cap_n', 'target_radius_m'];

function modeFields(kind, mode) {
  if (mode === 'active_assisted') return ['force_threshold_n', 'initiation_timeout_s'];
  if (mode === 'active') {
    return ['corridor_m', 'stall_s', ...(kind === 'intercept' ? [] : ['movement_timeout_s']),
      ...(kind === 'fork' ? ['force_threshold_n'] : [])];
  }
  return [];
}

/** The field groups an exercise of this kind and mode takes: [{title, fields: [{name, key, ...}]}]. */
export function fieldGroups(kind, mode) {
  const spec = (name) => ({ name, key: F[name].key || name, ...F[name] });
  return [
    { title: 'Where', fields: KIND_FIELDS[kind].map(spec) },
    { title: 'Timing', fields: COMMON.map(spec) },
    { title: MODES[mode], fields: modeFields(kind, mode).map(spec) },
    { title: 'Guidance', fields: GUIDANCE.map(spec) },
  ].filter((g) => g.fields.length);
}

/** The JSON keys an exercise of this kind and mode may have. */
export function allowedKeys(kind, mode) {
  return new Set(['kind', 'mode', ...fieldGroups(kind, mode).flatMap((g) => g.fields.map((f) => f.key))]);
}

/** The time maps a mode allows (docs/api.md: passive linear|quadratic, assisted linear, active progress). */
export function timeMapsFor(mode) {
  if (mode === 'active') return ['progress'];
  if (mode === 'active_assisted') return ['linear'];
  return ['linear', 'quadratic'];
}

/** A new exercise of `kind`: its required fields filled with a sensible first value. */
export function newExercise(kind = 'point_to_point', mode) {
  const m = mode && modesFor(kind).includes(mode) ? mode : modesFor(kind)[0];
  return conform({ kind, mode: m }, kind, m);
}

/**
 * The exercise changed to `kind` and `mode`: keeps the fields both share, drops the others, and
 * fills the new kind's required ones (a point list carries over between point_to_point and fork).
 */
export function conform(ex, kind, mode) {
  const keep = allowedKeys(kind, mode);
  const out = { kind, mode };
  for (const [k, v] of Object.entries(ex)) if (keep.has(k) && k !== 'kind' && k !== 'mode') out[k] = v;
  if (out.time_map && !timeMapsFor(mode).includes(out.time_map.kind)) delete out.time_map;
  for (const g of fieldGroups(kind, mode)) {
    for (const f of g.fields) {
      if (!f.required || out[f.key] !== undefined) continue;
      if (f.key === 'targets' && Array.isArray(ex.targets) && ex.targets.length >= (f.min || 1)) out.targets = ex.targets;
      else out[f.key] = structuredClone(f.initial);
    }
  }
  if (kind === 'fork' && Array.isArray(out.targets) && out.targets.length < 2) out.targets = structuredClone(F.fork_targets.initial);
  return out;
}
