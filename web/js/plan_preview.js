// The live preview of a plan being built: the server expands and validates it
// (POST /api/plans/preview, the same checks as creating a session) and samples every planned
// movement; the preview draws them in 3D, in the top and side views, and as the planned speed
// profile laid end to end on plan time. Debounced while typing; an answer for an older plan is
// dropped.
import { api } from './api.js';
import { Scene3D, webglAvailable } from './scene3d.js';
import { WorkspaceViews } from './workspace_views.js';
import { PlannedSpeedPlot } from './planned_speed_plot.js';

const DEBOUNCE_MS = 250;

export class PlanPreview {
  /** els: {scene, top, side, speed, summary}; hooks: the test hook object. */
  constructor(els, hooks) {
    this.els = els;
    this.hooks = hooks;
    this.views = new WorkspaceViews(els.top, els.side);
    this.speed = null;
    this.scene = null;
    this.timer = null;
    this.generation = 0;
    this.last = null; // the last good answer
    this.onResult = null; // (answer | null, error | null)
    this.describeError = (err) => err.message; // an error as the page words it
    this.placing = null; // the point a click on the views would place, ringed in them
  }

  ensureDrawn() {
    if (!this.speed) this.speed = new PlannedSpeedPlot(this.els.speed);
    if (!this.scene && webglAvailable()) this.scene = new Scene3D(this.els.scene);
    if (!this.scene && !this.els.scene.dataset.fallback) {
      this.els.scene.dataset.fallback = 'no-webgl';
      this.els.scene.textContent = 'This browser cannot draw 3D (no WebGL); the top and side views show the plan.';
    }
  }

  update(plan) {
    clearTimeout(this.timer);
    const generation = ++this.generation;
    this.timer = setTimeout(() => this.fetch(plan, generation), DEBOUNCE_MS);
  }

  async fetch(plan, generation) {
    this.ensureDrawn();
    let answer;
    try {
      answer = await api.previewPlan(plan);
    } catch (err) {
      if (generation !== this.generation) return;
      this.hooks.planPreviewError = err.message;
      this.els.summary.classList.add('bad');
      this.els.summary.textContent = err.status === 422 || err.status === 400
        ? `The plan cannot run yet: ${this.describeError(err)}` : `Preview failed: ${err.message}`;
      this.onResult?.(null, err);
      return;
    }
    if (generation !== this.generation) return;
    this.last = answer;
    this.draw();
    const ex = answer.plan.exercises.length;
    this.els.summary.classList.remove('bad');
    this.els.summary.textContent = `${ex} exercise${ex === 1 ? '' : 's'}, ${answer.trials_total} movements, `
      + `about ${answer.duration_s.toFixed(1)} s (rests included; active modes wait for the patient).`;
    this.hooks.planPreviewError = null;
    this.hooks.planPreviews++;
    this.hooks.planMovements = answer.movements.length;
    this.onResult?.(answer, null);
  }

  draw() {
    const a = this.last;
    if (!a) return;
    this.drawViews();
    this.scene?.setPlan(a.movements);
    this.speed.show(a.movements.map((m) => ({ start_s: m.start_s, preview: m.path })));
    this.hooks.planSpeedPoints = this.speed.points;
  }

  /** The top and side views of the last good answer, with the point being placed. */
  drawViews() {
    const a = this.last;
    const movements = a ? a.movements.map((m) => ({ ...m, points: m.path?.position })) : [];
    this.views.draw({ plan: a?.plan, movements, currentMovement: null, placing: this.placing });
  }

  /** Rings `point` (or nothing, null) as the one a click on the views places. */
  setPlacing(point) {
    this.placing = point;
    this.drawViews();
  }

  /** Called once per animation frame while the page shows. */
  render() {
    if (this.scene?.render()) this.hooks.planSceneRenders = this.scene.renders;
  }

  resize() {
    this.draw();
  }
}
