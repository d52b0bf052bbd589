// The workspace in 3D (three.js, orbit controls): the robot's cylinder-segment workspace, the
// planned paths, targets and obstacles of a plan, and live the hand, the bead, the ball and the
// hand's path so far. Used by the plan preview and the live session view.
//
// Robot base frame (docs/api.md): x forward, y to the patient's right, z up. three.js is y-up, so
// a robot point [x, y, z] is drawn at (y, z, -x): the default camera stands behind the patient
// and looks toward the robot. Nothing is drawn unless something changed (render() is called once
// per animation frame and returns at once when clean), and every live buffer has a fixed size.
import * as THREE from 'three';
import { OrbitControls } from '/vendor/three/OrbitControls.js';
import { WORKSPACE } from './workspace_views.js';
import { webglAvailable } from './webgl.js';

const TRAIL_POINTS = 4000; // the hand's path so far: fixed buffer, thinned by half when full
const ARC_STEPS = 48;
const COLORS = {
  background: 0xf7f9fb,
  workspace: 0x7ba8ae,
  column: 0x9aa5b1,
  path: 0x0b6e79,
  pathOther: 0xb8c4cf,
  pathCurrent: 0x0b6e79,
  offered: 0x5d9aa1,
  target: 0x0b6e79,
  start: 0x3e4c59,
  obstacle: 0xc05621,
  hand: 0x1d4ed8,
  trail: 0x1d4ed8,
  bead: 0xc05621,
  ball: 0xd97706,
  ballPath: 0xf0b36a,
};

export { webglAvailable };

export function toScene(p) {
  return new THREE.Vector3(p[1], p[2], -p[0]);
}

function lineOf(points, color, opts = {}) {
  const g = new THREE.BufferGeometry().setFromPoints(points.map(toScene));
  const m = opts.dashed
    ? new THREE.LineDashedMaterial({ color, dashSize: 0.01, gapSize: 0.007, transparent: true, opacity: opts.opacity ?? 1 })
    : new THREE.LineBasicMaterial({ color, transparent: opts.opacity !== undefined, opacity: opts.opacity ?? 1 });
  const line = new THREE.Line(g, m);
  if (opts.dashed) line.computeLineDistances();
  return line;
}

function disposeGroup(group) {
  for (const child of [...group.children]) {
    child.traverse((o) => {
      o.geometry?.dispose();
      if (o.material) (Array.isArray(o.material) ? o.material : [o.material]).forEach((m) => m.dispose());
    });
    group.remove(child);
  }
}

export class Scene3D {
  /** container: an element the canvas fills; W: the workspace (WORKSPACE's fields). */
  constructor(container, W = WORKSPACE) {
    this.container = container;
    this.W = W;
    // No MSAA: where WebGL runs on the CPU (SwiftShader) it costs more than the rest of a frame.
    this.renderer = new THREE.WebGLRenderer({ antialias: false });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.domElement.className = 'scene3d-canvas';
    this.renderer.domElement.setAttribute('aria-label', '3D view of the workspace: drag to orbit, scroll to zoom');
    this.renderer.domElement.tabIndex = 0;
    container.append(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(COLORS.background);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 20);
    this.camera.position.set(0.5, 0.62, 1.05);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, -0.1);
    this.controls.minDistance = 0.2;
    this.controls.maxDistance = 4;
    this.controls.update();
    this.controls.addEventListener('change', () => { this.dirty = true; });
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.75));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(0.5, 1.5, 1);
    this.scene.add(sun);

    this.workspaceGroup = new THREE.Group();
    this.planGroup = new THREE.Group();
    this.scene.add(this.workspaceGroup, this.planGroup);
    this.drawWorkspace();

    const sphere = (r, color) => new THREE.Mesh(new THREE.SphereGeometry(r, 20, 14), new THREE.MeshStandardMaterial({ color, roughness: 0.5 }));
    this.hand = sphere(0.012, COLORS.hand);
    this.bead = sphere(0.008, COLORS.bead);
    this.ball = sphere(0.02, COLORS.ball);
    for (const o of [this.hand, this.bead, this.ball]) { o.visible = false; this.scene.add(o); }

    this.trailPositions = new Float32Array(TRAIL_POINTS * 3);
    this.trailCount = 0;
    const tg = new THREE.BufferGeometry();
    tg.setAttribute('position', new THREE.BufferAttribute(this.trailPositions, 3).setUsage(THREE.DynamicDrawUsage));
    tg.setDrawRange(0, 0);
    this.trail = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: COLORS.trail }));
    this.trail.frustumCulled = false;
    this.scene.add(this.trail);

    this.pathLines = [];  // per movement index: the planned path line
    this.currentMovement = null;
    this.renders = 0;
    this.dirty = true;
    this.resizer = new ResizeObserver(() => this.resize());
    this.resizer.observe(container);
    this.resize();
  }

  resize() {
    const w = Math.max(160, Math.round(this.container.clientWidth));
    const h = Math.max(160, Math.round(this.container.clientHeight || w * 0.75));
    this.renderer.setSize(w, h, true);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  /** The workspace's outline: arcs at both radii, top and bottom, and the corner verticals. */
  drawWorkspace() {
    disposeGroup(this.workspaceGroup);
    const W = this.W;
    const at = (r, th, z) => [W.axisX - r * Math.cos(th), r * Math.sin(th), z];
    const arc = (r, z) => Array.from({ length: ARC_STEPS + 1 }, (_, i) => at(r, -W.rot + (2 * W.rot * i) / ARC_STEPS, z));
    for (const z of [W.zMin, W.zMax]) {
      for (const r of [W.rMin, W.rMax]) this.workspaceGroup.add(lineOf(arc(r, z), COLORS.workspace, { opacity: 0.8 }));
      for (const th of [-W.rot, W.rot]) this.workspaceGroup.add(lineOf([at(W.rMin, th, z), at(W.rMax, th, z)], COLORS.workspace, { opacity: 0.8 }));
    }
    for (const r of [W.rMin, W.rMax]) {
      for (const th of [-W.rot, W.rot]) this.workspaceGroup.add(lineOf([at(r, th, W.zMin), at(r, th, W.zMax)], COLORS.workspace, { opacity: 0.5 }));
    }
    this.workspaceGroup.add(lineOf(arc((W.rMin + W.rMax) / 2, W.zMin), COLORS.workspace, { dashed: true, opacity: 0.5 }));
    // the robot's column, and a floor grid at the bottom of the workspace
    const column = new THREE.Mesh(new THREE.CylinderGeometry(0.03, 0.03, W.zMax - W.zMin + 0.1, 16),
      new THREE.MeshStandardMaterial({ color: COLORS.column, transparent: true, opacity: 0.5 }));
    column.position.copy(toScene([W.axisX, 0, (W.zMin + W.zMax) / 2]));
    this.workspaceGroup.add(column);
    const grid = new THREE.GridHelper(1.2, 12, 0xcbd5df, 0xe6ebf0);
    grid.position.set(0, W.zMin, -0.15);
    this.workspaceGroup.add(grid);
    this.dirty = true;
  }

  /**
   * The planned movements, as POST /api/plans/preview or a session's `movements` give them
   * (each with `path.position`, or with only `from` and `to`); targets and starts as markers,
   * an up-and-over's obstacle under its apex, an intercept's ball flight.
   */
  setPlan(movements = []) {
    disposeGroup(this.planGroup);
    this.pathLines = [];
    const marks = new Map();
    const mark = (p, color, r) => {
      const key = p.map((v) => v.toFixed(4)).join(',');
      if (marks.has(key)) return;
      const m = new THREE.Mesh(new THREE.SphereGeometry(r, 16, 12), new THREE.MeshStandardMaterial({ color, transparent: true, opacity: 0.55 }));
      m.position.copy(toScene(p));
      marks.set(key, m);
      this.planGroup.add(m);
    };
    for (const mv of movements) {
      const points = mv.path?.position?.length ? mv.path.position : [mv.from, mv.to].filter(Array.isArray);
      const base = mv.is_return ? COLORS.pathOther : COLORS.path;
      const line = lineOf(points, base, { dashed: !!mv.is_return });
      line.userData.base = base;
      this.pathLines[mv.index] = line;
      this.planGroup.add(line);
      for (const o of mv.offered_paths || []) {
        if (o.target === 0) continue; // the main path already goes to the first target
        this.planGroup.add(lineOf(o.position, COLORS.offered, { dashed: true }));
      }
      for (const t of mv.targets || [mv.to]) if (Array.isArray(t)) mark(t, COLORS.target, 0.012);
      if (Array.isArray(mv.from)) mark(mv.from, COLORS.start, 0.008);
      if (mv.kind === 'up_and_over' && !mv.is_return && typeof mv.height_m === 'number') this.addObstacle(mv);
      if (mv.ball?.position?.length) this.planGroup.add(lineOf(mv.ball.position, COLORS.ballPath, { dashed: true }));
    }
    this.currentMovement = null;
    this.highlight(null);
    this.dirty = true;
  }

  /** The obstacle an up-and-over reaches over: a block under the apex, 70% of the lift high. */
  addObstacle(mv) {
    const a = toScene(mv.from);
    const b = toScene(mv.to);
    const dir = new THREE.Vector3().subVectors(b, a);
    const length = dir.length();
    if (length < 1e-6) return;
    const base = Math.min(a.y, b.y);
    const height = mv.height_m * 0.7;
    const box = new THREE.Mesh(new THREE.BoxGeometry(0.1, height, Math.min(0.03, length / 3)),
      new THREE.MeshStandardMaterial({ color: COLORS.obstacle, transparent: true, opacity: 0.35 }));
    const mid = new THREE.Vector3().addVectors(a, b).multiplyScalar(0.5);
    box.position.set(mid.x, base + height / 2 - 0.005, mid.z);
    box.rotation.y = Math.atan2(dir.x, dir.z);
    this.planGroup.add(box);
  }

  /** Draws the movement `index` (or none) as the current one. */
  highlight(index) {
    if (index === this.currentMovement) return;
    this.currentMovement = index;
    this.pathLines.forEach((line, i) => {
      if (!line) return;
      const current = index === null || i === index;
      line.material.transparent = !current;
      line.material.opacity = current ? 1 : 0.3;
      line.material.color.setHex(index !== null && i === index ? COLORS.pathCurrent : line.userData.base);
    });
    this.dirty = true;
  }

  /** Live positions ([x, y, z] or null each). */
  setLive({ hand, bead, ball }) {
    for (const [obj, p] of [[this.hand, hand], [this.bead, bead], [this.ball, ball]]) {
      obj.visible = Array.isArray(p);
      if (obj.visible) obj.position.copy(toScene(p));
    }
    this.dirty = true;
  }

  /** Appends hand positions to the path so far; thins it by half when the buffer is full. */
  addTrail(points) {
    const buf = this.trailPositions;
    for (const p of points) {
      if (this.trailCount === TRAIL_POINTS) {
        for (let i = 0; i < TRAIL_POINTS / 2; i++) buf.copyWithin(i * 3, i * 6, i * 6 + 3);
        this.trailCount = TRAIL_POINTS / 2;
      }
      const k = this.trailCount * 3;
      buf[k] = p[1]; buf[k + 1] = p[2]; buf[k + 2] = -p[0];
      this.trailCount++;
    }
    const g = this.trail.geometry;
    g.setDrawRange(0, this.trailCount);
    g.attributes.position.needsUpdate = true;
    this.dirty = true;
  }

  clearTrail() {
    this.trailCount = 0;
    this.trail.geometry.setDrawRange(0, 0);
    this.dirty = true;
  }

  get trailPoints() { return this.trailCount; }

  /** Draws if anything changed; returns whether it drew. */
  render() {
    if (!this.dirty) return false;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
    this.renders++;
    return true;
  }

  destroy() {
    this.resizer.disconnect();
    this.controls.dispose();
    disposeGroup(this.planGroup);
    disposeGroup(this.workspaceGroup);
    this.renderer.dispose();
    this.renderer.domElement.remove();
  }
}
