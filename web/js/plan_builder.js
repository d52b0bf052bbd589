// The plan builder: a form for every exercise kind and mode (web/js/plan_schema.js), edited in
// place on a plan object with the JSON field names of docs/api.md. An empty number field means
// the server's default (shown as its placeholder). Every input's wrapper carries data-field, the
// path the server uses in its errors (plan.exercises[0].targets[1]), so showError() puts a
// server message beside the field it names.
import { $$, el } from './dom.js';
import { KINDS, MODES, modesFor, fieldGroups, timeMapsFor, newExercise, conform } from './plan_schema.js';

const MAX_EXERCISES = 20;
const AXES = ['x', 'y', 'z'];

function numberOrUndefined(input) {
  const v = input.value.trim();
  if (v === '') return undefined;
  const n = Number(v);
  return Number.isFinite(n) ? n : v; // the server names a non-number as such
}

export class PlanBuilder {
  /** root: the builder's element; onChange(plan) after every edit. */
  constructor(root, onChange) {
    this.root = root;
    this.onChange = onChange;
    this.plan = { exercises: [newExercise()] };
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
    const list = this.plan.exercises.map((ex, i) => this.exerciseCard(ex, i));
    const addKind = el('select', { class: 'pb-add-kind', 'aria-label': 'Kind of exercise to add', dataset: { testid: 'pb-add-kind' } },
      ...Object.entries(KINDS).map(([k, label]) => el('option', { value: k }, label)));
    const add = el('button', {
      type: 'button', class: 'btn', dataset: { testid: 'pb-add' },
      disabled: this.plan.exercises.length >= MAX_EXERCISES,
      onclick: () => { this.plan.exercises.push(newExercise(addKind.value)); this.changed(true); this.focusExercise(this.plan.exercises.length - 1); },
    }, '+ Add exercise');
    const cap = this.numberInput({ label: 'Session force cap', unit: 'N', min: 1, max: 100, step: 1, default: 100 },
      this.plan.force_cap_n, (v) => { if (v === undefined) delete this.plan.force_cap_n; else this.plan.force_cap_n = v; }, 'plan.force_cap_n');
    this.root.replaceChildren(
      el('div', { class: 'pb-plan-fields' }, cap),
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
    const kind = el('select', { 'aria-label': `Exercise ${i + 1} kind`, dataset: { testid: 'pb-kind' } },
      ...Object.entries(KINDS).map(([k, label]) => el('option', { value: k, selected: k === ex.kind }, label)));
    kind.addEventListener('change', () => {
      const mode = modesFor(kind.value).includes(ex.mode) ? ex.mode : modesFor(kind.value)[0];
      this.plan.exercises[i] = conform(ex, kind.value, mode);
      this.changed(true);
      this.focusExercise(i);
    });
    const mode = el('select', { 'aria-label': `Exercise ${i + 1} mode`, dataset: { testid: 'pb-mode' } },
      ...modesFor(ex.kind).map((m) => el('option', { value: m, selected: m === (ex.mode || 'passive') }, MODES[m])));
    mode.addEventListener('change', () => {
      this.plan.exercises[i] = conform(ex, ex.kind, mode.value);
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
        tool('Duplicate', 'Copy', () => { this.plan.exercises.splice(i + 1, 0, structuredClone(ex)); this.changed(true); }, n >= MAX_EXERCISES),
        tool('Remove', '✕', () => { this.plan.exercises.splice(i, 1); this.changed(true); }, n <= 1)));
    const groups = fieldGroups(ex.kind, ex.mode || 'passive').map((g) => el('fieldset', { class: 'pb-group' },
      el('legend', {}, g.title),
      ...g.fields.map((f) => this.fieldInput(ex, f, `${path}.${f.key}`))));
    return el('li', { class: 'pb-exercise', dataset: { testid: 'pb-exercise', field: path, kind: ex.kind } },
      head, el('p', { class: 'field-error pb-exercise-error', hidden: true }), el('div', { class: 'pb-groups' }, ...groups));
  }

  fieldInput(ex, f, path) {
    const set = (v) => { if (v === undefined) delete ex[f.key]; else ex[f.key] = v; };
    switch (f.type) {
      case 'number':
      case 'integer':
        return this.numberInput(f, ex[f.key], set, path);
      case 'bool': {
        const box = el('input', { type: 'checkbox', checked: !!ex[f.key] });
        box.addEventListener('change', () => { set(box.checked ? true : undefined); this.changed(false); });
        return el('div', { class: 'pb-field pb-bool', dataset: { field: path } }, el('label', {}, box, ` ${f.label}`), el('p', { class: 'field-error', hidden: true }));
      }
      case 'point':
        return this.pointField(f.label, ex[f.key] ?? f.default, (p) => set(p), path, f.default);
      case 'points':
        return this.pointsField(ex, f, path);
      case 'time_map':
        return this.timeMapField(ex, path);
      case 'parts':
        return this.partsField(ex, path);
      case 'launch':
        return this.launchField(ex, path);
      default:
        return el('p', {}, `unsupported field ${f.key}`);
    }
  }

  numberInput(f, value, set, path) {
    const input = el('input', {
      type: 'number', min: f.min, max: f.max, step: f.step ?? (f.type === 'integer' ? 1 : 'any'),
      placeholder: f.default !== undefined ? String(f.default) : '', value: value ?? '', inputmode: 'decimal',
      'aria-label': f.label,
    });
    input.addEventListener('input', () => { set(numberOrUndefined(input)); this.changed(false); });
    return el('div', { class: 'pb-field', dataset: { field: path } },
      el('label', {}, el('span', { class: 'pb-label' }, f.label, f.unit ? el('span', { class: 'pb-unit' }, ` (${f.unit})`) : null), input),
      el('p', { class: 'field-error', hidden: true }));
  }

  /** Three number inputs in metres; `onSet` gets the new point. */
  pointField(label, point, onSet, path, placeholder) {
    const p = Array.isArray(point) ? [...point] : [0, 0, 0];
    const inputs = AXES.map((a, k) => {
      const input = el('input', { type: 'number', step: 0.01, value: Array.isArray(point) ? p[k] : '', placeholder: placeholder ? placeholder[k] : '', 'aria-label': `${label} ${a} (m)`, class: 'pb-coord' });
      input.addEventListener('input', () => {
        const v = numberOrUndefined(input);
        p[k] = v === undefined ? 0 : v;
        onSet([...p]);
        this.changed(false);
      });
      return el('label', { class: 'pb-axis' }, el('span', {}, a), input);
    });
    return el('div', { class: 'pb-field pb-point', dataset: { field: path } },
      el('span', { class: 'pb-label' }, label, el('span', { class: 'pb-unit' }, ' (m)')), el('div', { class: 'pb-coords' }, ...inputs),
      el('p', { class: 'field-error', hidden: true }));
  }

  pointsField(ex, f, path) {
    const list = ex[f.key] || (ex[f.key] = []);
    const rows = list.map((pt, j) => el('div', { class: 'pb-list-row' },
      this.pointField(`${f.key === 'targets' ? 'Target' : 'Point'} ${j + 1}`, pt, (p) => { list[j] = p; }, `${path}[${j}]`),
      el('button', { type: 'button', class: 'btn btn-small btn-icon', 'aria-label': `Remove target ${j + 1}`, title: 'Remove', disabled: list.length <= f.min,
        onclick: () => { list.splice(j, 1); this.changed(true); } }, '✕')));
    const add = el('button', { type: 'button', class: 'btn btn-small', dataset: { testid: 'pb-add-target' }, disabled: list.length >= f.max,
      onclick: () => { const last = list[list.length - 1] || [0.1, 0, 0]; list.push([last[0], Number((last[1] + 0.05).toFixed(3)), last[2]]); this.changed(true); } }, '+ Target');
    return el('div', { class: 'pb-field pb-list', dataset: { field: path } }, el('span', { class: 'pb-label' }, f.label), ...rows, add, el('p', { class: 'field-error', hidden: true }));
  }

  timeMapField(ex, path) {
    const kinds = timeMapsFor(ex.mode || 'passive');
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
    return el('div', { class: 'pb-field', dataset: { field: path } }, el('label', {}, el('span', { class: 'pb-label' }, 'Time map'), select), bBox, el('p', { class: 'field-error', hidden: true }));
  }

  partsField(ex, path) {
    if (!Array.isArray(ex.parts)) { delete ex.switch_at_s; delete ex.new_target; ex.parts = ex.parts || []; }
    const parts = ex.parts;
    const rows = parts.map((part, j) => {
      const p = `${path}[${j}]`;
      return el('div', { class: 'pb-part' },
        this.pointField(`Displacement ${j + 1}`, part.displacement, (d) => { part.displacement = d; }, `${p}.displacement`),
        this.numberInput({ label: 'Starts after', unit: 's', min: 0, max: 60, step: 0.1 }, part.start_s, (v) => { part.start_s = v; }, `${p}.start_s`),
        this.numberInput({ label: 'Duration', unit: 's', min: 0.2, max: 30, step: 0.1, default: ex.duration_s ?? 2 }, part.duration_s,
          (v) => { if (v === undefined) delete part.duration_s; else part.duration_s = v; }, `${p}.duration_s`),
        el('button', { type: 'button', class: 'btn btn-small', disabled: parts.length <= 1, onclick: () => { parts.splice(j, 1); this.changed(true); } }, 'Remove'));
    });
    const add = el('button', { type: 'button', class: 'btn btn-small', disabled: parts.length >= 8,
      onclick: () => { parts.push({ displacement: [0, 0.05, 0], start_s: 0.5 }); this.changed(true); } }, '+ Displacement');
    return el('div', { class: 'pb-field pb-list', dataset: { field: path } }, el('span', { class: 'pb-label' }, 'Later displacements (eqs 16–18)'), ...rows, add, el('p', { class: 'field-error', hidden: true }));
  }

  launchField(ex, path) {
    const launch = ex.launch || (ex.launch = { position: [-1, 0, 0.1], velocity: [2, 0, 2.5] });
    return el('div', { class: 'pb-field pb-list', dataset: { field: path } },
      el('span', { class: 'pb-label' }, 'Ball launch'),
      this.pointField('Position', launch.position, (p) => { launch.position = p; }, `${path}.position`),
      this.pointField('Velocity (m/s)', launch.velocity, (v) => { launch.velocity = v; }, `${path}.velocity`),
      el('p', { class: 'field-error', hidden: true }));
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
    slot.textContent = err.message;
    slot.hidden = false;
    slot.dataset.testid = 'pb-error';
    if (best.classList.contains('pb-exercise')) return true; // about the whole exercise (e.g. its path)
    for (const input of best.querySelectorAll(':scope input, :scope select')) {
      input.classList.add('invalid');
      input.setAttribute('aria-invalid', 'true');
    }
    return true;
  }
}
