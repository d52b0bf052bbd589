// The route matrix (issue 8): every route of the server × {no token, expired token, another
// therapist, the owning therapist, admin} → the expected status, from ONE table (ROUTES below).
//
// So that a new route cannot be forgotten, the table is compared both ways with
//   - the routes the server registers (parsed from server/**/*.cpp: Router::add / add_public /
//     add_websocket and the helpers add_command and add_report_route), and
//   - the routes docs/api.md documents (every "`VERB /path`" and "`/ws/...`" mention),
// both read by lib/routes.mjs. A route in either list but not in the table fails, and so does a table route in neither.
//
// Columns:
//   none     no token at all
//   expired  a token (the admin's, so no role can save it) unused for longer than
//            --token-idle-seconds 10
//   other    therapist B, who does not own the patient
//   own      therapist A, who owns the patient (and so its sessions)
//   admin    the admin, who sees everything
// Destructive cells (commands, logout, password changes, disabling) get a fixture of their own
// per cell (a fresh session in the right state, a fresh token, a fresh user), so the cells stay
// independent of one another and of their order.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer, makeTempDir } from './lib/server.mjs';
import { routeKey, routesFromSources, routesFromDocs } from './lib/routes.mjs';
import {
  DEMO_PLAN, LIMP, TERMINAL_STATES, clone, expectJson, createPatient, createSession, command,
  waitForState, waitForSettled, sleep,
} from './lib/bead.mjs';

const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const COLUMNS = ['none', 'expired', 'other', 'own', 'admin'];
const IDLE_S = 10;

// Expected statuses per column, for the kinds of route.
const everyone = (s) => ({ none: s, expired: s, other: s, own: s, admin: s });
const anyUser = (s) => ({ none: 401, expired: 401, other: s, own: s, admin: s });
const owned = (s) => ({ none: 401, expired: 401, other: 404, own: s, admin: s });
const adminOnly = (s) => ({ none: 401, expired: 401, other: 403, own: 403, admin: s });

const UP_AND_OVER = { kind: 'up_and_over', from: [0.1, 0, 0.02], to: [-0.1, 0.1, 0.02], duration_s: 1, height_m: 0.05 };

// The points of a reach calibration given as points (docs/api.md "Reach calibration"): 40 on an
// ellipse 20 cm across forward and back, 12 cm to the sides, rising and falling 2 cm.
const CALIBRATION_POINTS = Array.from({ length: 40 }, (_, i) => {
  const a = (2 * Math.PI * i) / 40;
  return [0.1 * Math.cos(a), 0.06 * Math.sin(a), 0.02 * Math.sin(3 * a)];
});

// The state a session must be in for a command to succeed.
const COMMAND_FROM = { start: 'created', pause: 'running', resume: 'paused', stop: 'running', estop: 'running' };

const commandRoute = (cmd) => ({
  method: 'POST',
  path: `/api/sessions/{id}/${cmd}`,
  setup: async (fx) => {
    const s = await fx.sessionIn(COMMAND_FROM[cmd]);
    return { params: { id: s.id }, session: s, state: COMMAND_FROM[cmd] };
  },
  // A refused command changes nothing; then the session is stopped so nothing keeps running.
  check: async (fx, col, ctx, status) => {
    const now = expectJson(await fx.admin.get(`/api/sessions/${ctx.session.id}`), 200, 'GET session');
    if (status !== 200 && now.state !== ctx.state) {
      return `refused with ${status} but the session went from ${ctx.state} to ${now.state}`;
    }
    return undefined;
  },
  cleanup: async (fx, ctx) => fx.stopQuietly(ctx.session.id),
  expect: owned(200),
});

// THE table: every route of the server. `params`: how {id}/{username} are filled (a fixture
// name, see before()); `query`: appended to the path; `body(fx, col, ctx)`: the JSON body;
// `setup(fx, col)` → {params?, view?, body?...}: a fixture of the cell's own; `check`: an extra
// check after the cell (a message when it fails); `cleanup`: after the cell.
export const ROUTES = [
  { method: 'GET', path: '/healthz', expect: everyone(200) },
  { method: 'GET', path: '/metrics', expect: everyone(200) }, // open like /healthz (docs/api.md "Metrics")

  // Accounts
  {
    method: 'POST', path: '/api/auth/login',
    body: (fx) => ({ username: fx.loginUser.username, password: fx.loginUser.password }),
    expect: everyone(200),
  },
  {
    method: 'POST', path: '/api/auth/logout',
    // Logout revokes the token it came with: a fresh token of the column's user per cell.
    setup: async (fx, col) => ({ view: await fx.freshTokenOf(col) }),
    check: async (fx, col, ctx, status) => {
      if (status !== 200 || !ctx.view) return undefined;
      const again = await ctx.view.get('/api/auth/me');
      return again.status === 401 ? undefined : `after the logout the token still works (HTTP ${again.status})`;
    },
    expect: anyUser(200),
  },
  { method: 'GET', path: '/api/auth/me', expect: anyUser(200) },
  {
    method: 'POST', path: '/api/auth/password',
    // Changing one's password revokes all one's tokens: a fresh user of the column's role.
    setup: async (fx, col) => {
      if (col === 'none' || col === 'expired') return {};
      const u = await fx.freshUser(col === 'admin' ? 'admin' : 'therapist', true);
      return { view: u.view, user: u };
    },
    body: (fx, col, ctx) => ({
      current_password: ctx.user?.password ?? 'not-the-password-at-all',
      new_password: 'a brand new password 0123',
    }),
    expect: anyUser(200),
  },
  { method: 'GET', path: '/api/users', expect: adminOnly(200) },
  {
    method: 'POST', path: '/api/users',
    body: (fx) => ({ username: fx.nextName('mx-new'), role: 'therapist', password: 'password of a new user' }),
    expect: adminOnly(201),
  },
  {
    method: 'POST', path: '/api/users/{username}/password',
    setup: async (fx) => ({ params: { username: (await fx.freshUser('therapist', false)).username } }),
    body: () => ({ password: 'set by the admin 0123' }),
    expect: adminOnly(200),
  },
  {
    method: 'POST', path: '/api/users/{username}/disable',
    setup: async (fx) => ({ params: { username: (await fx.freshUser('therapist', false)).username } }),
    check: async (fx, col, ctx, status) => {
      const users = expectJson(await fx.admin.get('/api/users'), 200, 'GET /api/users').users;
      const u = users.find((x) => x.username === ctx.params.username);
      if (!u) return `user ${ctx.params.username} is not listed`;
      if (status === 200 && !u.disabled) return 'answered 200 but the user is not disabled';
      if (status !== 200 && u.disabled) return `refused with ${status} but the user was disabled`;
      return undefined;
    },
    expect: adminOnly(200),
  },
  { method: 'GET', path: '/api/audit', expect: adminOnly(200) },

  // Plans, trajectories
  { method: 'GET', path: '/api/demo-plan', expect: anyUser(200) },
  { method: 'GET', path: '/api/schema/plan', expect: anyUser(200) },
  { method: 'GET', path: '/api/openapi.json', expect: anyUser(200) },
  { method: 'POST', path: '/api/trajectories/preview', body: () => ({ spec: UP_AND_OVER, rate_hz: 10 }), expect: anyUser(200) },
  { method: 'POST', path: '/api/plans/preview', body: () => ({ plan: clone(DEMO_PLAN), rate_hz: 10 }), expect: anyUser(200) },
  { method: 'GET', path: '/api/calibration/plan', expect: anyUser(200) },

  // The exercise library: every logged-in user reads it and saves presets of their own; a
  // therapist's own presets are theirs (and the admins'), the shipped ones everyone's.
  { method: 'GET', path: '/api/presets', expect: anyUser(200) },
  {
    method: 'POST', path: '/api/presets',
    body: (fx, col) => ({
      name: `MX preset ${col}`, goal: 'forward_reach',
      exercise: { kind: 'point_to_point', targets: [{ reach_percent: 60, direction: 'forward' }] },
    }),
    check: async (fx, col, ctx, status) => {
      const presets = expectJson(await fx.admin.get('/api/presets'), 200, 'GET /api/presets').presets;
      const stored = presets.some((x) => x.name === `MX preset ${col}`);
      if (status === 201 && !stored) return 'answered 201 but the preset is not listed';
      if (status !== 201 && stored) return `refused with ${status} but the preset was stored`;
      return undefined;
    },
    expect: anyUser(201),
  },
  {
    method: 'GET', path: '/api/presets/{id}', params: { id: 'preset' }, // a shipped one
    // Therapist A's own preset: A's and the admins', 404 to B as if it did not exist.
    check: async (fx, col) => {
      if (col === 'none' || col === 'expired') return undefined;
      const want = col === 'other' ? 404 : 200;
      const got = (await fx.views[col].get(`/api/presets/${fx.ownPreset.id}`)).status;
      return got === want ? undefined : `A's own preset: expected ${want}, got ${got}`;
    },
    expect: anyUser(200),
  },
  {
    method: 'GET', path: '/api/presets/{id}/picture.svg', params: { id: 'preset' },
    check: async (fx, col, ctx, status) => {
      if (status !== 200) return undefined;
      const res = await fx.views[col].get(`/api/presets/${fx.preset.id}/picture.svg`);
      const type = res.headers['content-type'] ?? '';
      if (type !== 'image/svg+xml') return `Content-Type "${type}", not image/svg+xml`;
      return res.text.startsWith('<svg') ? undefined : `not an SVG: ${res.text.slice(0, 80)}`;
    },
    expect: anyUser(200),
  },

  // Patients
  { method: 'POST', path: '/api/patients', body: (fx, col) => ({ display_name: `MX-${col}` }), expect: anyUser(201) },
  { method: 'GET', path: '/api/patients', expect: anyUser(200) },
  { method: 'GET', path: '/api/patients/{id}', params: { id: 'patient' }, expect: owned(200) },
  {
    method: 'PATCH', path: '/api/patients/{id}', params: { id: 'patient' },
    body: (fx, col) => ({ notes: `patched by ${col}` }),
    check: async (fx, col, ctx, status) => {
      const p = expectJson(await fx.admin.get(`/api/patients/${fx.patient.id}`), 200, 'GET patient');
      if (status === 200 && p.notes !== `patched by ${col}`) return `answered 200 but notes are "${p.notes}"`;
      if (status !== 200 && p.notes === `patched by ${col}`) return `refused with ${status} but the notes changed`;
      return undefined;
    },
    expect: owned(200),
  },
  // Disabling and enabling: a patient of A's own per cell, so the shared one stays enabled.
  ...['disable', 'enable'].map((cmd) => ({
    method: 'POST', path: `/api/patients/{id}/${cmd}`,
    setup: async (fx, col) => {
      const p = await createPatient(fx.own, { display_name: `MX-${cmd}-${col}` });
      if (cmd === 'enable') expectJson(await fx.own.post(`/api/patients/${p.id}/disable`), 200, 'disable first');
      return { params: { id: p.id } };
    },
    check: async (fx, col, ctx, status) => {
      const p = expectJson(await fx.admin.get(`/api/patients/${ctx.params.id}`), 200, 'GET patient');
      const want = cmd === 'disable';
      if (status === 200 && p.disabled !== want) return `answered 200 but disabled is ${p.disabled}`;
      if (status !== 200 && p.disabled === want) return `refused with ${status} but disabled is ${p.disabled}`;
      return undefined;
    },
    expect: owned(200),
  })),
  {
    method: 'POST', path: '/api/patients/{id}/plans', params: { id: 'patient' },
    body: (fx, col) => ({ name: `MX plan ${col}`, plan: clone(DEMO_PLAN) }),
    expect: owned(201),
  },
  { method: 'GET', path: '/api/patients/{id}/plans', params: { id: 'patient' }, expect: owned(200) },
  {
    method: 'POST', path: '/api/patients/{id}/calibrations', params: { id: 'patient' },
    body: (fx, col) => ({ points: CALIBRATION_POINTS, notes: `calibrated by ${col}` }),
    check: async (fx, col, ctx, status) => {
      const list = expectJson(await fx.admin.get(`/api/patients/${fx.patient.id}/calibrations`), 200, 'GET calibrations').calibrations;
      const stored = list.some((x) => x.notes === `calibrated by ${col}`);
      if (status === 201 && !stored) return 'answered 201 but the calibration is not listed';
      if (status !== 201 && stored) return `refused with ${status} but the calibration was stored`;
      return undefined;
    },
    expect: owned(201),
  },
  { method: 'GET', path: '/api/patients/{id}/calibrations', params: { id: 'patient' }, expect: owned(200) },
  { method: 'GET', path: '/api/patients/{id}/scores', params: { id: 'patient' }, expect: owned(200) },
  {
    method: 'POST', path: '/api/patients/{id}/scores', params: { id: 'patient' },
    body: (fx, col) => ({ scale: 'fm_ue', assessed_on: '2026-01-05', score: 30, notes: `scored by ${col}` }),
    check: async (fx, col, ctx, status) => {
      const scores = expectJson(await fx.admin.get(`/api/patients/${fx.patient.id}/scores`), 200, 'GET scores').scores;
      const stored = scores.some((x) => x.notes === `scored by ${col}`);
      if (status === 201 && !stored) return 'answered 201 but the score is not listed';
      if (status !== 201 && stored) return `refused with ${status} but the score was stored`;
      return undefined;
    },
    expect: owned(201),
  },
  {
    method: 'DELETE', path: '/api/patients/{id}/scores/{score_id}',
    // A score of its own per cell, recorded by the owner.
    setup: async (fx, col) => {
      const body = { scale: 'arat', assessed_on: '2026-01-06', score: 12, notes: `to delete, ${col}` };
      const score = expectJson(await fx.own.post(`/api/patients/${fx.patient.id}/scores`, body), 201, 'POST score');
      return { params: { id: fx.patient.id, score_id: score.id } };
    },
    check: async (fx, col, ctx, status) => {
      const scores = expectJson(await fx.admin.get(`/api/patients/${fx.patient.id}/scores`), 200, 'GET scores').scores;
      const still = scores.some((x) => x.id === ctx.params.score_id);
      if (status === 200 && still) return 'answered 200 but the score is still listed';
      if (status !== 200 && !still) return `refused with ${status} but the score was deleted`;
      return undefined;
    },
    expect: owned(200),
  },
  { method: 'GET', path: '/api/patients/{id}/sessions', params: { id: 'patient' }, expect: owned(200) },
  { method: 'GET', path: '/api/patients/{id}/progress', params: { id: 'patient' }, expect: owned(200) },
  // format=html: a PDF may be 503 while chromium is busy.
  { method: 'GET', path: '/api/patients/{id}/report', query: '?format=html', params: { id: 'patient' }, expect: owned(200) },

  // Sessions
  {
    method: 'POST', path: '/api/sessions',
    body: (fx) => ({ patient_id: fx.patient.id, plan: clone(DEMO_PLAN), patient_model: { ...LIMP }, pacing: 'fast' }),
    expect: owned(201), // another therapist: 404 (field patient_id), as if the patient did not exist
  },
  { method: 'GET', path: '/api/sessions/{id}', params: { id: 'session' }, expect: owned(200) },
  {
    method: 'PATCH', path: '/api/sessions/{id}', params: { id: 'session' },
    body: (fx, col) => ({ notes: `noted by ${col}` }),
    check: async (fx, col, ctx, status) => {
      const s = expectJson(await fx.admin.get(`/api/sessions/${fx.session.id}`), 200, 'GET session');
      if (status === 200 && s.notes !== `noted by ${col}`) return `answered 200 but notes are "${s.notes}"`;
      if (status !== 200 && s.notes === `noted by ${col}`) return `refused with ${status} but the notes changed`;
      return undefined;
    },
    expect: owned(200),
  },
  ...['start', 'pause', 'resume', 'stop', 'estop'].map(commandRoute),
  {
    method: 'POST', path: '/api/sessions/{id}/assistance',
    // A running session of its own per cell; a refused change leaves no event behind.
    setup: async (fx) => {
      const s = await fx.sessionIn('running');
      return { params: { id: s.id }, session: s };
    },
    body: () => ({ assistance: 0.5 }),
    check: async (fx, col, ctx, status) => {
      await sleep(100); // a tick or more
      await fx.stopQuietly(ctx.session.id);
      const events = expectJson(await fx.admin.get(`/api/sessions/${ctx.session.id}/events`), 200, 'GET events').events;
      const changed = events.some((e) => e.kind === 'assistance_changed');
      if (status === 200 && !changed) return 'answered 200 but no assistance_changed event';
      if (status !== 200 && changed) return `refused with ${status} but the assistance changed`;
      return undefined;
    },
    expect: owned(200),
  },
  {
    method: 'POST', path: '/api/sessions/{id}/continue',
    // A session stopped part-way, of its own per cell: continued as a new session (created).
    setup: async (fx) => {
      const s = await fx.sessionIn('running');
      await fx.stopQuietly(s.id);
      return { params: { id: s.id } };
    },
    expect: owned(201),
  },
  { method: 'GET', path: '/api/sessions/{id}/trials', params: { id: 'session' }, expect: owned(200) },
  {
    method: 'GET', path: '/api/sessions/{id}/trials/{index}/path', query: '?rate_hz=10',
    setup: async (fx) => ({ params: { id: fx.session.id, index: 0 } }),
    expect: owned(200),
  },
  { method: 'GET', path: '/api/sessions/{id}/events', params: { id: 'session' }, expect: owned(200) },
  { method: 'GET', path: '/api/sessions/{id}/telemetry', query: '?format=csv', params: { id: 'session' }, expect: owned(200) },
  { method: 'GET', path: '/api/sessions/{id}/export', query: '?format=json', params: { id: 'session' }, expect: owned(200) },
  { method: 'GET', path: '/api/sessions/{id}/report', query: '?format=html', params: { id: 'session' }, expect: owned(200) },

  // Patient screens: a fresh session (created) per cell where a display is made, so that no
  // cell meets the limit of four; the view of the shared (completed) session is readable by who
  // may see it. The code's exchange is public, like the login.
  {
    method: 'POST', path: '/api/sessions/{id}/displays',
    setup: async (fx) => ({ params: { id: (await fx.sessionIn('created')).id } }),
    expect: owned(201),
  },
  { method: 'GET', path: '/api/sessions/{id}/displays', params: { id: 'session' }, expect: owned(200) },
  {
    method: 'DELETE', path: '/api/sessions/{id}/displays/{display_id}',
    setup: async (fx) => {
      const s = await fx.sessionIn('created');
      const d = expectJson(await fx.own.post(`/api/sessions/${s.id}/displays`), 201, 'POST display');
      return { params: { id: s.id, display_id: d.id } };
    },
    check: async (fx, col, ctx, status) => {
      const list = expectJson(await fx.admin.get(`/api/sessions/${ctx.params.id}/displays`), 200, 'GET displays').displays;
      const revoked = list.find((d) => d.id === ctx.params.display_id)?.revoked;
      if (status === 200 && !revoked) return 'answered 200 but the display is not revoked';
      if (status !== 200 && revoked) return `refused with ${status} but the display was revoked`;
      return undefined;
    },
    expect: owned(200),
  },
  { method: 'GET', path: '/api/sessions/{id}/display', params: { id: 'session' }, expect: owned(200) },
  {
    method: 'POST', path: '/api/displays/exchange',
    setup: async (fx) => {
      const s = await fx.sessionIn('created');
      return { code: expectJson(await fx.own.post(`/api/sessions/${s.id}/displays`), 201, 'POST display').code };
    },
    body: (fx, col, ctx) => ({ code: ctx.code }),
    expect: everyone(200),
  },

  // WebSocket: the upgrade refused (401/404) or accepted (101).
  { method: 'WS', path: '/ws/sessions/{id}', params: { id: 'session' }, expect: { none: 401, expired: 401, other: 404, own: 101, admin: 101 } },
  { method: 'WS', path: '/ws/sessions/{id}/patient', params: { id: 'session' }, expect: { none: 401, expired: 401, other: 404, own: 101, admin: 101 } },
];

function compare(tableKeys, other, otherName) {
  const missingFromTable = [...other.keys()].filter((k) => !tableKeys.has(k));
  const notInOther = [...tableKeys].filter((k) => !other.has(k));
  const lines = [];
  if (missingFromTable.length) {
    lines.push(`${otherName} has routes that the route matrix (ROUTES in route_matrix.test.mjs) lacks — add a row with the expected status per column:`);
    for (const k of missingFromTable) lines.push(`  ${k}   (${other.get(k)})`);
  }
  if (notInOther.length) {
    lines.push(`the route matrix has routes that ${otherName} lacks:`);
    for (const k of notInOther) lines.push(`  ${k}`);
  }
  return lines;
}

describe('route matrix: the table lists every route, and only real ones', () => {
  const tableKeys = new Set(ROUTES.map((r) => routeKey(r.method, r.path)));

  test('the table has each route once', () => {
    const seen = new Set();
    const twice = ROUTES.map((r) => routeKey(r.method, r.path)).filter((k) => seen.has(k) || !seen.add(k));
    assert.deepEqual(twice, [], 'routes listed twice in ROUTES');
    for (const r of ROUTES) {
      assert.deepEqual(Object.keys(r.expect).sort(), [...COLUMNS].sort(), `${r.method} ${r.path}: an expected status for every column`);
    }
  });

  test('every route the server registers (server/**/*.cpp) is in the table, and every table route is registered', () => {
    const { routes, problems } = routesFromSources();
    assert.ok(routes.size >= 20, `expected to find the server's routes in server/**/*.cpp, found ${routes.size}: ${[...routes.keys()].join(', ')}`);
    const lines = [...problems, ...compare(tableKeys, routes, 'server/**/*.cpp')];
    assert.deepEqual(lines, [], lines.join('\n'));
  });

  test('the readers would notice a new route (self-check on altered copies of the sources and docs)', () => {
    const tmp = makeTempDir('bead-it-matrix-src-');
    try {
      const dir = path.join(tmp.dir, 'server');
      fs.cpSync(path.join(REPO, 'server'), dir, { recursive: true, filter: (f) => !f.endsWith('.hpp') });
      fs.appendFileSync(path.join(dir, 'api', 'api_routes.cpp'), [
        'void more(Router& router) {',
        '  router.add(http::verb::delete_, "/api/patients/{id}", h);',
        '  router.add_public(',
        '      http::verb::get, "/api/public-thing", h);',
        '  add_report_route(router, "/api/plans/{id}/report", "plan-", slots, r);',
        '  router.add(http::verb::get, computed_pattern, h);',
        '}',
      ].join('\n'));
      const { routes, problems } = routesFromSources(dir);
      for (const k of ['DELETE /api/patients/{}', 'GET /api/public-thing', 'GET /api/plans/{}/report', 'POST /api/sessions/{}/estop']) {
        assert.ok(routes.has(k), `the source reader should find ${k}; found ${[...routes.keys()].join(', ')}`);
      }
      assert.equal(problems.length, 1, `a registration it cannot read is reported: ${JSON.stringify(problems)}`);
      assert.match(problems[0], /computed_pattern/);

      const doc = path.join(tmp.dir, 'api.md');
      fs.writeFileSync(doc, [
        '`DELETE /api/patients/{id}` → 204; `GET /api/things/{thing}/report[?format=html|pdf]`',
        'Commands `POST /api/robots/{id}/home | park`; `GET /api/audit[?limit=1..1000 (100)][&before=<id>]`',
        '## WebSocket `/ws/robots/{id}`; `GET /api/x?format=csv` and `export?format=csv` (no verb: not a route)',
      ].join('\n'));
      assert.deepEqual([...routesFromDocs(doc).keys()].sort(), [
        'DELETE /api/patients/{}', 'GET /api/audit', 'GET /api/things/{}/report', 'GET /api/x',
        'POST /api/robots/{}/home', 'POST /api/robots/{}/park', 'WS /ws/robots/{}',
      ]);
    } finally {
      tmp.cleanup();
    }
  });

  test('every route docs/api.md documents is in the table, and every table route is documented', () => {
    const routes = routesFromDocs();
    assert.ok(routes.size >= 10, `expected to find routes in docs/api.md, found ${routes.size}`);
    const lines = compare(tableKeys, routes, 'docs/api.md');
    assert.deepEqual(lines, [], lines.join('\n'));
  });
});

describe('route matrix: every route × {none, expired, other, own, admin}', () => {
  let tmp;
  let server;
  const fx = {};
  const results = new Map(); // route key → {col: status}
  let keepAlive;

  before(async () => {
    tmp = makeTempDir('bead-it-matrix-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir, args: ['--token-idle-seconds', String(IDLE_S)] });
    fx.server = server;
    fx.admin = server;

    // The expired token: the admin's second login, used once now and then left unused.
    const expiredLogin = await server.login('admin', server.adminPassword);
    assert.equal(expiredLogin.status, 200, `second admin login: HTTP ${expiredLogin.status} ${expiredLogin.text}`);
    const expiredAt = Date.now();
    fx.expiredToken = expiredLogin.json.token;
    expectJson(await server.as(fx.expiredToken).get('/api/auth/me'), 200, 'the token-to-expire works at first');

    let n = 0;
    fx.nextName = (prefix) => `${prefix}-${++n}`;
    const passwords = new Map();
    const addUser = async (username, role) => {
      const password = `password of ${username} 0123`;
      expectJson(await server.post('/api/users', { username, role, password }), 201, `POST /api/users ${username}`);
      passwords.set(username, password);
      return { username, password };
    };
    // A user of its own for a destructive cell; `login`: with a view (logged in).
    fx.freshUser = async (role, login) => {
      const u = await addUser(fx.nextName(`mx-${role}`), role);
      if (login) u.view = await server.loginAs(u.username, u.password);
      return u;
    };
    const A = await addUser('ann', 'therapist');
    const B = await addUser('bob', 'therapist');
    fx.loginUser = await addUser('mx-login', 'therapist');
    fx.own = await server.loginAs(A.username, A.password);
    fx.other = await server.loginAs(B.username, B.password);
    const userOf = { other: B.username, own: A.username, admin: 'admin' };
    fx.freshTokenOf = async (col) => {
      if (col === 'none' || col === 'expired') return undefined;
      const username = userOf[col];
      return server.loginAs(username, username === 'admin' ? server.adminPassword : passwords.get(username));
    };

    // Tokens expire after IDLE_S unused: the fixture tokens are kept in use.
    keepAlive = setInterval(() => {
      for (const v of [fx.own, fx.other, server]) v.get('/api/auth/me').catch(() => {});
    }, 1000);

    fx.patient = await createPatient(fx.own, { display_name: 'MX-P', birth_year: 1960, affected_side: 'right' });
    // A shipped preset (everyone's) and one of therapist A's own (A's and the admins').
    fx.preset = expectJson(await fx.own.get('/api/presets'), 200, 'GET /api/presets').presets.find((x) => x.shipped);
    assert.ok(fx.preset, 'a shipped preset');
    fx.ownPreset = expectJson(await fx.own.post('/api/presets', {
      name: 'MX own preset', goal: 'lateral_reach',
      exercise: { kind: 'point_to_point', targets: [{ reach_percent: 50, direction: 'right' }] },
    }), 201, 'POST /api/presets');
    let s = await createSession(fx.own, fx.patient.id, { pacing: 'fast' });
    await command(fx.own, s.id, 'start');
    await waitForState(fx.own, s.id, 'completed', 30_000);
    s = await waitForSettled(fx.own, s.id);
    fx.session = s;

    fx.sessionIn = async (state) => {
      const created = await createSession(fx.own, fx.patient.id, { pacing: state === 'created' ? 'fast' : 'realtime' });
      if (state === 'created') return created;
      await command(fx.own, created.id, 'start');
      await waitForState(fx.own, created.id, 'running', 10_000);
      if (state === 'paused') {
        await command(fx.own, created.id, 'pause');
        await waitForState(fx.own, created.id, 'paused', 10_000);
      }
      return created;
    };
    fx.stopQuietly = async (id) => {
      const now = expectJson(await server.get(`/api/sessions/${id}`), 200, `GET /api/sessions/${id}`);
      if (!TERMINAL_STATES.includes(now.state) && now.state !== 'created') {
        await server.request('POST', `/api/sessions/${id}/stop`);
      }
    };
    fx.views = { none: server, expired: server.as(fx.expiredToken), other: fx.other, own: fx.own, admin: server };

    // Let the expired token pass its idle expiry (whole seconds are stored: 2 s to spare).
    const wait = expiredAt + (IDLE_S + 2) * 1000 - Date.now();
    if (wait > 0) await sleep(wait);
  });

  after(async () => {
    clearInterval(keepAlive);
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  async function runCell(route, col) {
    const ctx = (route.setup ? await route.setup(fx, col) : {}) ?? {};
    const params = {};
    for (const [k, v] of Object.entries(route.params ?? {})) params[k] = fx[v].id;
    Object.assign(params, ctx.params ?? {});
    ctx.params = params;
    const target = route.path.replace(/\{(\w+)\}/g, (_, k) => {
      assert.ok(params[k] !== undefined, `${route.method} ${route.path}: no value for {${k}}`);
      return encodeURIComponent(String(params[k]));
    }) + (route.query ?? '');
    const view = col === 'none' ? server : ctx.view ?? fx.views[col];
    const auth = col !== 'none';
    let status;
    let detail = '';
    try {
      if (route.method === 'WS') {
        try {
          const ws = await view.openWs(target, { auth });
          status = 101;
          await ws.close();
        } catch (e) {
          if (e.statusCode === undefined) throw e;
          status = e.statusCode;
          detail = e.body ?? '';
        }
      } else {
        const json = route.body ? route.body(fx, col, ctx) : undefined;
        const res = await view.request(route.method, target, { json, auth });
        status = res.status;
        detail = res.text;
      }
      const problem = route.check ? await route.check(fx, col, ctx, status) : undefined;
      return { status, detail, target, problem };
    } finally {
      if (route.cleanup) await route.cleanup(fx, ctx);
    }
  }

  for (const route of ROUTES) {
    const key = routeKey(route.method, route.path);
    test(`${route.method} ${route.path}${route.query ?? ''}`, async (t) => {
      const got = {};
      const wrong = [];
      for (const col of COLUMNS) {
        const cell = await runCell(route, col);
        got[col] = cell.status;
        if (cell.status !== route.expect[col]) {
          wrong.push(`${col}: ${route.method} ${cell.target} → expected ${route.expect[col]}, got ${cell.status} ${cell.detail.slice(0, 200)}`);
        }
        if (cell.problem) wrong.push(`${col}: ${route.method} ${cell.target}: ${cell.problem}`);
      }
      results.set(key, got);
      t.diagnostic(`${COLUMNS.map((c) => `${c}=${got[c]}`).join(' ')}`);
      assert.deepEqual(wrong, [], `${route.method} ${route.path}:\n${wrong.join('\n')}`);
    });
  }

  test('the results, as a table', (t) => {
    const width = Math.max(...ROUTES.map((r) => `${r.method} ${r.path}`.length));
    const head = `${'route'.padEnd(width)}  ${COLUMNS.map((c) => c.padStart(7)).join(' ')}`;
    t.diagnostic(head);
    for (const r of ROUTES) {
      const got = results.get(routeKey(r.method, r.path));
      const cells = COLUMNS.map((c) => {
        if (!got) return '-'.padStart(7);
        const mark = got[c] === r.expect[c] ? '' : `!${r.expect[c]}`;
        return `${got[c]}${mark}`.padStart(7);
      });
      t.diagnostic(`${`${r.method} ${r.path}`.padEnd(width)}  ${cells.join(' ')}`);
    }
    t.diagnostic('(!N: N was expected)');
  });
});
