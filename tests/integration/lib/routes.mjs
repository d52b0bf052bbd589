// The routes of the server, read from its sources (server/**/*.cpp: Router::add / add_public /
// add_websocket and the helpers add_command and add_report_route), and the routes docs/api.md
// documents (every "`VERB /path`" and "`/ws/...`" mention). route_matrix.test.mjs compares both
// with its table, openapi_routes.test.mjs the first with docs/openapi.json.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..', '..');

// "GET /api/patients/{}": a route's method and pattern, its parameters' names left out.
export const routeKey = (method, p) => `${method} ${p.replace(/\{[^}/]*\}/g, '{}')}`;

// ---- The routes the server registers, read from its sources. ----
function lineOf(text, offset) {
  return text.slice(0, offset).split('\n').length;
}

// The body of the function `name` defined in `text`: [start, end) offsets, or null.
function functionBody(text, name) {
  const m = new RegExp(`\\n(?:template <[^>]*>\\s*)?[\\w:<>]+\\s+${name}\\s*\\(`).exec(text);
  if (!m) return null;
  const open = text.indexOf('{', m.index);
  let depth = 0;
  for (let i = open; i < text.length; i++) {
    if (text[i] === '{') depth++;
    else if (text[i] === '}' && --depth === 0) return [m.index, i + 1];
  }
  return null;
}

export function routesFromSources(serverDir = path.join(REPO, 'server')) {
  const found = new Map(); // key → "file:line"
  const problems = [];
  const add = (method, pattern, where) => {
    if (!found.has(routeKey(method, pattern))) found.set(routeKey(method, pattern), where);
  };
  const sources = fs.readdirSync(serverDir, { recursive: true }).filter((f) => f.endsWith('.cpp')).sort();
  for (const name of sources) {
    const text = fs.readFileSync(path.join(serverDir, name), 'utf8');
    const helpers = ['add_command', 'add_report_route'].map((f) => functionBody(text, f)).filter(Boolean);
    const inHelper = (offset) => helpers.some(([a, b]) => offset >= a && offset < b);

    // Router::add(verb, pattern, ...) and add_public(verb, pattern, ...), on any Router object.
    for (const m of text.matchAll(/\.\s*(add|add_public)\s*\(\s*http::verb::(\w+)\s*,\s*("([^"]*)"|[^,]+)/g)) {
      const where = `server/${name}:${lineOf(text, m.index)}`;
      if (m[4] !== undefined) add(m[2].replace(/_$/, '').toUpperCase(), m[4], where); // verb::delete_
      else if (!inHelper(m.index)) problems.push(`${where}: a route registered with a pattern that is not a string literal (${m[3].trim()}); teach routesFromSources in ${path.basename(fileURLToPath(import.meta.url))} how to read it`);
    }
    for (const m of text.matchAll(/\.\s*add_websocket\s*\(\s*("([^"]*)"|[^,]+)/g)) {
      const where = `server/${name}:${lineOf(text, m.index)}`;
      if (m[2] !== undefined) add('WS', m[2], where);
      else problems.push(`${where}: a WebSocket route whose pattern is not a string literal (${m[1].trim()})`);
    }
    // add_report_route(router, "/api/...", ...): GET pattern.
    for (const m of text.matchAll(/\badd_report_route\s*\(\s*\w+\s*,\s*"([^"]*)"/g)) {
      add('GET', m[1], `server/${name}:${lineOf(text, m.index)}`);
    }
    // add_command: POST <prefix> + the command's name, for each command it is called with.
    const cmdBody = functionBody(text, 'add_command');
    if (cmdBody) {
      const body = text.slice(...cmdBody);
      const prefix = /"([^"]*)"\s*\+\s*std::string\s*\(\s*to_string\s*\(\s*command\s*\)\s*\)/.exec(body)?.[1];
      const verb = /http::verb::(\w+)/.exec(body)?.[1];
      if (!prefix || !verb) problems.push(`server/${name}: cannot read the pattern of add_command`);
      const rest = text.slice(0, cmdBody[0]) + text.slice(cmdBody[1]);
      const commands = [];
      for (const m of rest.matchAll(/for\s*\(\s*auto\s+(\w+)\s*:\s*\{([^}]*)\}\s*\)\s*add_command\s*\([^;]*\b\1\s*\)/g)) {
        for (const c of m[2].matchAll(/SessionCommand::(\w+)/g)) commands.push(c[1]);
      }
      for (const m of rest.matchAll(/\badd_command\s*\([^;]*SessionCommand::(\w+)\s*\)/g)) commands.push(m[1]);
      const calls = [...rest.matchAll(/\badd_command\s*\(/g)].length;
      if (calls > 0 && commands.length === 0) problems.push(`server/${name}: add_command is called but its commands cannot be read`);
      for (const c of commands) if (prefix && verb) add(verb.toUpperCase(), prefix + c, `server/${name} (add_command ${c})`);
    }
  }
  return { routes: found, problems };
}

// ---- The routes docs/api.md documents. ----
export function routesFromDocs(file = path.join(REPO, 'docs', 'api.md')) {
  const text = fs.readFileSync(file, 'utf8');
  const found = new Map(); // key → "docs/api.md:line"
  for (const m of text.matchAll(/`([^`\n]+)`/g)) {
    const span = m[1].trim();
    const where = `docs/api.md:${lineOf(text, m.index)}`;
    let method;
    let rest;
    const verb = /^(GET|POST|PUT|PATCH|DELETE|HEAD|OPTIONS)\s+(\/\S.*)$/.exec(span);
    if (verb) [, method, rest] = verb;
    else if (/^\/ws\/\S+$/.test(span)) [method, rest] = ['WS', span];
    else continue;
    // "/api/x/{id}/report[?format=html|pdf]", "/api/x?format=csv", "/api/audit[?limit=..][&before=..]"
    let p = rest.replace(/\[[^\]]*\]/g, '').split('?')[0].trim();
    // "/api/sessions/{id}/start | pause | resume": one route per alternative.
    const bar = p.indexOf('|');
    const paths = [];
    if (bar >= 0) {
      const base = p.slice(0, p.lastIndexOf('/', bar) + 1);
      for (const alt of p.slice(base.length).split('|')) paths.push(base + alt.trim());
    } else {
      paths.push(p.split(/\s/)[0]);
    }
    for (const one of paths) {
      const key = routeKey(method, one.replace(/[….]+$/, ''));
      if (!found.has(key)) found.set(key, where);
    }
  }
  return found;
}

