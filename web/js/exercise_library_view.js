// The exercise library on the new-session page (GET /api/presets, docs/api.md "Exercise library"):
// presets grouped by goal, each with its picture (drawn by the server from its planned path,
// fitted to this patient's reach) and its purpose. Ticking presets and "Use chosen" makes them
// the plan's exercises (or "Add to plan" appends them); the plan's exercise can be saved as the
// therapist's own preset (a new version when the name is taken).
import { api } from './api.js';
import { $, el } from './dom.js';

export class ExerciseLibraryView {
  /** root: the library's element; builder: the PlanBuilder; onPlan(plan) after the plan changed. */
  constructor(root, builder, onPlan, hooks) {
    this.root = root;
    this.builder = builder;
    this.onPlan = onPlan;
    this.hooks = hooks;
    this.presets = [];
    this.goals = [];
    this.patientId = null;
    this.chosen = [];  // preset ids, in the order they were ticked
    $('#library-use').addEventListener('click', () => this.use(false));
    $('#library-add').addEventListener('click', () => this.use(true));
    $('#preset-save').addEventListener('click', () => this.save());
  }

  async load(patientId) {
    this.patientId = patientId;
    this.chosen = [];
    const status = $('#library-status');
    status.textContent = 'Loading the exercise library…';
    try {
      const answer = await api.presets();
      this.presets = answer.presets;
      this.goals = answer.goals;
      status.textContent = '';
    } catch (err) {
      this.presets = [];
      status.textContent = `Could not load the exercise library: ${err.message}`;
    }
    this.render();
  }

  render() {
    const list = $('#library-list');
    const byGoal = this.goals.map((g) => ({ goal: g, presets: this.presets.filter((p) => p.goal === g.name) }))
      .filter((g) => g.presets.length);
    list.replaceChildren(...byGoal.map(({ goal, presets }) => el('section', { class: 'library-goal', dataset: { goal: goal.name } },
      el('h3', {}, goal.label),
      el('div', { class: 'library-cards' }, ...presets.map((p) => this.card(p))))));
    const select = $('#preset-goal');
    select.replaceChildren(...this.goals.map((g) => new Option(g.label, g.name)));
    this.updateButtons();
    this.hooks.presetsListed = this.presets.length;
  }

  card(p) {
    const box = el('input', { type: 'checkbox', value: String(p.id), dataset: { testid: 'preset-choose' },
      'aria-label': `Choose ${p.name}` });
    box.checked = this.chosen.includes(p.id);
    box.addEventListener('change', () => {
      this.chosen = box.checked ? [...this.chosen, p.id] : this.chosen.filter((id) => id !== p.id);
      this.updateButtons();
    });
    const picture = `${p.picture}${this.patientId ? `?patient_id=${this.patientId}` : ''}`;
    return el('label', { class: 'preset-card', dataset: { testid: 'preset-card', presetKey: p.key } },
      el('img', { src: picture, alt: `${p.name}: its planned path from above and from the side`, width: 252, height: 120, loading: 'lazy' }),
      el('span', { class: 'preset-head' }, box, el('strong', {}, p.name),
        p.shipped ? el('span', { class: 'badge', title: 'Shipped with Bead: read-only' }, 'Bead') : el('span', { class: 'badge badge-own' }, `yours, v${p.version}`)),
      el('span', { class: 'preset-purpose small muted' }, p.purpose));
  }

  updateButtons() {
    const n = this.chosen.length;
    $('#library-use').disabled = n === 0;
    $('#library-add').disabled = n === 0;
    $('#library-use').textContent = n ? `Use the ${n} chosen` : 'Use the chosen';
  }

  use(append) {
    const exercises = this.chosen.map((id) => this.presets.find((p) => p.id === id)).filter(Boolean)
      .map((p) => structuredClone(p.exercise));
    if (!exercises.length) return;
    const plan = structuredClone(this.builder.getPlan());
    plan.exercises = append ? [...plan.exercises, ...exercises] : exercises;
    this.onPlan(plan);
    $('#library-status').textContent = `${append ? 'Added' : 'The plan is now'} ${exercises.length} exercise${exercises.length === 1 ? '' : 's'} from the library.`;
  }

  async save() {
    const status = $('#preset-status');
    const plan = this.builder.getPlan();
    const index = Math.max(0, Number($('#preset-exercise').value || 1) - 1);
    const exercise = plan.exercises[index];
    if (!exercise) {
      status.textContent = `The plan has no exercise ${index + 1}.`;
      return;
    }
    try {
      const saved = await api.savePreset({
        name: $('#preset-name').value, goal: $('#preset-goal').value, purpose: $('#preset-purpose').value, exercise,
      });
      status.textContent = `Saved “${saved.name}” (version ${saved.version}).`;
      await this.load(this.patientId);
    } catch (err) {
      status.textContent = err.field ? `${err.field}: ${err.message}` : err.message;
    }
  }
}
