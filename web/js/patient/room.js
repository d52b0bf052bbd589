// The patient's virtual room (three.js): a table seen from the patient's seat, a mat where the
// robot reaches, targets as glowing discs (on a stand when they are raised: a shelf), the
// up-and-over's block, an intercept's ball in flight, the bead as a soft glowing light to
// follow and the hand as a simple avatar, each with a soft shadow on the table. Big, bright
// shapes on a dark room, to read from 3 m away.
//
// Robot frame (docs/api.md): x forward (away from the patient), y to the patient's right, z up.
// The screen's frame is the robot's mirrored (y → −y) for a left-affected arm; three.js is y-up,
// so a screen point [x, y, z] is drawn at (y, z, −x) and the camera, at the patient's eyes,
// looks along −z.
import * as THREE from 'three';
import { WORKSPACE } from '../workspace_views.js';
import { webglAvailable } from '../webgl.js';

const COLORS = {
  background: 0x16233a,
  floor: 0x2a3446,
  wall: 0x2b3d5a,
  wallSide: 0x233349,
  window: 0x6d98c6,
  frame: 0xdfe7f1,
  table: 0xa77c50,
  tableEdge: 0x8a6239,
  mat: 0x2f4a66,
  matEdge: 0x7fa6c9,
  target: 0x35f0a0,
  targetRim: 0xffffff,
  home: 0xe8eef6,
  catch: 0xffd23f,
  stand: 0xd9b48a,
  obstacle: 0xff5c7a,
  obstacleStripe: 0xffffff,
  bead: 0xffd84d,
  hand: 0x8fd0ff,
  handDark: 0x4a90c8,
  ball: 0xff7a2f,
  shadow: 0x000000,
};
const MAX_TARGETS = 8;
const TARGET_R = 0.034;    // drawn radius: larger than the plan's 2 cm to be seen across a room
const BEAD_R = 0.02;
const BALL_R = 0.03;
const BALL_GHOSTS = 6;
const STAND_MIN_M = 0.03;  // a target this far above the table stands on a block (a shelf)

/** Robot [x, y, z] → three.js, mirrored or not. */
export function toThree(p, mirrored, out = new THREE.Vector3()) {
  return out.set(mirrored ? -p[1] : p[1], p[2], -p[0]);
}

function glowTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 128;
  const g = c.getContext('2d');
  const grad = g.createRadialGradient(64, 64, 0, 64, 64, 64);
  grad.addColorStop(0, 'rgba(255,255,255,1)');
  grad.addColorStop(0.25, 'rgba(255,255,255,0.55)');
  grad.addColorStop(0.6, 'rgba(255,255,255,0.12)');
  grad.addColorStop(1, 'rgba(255,255,255,0)');
  g.fillStyle = grad;
  g.fillRect(0, 0, 128, 128);
  const tex = new THREE.CanvasTexture(c);
  tex.colorSpace = THREE.SRGBColorSpace;
  return tex;
}

function shadowTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 64;
  const g = c.getContext('2d');
  const grad = g.createRadialGradient(32, 32, 0, 32, 32, 32);
  grad.addColorStop(0, 'rgba(0,0,0,0.6)');
  grad.addColorStop(0.6, 'rgba(0,0,0,0.25)');
  grad.addColorStop(1, 'rgba(0,0,0,0)');
  g.fillStyle = grad;
  g.fillRect(0, 0, 64, 64);
  return new THREE.CanvasTexture(c);
}

/** Whether WebGL runs in software here (SwiftShader, llvmpipe): then no MSAA, it costs too much. */
function softwareGl() {
  try {
    const gl = document.createElement('canvas').getContext('webgl');
    if (!gl) return true;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(String(name));
  } catch {
    return true;
  }
}

/** Static surfaces merged into one unlit mesh, lit once here (a sun and a sky) by their normals. */
class Baker {
  constructor() {
    this.positions = [];
    this.colors = [];
    this.light = new THREE.Vector3(-0.35, 0.85, 0.45).normalize();
  }

  add(geometry, hex, matrix, lit = true) {
    const g = geometry.index ? geometry.toNonIndexed() : geometry;
    g.applyMatrix4(matrix);
    const p = g.attributes.position;
    const n = g.attributes.normal;
    const c = new THREE.Color(hex);
    const normal = new THREE.Vector3();
    for (let i = 0; i < p.count; i++) {
      normal.fromBufferAttribute(n, i);
      const shade = lit ? 0.42 + 0.5 * Math.max(0, normal.dot(this.light)) + 0.08 * Math.max(0, normal.y) : 1;
      this.positions.push(p.getX(i), p.getY(i), p.getZ(i));
      this.colors.push(c.r * shade, c.g * shade, c.b * shade);
    }
    geometry.dispose();
    if (g !== geometry) g.dispose();
  }

  mesh() {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(this.positions, 3));
    g.setAttribute('color', new THREE.Float32BufferAttribute(this.colors, 3));
    return new THREE.Mesh(g, new THREE.MeshBasicMaterial({ vertexColors: true }));
  }
}

export { webglAvailable };

export class Room {
  constructor(container, { reducedMotion = false } = {}) {
    this.container = container;
    this.reducedMotion = reducedMotion;
    this.mirrored = false;
    this.tableZ = -0.012;
    this.software = softwareGl();
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.software, powerPreference: 'high-performance' });
    this.baseRatio = Math.min(window.devicePixelRatio || 1, 2);
    this.scale = 1;
    this.renderer.setPixelRatio(this.baseRatio);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    const canvas = this.renderer.domElement;
    canvas.className = 'room-canvas';
    canvas.setAttribute('aria-hidden', 'true'); // the container carries the description
    container.append(canvas);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(COLORS.background);
    this.camera = new THREE.PerspectiveCamera(45, 16 / 9, 0.02, 20);
    this.glow = glowTexture();
    this.shadowTex = shadowTexture();

    this.scene.add(new THREE.HemisphereLight(0xe6efff, 0x3b2c1e, 1.25));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(-0.6, 2.2, 1.2);
    this.scene.add(sun);

    this.static = new THREE.Group();
    this.scene.add(this.static);
    this.buildDynamic();
    this.setTable(this.tableZ, false);

    this.size = { w: 0, h: 0 };
    this.resize();
    this.ro = new ResizeObserver(() => this.resize());
    this.ro.observe(container);
    this.renders = 0;
    this.tmp = new THREE.Vector3();
  }

  /** The table's height (robot z of its top) and the view's mirroring: rebuilds the room. */
  setTable(tableZ, mirrored) {
    if (tableZ === this.builtZ && mirrored === this.builtMirrored) return;
    this.tableZ = tableZ;
    this.mirrored = mirrored;
    this.builtZ = tableZ;
    this.builtMirrored = mirrored;
    for (const child of [...this.static.children]) {
      child.traverse((o) => { o.geometry?.dispose(); o.material?.dispose?.(); });
      this.static.remove(child);
    }
    // Every static surface in one unlit mesh, its light baked into vertex colours: one draw and
    // the cheapest pixels (software WebGL fills every pixel on the CPU).
    const bake = new Baker();
    const box = (w, h, d, color, x, y, z) => bake.add(new THREE.BoxGeometry(w, h, d), color, new THREE.Matrix4().makeTranslation(x, y, z));
    const plane = (w, h, color, matrix, lit = true) => bake.add(new THREE.PlaneGeometry(w, h), color, matrix, lit);
    const top = tableZ;
    const floorY = top - 0.74;
    // The room: floor, back and side walls, a window and a shelf with books on the back wall.
    plane(8, 8, COLORS.floor, new THREE.Matrix4().makeTranslation(0, floorY, -1).multiply(new THREE.Matrix4().makeRotationX(-Math.PI / 2)));
    plane(8, 4, COLORS.wall, new THREE.Matrix4().makeTranslation(0, floorY + 2, -2.2));
    for (const side of [-1, 1]) {
      plane(5, 4, COLORS.wallSide, new THREE.Matrix4().makeTranslation(side * 1.9, floorY + 2, -0.4).multiply(new THREE.Matrix4().makeRotationY(-side * Math.PI / 2)));
    }
    plane(1.1, 0.7, COLORS.window, new THREE.Matrix4().makeTranslation(-0.75, top + 0.75, -2.19), false);
    box(1.16, 0.04, 0.02, COLORS.frame, -0.75, top + 0.38, -2.18);
    box(1.16, 0.04, 0.02, COLORS.frame, -0.75, top + 1.12, -2.18);
    box(0.04, 0.78, 0.02, COLORS.frame, -1.31, top + 0.75, -2.18);
    box(0.04, 0.78, 0.02, COLORS.frame, -0.19, top + 0.75, -2.18);
    box(0.02, 0.78, 0.02, COLORS.frame, -0.75, top + 0.75, -2.18);
    box(0.9, 0.03, 0.22, COLORS.stand, 0.7, top + 0.55, -2.09);
    const books = [0xe85d75, 0xf2c14e, 0x5fb49c, 0x7d8cf0, 0xf28f3b];
    books.forEach((c, i) => box(0.06, 0.2 + 0.03 * (i % 2), 0.16, c, 0.38 + i * 0.085, top + 0.665 + 0.015 * (i % 2), -2.09));
    box(0.16, 0.16, 0.16, 0x9fd6b5, 0.95, top + 0.645, -2.09);

    // The table: top, edge band and legs, from the patient's edge (x = -0.42) to beyond the reach.
    const t0 = -0.42;
    const t1 = 0.62;
    const width = 1.3;
    const mid = -(t0 + t1) / 2;
    const depth = t1 - t0;
    box(width, 0.04, depth, COLORS.table, 0, top - 0.02, mid);
    box(width + 0.01, 0.025, 0.012, COLORS.tableEdge, 0, top - 0.03, -t0 + 0.006);
    for (const [lx, lz] of [[-0.6, -t0 - 0.05], [0.6, -t0 - 0.05], [-0.6, -t1 + 0.05], [0.6, -t1 + 0.05]]) {
      box(0.05, 0.7, 0.05, COLORS.tableEdge, lx, top - 0.39, lz);
    }
    // The mat: where the robot reaches (its workspace's footprint), so targets stand out.
    const W = WORKSPACE;
    const shape = new THREE.Shape();
    const steps = 40;
    const pt = (r, th) => {
      const x = W.axisX - r * Math.cos(th);
      const y = r * Math.sin(th);
      return [mirrored ? -y : y, x]; // shape in (three x, robot x); laid flat below
    };
    const outer = [];
    for (let i = 0; i <= steps; i++) outer.push(pt(W.rMax + 0.02, -W.rot - 0.05 + (2 * (W.rot + 0.05) * i) / steps));
    const inner = [];
    for (let i = steps; i >= 0; i--) inner.push(pt(W.rMin - 0.02, -W.rot - 0.05 + (2 * (W.rot + 0.05) * i) / steps));
    [...outer, ...inner].forEach(([a, b], i) => (i ? shape.lineTo(a, b) : shape.moveTo(a, b)));
    // Shape (a, b) → three (a, top, -b): the XY plane turned onto XZ, facing up.
    bake.add(new THREE.ShapeGeometry(shape), COLORS.mat, new THREE.Matrix4().makeTranslation(0, top + 0.001, 0).multiply(new THREE.Matrix4().makeRotationX(-Math.PI / 2)));
    const S = this.static;
    S.add(bake.mesh());
    const edge = new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints([...outer, ...inner].map(([a, b]) => new THREE.Vector3(a, top + 0.002, -b))),
      new THREE.LineBasicMaterial({ color: COLORS.matEdge }));
    S.add(edge);
    this.layoutCamera();
  }

  buildDynamic() {
    const D = new THREE.Group();
    this.scene.add(D);
    const sprite = (color, size, opacity = 1) => {
      const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: this.glow, color, transparent: true, opacity, blending: THREE.AdditiveBlending, depthWrite: false, depthTest: false }));
      s.scale.set(size, size, 1);
      s.renderOrder = 3;
      return s;
    };
    const shadow = (r) => {
      const m = new THREE.Mesh(new THREE.PlaneGeometry(1, 1), new THREE.MeshBasicMaterial({ map: this.shadowTex, transparent: true, depthWrite: false }));
      m.rotation.x = -Math.PI / 2;
      m.scale.set(r * 2.6, r * 2.6, 1);
      m.renderOrder = 1;
      D.add(m);
      return m;
    };

    // Targets: a disc with a white rim and a halo; a stand under a raised one.
    this.targets = [];
    const discGeo = new THREE.CylinderGeometry(TARGET_R, TARGET_R, 0.008, 40);
    const rimGeo = new THREE.TorusGeometry(TARGET_R + 0.004, 0.0035, 8, 48);
    rimGeo.rotateX(Math.PI / 2);
    const ringGeo = new THREE.TorusGeometry(TARGET_R, 0.006, 8, 48);
    ringGeo.rotateX(Math.PI / 2);
    for (let i = 0; i < MAX_TARGETS; i++) {
      const g = new THREE.Group();
      const disc = new THREE.Mesh(discGeo, new THREE.MeshBasicMaterial({ color: COLORS.target }));
      const rim = new THREE.Mesh(rimGeo, new THREE.MeshBasicMaterial({ color: COLORS.targetRim }));
      const ring = new THREE.Mesh(ringGeo, new THREE.MeshBasicMaterial({ color: COLORS.home }));
      const halo = sprite(COLORS.target, 0.12, 0.7);
      halo.position.y = 0.01;
      const stand = new THREE.Mesh(new THREE.BoxGeometry(0.11, 1, 0.11), new THREE.MeshLambertMaterial({ color: COLORS.stand }));
      g.add(disc, rim, ring, halo);
      g.visible = false;
      D.add(g, stand);
      stand.visible = false;
      this.targets.push({ g, disc, rim, ring, halo, stand });
    }
    // The start of the movement: a quiet ring.
    this.home = new THREE.Mesh(ringGeo, new THREE.MeshBasicMaterial({ color: COLORS.home, transparent: true, opacity: 0.55 }));
    this.home.visible = false;
    D.add(this.home);

    // The up-and-over's block, with a white band so its top edge reads.
    this.obstacle = new THREE.Group();
    this.obstacleBox = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshLambertMaterial({ color: COLORS.obstacle }));
    this.obstacleBand = new THREE.Mesh(new THREE.BoxGeometry(1, 1, 1), new THREE.MeshLambertMaterial({ color: COLORS.obstacleStripe }));
    this.obstacle.add(this.obstacleBox, this.obstacleBand);
    this.obstacle.visible = false;
    D.add(this.obstacle);

    // The bead: a soft warm light.
    this.bead = new THREE.Group();
    // Drawn over everything (the hand on it too): it is the cue.
    this.beadCore = new THREE.Mesh(new THREE.SphereGeometry(BEAD_R, 24, 16), new THREE.MeshBasicMaterial({ color: COLORS.bead, depthTest: false, transparent: true }));
    this.beadCore.renderOrder = 4;
    this.beadHalo = sprite(COLORS.bead, 0.1, 0.9);
    this.bead.add(this.beadCore, this.beadHalo);
    this.bead.visible = false;
    D.add(this.bead);
    this.beadShadow = shadow(BEAD_R);

    // The hand: a mitten (palm, four fingers, a thumb), a little smaller than a hand and a
    // little see-through, so the bead and the target under it stay in sight.
    this.hand = new THREE.Group();
    const skin = new THREE.MeshLambertMaterial({ color: COLORS.hand, emissive: 0x1a3550, transparent: true, opacity: 0.82 });
    const palm = new THREE.Mesh(new THREE.SphereGeometry(0.026, 20, 14), skin);
    palm.scale.set(1.1, 0.42, 1.25);
    this.hand.add(palm);
    for (let i = 0; i < 4; i++) {
      const f = new THREE.Mesh(new THREE.CapsuleGeometry(0.0065, 0.026 - Math.abs(i - 1.5) * 0.004, 4, 10), skin);
      f.rotation.x = -Math.PI / 2 + 0.12;
      f.position.set(-0.0195 + i * 0.013, 0.003, -0.04 + Math.abs(i - 1.5) * 0.003);
      this.hand.add(f);
    }
    const thumb = new THREE.Mesh(new THREE.CapsuleGeometry(0.0072, 0.02, 4, 10), skin);
    thumb.rotation.set(-Math.PI / 2, 0, 0.9);
    thumb.position.set(-0.031, 0, -0.006);
    this.hand.add(thumb);
    this.hand.renderOrder = 2;
    this.hand.visible = false;
    D.add(this.hand);
    this.handShadow = shadow(0.045);

    // The ball, and fading copies where it just was.
    this.ball = new THREE.Group();
    const ballCore = new THREE.Mesh(new THREE.SphereGeometry(BALL_R, 24, 16), new THREE.MeshLambertMaterial({ color: COLORS.ball, emissive: 0x5a1e00 }));
    this.ball.add(ballCore, sprite(COLORS.ball, 0.1, 0.6));
    this.ball.visible = false;
    D.add(this.ball);
    this.ballShadow = shadow(BALL_R);
    this.ghosts = [];
    for (let i = 0; i < BALL_GHOSTS; i++) {
      const gm = new THREE.Mesh(new THREE.SphereGeometry(BALL_R * (0.85 - i * 0.08), 12, 8),
        new THREE.MeshBasicMaterial({ color: COLORS.ball, transparent: true, opacity: 0.45 - i * 0.06, depthWrite: false }));
      gm.visible = false;
      D.add(gm);
      this.ghosts.push(gm);
    }
    this.shadows = [this.beadShadow, this.handShadow, this.ballShadow];
    for (const s of this.shadows) s.visible = false;
  }

  /**
   * What the camera must show: the box of the plan's points (robot frame: {x0, x1, y0, y1, z1}).
   * The camera stays at the patient's eyes, behind and above the start, and is zoomed to fit.
   */
  setFocus(box) {
    const key = JSON.stringify(box);
    if (key === this.focusKey) return;
    this.focusKey = key;
    this.focus = box;
    this.layoutCamera();
  }

  /** The camera at the patient's eyes, looking at the reach, zoomed so all of it fits. */
  layoutCamera() {
    const { w, h } = this.size || { w: 16, h: 9 };
    const aspect = w && h ? w / h : 16 / 9;
    const top = this.tableZ;
    const f = this.focus || { x0: -0.05, x1: 0.15, y0: -0.12, y1: 0.12, z1: top };
    const M = this.mirrored;
    const cx = (f.x0 + f.x1) / 2;
    const cy = (f.y0 + f.y1) / 2;
    const cam = this.camera;
    cam.aspect = aspect;
    cam.position.copy(toThree([f.x0 - 0.66, 0, top + 0.4], M));
    cam.lookAt(toThree([cx + 0.02, cy, top], M));
    // The box with a margin (the hand's size, a raised target's stand), inside the screen less
    // the bars at the top and the bottom.
    const m = 0.1;
    const zTop = Math.max(top + 0.1, (f.z1 ?? top) + 0.06);
    const corners = [];
    for (const x of [f.x0 - m, f.x1 + m]) for (const y of [f.y0 - m, f.y1 + m]) for (const z of [top, zTop]) corners.push(toThree([x, y, z], M));
    const yTop = aspect < 1 ? 0.5 : 0.62;
    const yBottom = aspect < 1 ? -0.62 : -0.66;
    let fov = 80;
    for (let v = 24; v <= 80; v += 1) {
      cam.fov = v;
      cam.updateProjectionMatrix();
      cam.updateMatrixWorld();
      const fits = corners.every((c) => {
        const p = c.clone().project(cam);
        return Math.abs(p.x) <= 0.82 && p.y <= yTop && p.y >= yBottom;
      });
      if (fits) { fov = v; break; }
    }
    cam.fov = fov;
    cam.updateProjectionMatrix();
  }

  resize() {
    const r = this.container.getBoundingClientRect();
    const w = Math.max(1, Math.round(r.width));
    const h = Math.max(1, Math.round(r.height));
    if (w === this.size.w && h === this.size.h) return;
    this.size = { w, h };
    this.applyRatio();
    this.layoutCamera();
  }

  /** The drawing buffer's resolution as a share of the screen's (for slow, software WebGL). */
  setScale(s) {
    this.scale = s;
    this.applyRatio();
  }

  /** Software WebGL draws at most about half a million pixels: it fills each on the CPU. */
  applyRatio() {
    const { w, h } = this.size;
    const cap = this.software ? Math.sqrt(500_000 / (w * h)) : Infinity;
    this.renderer.setPixelRatio(Math.min(this.baseRatio * this.scale, cap));
    this.renderer.setSize(w, h, false);
  }

  /** The drawn share of the screen's pixels (in each direction). */
  get pixelShare() { return this.renderer.getPixelRatio() / this.baseRatio; }

  placeShadow(s, p, r) {
    const height = Math.max(0, p[2] - this.tableZ);
    s.visible = true;
    toThree([p[0], p[1], this.tableZ], this.mirrored, s.position);
    s.position.y += 0.003;
    const k = 1 + height * 4;
    s.scale.set(r * 2.6 * k, r * 2.6 * k, 1);
    s.material.opacity = Math.max(0.15, 0.9 - height * 3);
  }

  /**
   * Draws the view of `coach.view()` at wall time `now` (s): the hand and bead of its sample,
   * the movement's targets, block and ball.
   */
  update(v, now) {
    const M = this.mirrored;
    const pulse = this.reducedMotion ? 1 : 1 + 0.12 * Math.sin(now * 4.2);
    const s = v.sample;

    // Targets, and the stands under raised ones.
    const targets = v.targets || [];
    for (let i = 0; i < MAX_TARGETS; i++) {
      const T = this.targets[i];
      const t = targets[i];
      T.g.visible = !!t;
      T.stand.visible = false;
      if (!t) continue;
      toThree(t.p, M, T.g.position);
      T.g.position.y -= 0.008;
      const target = t.kind === 'target';
      T.disc.visible = target;
      T.rim.visible = target;
      T.ring.visible = !target;
      T.ring.material.color.setHex(t.kind === 'catch' ? COLORS.catch : COLORS.home);
      T.halo.material.color.setHex(t.kind === 'catch' ? COLORS.catch : t.kind === 'home' ? COLORS.home : COLORS.target);
      const live = v.moving;
      T.halo.material.opacity = live ? 0.75 : 0.4;
      const hs = live ? 0.13 * pulse : 0.1;
      T.halo.scale.set(hs, hs, 1);
      T.disc.material.color.setHex(COLORS.target);
      const raised = t.p[2] - this.tableZ;
      if (raised > STAND_MIN_M) this.placeStand(T.stand, t.p, raised);
    }
    // A stand for where a moving target goes (the shelf it is lifted to), shown from the start.
    const final = v.movement && !v.movement.is_return && v.movement.kind === 'superposition' ? v.movement.to : null;
    if (final && final[2] - this.tableZ > STAND_MIN_M && targets.length < MAX_TARGETS) {
      const T = this.targets[MAX_TARGETS - 1];
      this.placeStand(T.stand, final, final[2] - this.tableZ);
    }

    if (v.home && !(targets.length === 1 && targets[0].kind === 'home')) {
      this.home.visible = true;
      toThree(v.home, M, this.home.position);
      this.home.position.y -= 0.006;
    } else this.home.visible = false;

    // The block of an up-and-over: across the path at its middle, below the apex.
    const ob = v.obstacle;
    this.obstacle.visible = !!ob;
    if (ob) {
      const a = toThree(ob.from, M, new THREE.Vector3());
      const b = toThree(ob.to, M, new THREE.Vector3());
      const len = Math.max(0.04, a.distanceTo(b) * 0.28);
      const topY = (a.y + b.y) / 2 + ob.height_m * 0.6;
      const bottom = this.tableZ;
      const h = Math.max(0.02, topY - bottom);
      this.obstacle.position.set((a.x + b.x) / 2, bottom + h / 2, (a.z + b.z) / 2);
      this.obstacle.rotation.y = Math.atan2(-(b.z - a.z), b.x - a.x);
      this.obstacleBox.scale.set(len, h, 0.16);
      this.obstacleBand.scale.set(len + 0.002, Math.min(0.018, h * 0.2), 0.162);
      this.obstacleBand.position.y = h / 2 - Math.min(0.018, h * 0.2) / 2 - 0.012;
    }

    // The hand and the bead.
    const show = s.has && v.state !== null;
    this.hand.visible = show;
    this.handShadow.visible = show;
    if (show) {
      toThree(s.hand, M, this.hand.position);
      this.hand.position.y += 0.012;
      this.hand.scale.x = M ? -1 : 1; // a left hand for a mirrored view
      this.placeShadow(this.handShadow, s.hand, 0.045);
    }
    const bead = show && (v.state === 'running' || v.state === 'paused');
    this.bead.visible = bead;
    this.beadShadow.visible = bead;
    if (bead) {
      toThree(s.bead, M, this.bead.position);
      this.bead.position.y += 0.012;
      const bs = 0.1 * (v.moving ? pulse : 1);
      this.beadHalo.scale.set(bs, bs, 1);
      this.placeShadow(this.beadShadow, s.bead, BEAD_R);
    }

    // The ball: drawn until it lands on the table.
    const ball = v.ball && v.ball[2] > this.tableZ - 0.01 ? v.ball : null;
    this.ball.visible = !!ball;
    this.ballShadow.visible = !!ball;
    for (let i = 0; i < BALL_GHOSTS; i++) this.ghosts[i].visible = false;
    if (ball) {
      toThree(ball, M, this.ball.position);
      this.placeShadow(this.ballShadow, ball, BALL_R);
      const trail = v.ballTrail || [];
      for (let i = 0; i < BALL_GHOSTS && i < trail.length; i++) {
        if (trail[i][2] < this.tableZ) continue;
        this.ghosts[i].visible = !this.reducedMotion;
        toThree(trail[i], M, this.ghosts[i].position);
      }
    }
  }

  placeStand(stand, p, raised) {
    stand.visible = true;
    toThree([p[0], p[1], this.tableZ], this.mirrored, stand.position);
    const h = raised - 0.012;
    stand.scale.set(1, h, 1);
    stand.position.y += h / 2;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.renders++;
  }

  /** A robot point's place on the screen, CSS pixels from the container's top left. */
  project(p) {
    const v = toThree(p, this.mirrored, this.tmp).project(this.camera);
    return [Math.round(((v.x + 1) / 2) * this.size.w), Math.round(((1 - v.y) / 2) * this.size.h)];
  }

  /**
   * The screen-frame point [x, y, z] under client pixel (cx, cy) at robot height z (the
   * horizontal plane through the hand), or null when that plane is not in front of the camera.
   */
  pick(cx, cy, z) {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((cx - r.left) / r.width) * 2 - 1, -((cy - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hit = new THREE.Vector3();
    if (!ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 1, 0), -z), hit)) return null;
    // three (a, b, c) → screen frame [x, y, z] = [-c, a, b] (no mirroring: the screen's own frame).
    return [-hit.z, hit.x, hit.y];
  }
}
