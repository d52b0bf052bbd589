// docs/openapi.json describes every route the server registers, and only those: the routes read
// from server/**/*.cpp (lib/routes.mjs, as the route matrix reads them) are compared with the
// description's paths and methods, both ways. A WebSocket route is a path with `x-websocket` and a
// `get` operation (the upgrade). Also checked here, for what the linter's rules that redocly.yaml
// switches off would have caught: every operation but the upgrade has a 2XX response, every
// component is referenced, and every error response is the error shape of its own status.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { routeKey, routesFromSources } from './lib/routes.mjs';

const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const DOC_PATH = path.join(REPO, 'docs', 'openapi.json');
const METHODS = ['get', 'put', 'post', 'delete', 'options', 'head', 'patch', 'trace'];

const readDoc = () => JSON.parse(fs.readFileSync(DOC_PATH, 'utf8'));

// route key → where, for every operation of the description.
function routesFromOpenApi(doc) {
  const found = new Map();
  for (const [p, item] of Object.entries(doc.paths)) {
    for (const m of METHODS) {
      if (!item[m]) continue;
      const method = m === 'get' && item['x-websocket'] ? 'WS' : m.toUpperCase();
      found.set(routeKey(method, p), `docs/openapi.json #/paths/${p}/${m}`);
    }
  }
  return found;
}

function compare(fromSources, fromDoc) {
  const lines = [];
  const missing = [...fromSources.keys()].filter((k) => !fromDoc.has(k));
  const extra = [...fromDoc.keys()].filter((k) => !fromSources.has(k));
  if (missing.length) {
    lines.push('routes the server registers that docs/openapi.json does not describe (add the path and method):');
    for (const k of missing) lines.push(`  ${k}   (${fromSources.get(k)})`);
  }
  if (extra.length) {
    lines.push('operations of docs/openapi.json that the server does not register:');
    for (const k of extra) lines.push(`  ${k}   (${fromDoc.get(k)})`);
  }
  return lines;
}

function* operations(doc) {
  for (const [p, item] of Object.entries(doc.paths)) {
    for (const m of METHODS) if (item[m]) yield { path: p, method: m, op: item[m], item };
  }
}

function refsIn(node, out = new Set()) {
  if (Array.isArray(node)) {
    for (const v of node) refsIn(v, out);
  } else if (node && typeof node === 'object') {
    for (const [k, v] of Object.entries(node)) {
      if (k === '$ref' && typeof v === 'string') out.add(v);
      else refsIn(v, out);
    }
  }
  return out;
}

function resolve(doc, ref) {
  assert.ok(ref.startsWith('#/'), `only references within the document: ${ref}`);
  let node = doc;
  for (const part of ref.slice(2).split('/')) node = node?.[part.replace(/~1/g, '/').replace(/~0/g, '~')];
  return node;
}

describe('docs/openapi.json: the routes', () => {
  test('every route the server registers is an operation of docs/openapi.json, and every operation a registered route', () => {
    const { routes, problems } = routesFromSources();
    assert.ok(routes.size >= 20, `expected the server's routes in server/**/*.cpp, found ${routes.size}`);
    const fromDoc = routesFromOpenApi(readDoc());
    const lines = [...problems, ...compare(routes, fromDoc)];
    assert.deepEqual(lines, [], lines.join('\n'));
  });

  test('the comparison would notice a route missing from the description, and an operation too many', () => {
    const doc = readDoc();
    delete doc.paths['/api/patients/{id}'].patch;
    doc.paths['/api/patients/{id}'].delete = { responses: {} };
    delete doc.paths['/ws/sessions/{id}']['x-websocket']; // now a plain GET, not the WebSocket
    const lines = compare(routesFromSources().routes, routesFromOpenApi(doc)).join('\n');
    assert.match(lines, /does not describe[^]*PATCH \/api\/patients\/\{\}/);
    assert.match(lines, /does not describe[^]*WS \/ws\/sessions\/\{\}/);
    assert.match(lines, /does not register[^]*DELETE \/api\/patients\/\{\}/);
    assert.match(lines, /does not register[^]*GET \/ws\/sessions\/\{\}/);
  });

  test('the WebSocket path names its frames', () => {
    const doc = readDoc();
    const ws = Object.entries(doc.paths).filter(([, item]) => item['x-websocket']);
    assert.ok(ws.length >= 1, 'a path with x-websocket');
    for (const [p, item] of ws) {
      const x = item['x-websocket'];
      for (const key of ['serverFrames', 'clientMessages']) {
        assert.ok(x[key]?.$ref && resolve(doc, x[key].$ref), `${p}: x-websocket.${key} is a reference that resolves`);
      }
      assert.ok(item.get?.responses?.['101'], `${p}: the upgrade's 101 response`);
    }
  });
});

describe('docs/openapi.json: what the switched-off lint rules would check', () => {
  test('every operation but the WebSocket upgrade has a 2XX response (operation-2xx-response)', () => {
    const lacking = [];
    for (const { path: p, method, op, item } of operations(readDoc())) {
      if (item['x-websocket'] && method === 'get') continue;
      if (!Object.keys(op.responses).some((s) => /^2(\d\d|XX)$/.test(s))) lacking.push(`${method.toUpperCase()} ${p}`);
    }
    assert.deepEqual(lacking, [], `operations without a 2XX response: ${lacking.join(', ')}`);
  });

  test('every component is referenced (no-unused-components), and every reference resolves', () => {
    const doc = readDoc();
    const refs = refsIn(doc);
    const unresolved = [...refs].filter((r) => resolve(doc, r) === undefined);
    assert.deepEqual(unresolved, [], `references that do not resolve: ${unresolved.join(', ')}`);
    const unused = [];
    for (const [kind, entries] of Object.entries(doc.components)) {
      if (kind === 'securitySchemes') continue; // referenced by name from `security`
      for (const name of Object.keys(entries)) {
        if (!refs.has(`#/components/${kind}/${name}`)) unused.push(`components.${kind}.${name}`);
      }
    }
    assert.deepEqual(unused, [], `components nothing refers to: ${unused.join(', ')}`);
  });

  test('every error response of an operation is the error shape of its own status (Error<status>)', () => {
    const doc = readDoc();
    const wrong = [];
    const check = (where, status, response) => {
      if (!/^[45]\d\d$/.test(status)) return;
      let r = response;
      while (r?.$ref) r = resolve(doc, r.$ref);
      const schema = r?.content?.['application/json']?.schema;
      if (schema?.$ref !== `#/components/schemas/Error${status}`) {
        wrong.push(`${where} ${status}: ${JSON.stringify(schema ?? r)}`);
      }
    };
    for (const { path: p, method, op } of operations(doc)) {
      if (p === '/healthz') continue; // 503 is {"status": "degraded"}, not an error
      for (const [status, response] of Object.entries(op.responses)) check(`${method.toUpperCase()} ${p}`, status, response);
    }
    for (const [status, response] of Object.entries(doc['x-bead-any-request'].responses)) check('x-bead-any-request', status, response);
    assert.deepEqual(wrong, [], wrong.join('\n'));
  });

  test('every operation has a login unless it is public, and only the public ones are', () => {
    const doc = readDoc();
    const open = [];
    for (const { path: p, method, op } of operations(doc)) {
      const security = op.security ?? doc.security;
      if (security.length === 0) open.push(`${method.toUpperCase()} ${p}`);
      else assert.ok(op.responses['401'], `${method.toUpperCase()} ${p} needs a login: it answers 401`);
    }
    // docs/api.md "Errors": every /api route but the login and a patient screen's code exchange
    // needs a token; /healthz and /metrics none.
    assert.deepEqual(open.sort(), ['GET /healthz', 'GET /metrics', 'POST /api/auth/login', 'POST /api/displays/exchange']);
  });
});
