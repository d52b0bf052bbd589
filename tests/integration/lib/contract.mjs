// The contract check: every response the integration tests receive through BeadServer.request
// (lib/server.mjs), every refused WebSocket upgrade and every WebSocket frame (lib/ws_client.mjs)
// is validated against the API's description, so that docs/openapi.json cannot drift from the
// server. The description is the one the server serves (`bead openapi`: docs/openapi.json with
// the plan schema put in); the JSON Schema validator is ajv (draft 2020-12) with ajv-formats, from
// web/node_modules (web/package.json's devDependencies).
//
// For a request to a described path and method, the status must be one of the operation's
// responses or of `x-bead-any-request` (what any request may get: 400, 404, 405, 413, 431), its
// required headers present, its Content-Type one of the response's media types, and the body
// valid against that media type's schema (JSON parsed; text, such as CSV, as a string). A path
// under /api or /ws that is not described may only get the `x-bead-any-request` responses; the
// dashboard's static files are not API and not checked.
//
// BEAD_CONTRACT=off switches the check off (for looking at a failure without it).
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';

const ID = 'https://bead.invalid/openapi.json';
// The schema names of a WebSocket path's server frames by their `type`, from its
// x-websocket.serverFrames (a oneOf of frame schemas, each with a `type` const).
function wsFrames(doc, template) {
  const name = (ref) => ref.split('/').pop();
  const frames = {};
  const union = doc.components.schemas[name(doc.paths[template]['x-websocket'].serverFrames.$ref)];
  for (const alt of union.oneOf) {
    const schema = name(alt.$ref);
    // A frame schema that is itself a oneOf (a command's result, ok or not) has its type in each.
    const shapes = doc.components.schemas[schema].oneOf ?? [doc.components.schemas[schema]];
    for (const shape of shapes) frames[shape.properties.type.const] = schema;
  }
  return frames;
}

export const contractEnabled = !['off', '0', 'false'].includes((process.env.BEAD_CONTRACT ?? '').toLowerCase());

let loaded;

// Violations not yet thrown at a test (a WebSocket frame no test waited for): reported at exit.
const unreported = new Set();
process.on('exit', () => {
  if (unreported.size === 0) return;
  process.stderr.write(`contract: ${unreported.size} violation(s) of docs/openapi.json that no test reported:\n`);
  for (const v of unreported) process.stderr.write(`  ${v.message}\n`);
  process.exitCode = 1;
});

function fromWeb(name) {
  const web = process.env.BEAD_WEB;
  if (!web) throw new Error('BEAD_WEB must be set to the web root (its node_modules holds ajv)');
  const require = createRequire(path.join(path.resolve(web), 'package.json'));
  try {
    return require(name);
  } catch (e) {
    throw new Error(`cannot load the npm package "${name}" from ${web}/node_modules (run scripts/setup, ` +
                    `or "npm ci" in ${web}): ${e.message}`);
  }
}

// The description as the server serves it (`bead openapi`), once per process.
export function servedDocument() {
  return load().doc;
}

// Loads the description and compiles its validators (a second or two), so that the first
// check of a response does not stall the event loop while a test's connections are open:
// startServer calls it before it starts the server.
export function prepareContract() {
  if (contractEnabled) load();
}

function load() {
  if (loaded) return loaded;
  const bin = process.env.BEAD_BIN;
  if (!bin) throw new Error('BEAD_BIN must be set to the bead binary (for `bead openapi`)');
  const r = spawnSync(bin, ['openapi'], { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.error || r.status !== 0) {
    throw new Error(`\`${bin} openapi\` failed (status ${r.status}): ${r.error ?? r.stderr}`);
  }
  const doc = JSON.parse(r.stdout);
  const Ajv2020 = fromWeb('ajv/dist/2020').default;
  const addFormats = fromWeb('ajv-formats').default;
  const ajv = new Ajv2020({ strict: true, strictTypes: false, strictTuples: false, strictRequired: false, allErrors: true });
  addFormats(ajv);
  // The description's own keywords (the document's root, OpenAPI's objects on the way to a
  // schema) and the annotations (x-…, the plan schema's among them, wherever they are): known,
  // with no effect on validation.
  const annotations = new Set();
  (function collect(node) {
    if (Array.isArray(node)) { node.forEach(collect); return; }
    if (!node || typeof node !== 'object') return;
    for (const [k, v] of Object.entries(node)) {
      if (k.startsWith('x-')) annotations.add(k);
      collect(v);
    }
  })(doc);
  for (const k of [...Object.keys(doc), ...annotations]) {
    if (!ajv.getKeyword(k)) ajv.addKeyword({ keyword: k });
  }
  ajv.addSchema({ ...doc, $id: ID });
  const paths = Object.keys(doc.paths).map((template) => {
    const segments = template.split('/');
    const regex = new RegExp(`^${segments.map((s) => (/^\{[^}]+\}$/.test(s) ? '[^/]+' : escapeRegex(s))).join('/')}$`);
    return { template, regex, literals: segments.filter((s) => !s.startsWith('{')).length };
  });
  paths.sort((a, b) => b.literals - a.literals); // /api/patients/x before /api/patients/{id}
  loaded = { doc, ajv, paths, compiled: new Map() };
  // Every validator now, once (a second or two): compiling one the first time a test meets its
  // response would stall that test's event loop in the middle of what it times.
  for (const ptr of schemaPointers(doc)) validator(ptr);
  return loaded;
}

function escapeRegex(s) {
  return s.replace(/[.*+?^${}()|[\]\\]/g, '\\$&');
}

const pointerPart = (s) => String(s).replace(/~/g, '~0').replace(/\//g, '~1');
const pointer = (...parts) => `#/${parts.map(pointerPart).join('/')}`;

function at(doc, ptr) {
  let node = doc;
  for (const part of ptr.slice(2).split('/')) {
    node = node?.[part.replace(/~1/g, '/').replace(/~0/g, '~')];
  }
  return node;
}

// A response object and the pointer it lives at, following a $ref into components.responses.
function deref(doc, node, ptr) {
  while (node && node.$ref) {
    ptr = node.$ref;
    node = at(doc, ptr);
  }
  return { node, ptr };
}

// The pointers of every response body's schema and of every WebSocket frame's.
function schemaPointers(doc) {
  const out = [];
  const responses = (ptr, list) => {
    for (const [status, r] of Object.entries(list ?? {})) {
      if (r.$ref) continue; // components.responses, listed once below
      for (const type of Object.keys(r.content ?? {})) out.push(`${ptr}/${pointerPart(status)}/content/${pointerPart(type)}/schema`);
    }
  };
  for (const [template, item] of Object.entries(doc.paths)) {
    for (const [method, op] of Object.entries(item)) {
      if (op && typeof op === 'object' && op.responses) responses(pointer('paths', template, method, 'responses'), op.responses);
    }
  }
  responses(pointer('components', 'responses'), doc.components.responses);
  for (const [template, item] of Object.entries(doc.paths)) {
    if (!item['x-websocket']) continue;
    for (const name of Object.values(wsFrames(doc, template))) out.push(pointer('components', 'schemas', name));
  }
  return [...new Set(out)];
}

function validator(ptr) {
  const { ajv, compiled } = loaded;
  let v = compiled.get(ptr);
  if (!v) {
    v = ajv.compile({ $ref: `${ID}${ptr}` });
    compiled.set(ptr, v);
  }
  return v;
}

function describeErrors(errors) {
  const shown = errors.slice(0, 6).map((e) => {
    const where = e.instancePath === '' ? '(the body)' : e.instancePath;
    const extra = e.params && Object.keys(e.params).length ? ` ${JSON.stringify(e.params)}` : '';
    return `${where} ${e.message}${extra} [schema ${e.schemaPath.replace(ID, '')}]`;
  });
  if (errors.length > shown.length) shown.push(`… and ${errors.length - shown.length} more`);
  return shown.join('; ');
}

class ContractError extends assert.AssertionError {
  constructor(message) {
    super({ message: `contract (docs/openapi.json): ${message}` });
    this.name = 'ContractError';
  }
}

function fail(message) {
  throw new ContractError(message);
}

// The described path template of `pathname`, or undefined.
function templateOf(pathname) {
  return loaded.paths.find((p) => p.regex.test(pathname))?.template;
}

function mediaTypeOf(headers) {
  return String(headers['content-type'] ?? '').split(';')[0].trim().toLowerCase();
}

// Checks one HTTP response; throws a ContractError naming the route, the status and the schema.
// `res`: {status, headers (lower-case names), text, json}.
export function checkResponse(method, target, res) {
  if (!contractEnabled) return;
  const { doc } = load();
  const raw = String(target).split('?')[0];
  let pathname = raw;
  try {
    pathname = decodeURI(raw);
  } catch {
    // a malformed escape: matched as sent
  }
  const template = templateOf(pathname);
  const verb = method.toUpperCase();
  const lookup = verb === 'HEAD' ? 'get' : verb.toLowerCase();
  const op = template ? doc.paths[template][lookup] : undefined;
  if (!template && !/^\/(api|ws)(\/|$)/.test(pathname)) return; // the dashboard's files
  const route = `${verb} ${template ?? pathname}`;
  const status = String(res.status);
  let found;
  if (op) {
    const own = op.responses[status] ?? op.responses[`${status[0]}XX`];
    if (own) found = { node: own, ptr: pointer('paths', template, lookup, 'responses', own === op.responses[status] ? status : `${status[0]}XX`) };
  }
  const any = doc['x-bead-any-request']?.responses ?? {};
  if (!found && any[status]) found = { node: any[status], ptr: pointer('x-bead-any-request', 'responses', status) };
  if (!found) {
    const listed = op ? Object.keys(op.responses).join(', ') : 'none (not a described operation)';
    fail(`${route} → ${status}: the status is not described (the operation's: ${listed}; any request's: ${Object.keys(any).join(', ')}); body ${String(res.text ?? '').slice(0, 300)}`);
  }
  const { node: response, ptr } = deref(doc, found.node, found.ptr);
  for (const [name, header] of Object.entries(response.headers ?? {})) {
    if (header.required && res.headers[name.toLowerCase()] === undefined) {
      fail(`${route} → ${status}: the required header ${name} is missing (${ptr}/headers)`);
    }
  }
  if (verb === 'HEAD') return;
  const content = response.content;
  const text = res.text ?? '';
  if (!content) {
    if (text.length > 0) fail(`${route} → ${status}: a body where ${ptr} describes none: ${text.slice(0, 200)}`);
    return;
  }
  const type = mediaTypeOf(res.headers);
  if (!content[type]) {
    fail(`${route} → ${status}: Content-Type "${res.headers['content-type']}" is not one of ${ptr}/content: ${Object.keys(content).join(', ')}`);
  }
  const schemaPtr = `${ptr}/content/${pointerPart(type)}/schema`;
  let body;
  if (/[/+]json$/.test(type)) {
    try {
      body = JSON.parse(text);
    } catch (e) {
      fail(`${route} → ${status} ${type}: the body is not JSON (${e.message}): ${text.slice(0, 200)}`);
    }
  } else if (type.startsWith('text/')) {
    body = text;
  } else {
    return; // binary (application/pdf): its media type was checked
  }
  const validate = validator(schemaPtr);
  if (!validate(body)) {
    fail(`${route} → ${status} ${type}: the body does not match ${schemaPtr}: ${describeErrors(validate.errors)}`);
  }
}

// Checks a server → client WebSocket frame of `pathname` against its x-websocket frames; returns
// the violation (a ContractError, also kept until some test reports it) or undefined.
export function checkWsFrame(pathname, data, { binary = false } = {}) {
  if (!contractEnabled) return undefined;
  const { doc } = load();
  const template = templateOf(pathname);
  const where = `WS ${template ?? pathname}`;
  let message;
  if (!template || !doc.paths[template]['x-websocket']) {
    message = `${where}: no x-websocket for this path`;
  } else if (binary || data === null || typeof data !== 'object' || 'unparsed' in data) {
    message = `${where}: a frame that is not a JSON text frame: ${JSON.stringify(data).slice(0, 200)}`;
  } else if (!wsFrames(doc, template)[data.type]) {
    message = `${where}: a frame of unknown type ${JSON.stringify(data.type)} (its x-websocket.serverFrames): ${JSON.stringify(data).slice(0, 200)}`;
  } else {
    const ptr = pointer('components', 'schemas', wsFrames(doc, template)[data.type]);
    const validate = validator(ptr);
    if (validate(data)) return undefined;
    message = `${where}: a "${data.type}" frame does not match ${ptr}: ${describeErrors(validate.errors)}`;
  }
  const error = new ContractError(message);
  unreported.add(error);
  return error;
}

// A violation has been thrown at a test: no need to report it at exit.
export function reported(error) {
  unreported.delete(error);
  return error;
}
