// GET /api/openapi.json: the description the server serves is docs/openapi.json with the plan
// schema of GET /api/schema/plan put in for its placeholder (the plan is written once, in the
// server's field table), the same as `bead openapi` prints; and the contract check that every
// integration test's responses go through (lib/contract.mjs) catches a body, a status or a frame
// that drifted from it.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer, makeTempDir } from './lib/server.mjs';
import { checkResponse, checkWsFrame, contractEnabled, reported, servedDocument } from './lib/contract.mjs';
import { createPatient, createSession, command, expectError, expectJson, runBead, waitForState } from './lib/bead.mjs';

const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

// The plan schema as the description holds it: its own document's $schema and $id left out, its
// references into its $defs pointing into components.schemas.Plan.
function asComponent(planSchema) {
  const copy = JSON.parse(JSON.stringify(planSchema, (k, v) => (typeof v === 'string' && k === '$ref' && v.startsWith('#/$defs/') ? `#/components/schemas/Plan/$defs/${v.slice(8)}` : v)));
  delete copy.$schema;
  delete copy.$id;
  return copy;
}

describe('GET /api/openapi.json', () => {
  let tmp;
  let server;
  let served;

  before(async () => {
    tmp = makeTempDir('bead-it-openapi-');
    server = await startServer({ dir: tmp.dir });
    const res = await server.get('/api/openapi.json');
    served = expectJson(res, 200, 'GET /api/openapi.json');
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  test('is docs/openapi.json with the plan schema of GET /api/schema/plan as components.schemas.Plan', async () => {
    const file = JSON.parse(fs.readFileSync(path.join(REPO, 'docs', 'openapi.json'), 'utf8'));
    assert.equal(file.components.schemas.Plan['x-bead-replaced-by'], 'GET /api/schema/plan',
                 'docs/openapi.json holds a placeholder for the plan, not a copy of its schema');
    const res = await server.get('/api/schema/plan');
    assert.equal(res.status, 200);
    const plan = JSON.parse(res.text);
    const expected = { ...file, components: { ...file.components, schemas: { ...file.components.schemas, Plan: asComponent(plan) } } };
    assert.deepEqual(served, expected);
    assert.equal(served.openapi.slice(0, 4), '3.1.');
  });

  test('is what `bead openapi` prints, and what the contract check validates against', () => {
    const r = runBead(['openapi']);
    assert.equal(r.status, 0, `bead openapi: ${r.stderr}`);
    assert.ok(r.stdout.endsWith('\n'));
    assert.deepEqual(JSON.parse(r.stdout), served);
    assert.deepEqual(servedDocument(), served);
  });

  test('needs a login like every /api route; HEAD gives the header without the body', async () => {
    expectError(await server.get('/api/openapi.json', { auth: false }), 401, 'unauthorized', undefined, 'GET /api/openapi.json without a token');
    const head = await server.request('HEAD', '/api/openapi.json');
    assert.equal(head.status, 200);
    assert.match(head.headers['content-type'], /^application\/json/);
    assert.equal(head.text, '');
  });

  test('describes every route docs/api.md names with its method', async () => {
    const { routesFromDocs, routeKey } = await import('./lib/routes.mjs');
    const described = new Set();
    for (const [p, item] of Object.entries(served.paths)) {
      for (const m of ['get', 'post', 'patch', 'put', 'delete']) {
        if (item[m]) described.add(routeKey(m === 'get' && item['x-websocket'] ? 'WS' : m.toUpperCase(), p));
      }
    }
    const missing = [...routesFromDocs().keys()].filter((k) => !described.has(k));
    assert.deepEqual(missing, [], `routes of docs/api.md the description lacks: ${missing.join(', ')}`);
  });
});

describe('the contract check catches drift', { skip: !contractEnabled && 'BEAD_CONTRACT is off' }, () => {
  let tmp;
  let server;
  let patient;
  let session;

  before(async () => {
    tmp = makeTempDir('bead-it-contract-');
    server = await startServer({ dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'P-CONTRACT' });
    session = await createSession(server, patient.id, { pacing: 'fast' });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  const json = { 'content-type': 'application/json' };
  const respond = (status, body, headers = json) => ({ status, headers, text: typeof body === 'string' ? body : JSON.stringify(body) });
  const rejects = (method, target, res, pattern) => {
    assert.throws(() => checkResponse(method, target, res), (e) => {
      assert.equal(e.name, 'ContractError');
      assert.match(e.message, pattern);
      return true;
    });
  };

  test('a body as the server sends it passes', () => {
    checkResponse('GET', `/api/patients/${patient.id}`, respond(200, patient));
    checkResponse('GET', `/api/sessions/${session.id}`, respond(200, session));
  });

  test('a missing member, a member of the wrong type, an unknown member: each named, with the route, status and schema', () => {
    const { display_name: _, ...without } = patient;
    rejects('GET', `/api/patients/${patient.id}`, respond(200, without),
            /GET \/api\/patients\/\{id\} → 200 application\/json: the body does not match #\/paths\/~1api~1patients~1\{id\}\/get\/responses\/200\/.*required property 'display_name'/);
    rejects('GET', `/api/patients/${patient.id}`, respond(200, { ...patient, birth_year: '1950' }), /\/birth_year must be integer,null/);
    rejects('GET', `/api/patients/${patient.id}`, respond(200, { ...patient, weight_kg: 80 }), /additional properties.*weight_kg/);
    rejects('GET', `/api/sessions/${session.id}`, respond(200, { ...session, state: 'sleeping' }), /\/state must be equal to one of the allowed values/);
    const plan = { ...session.plan, exercises: [{ ...session.plan.exercises[0], duration_s: 'long' }] };
    rejects('GET', `/api/sessions/${session.id}`, respond(200, { ...session, plan }), /\/plan\/exercises\/0/);
  });

  test('a status the operation does not describe, a wrong media type, an error code of another status', () => {
    rejects('GET', `/api/patients/${patient.id}`, respond(409, { error: { code: 'conflict', message: 'm' } }), /→ 409: the status is not described/);
    rejects('GET', `/api/patients/${patient.id}`, respond(200, patient, { 'content-type': 'text/plain' }), /Content-Type "text\/plain" is not one of/);
    rejects('GET', `/api/patients/${patient.id}`, respond(404, { error: { code: 'invalid_field', message: 'm' } }), /→ 404 .*#\/components\/responses\/NotFound.*\/error\/code/);
    rejects('POST', '/api/auth/login', respond(200, { token: 'x' }), /required header Set-Cookie is missing/);
    rejects('GET', `/api/sessions/${session.id}/telemetry`, respond(200, 't,x\n1,2\n', { 'content-type': 'text/csv', 'content-disposition': 'attachment' }),
            /\(the body\) must match pattern/);
  });

  test('a WebSocket frame that drifted is a violation, reported to the test that waits for frames', () => {
    const target = `/ws/sessions/${session.id}`;
    const good = { type: 'state', state: 'running', t_s: 0.5, active_s: 0.5 };
    assert.equal(checkWsFrame(target, good), undefined);
    for (const [frame, pattern] of [
      [{ ...good, t_s: 'soon' }, /"state" frame does not match #\/components\/schemas\/WsState: \/t_s must be number/],
      [{ type: 'telemetry', t_s: [0] }, /"telemetry" frame .*required property 'hand'/],
      [{ type: 'gossip' }, /unknown type "gossip"/],
    ]) {
      const violation = checkWsFrame(target, frame);
      assert.ok(violation, `${JSON.stringify(frame)} is a violation`);
      assert.match(reported(violation).message, pattern);
    }
  });

  test("a live session's frames and command replies pass", async () => {
    const live = await createSession(server, patient.id, { pacing: 'realtime' });
    const ws = await server.openWs(`/ws/sessions/${live.id}`);
    await ws.waitFor((m) => m.type === 'hello', { what: 'the hello' });
    await command(server, live.id, 'start');
    await ws.waitFor((m) => m.type === 'telemetry', { what: 'a telemetry frame' });
    ws.send({ command: 'pause' });
    await ws.waitFor((m) => m.type === 'command_result' && m.command === 'pause', { what: 'the pause reply' });
    ws.send({ command: 'pause' }); // paused already: refused, with an error object
    await ws.waitFor((m) => m.type === 'command_result' && m.ok === false, { what: 'the refused pause' });
    ws.send({ command: 'stop' });
    await waitForState(server, live.id, 'stopped', 10_000);
    await ws.waitFor((m) => m.type === 'state' && m.state === 'stopped', { what: 'the stopped state' });
    await ws.close();
  });
});
