// Security of `bead serve` (issue 8) against the real binary: hostile strings are stored and
// returned literally and escaped in the HTML reports; no static path outside web/ is served,
// however encoded, and no path or framing trick reaches /api without a token; header/body
// limits answer 431/413 with JSON; unknown, over-long and mistyped JSON fields are 422 naming
// the field; the cookie login (HttpOnly, SameSite=Strict, X-CSRF-Token for changes); password
// changes, logout and disabling revoke tokens; the WebSocket checks token, Origin and the
// per-user cap; another therapist's patients look exactly like missing ones; the audit log
// records who did what from where and is append-only; a slow client is cut off by
// --read-timeout-seconds without slowing anyone else; a login flood is throttled (429 +
// Retry-After) per user and per address while logged-in users are still answered; tokens end
// after --token-idle-seconds unused and --token-lifetime-seconds whatever the use. Every
// response carries nosniff and a Referrer-Policy, HTML a Content-Security-Policy that forbids
// framing (the dashboard's allows its own import map by hash); only the dashboard's own files
// are served (not node_modules/, package.json, ...); over TLS the cookie is Secure and every
// response has HSTS; one client address gets at most --max-connections-per-client connections.
//
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import crypto from 'node:crypto';
import fs from 'node:fs';
import net from 'node:net';
import path from 'node:path';
import { performance } from 'node:perf_hooks';

import { startServer, makeTempDir, requiredEnv } from './lib/server.mjs';
import {
  DEMO_PLAN, LIMP, clone, expectJson, expectError, createPatient, createSession, command, getSession,
  waitForState, waitForSettled, sleep,
} from './lib/bead.mjs';

const KiB = 1024;
const MiB = 1024 * KiB;

const htmlEscape = (s) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;')
  .replace(/"/g, '&quot;').replace(/'/g, '&#39;');

const percentile = (values, p) => {
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))];
};

// Writes `data` (string or Buffer) on a fresh TCP connection exactly as given (no path
// normalisation, unlike http.request) and reads until the server closes. Resolves with
// {status, headers (lower-case names), body, raw, closedAfterMs}; status undefined when the
// server closed without answering.
function rawRequest(port, data, { timeoutMs = 5000 } = {}) {
  return new Promise((resolve, reject) => {
    const started = performance.now();
    const socket = net.connect(port, '127.0.0.1');
    const chunks = [];
    const timer = setTimeout(() => {
      socket.destroy();
      reject(new Error(`raw request ${JSON.stringify(String(data).slice(0, 80))}: no close within ${timeoutMs} ms`));
    }, timeoutMs);
    socket.on('connect', () => socket.write(data));
    socket.on('data', (c) => chunks.push(c));
    socket.on('error', () => {}); // a reset after the answer: the answer counts
    socket.on('close', () => {
      clearTimeout(timer);
      const raw = Buffer.concat(chunks);
      const text = raw.toString('latin1');
      const end = text.indexOf('\r\n\r\n');
      const head = end >= 0 ? text.slice(0, end) : text;
      const lines = head.split('\r\n');
      const status = /^HTTP\/1\.[01] (\d{3})/.exec(lines[0] ?? '')?.[1];
      const headers = {};
      for (const l of lines.slice(1)) {
        const i = l.indexOf(':');
        if (i > 0) headers[l.slice(0, i).trim().toLowerCase()] = l.slice(i + 1).trim();
      }
      let body = end >= 0 ? raw.subarray(end + 4).toString('utf8') : '';
      if (/chunked/i.test(headers['transfer-encoding'] ?? '')) body = dechunk(body);
      resolve({ status: status ? Number(status) : undefined, headers, body, raw, closedAfterMs: performance.now() - started });
    });
  });
}

function dechunk(text) {
  let out = '';
  let rest = text;
  for (;;) {
    const nl = rest.indexOf('\r\n');
    if (nl < 0) return out;
    const n = parseInt(rest.slice(0, nl), 16);
    if (!n) return out;
    out += rest.slice(nl + 2, nl + 2 + n);
    rest = rest.slice(nl + 2 + n + 2);
  }
}

// The CSP source of the dashboard's inline import map, from the web root's own index.html.
function importMapHashSource() {
  const html = fs.readFileSync(path.join(requiredEnv('BEAD_WEB'), 'index.html'), 'utf8');
  const map = /<script type="importmap">([\s\S]*?)<\/script>/.exec(html);
  assert.ok(map, 'web/index.html has an inline import map');
  return `'sha256-${crypto.createHash('sha256').update(map[1].replace(/\r\n?/g, '\n'), 'utf8').digest('base64')}'`;
}

const REPORT_POLICY = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

const jsonOf = (res) => {
  try {
    return JSON.parse(res.body);
  } catch {
    return undefined;
  }
};

// ----------------------------------------------------------------------------------------
describe('security: hostile input, static files, limits, JSON fields, cookies, tokens, WebSocket, audit', () => {
  let tmp;
  let server;
  const ALLOWED_ORIGIN = 'http://allowed.example';

  before(async () => {
    tmp = makeTempDir('bead-it-security-');
    server = await startServer({
      dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir,
      args: ['--allowed-origin', ALLOWED_ORIGIN, '--max-websockets-per-user', '2'],
    });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  // -------------------------------------------------------------------------------------
  describe('injection strings are stored literally and escaped in the reports', () => {
    const HOSTILE = {
      sql: "'); DROP TABLE patients;--",
      sql2: "x' OR '1'='1",
      script: '<script>alert(1)</script>',
      img: '"><img src=x onerror=alert(1)>',
      path: '../../etc/passwd',
      unicode: 'Zoë Łódź 患者 🚑 \u202eevil\u202c ﷽',
      nul: 'before\u0000after',
      entity: '&lt;b&gt; &amp; &#60;',
    };
    const created = {};
    let mixed;
    let session;

    test('each string as display_name and notes comes back literally from GET', async () => {
      for (const [name, s] of Object.entries(HOSTILE)) {
        const body = { display_name: s, notes: `notes: ${s}` };
        const p = expectJson(await server.post('/api/patients', body), 201, `POST /api/patients (${name})`);
        assert.equal(p.display_name, s, `${name}: POST answered display_name ${JSON.stringify(p.display_name)}`);
        const got = expectJson(await server.get(`/api/patients/${p.id}`), 200, `GET /api/patients/${p.id} (${name})`);
        assert.equal(got.display_name, s, `${name}: GET display_name: expected ${JSON.stringify(s)}, got ${JSON.stringify(got.display_name)}`);
        assert.equal(got.notes, `notes: ${s}`, `${name}: GET notes: expected ${JSON.stringify(`notes: ${s}`)}, got ${JSON.stringify(got.notes)}`);
        created[name] = p;
      }
      const list = expectJson(await server.get('/api/patients'), 200, 'GET /api/patients').patients;
      for (const [name, p] of Object.entries(created)) {
        const listed = list.find((x) => x.id === p.id);
        assert.ok(listed, `${name}: patient ${p.id} listed (the patients table is still there)`);
        assert.equal(listed.display_name, HOSTILE[name], `${name}: listed display_name`);
      }
    });

    test('the session report and the patient report contain them HTML-escaped, never raw', async () => {
      const name = `${HOSTILE.script}${HOSTILE.img}`;
      const notes = Object.values(HOSTILE).join('\n');
      mixed = await createPatient(server, { display_name: name, notes, affected_side: 'left' });
      session = await createSession(server, mixed.id, { pacing: 'fast' });
      await command(server, session.id, 'start');
      await waitForState(server, session.id, 'completed', 30_000);
      await waitForSettled(server, session.id);

      const reports = {
        session: await server.get(`/api/sessions/${session.id}/report?format=html`),
        patient: await server.get(`/api/patients/${mixed.id}/report?format=html`),
      };
      for (const [which, res] of Object.entries(reports)) {
        assert.equal(res.status, 200, `${which} report: HTTP ${res.status} ${res.text.slice(0, 300)}`);
        assert.match(res.headers['content-type'] ?? '', /^text\/html/, `${which} report: Content-Type`);
        const html = res.text;
        assert.ok(!/<script/i.test(html), `${which} report: must not contain "<script" (user data or not)`);
        assert.ok(!/<img/i.test(html), `${which} report: must not contain a raw "<img" from user data`);
        assert.ok(!html.includes(HOSTILE.img), `${which} report: the raw attribute-breaking string must not appear`);
        assert.ok(html.includes(htmlEscape(name)), `${which} report: expected the display name escaped as ${htmlEscape(name)}`);
      }
      // The patient report shows the notes: each string escaped.
      const html = reports.patient.text;
      for (const [k, s] of Object.entries(HOSTILE)) {
        if (k === 'nul') continue; // checked below
        assert.ok(html.includes(htmlEscape(s)), `patient report: expected notes line ${k} escaped as ${JSON.stringify(htmlEscape(s))}`);
      }
      assert.ok(html.includes('&amp;lt;b&amp;gt;'), 'patient report: an entity typed by the user is shown as typed (its & escaped)');
      assert.ok(html.includes('before') && html.includes('after'), 'patient report: the NUL string is shown');
    });

    test('the HTML reports carry a Content-Security-Policy without script that nothing may frame', async () => {
      for (const p of [`/api/sessions/${session.id}/report?format=html`, `/api/patients/${mixed.id}/report?format=html`]) {
        const res = await server.get(p);
        assert.equal(res.status, 200, `GET ${p}: ${res.text.slice(0, 200)}`);
        assert.equal(res.headers['content-security-policy'], REPORT_POLICY, `GET ${p}: Content-Security-Policy`);
        assert.equal(res.headers['x-content-type-options'], 'nosniff', `GET ${p}: X-Content-Type-Options`);
        assert.equal(res.headers['referrer-policy'], 'same-origin', `GET ${p}: Referrer-Policy`);
      }
    });
  });

  // -------------------------------------------------------------------------------------
  describe('static files: nothing outside web/ is served', () => {
    const TRAVERSALS = [
      '/../etc/passwd',
      '/../../../../../../etc/passwd',
      '/%2e%2e/%2e%2e/etc/passwd',
      '/%2E%2E%2Fetc%2Fpasswd',
      '/%2e%2e%2f%2e%2e%2f%2e%2e%2fetc%2fpasswd',
      '/.%2e/.%2e/etc/passwd',
      '/..%5c..%5cetc%5cpasswd',
      '/js/..%2f..%2f..%2fetc/passwd',
      '/js/../../../etc/passwd',
      '/js/%2e%2e/%2e%2e/%2e%2e/etc/passwd',
      '/..\\..\\..\\etc\\passwd',
      '/js\\..\\..\\..\\etc\\passwd',
      '//etc/passwd',
      '///etc/passwd',
      '/%2fetc%2fpasswd',
      '/etc/passwd',
      '/%00',
      '/index.html%00.js',
      '/index.html%00',
      '/%252e%252e/%252e%252e/etc/passwd',
      '/%252e%252e%252f%252e%252e%252fetc%252fpasswd',
      '/%c0%ae%c0%ae/%c0%ae%c0%ae/etc/passwd',
      '/%e0%80%ae%e0%80%ae/etc/passwd',
      '/..;/..;/etc/passwd',
      '/C:/Windows/win.ini',
      '/js/./../../etc/passwd',
      '/./../etc/passwd',
      '/%2e%2e',
      '/..',
      '/%',
      '/%zz/etc/passwd',
      '/js/..%c0%af..%c0%afetc/passwd',
      'http://127.0.0.1/../etc/passwd',
      '*',
    ];

    test('each traversal target, sent raw, is 400 or 404 and never a file from outside', async (t) => {
      const rows = [];
      const wrong = [];
      for (const target of TRAVERSALS) {
        const req = `GET ${target} HTTP/1.1\r\nHost: 127.0.0.1:${server.port}\r\nConnection: close\r\n\r\n`;
        const res = await rawRequest(server.port, req);
        rows.push(`${String(res.status).padStart(3)}  ${target}`);
        if (![400, 404].includes(res.status)) wrong.push(`GET ${target}: expected 400 or 404, got ${res.status ?? 'no answer (closed)'} ${res.body.slice(0, 100)}`);
        if (/root:/.test(res.body) || /\[fonts\]/i.test(res.body)) wrong.push(`GET ${target}: the body holds a system file: ${res.body.slice(0, 100)}`);
        // Not the dashboard either (a traversal that resolves back into web/ is harmless, but
        // these targets name files outside it).
        if (res.status === 200) wrong.push(`GET ${target}: served a file (${res.headers['content-type']})`);
      }
      for (const r of rows) t.diagnostic(r);
      assert.deepEqual(wrong, [], wrong.join('\n') + '\n' + rows.join('\n'));
    });

    test('HEAD of a traversal target is refused too', async () => {
      const res = await rawRequest(server.port, `HEAD /%2e%2e/%2e%2e/etc/passwd HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`);
      assert.ok([400, 404].includes(res.status), `HEAD traversal: expected 400 or 404, got ${res.status}`);
    });

    test('a real file (/index.html, and / itself) is served', async () => {
      for (const target of ['/index.html', '/']) {
        const res = await rawRequest(server.port, `GET ${target} HTTP/1.1\r\nHost: 127.0.0.1:${server.port}\r\nConnection: close\r\n\r\n`);
        assert.equal(res.status, 200, `GET ${target}: expected 200, got ${res.status} ${res.body.slice(0, 100)}`);
        assert.match(res.headers['content-type'] ?? '', /^text\/html/, `GET ${target}: Content-Type`);
        assert.match(res.body, /<html/i, `GET ${target}: the dashboard page`);
        assert.equal(res.headers['x-content-type-options'], 'nosniff', `GET ${target}: X-Content-Type-Options`);
      }
    });
  });

  // -------------------------------------------------------------------------------------
  describe('static files: only the dashboard\'s own', () => {
    const NOT_SERVED = [
      '/package.json', '/package-lock.json', '/README.md', '/tools/vendor.mjs', '/tools/',
      '/node_modules/', '/node_modules/ws/package.json', '/node_modules/playwright-core/package.json',
      '/node_modules/.package-lock.json', '/node_modules/.bead-lock-stamp', '/%6eode_modules/ws/package.json',
      '/NODE_MODULES/ws/package.json', '/js/../package.json', '/vendor/../package.json',
    ];

    test('node_modules/, package.json, package-lock.json, README.md and tools/ are not served (GET or HEAD)', async () => {
      const wrong = [];
      for (const target of NOT_SERVED) {
        for (const method of ['GET', 'HEAD']) {
          const res = await rawRequest(server.port, `${method} ${target} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`);
          if (![400, 404].includes(res.status)) wrong.push(`${method} ${target}: expected 400 or 404, got ${res.status} ${res.body.slice(0, 80)}`);
        }
      }
      assert.deepEqual(wrong, [], wrong.join('\n'));
    });

    test('the dashboard\'s files are: index.html, css/, js/, vendor/ (GET and HEAD)', async () => {
      for (const target of ['/', '/index.html', '/css/bead.css', '/js/app.js', '/js/api.js', '/vendor/uPlot.esm.js', '/vendor/three/three.module.js']) {
        const get = await rawRequest(server.port, `GET ${target} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`);
        assert.equal(get.status, 200, `GET ${target}`);
        const head = await rawRequest(server.port, `HEAD ${target} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`);
        assert.equal(head.status, 200, `HEAD ${target}`);
        assert.equal(head.headers['content-length'], String(Buffer.byteLength(get.body)), `HEAD ${target}: the GET's Content-Length`);
        assert.equal(head.body, '', `HEAD ${target}: no body`);
      }
    });
  });

  // -------------------------------------------------------------------------------------
  describe('security headers over plain HTTP', () => {
    test('the dashboard page: a CSP that allows its import map by hash and no framing', async () => {
      const res = await server.get('/', { auth: false });
      assert.equal(res.status, 200);
      const csp = res.headers['content-security-policy'] ?? '';
      const directives = new Map(csp.split(';').map((d) => d.trim().split(/\s+/)).map(([k, ...v]) => [k, v]));
      assert.deepEqual(directives.get('frame-ancestors'), ["'none'"], `frame-ancestors: ${csp}`);
      assert.deepEqual(directives.get('default-src'), ["'self'"], `default-src: ${csp}`);
      assert.deepEqual(directives.get('script-src'), ["'self'", importMapHashSource()], `script-src: ${csp}`);
      assert.deepEqual(directives.get('object-src'), ["'none'"], `object-src: ${csp}`);
      assert.ok(!/unsafe/.test(csp), `no unsafe-* in the dashboard's policy: ${csp}`);
      assert.equal(res.headers['x-content-type-options'], 'nosniff');
      assert.equal(res.headers['referrer-policy'], 'same-origin');
      assert.equal(res.headers['strict-transport-security'], undefined, 'no HSTS over plain HTTP');
    });

    test('every other response: nosniff and Referrer-Policy, no CSP on JSON, no HSTS', async () => {
      for (const [p, auth] of [['/healthz', false], ['/api/patients', true], ['/api/patients', false], ['/api/nothing', true],
        ['/js/app.js', false], ['/missing.js', false], ['/metrics', false]]) {
        const res = await server.get(p, { auth });
        assert.equal(res.headers['x-content-type-options'], 'nosniff', `GET ${p} (${res.status}): X-Content-Type-Options`);
        assert.equal(res.headers['referrer-policy'], 'same-origin', `GET ${p} (${res.status}): Referrer-Policy`);
        assert.equal(res.headers['strict-transport-security'], undefined, `GET ${p}: no HSTS over plain HTTP`);
        if (/json/.test(res.headers['content-type'] ?? '')) assert.equal(res.headers['content-security-policy'], undefined, `GET ${p}: no CSP on JSON`);
      }
      const big = await rawRequest(server.port, `GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Fill: ${'a'.repeat(17 * KiB)}\r\nConnection: close\r\n\r\n`);
      assert.equal(big.status, 431);
      assert.equal(big.headers['x-content-type-options'], 'nosniff', '431: X-Content-Type-Options');
    });
  });

  // -------------------------------------------------------------------------------------
  describe('no way around the token through the path or the framing', () => {
    const TRICKS = [
      '/%61pi/patients', '/%41PI/patients', '/api/patients/', '/api//patients', '/api/./patients',
      '/api/../api/patients', '/./api/patients', '//api/patients', '/%2fapi/patients', '/api%2fpatients',
      '/API/patients', '/api/patients;x', '/api/patients?token=x', '/ws/../api/patients', '/healthz/../api/patients',
      '/js/../api/patients', '/api/users/', '/%61pi/audit', '/api/audit/..', '/api/sessions/1/../../patients',
    ];

    test('paths that could reach an /api route without a token are 400, 401 or 404, never 200', async (t) => {
      const wrong = [];
      for (const target of TRICKS) {
        const res = await rawRequest(server.port, `GET ${target} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`);
        t.diagnostic(`${res.status}  ${target}`);
        if (![400, 401, 404].includes(res.status)) wrong.push(`GET ${target} without a token: expected 400, 401 or 404, got ${res.status} ${res.body.slice(0, 100)}`);
        if (/"patients"|"users"|"entries"/.test(res.body)) wrong.push(`GET ${target} without a token: data in the body: ${res.body.slice(0, 100)}`);
      }
      assert.deepEqual(wrong, [], wrong.join('\n'));
    });

    test('ambiguous framing (Content-Length with Transfer-Encoding, two Content-Lengths) is 400, nothing smuggled', async () => {
      const smuggle = await rawRequest(server.port, 'POST /api/auth/login HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 5\r\n' +
        'Transfer-Encoding: chunked\r\n\r\n0\r\n\r\nGET /api/patients HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n');
      assert.equal(smuggle.status, 400, `Content-Length + Transfer-Encoding: expected 400, got ${smuggle.status}`);
      assert.equal(smuggle.raw.toString('latin1').split('HTTP/1.1 ').length - 1, 1, `one answer only: ${smuggle.raw.toString('latin1').slice(0, 400)}`);
      const twice = await rawRequest(server.port, 'POST /api/auth/login HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\n' +
        'Content-Length: 40\r\nConnection: close\r\n\r\n{}');
      assert.equal(twice.status, 400, `two Content-Lengths: expected 400, got ${twice.status}`);
      assert.equal(jsonOf(twice)?.error?.code, 'bad_request');
    });
  });

  // -------------------------------------------------------------------------------------
  describe('request limits answer with a JSON error, not a dropped connection', () => {
    test('a header over 16 KiB → 431 header_too_large (JSON)', async () => {
      for (const target of ['/healthz', '/api/patients', '/index.html']) {
        const req = `GET ${target} HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer ${server.token}\r\n` +
                    `X-Fill: ${'a'.repeat(17 * KiB)}\r\nConnection: close\r\n\r\n`;
        const res = await rawRequest(server.port, req);
        assert.equal(res.status, 431, `GET ${target} with a 17 KiB header: expected 431, got ${res.status ?? 'a closed connection'} ${res.body.slice(0, 200)}`);
        assert.match(res.headers['content-type'] ?? '', /^application\/json/, `431: Content-Type`);
        assert.equal(jsonOf(res)?.error?.code, 'header_too_large', `431 body: ${res.body.slice(0, 200)}`);
      }
      // Many small headers adding up to over 16 KiB count too.
      const many = Array.from({ length: 400 }, (_, i) => `X-H${i}: ${'b'.repeat(40)}\r\n`).join('');
      const res = await rawRequest(server.port, `GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n${many}Connection: close\r\n\r\n`);
      assert.equal(res.status, 431, `400 headers of 46 bytes: expected 431, got ${res.status}`);
      assert.equal(jsonOf(res)?.error?.code, 'header_too_large');
      // Just under the limit is fine.
      const ok = await rawRequest(server.port, `GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Fill: ${'a'.repeat(15 * KiB)}\r\nConnection: close\r\n\r\n`);
      assert.equal(ok.status, 200, `a 15 KiB header: expected 200, got ${ok.status}`);
    });

    test('a body over 1 MiB → 413 body_too_large (JSON); exactly 1 MiB is read', async () => {
      const small = '{"display_name": "LIMIT-1"}';
      const exact = small + ' '.repeat(MiB - small.length);
      const atLimit = await server.request('POST', '/api/patients', { body: exact, headers: { 'Content-Type': 'application/json' } });
      expectJson(atLimit, 201, 'POST /api/patients with a body of exactly 1 MiB');

      const over = await server.request('POST', '/api/patients', { body: exact + ' ', headers: { 'Content-Type': 'application/json' } });
      expectError(over, 413, 'body_too_large', undefined, 'POST /api/patients with 1 MiB + 1 byte');
      const big = await server.request('POST', '/api/patients', { body: Buffer.alloc(3 * MiB, 0x20), headers: { 'Content-Type': 'application/json' } });
      expectError(big, 413, 'body_too_large', undefined, 'POST /api/patients with 3 MiB');

      // A Content-Length over the limit is refused at once, before any of the body is sent.
      const declared = await rawRequest(server.port, `POST /api/patients HTTP/1.1\r\nHost: 127.0.0.1\r\n` +
        `Authorization: Bearer ${server.token}\r\nContent-Type: application/json\r\nContent-Length: ${2 * MiB}\r\n\r\n`);
      assert.equal(declared.status, 413, `Content-Length 2 MiB and no body: expected 413, got ${declared.status}`);
      assert.equal(jsonOf(declared)?.error?.code, 'body_too_large');
      assert.ok(declared.closedAfterMs < 2000, `answered at once, not after a timeout (${declared.closedAfterMs.toFixed(0)} ms)`);

      // Chunked bodies are counted as well.
      const chunk = ' '.repeat(MiB + 10);
      const chunked = await rawRequest(server.port, `POST /api/patients HTTP/1.1\r\nHost: 127.0.0.1\r\n` +
        `Authorization: Bearer ${server.token}\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n` +
        `${chunk.length.toString(16)}\r\n${chunk}\r\n0\r\n\r\n`);
      assert.equal(chunked.status, 413, `a chunked body over 1 MiB: expected 413, got ${chunked.status}`);
      assert.equal(jsonOf(chunked)?.error?.code, 'body_too_large');
    });
  });

  // -------------------------------------------------------------------------------------
  describe('JSON input: unknown fields, over-long strings, wrong types → 422 naming the field', () => {
    let patient;

    before(async () => {
      patient = await createPatient(server, { display_name: 'JSON-1' });
    });

    test('unknown fields are 422 unknown_field naming the field', async () => {
      expectJson(await server.post('/api/users', { username: 'unk-pw', role: 'therapist', password: 'password of unk-pw' }), 201, 'POST /api/users unk-pw');
      const unkPw = await server.loginAs('unk-pw', 'password of unk-pw');
      const cases = [
        ['/api/patients', { display_name: 'U-1', is_admin: true }, 'is_admin'],
        ['/api/patients', { display_name: 'U-1', owner_id: 1 }, 'owner_id'],
        ['/api/sessions', { patient_id: patient.id, plan: clone(DEMO_PLAN), patient_model: LIMP, pacing: 'fast', evil: 1 }, 'evil'],
        ['/api/auth/login', { username: 'admin', password: server.adminPassword, role: 'admin' }, 'role'],
        ['/api/users', { username: 'unk-1', role: 'therapist', password: 'a long password 123', disabled: false }, 'disabled'],
        ['/api/auth/password', { current_password: 'password of unk-pw', new_password: 'another password 0123', user: 'admin' }, 'user', unkPw],
      ];
      for (const [p, body, field, view = server] of cases) {
        const err = expectError(await view.post(p, body), 422, 'unknown_field', field, `POST ${p} with "${field}"`);
        assert.ok(err.message.includes(field), `POST ${p}: the message names ${field}: ${err.message}`);
      }
      // Nothing was created by them.
      const users = expectJson(await server.get('/api/users'), 200, 'GET /api/users').users;
      assert.ok(!users.some((u) => u.username === 'unk-1'), 'the refused user was not created');
    });

    test('over-long strings are 422 naming the field; the limits count characters', async () => {
      const cases = [
        ['/api/patients', { display_name: 'x'.repeat(101) }, 'display_name'],
        ['/api/patients', { display_name: 'é'.repeat(101) }, 'display_name'],
        ['/api/patients', { display_name: 'ok', notes: 'n'.repeat(2001) }, 'notes'],
        ['/api/users', { username: 'u'.repeat(65), role: 'therapist', password: 'a long password 123' }, 'username'],
        ['/api/auth/login', { username: 'u'.repeat(65), password: 'whatever password' }, 'username'],
        ['/api/users', { username: 'long-pw', role: 'therapist', password: 'p'.repeat(1025) }, 'password'],
      ];
      for (const [p, body, field] of cases) {
        expectError(await server.post(p, body), 422, 'invalid_field', field, `POST ${p} with a too long ${field}`);
      }
      // At the limits: accepted (100 characters of 2 or 4 bytes each, a 64-character username).
      for (const name of ['x'.repeat(100), 'é'.repeat(100), '🚑'.repeat(100)]) {
        const p = expectJson(await server.post('/api/patients', { display_name: name }), 201, `display_name of 100 × ${name[0]}`);
        assert.equal(p.display_name, name);
      }
      expectJson(await server.post('/api/users', { username: 'u'.repeat(64), role: 'therapist', password: 'a long password 123' }), 201, 'a 64-character username');
    });

    test('wrong types and bad values are 422 naming the field', async () => {
      const cases = [
        ['/api/patients', { display_name: 5 }, 'display_name'],
        ['/api/patients', { display_name: ['x'] }, 'display_name'],
        ['/api/patients', { display_name: 'T', birth_year: '1950' }, 'birth_year'],
        ['/api/patients', { display_name: 'T', birth_year: 1950.5 }, 'birth_year'],
        ['/api/patients', { display_name: 'T', affected_side: 'top' }, 'affected_side'],
        ['/api/patients', { display_name: 'T', notes: { a: 1 } }, 'notes'],
        ['/api/sessions', { patient_id: String(patient.id), plan: clone(DEMO_PLAN) }, 'patient_id'],
        ['/api/sessions', { patient_id: patient.id, plan: clone(DEMO_PLAN), pacing: 'warp' }, 'pacing'],
        ['/api/auth/login', { username: 123, password: 'x'.repeat(20) }, 'username'],
        ['/api/auth/login', { username: 'admin', password: 12345678901234 }, 'password'],
        ['/api/users', { username: 'typed', role: 'root', password: 'a long password 123' }, 'role'],
        ['/api/users', { username: 'typed', role: 'therapist', password: 123456789012345 }, 'password'],
        ['/api/users', { username: "x'; DROP TABLE users;--", role: 'therapist', password: 'a long password 123' }, 'username'],
        ['/api/users', { username: '../admin', role: 'therapist', password: 'a long password 123' }, 'username'],
      ];
      for (const [p, body, field] of cases) {
        expectError(await server.post(p, body), 422, ['invalid_field', 'missing_field'], field, `POST ${p} ${JSON.stringify(body).slice(0, 80)}`);
      }
      // Not an object at all: 400 malformed_json.
      for (const p of ['/api/patients', '/api/auth/login', '/api/users']) {
        expectError(await server.request('POST', p, { body: '["x"]', headers: { 'Content-Type': 'application/json' } }), 400, 'malformed_json', undefined, `POST ${p} with an array`);
      }
    });
  });

  // -------------------------------------------------------------------------------------
  describe('cookie login: HttpOnly, SameSite=Strict, CSRF header for changes', () => {
    let login;
    let cookie;

    before(async () => {
      expectJson(await server.post('/api/users', { username: 'cookie', role: 'therapist', password: 'cookie password 0123' }), 201, 'POST /api/users cookie');
      login = await server.login('cookie', 'cookie password 0123');
      assert.equal(login.status, 200, `login: ${login.text}`);
    });

    test('the login sets bead_token with HttpOnly, SameSite=Strict, Path=/, no-store', () => {
      const set = [].concat(login.headers['set-cookie'] ?? []);
      assert.equal(set.length, 1, `expected one Set-Cookie, got ${JSON.stringify(set)}`);
      const parts = set[0].split(';').map((s) => s.trim());
      assert.equal(parts[0], `bead_token=${login.json.token}`, `the cookie carries the token: ${set[0]}`);
      assert.ok(parts.includes('HttpOnly'), `HttpOnly: ${set[0]}`);
      assert.ok(parts.includes('SameSite=Strict'), `SameSite=Strict: ${set[0]}`);
      assert.ok(parts.includes('Path=/'), `Path=/: ${set[0]}`);
      assert.ok(!parts.includes('Secure'), 'no Secure without TLS');
      assert.equal(login.headers['strict-transport-security'], undefined, 'no HSTS without TLS');
      assert.match(login.headers['cache-control'] ?? '', /no-store/, 'the login answer is not cached');
      assert.match(login.json.csrf_token, /^[0-9a-f]{64}$/, 'a csrf_token');
      cookie = `bead_token=${login.json.token}`;
    });

    test('with the cookie alone: GET works, a POST without X-CSRF-Token is 403, with it succeeds', async () => {
      const get = await server.get('/api/patients', { auth: false, headers: { Cookie: cookie } });
      expectJson(get, 200, 'GET /api/patients with the cookie');
      const me = expectJson(await server.get('/api/auth/me', { auth: false, headers: { Cookie: cookie } }), 200, 'GET /api/auth/me with the cookie');
      assert.equal(me.user.username, 'cookie');
      assert.equal(me.csrf_token, login.json.csrf_token, 'GET /api/auth/me gives the CSRF token of the cookie');

      const before = expectJson(await server.get('/api/patients', { auth: false, headers: { Cookie: cookie } }), 200, 'GET').patients.length;
      expectError(await server.post('/api/patients', { display_name: 'CSRF-1' }, { auth: false, headers: { Cookie: cookie } }),
                  403, 'forbidden', 'X-CSRF-Token', 'POST /api/patients with the cookie and no X-CSRF-Token');
      expectError(await server.post('/api/patients', { display_name: 'CSRF-2' }, { auth: false, headers: { Cookie: cookie, 'X-CSRF-Token': 'f'.repeat(64) } }),
                  403, 'forbidden', 'X-CSRF-Token', 'POST /api/patients with a wrong X-CSRF-Token');
      expectError(await server.post('/api/patients', { display_name: 'CSRF-3' }, { auth: false, headers: { Cookie: cookie, 'X-CSRF-Token': '' } }),
                  403, 'forbidden', 'X-CSRF-Token', 'POST /api/patients with an empty X-CSRF-Token');
      const after = expectJson(await server.get('/api/patients', { auth: false, headers: { Cookie: cookie } }), 200, 'GET').patients.length;
      assert.equal(after, before, 'the refused POSTs created nothing');

      const ok = await server.post('/api/patients', { display_name: 'CSRF-OK' }, { auth: false, headers: { Cookie: cookie, 'X-CSRF-Token': login.json.csrf_token } });
      assert.equal(expectJson(ok, 201, 'POST /api/patients with the cookie and the X-CSRF-Token').display_name, 'CSRF-OK');
      // Someone else's CSRF token does not do either.
      const adminMe = expectJson(await server.get('/api/auth/me'), 200, 'admin me');
      expectError(await server.post('/api/patients', { display_name: 'CSRF-4' }, { auth: false, headers: { Cookie: cookie, 'X-CSRF-Token': adminMe.csrf_token } }),
                  403, 'forbidden', 'X-CSRF-Token', 'POST with the CSRF token of another login');
    });

    test('logout needs the CSRF token too, clears the cookie, and the token is then refused', async () => {
      expectError(await server.post('/api/auth/logout', undefined, { auth: false, headers: { Cookie: cookie } }), 403, 'forbidden', undefined, 'logout with the cookie and no X-CSRF-Token');
      expectJson(await server.get('/api/auth/me', { auth: false, headers: { Cookie: cookie } }), 200, 'the refused logout left the token valid');

      const out = await server.post('/api/auth/logout', undefined, { auth: false, headers: { Cookie: cookie, 'X-CSRF-Token': login.json.csrf_token } });
      expectJson(out, 200, 'POST /api/auth/logout with the cookie and X-CSRF-Token');
      const set = [].concat(out.headers['set-cookie'] ?? []);
      assert.equal(set.length, 1, `logout: expected a Set-Cookie that clears the cookie, got ${JSON.stringify(set)}`);
      assert.match(set[0], /^bead_token=;/, `logout: the cookie is emptied: ${set[0]}`);
      assert.match(set[0], /Max-Age=0/, `logout: the cookie expires now: ${set[0]}`);

      expectError(await server.get('/api/patients', { auth: false, headers: { Cookie: cookie } }), 401, 'unauthorized', undefined, 'the cookie after logout');
      expectError(await server.as(login.json.token).get('/api/patients'), 401, 'unauthorized', undefined, 'the token as Bearer after logout');
    });
  });

  // -------------------------------------------------------------------------------------
  describe('password changes revoke tokens', () => {
    test('POST /api/auth/password revokes every token of the user; the new password logs in, the old does not', async () => {
      const old = 'first password of pat';
      const fresh = 'second password of pat';
      expectJson(await server.post('/api/users', { username: 'pat', role: 'therapist', password: old }), 201, 'POST /api/users pat');
      const t1 = await server.loginAs('pat', old);
      const t2 = await server.loginAs('pat', old);
      expectJson(await t2.get('/api/auth/me'), 200, 'the second token works');

      // A wrong current password: 403 naming current_password, nothing revoked.
      expectError(await t1.post('/api/auth/password', { current_password: 'not the password', new_password: fresh }),
                  403, 'forbidden', 'current_password', 'password change with a wrong current password');
      expectJson(await t1.get('/api/auth/me'), 200, 'after the refused change the token still works');
      // A too short new password: 422 naming new_password.
      expectError(await t1.post('/api/auth/password', { current_password: old, new_password: 'short' }),
                  422, undefined, 'new_password', 'password change to a too short password');

      expectJson(await t1.post('/api/auth/password', { current_password: old, new_password: fresh }), 200, 'POST /api/auth/password');
      expectError(await t1.get('/api/auth/me'), 401, 'unauthorized', undefined, 'the token the change came with');
      expectError(await t2.get('/api/patients'), 401, 'unauthorized', undefined, 'another token of the user');
      expectError(await server.login('pat', old), 401, 'unauthorized', undefined, 'login with the old password');
      const again = await server.loginAs('pat', fresh);
      expectJson(await again.get('/api/auth/me'), 200, 'a token from the new password');
    });

    test('an admin setting the password, or disabling the user, revokes the user\'s tokens too', async () => {
      expectJson(await server.post('/api/users', { username: 'rev', role: 'therapist', password: 'first password of rev' }), 201, 'POST /api/users rev');
      const t = await server.loginAs('rev', 'first password of rev');
      expectJson(await server.post('/api/users/rev/password', { password: 'set by the admin 0123' }), 200, 'POST /api/users/rev/password');
      expectError(await t.get('/api/auth/me'), 401, 'unauthorized', undefined, 'the token after the admin set the password');
      const t2 = await server.loginAs('rev', 'set by the admin 0123');
      expectJson(await server.post('/api/users/rev/disable'), 200, 'POST /api/users/rev/disable');
      expectError(await t2.get('/api/auth/me'), 401, 'unauthorized', undefined, 'the token after the user was disabled');
      expectError(await server.login('rev', 'set by the admin 0123'), 401, 'unauthorized', undefined, 'a disabled user logs in');
    });
  });

  // -------------------------------------------------------------------------------------
  describe('WebSocket: token, Origin, per-user cap', () => {
    let session;
    const open = [];
    const refusedWith = async (promise, status, what) => {
      await assert.rejects(promise, (e) => {
        assert.equal(e.statusCode, status, `${what}: expected the upgrade refused with ${status}, got ${e.statusCode ?? e.message}`);
        return true;
      });
    };

    before(async () => {
      const p = await createPatient(server, { display_name: 'WS-SEC' });
      session = await createSession(server, p.id, { pacing: 'fast' });
    });

    after(async () => {
      for (const ws of open) await ws.close();
    });

    test('no token → 401; a bad token → 401', async () => {
      await refusedWith(server.openWs(`/ws/sessions/${session.id}`, { auth: false }), 401, 'no token');
      await refusedWith(server.as('0'.repeat(64)).openWs(`/ws/sessions/${session.id}`), 401, 'an unknown token');
      await refusedWith(server.openWs(`/ws/sessions/${session.id}`, { auth: false, headers: { Origin: server.url } }), 401, 'no token, own Origin');
    });

    test('a foreign Origin with a valid token → 403; the own origin and --allowed-origin are accepted', async () => {
      for (const origin of ['http://evil.example', 'https://evil.example', 'null', `http://127.0.0.1:${server.port}.evil.example`,
        `http://127.0.0.1:${server.port + 1}`, `${ALLOWED_ORIGIN}.evil.example`, 'http://ALLOWED.example.evil']) {
        await refusedWith(server.openWs(`/ws/sessions/${session.id}`, { headers: { Origin: origin } }), 403, `Origin ${origin}`);
      }
      for (const origin of [`http://127.0.0.1:${server.port}`, ALLOWED_ORIGIN]) {
        const ws = await server.openWs(`/ws/sessions/${session.id}`, { headers: { Origin: origin } });
        const hello = await ws.waitFor((d) => d?.type === 'hello', { what: 'hello' });
        assert.equal(hello.data.session?.id, session.id, `Origin ${origin}: hello`);
        await ws.close();
      }
      // A foreign Origin cannot use a cookie either.
      const login = await server.login('admin', server.adminPassword);
      await refusedWith(server.openWs(`/ws/sessions/${session.id}`, { auth: false, headers: { Origin: 'http://evil.example', Cookie: `bead_token=${login.json.token}` } }),
                        403, 'a foreign Origin with the cookie');
    });

    test('more than --max-websockets-per-user 2 at once → 429 with Retry-After; closing one frees a place', async () => {
      await sleep(200); // the views closed above are counted off
      open.push(await server.openWs(`/ws/sessions/${session.id}`));
      open.push(await server.openWs(`/ws/sessions/${session.id}`));
      let refusal;
      await assert.rejects(server.openWs(`/ws/sessions/${session.id}`), (e) => {
        refusal = e;
        assert.equal(e.statusCode, 429, `a third view: expected 429, got ${e.statusCode ?? e.message}`);
        return true;
      });
      assert.equal(JSON.parse(refusal.body)?.error?.code, 'too_many_requests', `429 body: ${refusal.body}`);
      // Another user is not limited by this one's views.
      expectJson(await server.post('/api/users', { username: 'wsother', role: 'admin', password: 'password of wsother' }), 201, 'POST /api/users');
      const other = await server.loginAs('wsother', 'password of wsother');
      open.push(await other.openWs(`/ws/sessions/${session.id}`));

      await open.shift().close();
      let ws;
      for (let i = 0; i < 20 && !ws; i++) {
        await sleep(100);
        ws = await server.openWs(`/ws/sessions/${session.id}`).catch(() => undefined);
      }
      assert.ok(ws, 'after closing a view, a new one opens');
      open.push(ws);
    });

    // Upgrades arriving together must not pass the cap together (checked again at open).
    test('concurrent upgrades never open more than --max-websockets-per-user views', async () => {
      expectJson(await server.post('/api/users', { username: 'wsrace', role: 'therapist', password: 'password of wsrace' }), 201, 'POST /api/users wsrace');
      const view = await server.loginAs('wsrace', 'password of wsrace');
      const p = await createPatient(view, { display_name: 'WS-RACE' });
      const s = await createSession(view, p.id, { pacing: 'fast' });
      const opened = [];
      for (let round = 0; round < 4; round++) {
        const tries = await Promise.allSettled(Array.from({ length: 12 }, () => view.openWs(`/ws/sessions/${s.id}`)));
        const ok = tries.filter((r) => r.status === 'fulfilled').map((r) => r.value);
        const refused = tries.filter((r) => r.status === 'rejected').map((r) => r.reason.statusCode ?? r.reason.message);
        opened.push(`round ${round}: ${ok.length} opened, refused ${JSON.stringify(refused)}`);
        for (const ws of ok) await ws.close();
        await sleep(300);
      }
      const over = opened.filter((l) => Number(/: (\d+) opened/.exec(l)[1]) > 2);
      assert.deepEqual(over, [], `12 concurrent upgrades with a cap of 2:\n${opened.join('\n')}`);
    });

    // An open live view is not asked for its token again: revoking the token closes it.
    test('revoking the token (logout, disabling the user) ends its live views', async () => {
      expectJson(await server.post('/api/users', { username: 'wsrev', role: 'therapist', password: 'password of wsrev' }), 201, 'POST /api/users wsrev');
      const still = [];
      for (const how of ['logout', 'disable']) {
        const view = await server.loginAs('wsrev', 'password of wsrev');
        const p = await createPatient(view, { display_name: `WS-REV-${how}` });
        const s = await createSession(view, p.id, { pacing: 'realtime' });
        const ws = await view.openWs(`/ws/sessions/${s.id}`);
        try {
          await ws.waitFor((d) => d?.type === 'hello', { what: 'hello' });
          if (how === 'logout') expectJson(await view.post('/api/auth/logout'), 200, 'logout');
          else expectJson(await server.post('/api/users/wsrev/disable'), 200, 'disable');
          expectError(await view.get(`/api/sessions/${s.id}`), 401, 'unauthorized', undefined, `HTTP with the token after ${how}`);
          await sleep(500);
          if (ws.closeInfo === undefined) ws.send({ command: 'start' });
          const result = ws.closeInfo === undefined
            ? await ws.waitFor((d) => d?.type === 'command_result', { timeoutMs: 2000, what: 'a command_result' }).catch(() => undefined)
            : undefined;
          const state = expectJson(await server.get(`/api/sessions/${s.id}`), 200, 'GET session (admin)').state;
          await server.request('POST', `/api/sessions/${s.id}/stop`);
          if (ws.closeInfo === undefined && result?.data?.ok !== false) {
            still.push(`after ${how}, the WebSocket of the revoked token is still open and its "start" was carried out ` +
                       `(command_result ${JSON.stringify(result?.data)}, session state ${state})`);
          }
        } finally {
          await ws.close();
        }
      }
      assert.deepEqual(still, [], still.join('\n'));
    });
  });

  // -------------------------------------------------------------------------------------
  describe('another therapist\'s patients look exactly like missing ones', () => {
    test('same status and body (but the id) for a foreign and a missing patient or session; lists hold only one\'s own', async () => {
      expectJson(await server.post('/api/users', { username: 'owner1', role: 'therapist', password: 'password of owner1' }), 201, 'owner1');
      expectJson(await server.post('/api/users', { username: 'snoop', role: 'therapist', password: 'password of snoop' }), 201, 'snoop');
      const owner = await server.loginAs('owner1', 'password of owner1');
      const snoop = await server.loginAs('snoop', 'password of snoop');
      const p = await createPatient(owner, { display_name: 'OWNED-1' });
      const s = await createSession(owner, p.id, { pacing: 'fast' });
      const missing = 987654;
      const same = (a, b, what) => {
        assert.equal(a.status, b.status, `${what}: foreign ${a.status}, missing ${b.status}`);
        assert.equal(a.text.replace(/\d+/g, 'N'), b.text.replace(/\d+/g, 'N'), `${what}: the bodies differ`);
      };
      for (const suffix of ['', '/sessions', '/progress', '/report?format=html']) {
        same(await snoop.get(`/api/patients/${p.id}${suffix}`), await snoop.get(`/api/patients/${missing}${suffix}`), `GET /api/patients/{id}${suffix}`);
      }
      for (const suffix of ['', '/trials', '/events', '/export?format=json', '/telemetry?format=csv', '/report?format=html']) {
        const a = await snoop.get(`/api/sessions/${s.id}${suffix}`);
        assert.equal(a.status, 404, `GET /api/sessions/{id}${suffix} of a foreign session`);
        same(a, await snoop.get(`/api/sessions/${missing}${suffix}`), `GET /api/sessions/{id}${suffix}`);
      }
      for (const cmd of ['start', 'stop', 'estop']) {
        same(await snoop.request('POST', `/api/sessions/${s.id}/${cmd}`), await snoop.request('POST', `/api/sessions/${missing}/${cmd}`), `POST /api/sessions/{id}/${cmd}`);
      }
      const body = (id) => ({ patient_id: id, plan: clone(DEMO_PLAN), patient_model: { ...LIMP }, pacing: 'fast' });
      same(await snoop.post('/api/sessions', body(p.id)), await snoop.post('/api/sessions', body(missing)), 'POST /api/sessions');
      const wsFail = async (id) => snoop.openWs(`/ws/sessions/${id}`).then(async (ws) => { await ws.close(); return { statusCode: 101 }; }, (e) => e);
      const [wa, wb] = [await wsFail(s.id), await wsFail(missing)];
      assert.equal(wa.statusCode, 404, 'WS on a foreign session');
      assert.equal(wa.body.replace(/\d+/g, 'N'), wb.body.replace(/\d+/g, 'N'), 'WS: the bodies differ');
      assert.equal((await getSession(server, s.id)).state, 'created', 'the foreign commands changed nothing');

      const mine = expectJson(await snoop.get('/api/patients'), 200, 'snoop lists').patients;
      assert.ok(!mine.some((x) => x.id === p.id), 'another therapist\'s patient is not listed');
      const theirs = expectJson(await owner.get('/api/patients'), 200, 'owner lists').patients;
      assert.deepEqual(theirs.map((x) => x.id), [p.id], 'the owner lists exactly their own');
      const all = expectJson(await server.get('/api/patients'), 200, 'admin lists').patients;
      assert.ok(all.some((x) => x.id === p.id), 'the admin lists every patient');
    });

    test('a session running on a control worker is checked from memory: still foreign to another therapist, the owner\'s e-stop works', async () => {
      const owner = await server.loginAs('owner1', 'password of owner1');
      const snoop = await server.loginAs('snoop', 'password of snoop');
      const p = await createPatient(owner, { display_name: 'OWNED-LIVE' });
      const s = await createSession(owner, p.id, { pacing: 'realtime' });
      expectJson(await owner.request('POST', `/api/sessions/${s.id}/start`), 200, 'the owner starts it');
      const missing = 987655;
      for (const cmd of ['pause', 'stop', 'estop']) {
        const a = await snoop.request('POST', `/api/sessions/${s.id}/${cmd}`);
        const b = await snoop.request('POST', `/api/sessions/${missing}/${cmd}`);
        assert.equal(a.status, 404, `snoop's ${cmd} of a running foreign session`);
        assert.equal(a.text.replace(/\d+/g, 'N'), b.text.replace(/\d+/g, 'N'), `${cmd}: the bodies differ`);
      }
      assert.equal(expectJson(await snoop.get(`/api/sessions/${s.id}`), 404, 'snoop reads it').error.code, 'not_found');
      assert.equal((await getSession(server, s.id)).state, 'running', 'the foreign commands changed nothing');
      const stopped = expectJson(await owner.request('POST', `/api/sessions/${s.id}/estop`), 200, 'the owner e-stops it');
      assert.equal(stopped.state, 'aborted');
      const admin = expectJson(await server.get(`/api/sessions/${s.id}`), 200, 'the admin reads it');
      assert.equal(admin.state, 'aborted');
    });
  });

  // -------------------------------------------------------------------------------------
  describe('audit log', () => {
    let tara;
    let mine;
    let foreign;
    const since = { id: 0 };

    before(async () => {
      const last = expectJson(await server.get('/api/audit?limit=1'), 200, 'GET /api/audit?limit=1').entries;
      since.id = last[0]?.id ?? 0;
      foreign = await createPatient(server, { display_name: 'AUD-ADMIN' });
      expectJson(await server.post('/api/users', { username: 'tara', role: 'therapist', password: 'password of tara' }), 201, 'POST /api/users tara');
      expectError(await server.login('tara', 'wrong password of tara'), 401, 'unauthorized', undefined, 'a failed login');
      tara = await server.loginAs('tara', 'password of tara');
      mine = await createPatient(tara, { display_name: 'AUD-1' });
      expectJson(await tara.get(`/api/patients/${mine.id}`), 200, 'tara reads her patient');
      expectError(await tara.get(`/api/patients/${foreign.id}`), 404, 'not_found', undefined, 'tara reads the admin\'s patient');
    });

    test('a therapist gets 403 on GET /api/audit', async () => {
      expectError(await tara.get('/api/audit'), 403, 'forbidden', undefined, 'GET /api/audit as a therapist');
    });

    test('GET /api/audit (admin) lists the reads, the creation, the logins and the failed login, with user, address and status', async () => {
      const body = expectJson(await server.get('/api/audit?limit=200'), 200, 'GET /api/audit');
      const entries = body.entries.filter((e) => e.id > since.id);
      const ids = entries.map((e) => e.id);
      assert.deepEqual(ids, [...ids].sort((a, b) => b - a), 'newest first');
      const taraId = expectJson(await server.get('/api/users'), 200, 'users').users.find((u) => u.username === 'tara').id;
      const find = (pred, what) => {
        const e = entries.find(pred);
        assert.ok(e, `expected an audit entry for ${what}; got:\n${entries.map((x) => JSON.stringify(x)).join('\n')}`);
        return e;
      };
      for (const e of entries) {
        assert.deepEqual(Object.keys(e).sort(), ['action', 'at', 'id', 'remote_address', 'resource', 'status', 'user_id', 'username'], `entry fields: ${JSON.stringify(e)}`);
        assert.equal(e.remote_address, '127.0.0.1', `remote_address of ${JSON.stringify(e)}`);
        assert.match(e.at, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ$/, `at of ${JSON.stringify(e)}`);
      }
      const created = find((e) => e.action === 'POST /api/patients' && e.username === 'tara', 'tara creating a patient');
      assert.equal(created.user_id, taraId);
      assert.equal(created.resource, '/api/patients');
      assert.equal(created.status, 201);
      const read = find((e) => e.action === 'GET /api/patients/{id}' && e.username === 'tara' && e.resource === `/api/patients/${mine.id}`, 'tara reading her patient');
      assert.equal(read.status, 200);
      assert.equal(read.user_id, taraId);
      const denied = find((e) => e.action === 'GET /api/patients/{id}' && e.username === 'tara' && e.resource === `/api/patients/${foreign.id}`, 'tara reading a foreign patient');
      assert.equal(denied.status, 404, 'the refused read is logged with its 404');
      const login = find((e) => e.action === 'login' && e.username === 'tara', 'tara\'s login');
      assert.equal(login.status, 200);
      assert.equal(login.resource, 'user:tara');
      assert.equal(login.user_id, taraId);
      const failed = find((e) => e.action === 'login_failed' && e.username === 'tara', 'the failed login');
      assert.equal(failed.status, 401);
      assert.equal(failed.user_id, null, 'a failed login has user_id null');
      assert.equal(failed.resource, 'user:tara');
      const forbidden = find((e) => e.action === 'GET /api/audit' && e.username === 'tara', 'tara\'s refused GET /api/audit');
      assert.equal(forbidden.status, 403);
      const adminCreate = find((e) => e.action === 'POST /api/users' && e.username === 'admin', 'the admin creating tara');
      assert.equal(adminCreate.status, 201);
      // The password is never in the log.
      assert.ok(!JSON.stringify(body).includes('password of tara'), 'no password in the audit log');
    });

    test('WebSocket upgrades are audited: accepted (101) and refused (403 Origin, 429 cap)', async () => {
      const all = expectJson(await server.get('/api/audit?limit=1000'), 200, 'GET /api/audit').entries.filter((e) => e.action === 'WS /ws/sessions/{id}');
      const statuses = new Set(all.map((e) => e.status));
      for (const s of [101, 403, 429]) {
        assert.ok(statuses.has(s), `expected a "WS /ws/sessions/{id}" entry with status ${s}, got ${JSON.stringify([...statuses])}`);
      }
      assert.ok(all.every((e) => /^\/ws\/sessions\/\d+$/.test(e.resource) && e.remote_address === '127.0.0.1' && e.username !== ''),
                `WS entries: ${JSON.stringify(all.slice(0, 3))}`);
    });

    test('limit and before page through the log', async () => {
      const page1 = expectJson(await server.get('/api/audit?limit=3'), 200, 'limit=3').entries;
      assert.equal(page1.length, 3);
      const page2 = expectJson(await server.get(`/api/audit?limit=3&before=${page1[2].id}`), 200, 'before').entries;
      assert.ok(page2.length > 0 && page2.every((e) => e.id < page1[2].id), `before=${page1[2].id}: older entries only`);
      for (const q of ['limit=0', 'limit=1001', 'limit=x', 'before=0', 'before=-1', 'limit=1e2']) {
        expectError(await server.get(`/api/audit?${q}`), 422, 'invalid_field', q.split('=')[0], `GET /api/audit?${q}`);
      }
    });

    // The audit table refuses UPDATE and DELETE (database triggers). Checked with Python's
    // sqlite3 module on the live database when python3 is there; skipped otherwise.
    const python = spawnSync('python3', ['-c', 'import sqlite3'], { encoding: 'utf8' });
    test('the audit table is append-only: UPDATE and DELETE are refused', { skip: python.status === 0 ? false : 'no python3 with sqlite3 here' }, async () => {
      const before = expectJson(await server.get('/api/audit?limit=1000'), 200, 'GET /api/audit').entries;
      const script = [
        'import sqlite3, sys',
        'db = sqlite3.connect(sys.argv[1], timeout=10)',
        'for sql in ["UPDATE audit_log SET status = 200, username = \'x\'", "DELETE FROM audit_log"]:',
        '    try:',
        '        db.execute(sql); db.commit(); print("ALLOWED", sql)',
        '    except sqlite3.DatabaseError as e:',
        '        db.rollback(); print("REFUSED", e)',
      ].join('\n');
      const r = spawnSync('python3', ['-c', script, server.dbPath], { encoding: 'utf8', timeout: 30_000 });
      assert.equal(r.status, 0, `python3: ${r.stderr}`);
      const lines = r.stdout.trim().split('\n');
      assert.equal(lines.length, 2, r.stdout);
      for (const l of lines) assert.match(l, /^REFUSED .*append-only/, `expected the change refused by the trigger, got: ${l}`);
      const after = expectJson(await server.get('/api/audit?limit=1000'), 200, 'GET /api/audit').entries;
      const kept = new Map(after.map((e) => [e.id, e]));
      for (const e of before) assert.deepEqual(kept.get(e.id), e, `audit entry ${e.id} unchanged`);
    });
  });
});

// ----------------------------------------------------------------------------------------
describe('TLS: the login cookie is Secure, every response carries Strict-Transport-Security', () => {
  let tmp;
  let server;

  before(async () => {
    tmp = makeTempDir('bead-it-tls-');
    const cert = path.join(tmp.dir, 'cert.pem');
    const key = path.join(tmp.dir, 'key.pem');
    const made = spawnSync('openssl', ['req', '-x509', '-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:P-256', '-nodes',
      '-days', '2', '-subj', '/CN=localhost', '-addext', 'subjectAltName=DNS:localhost,IP:127.0.0.1',
      '-keyout', key, '-out', cert], { encoding: 'utf8' });
    assert.equal(made.status, 0, `openssl req: ${made.stderr}`);
    server = await startServer({ dir: tmp.dir, tls: { cert, key } });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  test('the login over https sets bead_token with Secure, HttpOnly, SameSite=Strict; logout clears it Secure too', async () => {
    assert.match(server.url, /^https:/);
    const login = await server.login('admin', server.adminPassword);
    assert.equal(login.status, 200, login.text);
    const set = [].concat(login.headers['set-cookie'] ?? []);
    assert.equal(set.length, 1, JSON.stringify(set));
    const parts = set[0].split(';').map((s) => s.trim());
    for (const attr of ['Secure', 'HttpOnly', 'SameSite=Strict', 'Path=/']) assert.ok(parts.includes(attr), `${attr}: ${set[0]}`);
    const me = await server.get('/api/auth/me', { auth: false, headers: { Cookie: `bead_token=${login.json.token}` } });
    assert.equal(me.status, 200, `the cookie works over https: ${me.text}`);
    const out = await server.request('POST', '/api/auth/logout', { auth: false, headers: { Authorization: `Bearer ${login.json.token}` } });
    assert.equal(out.status, 200, out.text);
    const cleared = [].concat(out.headers['set-cookie'] ?? [])[0] ?? '';
    assert.ok(cleared.split(';').map((s) => s.trim()).includes('Secure'), `the clearing cookie is Secure too: ${cleared}`);
  });

  test('Strict-Transport-Security: max-age=31536000 on the page, the API, errors and the login', async () => {
    const responses = {
      page: await server.get('/', { auth: false }),
      script: await server.get('/js/app.js', { auth: false }),
      healthz: await server.get('/healthz', { auth: false }),
      api: await server.get('/api/patients'),
      unauthorized: await server.get('/api/patients', { auth: false }),
      missing: await server.get('/nothing.js', { auth: false }),
      failedLogin: await server.login('admin', 'not the password at all'),
    };
    for (const [what, res] of Object.entries(responses)) {
      assert.equal(res.headers['strict-transport-security'], 'max-age=31536000', `${what} (${res.status}): HSTS`);
      assert.equal(res.headers['x-content-type-options'], 'nosniff', `${what}: nosniff`);
    }
    assert.match(responses.page.headers['content-security-policy'] ?? '', /frame-ancestors 'none'/);
  });
});

// ----------------------------------------------------------------------------------------
describe('--max-connections-per-client 3: a fourth connection from one address is closed at once', () => {
  let tmp;
  let server;

  before(async () => {
    tmp = makeTempDir('bead-it-conns-');
    // No login: the harness's own connection could still hold a place while the server closes it.
    server = await startServer({ dir: tmp.dir, login: false, args: ['--max-connections-per-client', '3'] });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  // A kept-alive connection that has had one answer.
  function openConnection() {
    return new Promise((resolve, reject) => {
      const socket = net.connect(server.port, '127.0.0.1');
      let text = '';
      socket.on('connect', () => socket.write(`GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n`));
      socket.on('data', (c) => {
        text += c.toString('latin1');
        if (/\r\n\r\n[\s\S]*"ok"/.test(text)) resolve(socket);
      });
      socket.on('error', reject);
      socket.on('close', () => reject(new Error(`closed before an answer: ${JSON.stringify(text)}`)));
    });
  }

  test('three kept-alive connections are answered, a fourth is closed unanswered and counted; closing one frees a place', async () => {
    const open = [await openConnection(), await openConnection(), await openConnection()];
    try {
      const fourth = await rawRequest(server.port, 'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n');
      assert.equal(fourth.status, undefined, `the fourth connection is closed without an answer: ${fourth.raw.toString('latin1').slice(0, 100)}`);
      assert.ok(fourth.closedAfterMs < 1000, `at once (${fourth.closedAfterMs.toFixed(0)} ms)`);
    } finally {
      for (const s of open.splice(1)) s.destroy();
    }
    // The places come back as the server sees the connections end.
    let answered;
    for (let i = 0; i < 50 && answered?.status !== 200; ++i) {
      await sleep(50);
      answered = await rawRequest(server.port, 'GET /metrics HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n');
    }
    assert.equal(answered?.status, 200, 'a new connection is answered after two closed');
    const refused = /^bead_http_connections_refused_total (\d+)$/m.exec(answered.body);
    assert.ok(refused && Number(refused[1]) >= 1, `bead_http_connections_refused_total counts the refusal: ${refused?.[0]}`);
    open[0].destroy();
  });
});

// ----------------------------------------------------------------------------------------
describe('slowloris: --read-timeout-seconds 2 cuts slow clients off, others are answered', () => {
  let tmp;
  let server;

  before(async () => {
    tmp = makeTempDir('bead-it-slow-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir, args: ['--read-timeout-seconds', '2'] });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  // A connection that sends `prefix` and then one byte of `drip` every 500 ms; resolves with
  // the time until the server closed it, and what it answered.
  function dripClient(prefix, drip = 'a', limitMs = 8000) {
    return new Promise((resolve) => {
      const started = performance.now();
      const socket = net.connect(server.port, '127.0.0.1');
      const chunks = [];
      let timer;
      let sent = 0;
      socket.on('connect', () => {
        socket.write(prefix);
        timer = setInterval(() => {
          if (socket.writable) socket.write(drip);
          sent++;
        }, 500);
      });
      socket.on('data', (c) => chunks.push(c));
      socket.on('error', () => {});
      const done = (closed) => {
        clearInterval(timer);
        clearTimeout(limit);
        socket.destroy();
        resolve({ closed, ms: performance.now() - started, sent, answer: Buffer.concat(chunks).toString('latin1') });
      };
      socket.on('close', () => done(true));
      const limit = setTimeout(() => done(false), limitMs);
    });
  }

  test('partial headers dripped a byte every 500 ms are disconnected within 4 s; normal requests meanwhile are quick', async (t) => {
    const slow = [];
    for (let i = 0; i < 20; i++) slow.push(dripClient(`GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow-${i}: `));
    // A slow body and an idle connection too.
    slow.push(dripClient(`POST /api/patients HTTP/1.1\r\nHost: 127.0.0.1\r\nAuthorization: Bearer ${server.token}\r\nContent-Type: application/json\r\nContent-Length: 100\r\n\r\n{`, ' '));
    slow.push(dripClient('', ''));

    const latencies = [];
    let stop = false;
    const normal = (async () => {
      while (!stop) {
        const t0 = performance.now();
        const res = await server.get('/api/patients');
        latencies.push(performance.now() - t0);
        assert.equal(res.status, 200, `a normal GET /api/patients during the slow clients: ${res.status}`);
        await sleep(100);
      }
    })();
    const results = await Promise.all(slow);
    stop = true;
    await normal;

    const times = results.map((r) => r.ms);
    for (const [i, r] of results.entries()) {
      assert.ok(r.closed, `slow client ${i}: expected the server to close it, still open after ${r.ms.toFixed(0)} ms`);
      assert.ok(r.ms <= 4000, `slow client ${i}: expected closed within 4 s, took ${r.ms.toFixed(0)} ms (${r.sent} bytes dripped)`);
      assert.ok(r.ms >= 1500, `slow client ${i}: closed after ${r.ms.toFixed(0)} ms, before the 2 s timeout`);
    }
    const p50 = percentile(latencies, 0.5);
    const max = Math.max(...latencies);
    assert.ok(latencies.length >= 10, `expected normal requests to keep being answered, got ${latencies.length}`);
    assert.ok(max < 500, `normal requests during the slow clients: max ${max.toFixed(0)} ms (p50 ${p50.toFixed(0)} ms), expected < 500 ms`);
    t.diagnostic(`slowloris: ${results.length} slow clients closed after ${Math.min(...times).toFixed(0)}–${Math.max(...times).toFixed(0)} ms; ` +
                `${latencies.length} normal GETs meanwhile, p50 ${p50.toFixed(1)} ms, max ${max.toFixed(1)} ms`);
  });
});

// ----------------------------------------------------------------------------------------
describe('login flood: throttled with 429 + Retry-After, logged-in users still answered', () => {
  let tmp;
  let server;
  let bystander;
  let failures = 0; // failed (401) logins from 127.0.0.1 so far

  const expectRetryAfter = (res, what) => {
    const ra = res.headers['retry-after'];
    assert.match(String(ra), /^\d+$/, `${what}: expected an integer Retry-After, got ${JSON.stringify(ra)}`);
    assert.ok(Number(ra) >= 1, `${what}: Retry-After ${ra} must be ≥ 1`);
    assert.equal(res.json?.error?.code, 'too_many_requests', `${what}: body ${res.text.slice(0, 200)}`);
    return Number(ra);
  };

  before(async () => {
    tmp = makeTempDir('bead-it-flood-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    for (const u of ['victim', 'bystander', 'flooded']) {
      expectJson(await server.post('/api/users', { username: u, role: 'therapist', password: `password of ${u}` }), 201, `POST /api/users ${u}`);
    }
    bystander = await server.loginAs('bystander', 'password of bystander');
    await createPatient(bystander, { display_name: 'FLOOD-1' });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  test('after 5 failures for a user, even the right password is 429 for that user (not for others)', async () => {
    for (let i = 1; i <= 5; i++) {
      const res = await server.login('victim', `wrong password ${i}`);
      assert.equal(res.status, 401, `wrong login ${i} of victim: expected 401, got ${res.status} ${res.text}`);
      failures++;
    }
    const sixth = await server.login('victim', 'wrong password 6');
    assert.equal(sixth.status, 429, `the 6th wrong login: expected 429, got ${sixth.status}`);
    expectRetryAfter(sixth, 'the 6th wrong login');
    const right = await server.login('victim', 'password of victim');
    assert.equal(right.status, 429, `the right password after 5 failures: expected 429 (throttled), got ${right.status} ${right.text}`);
    const ra = expectRetryAfter(right, 'the right password while throttled');
    assert.ok(ra <= 300, `Retry-After ${ra} within the 5-minute window`);
    // The username is matched exactly: a case variant is another (unknown) user, no way round.
    const variant = await server.login('VICTIM', 'password of victim');
    assert.ok([401, 422, 429].includes(variant.status), `"VICTIM" with victim's password: expected a refusal, got ${variant.status} ${variant.text}`);
    if (variant.status === 401) failures++;
    // Another user from the same address is not throttled (few failures from it).
    expectJson(await server.login('bystander', 'password of bystander'), 200, 'another user logs in');
  });

  test('30 concurrent wrong-password logins: some 429 with Retry-After; GET /api/patients by another user stays fast', async (t) => {
    const latencies = [];
    let flooding = true;
    const reader = (async () => {
      while (flooding) {
        const t0 = performance.now();
        const res = await bystander.get('/api/patients');
        latencies.push(performance.now() - t0);
        assert.equal(res.status, 200, `GET /api/patients during the flood: ${res.status} ${res.text.slice(0, 200)}`);
        await sleep(20);
      }
    })();
    await sleep(50);
    const t0 = performance.now();
    const flood = await Promise.all(Array.from({ length: 30 }, (_, i) => server.login('flooded', `wrong flood password ${i}`)));
    const floodMs = performance.now() - t0;
    await sleep(200);
    flooding = false;
    await reader;

    const counts = {};
    for (const r of flood) counts[r.status] = (counts[r.status] ?? 0) + 1;
    assert.deepEqual(Object.keys(counts).filter((s) => !['401', '429'].includes(s)), [], `flood statuses: ${JSON.stringify(counts)}`);
    assert.ok((counts[429] ?? 0) > 0, `expected some 429 among 30 concurrent logins, got ${JSON.stringify(counts)}`);
    // At most 5 password checks for one user: attempts in flight count towards the limit.
    assert.ok((counts[401] ?? 0) <= 5, `at most 5 passwords checked for one user before it is throttled, got ${counts[401]} 401s`);
    for (const r of flood.filter((x) => x.status === 429)) expectRetryAfter(r, 'a flood 429');
    failures += counts[401] ?? 0;

    const p50 = percentile(latencies, 0.5);
    const max = Math.max(...latencies);
    t.diagnostic(`login flood: 30 logins in ${floodMs.toFixed(0)} ms → ${JSON.stringify(counts)}; ` +
                `${latencies.length} GET /api/patients meanwhile: p50 ${p50.toFixed(1)} ms, max ${max.toFixed(1)} ms`);
    assert.ok(latencies.length >= 3, `expected GETs during the flood, got ${latencies.length}`);
    // The typical read, not the slowest, is asserted: on a shared machine one read can lose the
    // CPU for a second whatever the server does (tests/bench measures the E-STOP in a flood).
    assert.ok(p50 < 250, `GET /api/patients during the flood: p50 ${p50.toFixed(0)} ms (max ${max.toFixed(0)} ms), expected < 250 ms`);
  });

  // Attempts in flight count towards the limit, so concurrent ones cannot pass it together.
  test('concurrent wrong logins cannot get past the 5-failure limit', async () => {
    expectJson(await server.post('/api/users', { username: 'racer', role: 'therapist', password: 'password of racer' }), 201, 'POST /api/users racer');
    for (let i = 1; i <= 4; i++) {
      const res = await server.login('racer', `wrong ${i}`);
      assert.equal(res.status, 401, `wrong login ${i}`);
      failures++;
    }
    const together = await Promise.all(Array.from({ length: 3 }, (_, i) => server.login('racer', `wrong together ${i}`)));
    const checked = together.filter((r) => r.status === 401).length;
    failures += checked;
    assert.ok(checked <= 1, `with 4 failures recorded, 3 concurrent wrong logins: expected 1 more password check (401) and 429s, got ${together.map((r) => r.status).join(', ')}`);
  });

  test('20 failures from one address throttle every username from it', async () => {
    // Wrong logins under fresh names until the address's 20th failure; the next is 429.
    let i = 0;
    while (failures < 20) {
      const res = await server.login(`nobody-${++i}`, 'wrong password');
      assert.equal(res.status, 401, `failure ${failures + 1} from the address: expected 401, got ${res.status} ${res.text}`);
      failures++;
    }
    const next = await server.login('nobody-new', 'wrong password');
    assert.equal(next.status, 429, `after 20 failures from the address, a fresh username: expected 429, got ${next.status}`);
    expectRetryAfter(next, 'address throttled');
    const right = await server.login('bystander', 'password of bystander');
    assert.equal(right.status, 429, `a right password from the throttled address: expected 429, got ${right.status}`);
    // Logged-in users go on.
    expectJson(await bystander.get('/api/patients'), 200, 'a token still works while its address is throttled for logins');
  });
});

// ----------------------------------------------------------------------------------------
describe('token expiry: --token-idle-seconds 10 --token-lifetime-seconds 20', () => {
  let tmp;
  let server;

  before(async () => {
    tmp = makeTempDir('bead-it-expiry-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir,
      args: ['--token-idle-seconds', '10', '--token-lifetime-seconds', '20'] });
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  test('a token in use lives past the idle time but not past the lifetime; an unused one ends after the idle time', async (t) => {
    const t0 = Date.now();
    const login = await server.login('admin', server.adminPassword);
    assert.equal(login.status, 200, login.text);
    const expires = Date.parse(login.json.expires_at);
    assert.ok(expires >= t0 + 8000 && expires <= t0 + 12000, `expires_at ${login.json.expires_at}: expected about now + 10 s (the idle time)`);
    assert.match([].concat(login.headers['set-cookie'])[0], /Max-Age=20(;|$)/, 'the cookie lives as long as the token may');
    const used = server.as(login.json.token);
    const unused = server.as((await server.login('admin', server.adminPassword)).json.token);
    expectJson(await unused.get('/api/auth/me'), 200, 'the second token works at first');

    const seen = [];
    let unusedAt;
    for (;;) {
      const at = (Date.now() - t0) / 1000;
      const status = (await used.get('/api/auth/me')).status;
      seen.push(`${at.toFixed(1)}s:${status}`);
      if (at < 18) assert.equal(status, 200, `the token in use, at ${at.toFixed(1)} s (before its 20 s lifetime): ${seen.join(' ')}`);
      if (at >= 21.5) {
        assert.equal(status, 401, `the token in use, at ${at.toFixed(1)} s (after its 20 s lifetime): ${seen.join(' ')}`);
        break;
      }
      if (unusedAt === undefined && at >= 12) {
        unusedAt = at;
        const res = await unused.get('/api/auth/me');
        expectError(res, 401, 'unauthorized', undefined, `the token left unused for ${at.toFixed(1)} s (idle 10 s)`);
        assert.equal(res.headers['www-authenticate'], 'Bearer', 'a 401 names the Bearer scheme');
      }
      await sleep(3000);
    }
    t.diagnostic(`token in use: ${seen.join(' ')}`);
  });
});
