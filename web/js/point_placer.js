// Click-to-place on the new-session page: an exercise's point (its start, target, targets, …) set
// by a click on the preview's top view (x and y; z kept) or side view (x and z; y kept). Which
// point a click places is the one chosen in "Place by clicking" beside the views; it follows the
// point field that last had the focus, and is ringed in both views. A click outside the robot's
// reach is refused in words, the point left as it was; one inside sets the point's fields as if
// typed (in cm; the plan keeps metres), and so the plan JSON and the preview.
import { fmtPointCm } from './dom.js';
import { inWorkspace, reachProblem } from './workspace_views.js';

const SNAP_M = 0.005; // a click lands on the points' typing step, 0.5 cm

const snap = (v) => Math.round(Math.round(v / SNAP_M) * SNAP_M * 1e6) / 1e6;

export class PointPlacer {
  /**
   * els: {top, side} the preview's canvases, {select, hint, message}; builder: the PlanBuilder;
   * preview: the PlanPreview (its views map pixels to the workspace); hooks: the test hook.
   */
  constructor(els, builder, preview, hooks) {
    this.els = els;
    this.builder = builder;
    this.preview = preview;
    this.hooks = hooks;
    this.path = null; // the point a click places
    hooks.placing = null;
    hooks.pointsPlaced = 0;
    hooks.placeRefusals = 0;
    // canvas CSS pixels of the workspace centre and pixels per metre, as the views are drawn now
    Object.defineProperty(hooks, 'placeMap', { get: () => preview.views.mapping(), enumerable: true, configurable: true });
    els.select.addEventListener('change', () => this.choose(els.select.value || null));
    builder.onPointFocus = (path) => this.choose(path);
    for (const [name, canvas] of [['top', els.top], ['side', els.side]]) {
      canvas.addEventListener('click', (e) => this.click(name, e));
    }
  }

  /** After every edit of the plan: the list of points, keeping the one chosen while it exists. */
  refresh() {
    const points = this.builder.placeablePoints();
    const { select } = this.els;
    select.replaceChildren(...points.map((p) => new Option(p.label, p.path)));
    select.disabled = !points.length;
    if (!points.some((p) => p.path === this.path)) {
      // the first exercise's first point after its start (its target), else its start
      const first = points.filter((p) => p.path.startsWith('plan.exercises[0].'));
      this.path = (first[1] || first[0] || points[0])?.path ?? null;
    }
    this.show(points);
  }

  choose(path) {
    if (path === this.path) return;
    this.path = path;
    this.setMessage('');
    this.show(this.builder.placeablePoints());
  }

  show(points) {
    const current = points.find((p) => p.path === this.path) || null;
    const { select, hint, top, side } = this.els;
    if (current) select.value = current.path;
    for (const c of [top, side]) c.classList.toggle('placing', !!current);
    hint.textContent = current
      ? `Click the top view to set x and y of ${current.label}, now at ${fmtPointCm(current.point)}; the side view sets x and z. Typing in cm works too.`
      : '';
    this.hooks.placing = current?.path ?? null;
    this.preview.setPlacing(current?.point ?? null);
  }

  click(name, e) {
    const current = this.builder.placeablePoints().find((p) => p.path === this.path);
    if (!current) return;
    // (offsetX/Y: CSS pixels from the canvas's padding box, where the views draw)
    const { point, fitted } = this.preview.views.pointAt(name, e.offsetX, e.offsetY, current.point);
    if (fitted) this.preview.drawViews();
    const p = point.map(snap);
    if (!inWorkspace(p)) {
      this.hooks.placeRefusals++;
      this.setMessage(`Not placed: ${fmtPointCm(p)} is outside the robot's reach: ${reachProblem(p)}. ${current.label} stays at ${fmtPointCm(current.point)}.`, true);
      return;
    }
    this.builder.placePoint(current.path, p);
    this.hooks.pointsPlaced++;
    this.setMessage(`${current.label} placed at ${fmtPointCm(p)}.`);
    this.show(this.builder.placeablePoints());
  }

  setMessage(text, refused = false) {
    const { message } = this.els;
    message.textContent = text;
    message.classList.toggle('bad', refused);
    message.dataset.refused = String(refused);
  }
}
