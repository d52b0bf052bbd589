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

/** What fitting the plan to the patient did, in a sentence or two ('' when nothing). */
function fittedText(fitted) {
  if (!fitted) return '';
  const parts = [];
  if (fitted.mirrored) parts.push('Mirrored for the patient\u2019s other arm.');
  if (fitted.resolved_places) {
    parts.push(fitted.calibrated
      ? `${fitted.resolved_places} place${fitted.resolved_places === 1 ? '' : 's'} set from the patient\u2019s reach calibration.`
      : `${fitted.resolved_places} place${fitted.resolved_places === 1 ? '' : 's'} shown for the robot\u2019s whole reach (no patient calibration).`);
  }
  for (const w of fitted.warnings || []) parts.push(`Check: ${w.field.replace(/^plan\./, '')} ${w.message}.`);
  return parts.length ? ` ${parts.join(' ')}` : '';
}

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
    this.patientId = null; // the plan is fitted to this patient (their arm, their reach)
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
      answer = await api.previewPlan(plan, 50, this.patientId);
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
      + `about ${answer.duration_s.toFixed(1)} s (rests included; active modes wait for the patient).`
      + fittedText(answer.fitted);
    this.els.summary.classList.toggle('warn', !!answer.fitted?.warnings?.length);
    this.hooks.planWarnings = answer.fitted?.warnings?.length || 0;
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
    const reach = a?.fitted?.calibrated ? a.fitted.reach : null;
    this.views.draw({ plan: a?.plan, movements, currentMovement: null, placing: this.placing, reach });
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
