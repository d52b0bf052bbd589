// Patient screens (docs/api.md "Patient screens (displays)") against the real server: a therapist
// makes a display of a session, its code is exchanged once for the bead_display cookie, the
// cookie or the token reads the session's display view and nothing else, a revoke or the
// session's end makes the token worthless, and wrong codes are throttled per address.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer } from './lib/server.mjs';
import { createPatient, createSession, command, waitForState, expectJson, expectError } from './lib/bead.mjs';

const CODE = /^[ABCDEFGHJKMNPQRSTUVWXYZ23456789]{6}$/;
const TOKEN = /^display_[0-9a-f]{64}$/;

// The Set-Cookie of an exchange as {name, value, attrs: {lower-case name: value or true}}.
function parseSetCookie(res) {
  const set = [].concat(res.headers['set-cookie'] ?? []);
  assert.equal(set.length, 1, `one Set-Cookie: ${JSON.stringify(set)}`);
  const [pair, ...rest] = set[0].split(';').map((s) => s.trim());
  const eq = pair.indexOf('=');
  const attrs = {};
  for (const a of rest) {
    const i = a.indexOf('=');
    if (i < 0) attrs[a.toLowerCase()] = true;
    else attrs[a.slice(0, i).toLowerCase()] = a.slice(i + 1);
  }
  return { name: pair.slice(0, eq), value: pair.slice(eq + 1), attrs, raw: set[0] };
}

describe('patient screens (displays)', () => {
  let server;
  let ann;
  let bob;
  let patient;
  let session;
  let other;
  let display; // the first display of `session`, as POST answered it
  let cookie; // "bead_display=…" from its exchange

  const exchange = (code, opts = {}) => server.request('POST', '/api/displays/exchange', { json: { code }, auth: false, ...opts });
  const withCookie = (c) => ({ auth: false, headers: { Cookie: c } });
  const withBearer = (t) => ({ headers: { Authorization: `Bearer ${t}` } });
  const view = (id, opts) => server.request('GET', `/api/sessions/${id}/display`, opts);
  const makeDisplay = async (id, as = ann) => expectJson(await as.post(`/api/sessions/${id}/displays`), 201, `POST /api/sessions/${id}/displays`);

  before(async () => {
    server = await startServer();
    ann = await server.addUser('ann', 'therapist');
    bob = await server.addUser('bob', 'therapist');
    patient = await createPatient(ann, { display_name: 'Greta Maria Lind', birth_year: 1950, affected_side: 'right' });
    session = await createSession(ann, patient.id, { pacing: 'fast' });
    other = await createSession(ann, patient.id, { pacing: 'fast' });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
  });

  test('the therapist who sees the session makes a display: a token, a code, where the page and its socket are', async () => {
    const before = Date.now();
    display = await makeDisplay(session.id);
    assert.match(display.token, TOKEN);
    assert.match(display.code, CODE);
    assert.match(display.id, /^[0-9a-f]{16}$/);
    assert.equal(display.session_id, session.id);
    assert.equal(display.url, `/patient?code=${display.code}`);
    assert.equal(display.websocket, `/ws/sessions/${session.id}/patient`);
    const hours = (Date.parse(display.expires_at) - before) / 3.6e6;
    assert.ok(hours > 11.9 && hours <= 12, `the display lasts 12 h: expires_at ${display.expires_at}`);
    const minutes = (Date.parse(display.code_expires_at) - before) / 6e4;
    assert.ok(minutes > 9.9 && minutes <= 10, `the code lasts 10 minutes: ${display.code_expires_at}`);

    expectError(await bob.post(`/api/sessions/${session.id}/displays`), 404, 'not_found', undefined, 'another therapist');
    expectError(await server.request('POST', `/api/sessions/${session.id}/displays`, { auth: false }), 401, 'unauthorized', undefined, 'no login');
    const admin = await makeDisplay(session.id, server);
    expectJson(await server.request('DELETE', `/api/sessions/${session.id}/displays/${admin.id}`), 200, 'the admin revokes its own');
  });

  test('the code is exchanged once for an HttpOnly SameSite=Strict cookie; wrong, used and malformed codes are refused', async () => {
    const res = await exchange(display.code);
    const body = expectJson(res, 200, 'POST /api/displays/exchange');
    assert.deepEqual(Object.keys(body).sort(), ['display_id', 'expires_at', 'first_name', 'session_id', 'websocket']);
    assert.equal(body.display_id, display.id);
    assert.equal(body.session_id, session.id);
    assert.equal(body.first_name, 'Greta', 'the first word of the display name, nothing else of the patient');
    assert.equal(body.websocket, `/ws/sessions/${session.id}/patient`);
    assert.equal(body.expires_at, display.expires_at);
    assert.match(res.headers['cache-control'] ?? '', /no-store/);
    const c = parseSetCookie(res);
    assert.equal(c.name, 'bead_display');
    assert.match(c.value, TOKEN);
    assert.notEqual(c.value, display.token, 'the exchange gives a token of its own');
    assert.equal(c.attrs.httponly, true, c.raw);
    assert.equal(c.attrs.samesite, 'Strict', c.raw);
    assert.equal(c.attrs.path, '/', c.raw);
    assert.equal(c.attrs.secure, undefined, 'no Secure without TLS');
    const maxAge = Number(c.attrs['max-age']);
    assert.ok(maxAge > 43_000 && maxAge <= 43_200, `Max-Age until the display's expiry: ${c.raw}`);
    cookie = `bead_display=${c.value}`;

    for (const [code, what] of [[display.code, 'the code again'], ['ZZZZZZ', 'a wrong code'], [display.code.toLowerCase(), 'the used code in lower case']]) {
      expectError(await exchange(code), 404, 'not_found', 'code', what);
    }
    expectError(await exchange('ABC'), 422, 'invalid_field', 'code', 'a code too short');
    expectError(await exchange('ABC0O1'), 422, 'invalid_field', 'code', 'a code with look-alikes');
    expectError(await exchange(123456), 422, 'invalid_field', 'code', 'a number');
    expectError(await server.request('POST', '/api/displays/exchange', { json: {}, auth: false }), 422, 'missing_field', 'code', 'no code');
  });

  test('the cookie and the token read the session\'s display view', async () => {
    for (const [opts, what] of [[withCookie(cookie), 'the cookie'], [withBearer(display.token), 'the token as Bearer']]) {
      const v = expectJson(await view(session.id, opts), 200, `GET display with ${what}`);
      assert.deepEqual(Object.keys(v).sort(), ['affected_side', 'first_name', 'plan', 'session_id', 'state', 'trials_total', 'websocket']);
      assert.equal(v.session_id, session.id);
      assert.equal(v.state, 'created');
      assert.equal(v.first_name, 'Greta');
      assert.equal(v.affected_side, 'right');
      assert.deepEqual(v.plan, session.plan);
      assert.equal(v.trials_total, session.trials_total);
      assert.equal(v.websocket, `/ws/sessions/${session.id}/patient`);
    }
    expectJson(await view(session.id, {}), 200, 'the admin sees the view too');
    expectJson(await ann.get(`/api/sessions/${session.id}/display`), 200, 'and the therapist');
    expectError(await bob.get(`/api/sessions/${session.id}/display`), 404, 'not_found', undefined, 'not another therapist');
  });

  test('a display is refused (404) everywhere else: other routes, another session, the therapist\'s socket', async () => {
    for (const opts of [withCookie(cookie), withBearer(display.token)]) {
      for (const [method, path] of [
        ['GET', '/api/patients'],
        ['GET', `/api/patients/${patient.id}`],
        ['GET', `/api/sessions/${session.id}`],
        ['GET', `/api/sessions/${session.id}/displays`],
        ['GET', `/api/sessions/${session.id}/events`],
        ['POST', `/api/sessions/${session.id}/start`],
        ['POST', `/api/sessions/${session.id}/estop`],
        ['GET', `/api/sessions/${other.id}/display`],
        ['GET', '/api/auth/me'],
        ['GET', '/api/audit'],
      ]) {
        expectError(await server.request(method, path, opts), 404, 'not_found', undefined, `${method} ${path} as a display`);
      }
    }
    expectJson(await ann.get(`/api/sessions/${session.id}`), 200, 'the therapist\'s token works as before');
    assert.equal((await ann.get(`/api/sessions/${session.id}`)).json.state, 'created', 'the refused start did nothing');
    for (const headers of [{ Cookie: cookie }, { Authorization: `Bearer ${display.token}` }]) {
      await assert.rejects(server.openWs(`/ws/sessions/${session.id}`, { auth: false, headers }), (e) => e.statusCode === 404,
                           'a display may not open the therapist\'s live view');
    }
    const ws = await ann.openWs(`/ws/sessions/${session.id}`);
    await ws.close();
  });

  test('the therapist lists the displays; creation, exchange and revoke are in the audit log', async () => {
    const list = expectJson(await ann.get(`/api/sessions/${session.id}/displays`), 200, 'GET displays').displays;
    const d = list.find((x) => x.id === display.id);
    assert.ok(d, `the display is listed: ${JSON.stringify(list)}`);
    assert.deepEqual({ active: d.active, revoked: d.revoked, code_used: d.code_used, connected: d.connected },
                     { active: true, revoked: false, code_used: true, connected: false });
    assert.equal(d.expires_at, display.expires_at);

    const revoked = expectJson(await ann.request('DELETE', `/api/sessions/${session.id}/displays/${display.id}`), 200, 'DELETE display');
    assert.deepEqual(revoked, { id: display.id, revoked: true });
    expectError(await view(session.id, withCookie(cookie)), 401, 'unauthorized', undefined, 'the cookie after the revoke');
    expectError(await view(session.id, withBearer(display.token)), 401, 'unauthorized', undefined, 'the token after the revoke');
    expectError(await ann.request('DELETE', `/api/sessions/${session.id}/displays/0123456789abcdef`), 404, 'not_found', 'display_id', 'an unknown display');
    expectError(await ann.request('DELETE', `/api/sessions/${other.id}/displays/${display.id}`), 404, 'not_found', 'display_id', 'through another session');
    const after = expectJson(await ann.get(`/api/sessions/${session.id}/displays`), 200, 'GET displays').displays.find((x) => x.id === display.id);
    assert.equal(after.revoked, true);
    assert.equal(after.active, false);

    const entries = expectJson(await server.get('/api/audit?limit=1000'), 200, 'GET /api/audit').entries;
    const find = (action, resource, username) =>
      entries.find((e) => e.action === action && e.resource === resource && (username === undefined || e.username === username));
    const made = find('POST /api/sessions/{id}/displays', `/api/sessions/${session.id}/displays`, 'ann');
    assert.ok(made && made.status === 201 && made.username === 'ann', `the creation is audited: ${JSON.stringify(made)}`);
    const exchanged = find('display_exchange', `/api/sessions/${session.id}/displays/${display.id}`, `display:${display.id}`);
    assert.ok(exchanged && exchanged.status === 200,
              `the exchange is audited: ${JSON.stringify(exchanged)}`);
    assert.ok(entries.some((e) => e.action === 'display_exchange_failed' && e.status === 404), 'failed exchanges are audited');
    const gone = find('DELETE /api/sessions/{id}/displays/{display_id}', `/api/sessions/${session.id}/displays/${display.id}`);
    assert.ok(gone && gone.status === 200, `the revoke is audited: ${JSON.stringify(gone)}`);
    const read = find('GET /api/sessions/{id}/display', `/api/sessions/${session.id}/display`, `display:${display.id}`);
    assert.ok(read && read.status === 200 && read.user_id === null, `the display's reads are audited under its name: ${JSON.stringify(read)}`);
  });

  test('at most four usable displays per session', async () => {
    const made = [];
    for (let i = 0; i < 4; i++) made.push(await makeDisplay(other.id));
    expectError(await ann.post(`/api/sessions/${other.id}/displays`), 409, 'conflict', undefined, 'a fifth display');
    expectJson(await ann.request('DELETE', `/api/sessions/${other.id}/displays/${made[0].id}`), 200, 'revoke one');
    made.push(await makeDisplay(other.id));
    for (const d of made.slice(1)) expectJson(await ann.request('DELETE', `/api/sessions/${other.id}/displays/${d.id}`), 200, 'clean up');
  });

  test('a session that has ended ends its displays, and no new one is made for it', async () => {
    const d = await makeDisplay(session.id);
    const unused = await makeDisplay(session.id);
    const res = await exchange(d.code);
    expectJson(res, 200, 'exchange');
    const c = `bead_display=${parseSetCookie(res).value}`;
    expectJson(await view(session.id, withCookie(c)), 200, 'works while the session has not ended');
    await command(ann, session.id, 'start');
    await waitForState(ann, session.id, 'completed', 30_000);
    expectError(await view(session.id, withCookie(c)), 401, 'unauthorized', undefined, 'the cookie after the end');
    expectError(await view(session.id, withBearer(d.token)), 401, 'unauthorized', undefined, 'the token after the end');
    expectError(await exchange(unused.code), 404, 'not_found', 'code', 'a code of a session that has ended');
    expectError(await ann.post(`/api/sessions/${session.id}/displays`), 409, 'conflict', undefined, 'a display of an ended session');
    const list = expectJson(await ann.get(`/api/sessions/${session.id}/displays`), 200, 'GET displays').displays;
    assert.ok(list.every((x) => !x.active), `nothing of it is usable: ${JSON.stringify(list)}`);
    const v = expectJson(await ann.get(`/api/sessions/${session.id}/display`), 200, 'the therapist still reads the view');
    assert.equal(v.state, 'completed');
  });

  // Last: it throttles this address's exchanges for 5 minutes.
  test('wrong codes are throttled per address like failed logins (429 with Retry-After)', async () => {
    const d = await makeDisplay(other.id);
    let throttled;
    for (let i = 0; i < 25 && !throttled; i++) {
      const res = await exchange('YYYYYY');
      if (res.status === 429) throttled = res;
      else expectError(res, 404, 'not_found', 'code', `wrong code ${i + 1}`);
    }
    assert.ok(throttled, 'after 20 wrong codes from one address, 429');
    expectError(throttled, 429, 'too_many_requests', undefined, 'throttled');
    assert.ok(Number(throttled.headers['retry-after']) >= 1, `Retry-After: ${throttled.headers['retry-after']}`);
    expectError(await exchange(d.code), 429, 'too_many_requests', undefined, 'even the right code, while throttled');
    expectJson(await ann.get(`/api/sessions/${other.id}/displays`), 200, 'the therapist is not throttled');
  });
});
