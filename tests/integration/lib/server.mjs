// Starts the real `bead serve` as a child process on an ephemeral loopback port, with a real
// SQLite file in a fresh temporary directory, and talks HTTP to it.
//
// Environment: BEAD_BIN = path of the bead binary, BEAD_WEB = the web root.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import http from 'node:http';
import https from 'node:https';

import { checkResponse, prepareContract } from './contract.mjs';
import { openWs } from './ws_client.mjs';

const STARTUP_TIMEOUT_MS = 15_000;
const STOP_GRACE_MS = 5_000;
const REQUEST_TIMEOUT_MS = 15_000;

const live = new Set();
process.on('exit', () => {
  for (const child of live) {
    try {
      child.kill('SIGKILL');
    } catch {
      // already gone
    }
  }
});

export function requiredEnv(name) {
  const value = process.env[name];
  if (!value) {
    throw new Error(`environment variable ${name} must be set (BEAD_BIN = the bead binary, ` +
                    `BEAD_WEB = the web root); ctest sets both`);
  }
  return value;
}

// A fresh temporary directory; removed by the returned cleanup unless BEAD_KEEP_TMP is set.
// The cleanups of the directories startServer made for itself, run when the process exits.
const ownDirs = new Set();
process.once('exit', () => { for (const cleanup of ownDirs) cleanup(); });

export function makeTempDir(prefix = 'bead-it-') {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), prefix));
  const cleanup = () => {
    if (process.env.BEAD_KEEP_TMP) return;
    fs.rmSync(dir, { recursive: true, force: true });
  };
  return { dir, cleanup };
}

export class BeadServer {
  // `ca`: the certificate (PEM text) a TLS server is trusted by; unset: plain http://.
  constructor(child, port, dbPath, logPath, { ca } = {}) {
    this.child = child;
    this.port = port;
    this.ca = ca;
    this.url = `${ca ? 'https' : 'http'}://127.0.0.1:${port}`;
    this.wsUrl = `${ca ? 'wss' : 'ws'}://127.0.0.1:${port}`;
    this.dbPath = dbPath;
    this.logPath = logPath;
    this.exit = new Promise((resolve) => {
      if (child.exitCode !== null || child.signalCode !== null) {
        resolve({ code: child.exitCode, signal: child.signalCode });
      } else {
        child.once('exit', (code, signal) => resolve({ code, signal }));
      }
    });
  }

  get running() {
    return this.child.exitCode === null && this.child.signalCode === null;
  }

  // SIGTERM, wait for the exit; SIGKILL after 5 s. Returns {code, signal, killed}.
  async stop() {
    if (!this.running) return { ...(await this.exit), killed: false };
    this.child.kill('SIGTERM');
    let timer;
    const timeout = new Promise((resolve) => {
      timer = setTimeout(() => resolve('timeout'), STOP_GRACE_MS);
    });
    const first = await Promise.race([this.exit, timeout]);
    clearTimeout(timer);
    if (first !== 'timeout') return { ...first, killed: false };
    this.child.kill('SIGKILL');
    return { ...(await this.exit), killed: true };
  }

  // Sends `signal` (e.g. SIGKILL) and waits for the process to be gone.
  async kill(signal = 'SIGKILL') {
    if (this.running) this.child.kill(signal);
    return this.exit;
  }

  log() {
    try {
      return fs.readFileSync(this.logPath, 'utf8');
    } catch {
      return '';
    }
  }

  logTail(n = 40) {
    return this.log().split('\n').slice(-n).join('\n');
  }

  // HTTP request. `json` is serialised as the body; `body` is sent as is (string or Buffer).
  // Resolves with {status, headers, text, json} (json undefined when the body is not JSON).
  // Sends `Authorization: Bearer <this.token>` (the admin's, after startServer) unless `auth`
  // is false or `headers` names an Authorization of its own. The response is checked against
  // docs/openapi.json (lib/contract.mjs): a mismatch rejects with a message naming the route,
  // the status and the schema.
  request(method, urlPath, { json, body, headers = {}, auth = true } = {}) {
    return httpRequest(this.url + urlPath, method, { json, body, headers: this.authHeaders(headers, auth), ca: this.ca })
      .then((res) => {
        checkResponse(method, urlPath, res);
        return res;
      });
  }

  authHeaders(headers = {}, auth = true) {
    const named = Object.keys(headers).some((h) => h.toLowerCase() === 'authorization');
    if (!auth || named || !this.token) return headers;
    return { ...headers, Authorization: `Bearer ${this.token}` };
  }

  // A WebSocket to `urlPath` with this view's token (see request()).
  openWs(urlPath, { headers = {}, auth = true, ...opts } = {}) {
    return openWs(this.wsUrl + urlPath, { ...opts, headers: this.authHeaders(headers, auth) });
  }

  // POST /api/auth/login; resolves with the response (json: {token, expires_at, csrf_token, user}).
  login(username, password) {
    return this.request('POST', '/api/auth/login', { json: { username, password }, auth: false });
  }

  // This server seen as the holder of `token`: the same methods, sending that token.
  as(token) {
    return Object.create(this, { token: { value: token } });
  }

  // Logs in and returns this server as that user (throws when the login fails).
  async loginAs(username, password) {
    const res = await this.login(username, password);
    if (res.status !== 200) {
      throw new Error(`login of ${username} failed: HTTP ${res.status} ${res.text}`);
    }
    return this.as(res.json.token);
  }

  // Creates a user through the API (as this view, an admin) and returns that user's view.
  async addUser(username, role = 'therapist', password = `pw-${username}-0123456789`) {
    const res = await this.post('/api/users', { username, role, password });
    if (res.status !== 201) throw new Error(`POST /api/users ${username}: HTTP ${res.status} ${res.text}`);
    return this.loginAs(username, password);
  }

  get(urlPath, opts) {
    return this.request('GET', urlPath, opts);
  }

  post(urlPath, json, opts = {}) {
    return this.request('POST', urlPath, { ...opts, json });
  }
}

// A plain node:http request (not fetch), so that a server which answers before it has read the
// whole body (413) is still seen: the response is taken even if writing the rest then fails.
// An https:// URL goes through node:https, trusting only `ca` (PEM) when given.
export function httpRequest(url, method, { json, body, headers = {}, ca } = {}) {
  let payload = body;
  const hdrs = { ...headers };
  if (json !== undefined) {
    payload = JSON.stringify(json);
    if (!Object.keys(hdrs).some((h) => h.toLowerCase() === 'content-type')) {
      hdrs['Content-Type'] = 'application/json';
    }
  }
  if (payload !== undefined) {
    if (typeof payload === 'string') payload = Buffer.from(payload, 'utf8');
    hdrs['Content-Length'] = String(payload.length);
  }
  return new Promise((resolve, reject) => {
    let settled = false;
    let writeError = null;
    const tls = url.startsWith('https:');
    const options = { method, headers: hdrs, agent: false, ...(tls && ca ? { ca } : {}) };
    const req = (tls ? https : http).request(url, options, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('error', (e) => {
        if (!settled) {
          settled = true;
          reject(new Error(`${method} ${url}: reading the response failed: ${e.message}`));
        }
      });
      res.on('end', () => {
        if (settled) return;
        settled = true;
        const raw = Buffer.concat(chunks);
        const text = raw.toString('utf8');
        let parsed;
        try {
          parsed = text.length ? JSON.parse(text) : undefined;
        } catch {
          parsed = undefined;
        }
        resolve({ status: res.statusCode, headers: res.headers, text, raw, json: parsed, writeError });
      });
    });
    req.setTimeout(REQUEST_TIMEOUT_MS, () => {
      req.destroy(new Error(`no answer within ${REQUEST_TIMEOUT_MS} ms`));
    });
    req.on('error', (e) => {
      // A reset while still writing a body the server refused: wait for the response if any.
      if (['EPIPE', 'ECONNRESET'].includes(e.code) && payload && payload.length > 65536) {
        writeError = e;
        setTimeout(() => {
          if (!settled) {
            settled = true;
            reject(new Error(`${method} ${url}: connection failed with ${e.code} and no response ` +
                             `was received`));
          }
        }, 1000);
        return;
      }
      if (!settled) {
        settled = true;
        reject(new Error(`${method} ${url}: ${e.message}`));
      }
    });
    if (payload !== undefined) req.end(payload);
    else req.end();
  });
}

// The admin password of a database: from the first-start line on stdout, else from the file the
// first start wrote beside the database.
function findAdminPassword(stdoutText, dbPath) {
  const m = /first start: created user "admin" with password (\S+)/.exec(stdoutText);
  if (m) return m[1];
  try {
    const text = fs.readFileSync(path.join(path.dirname(dbPath), 'initial-admin-password.txt'), 'utf8');
    return /password: (\S+)/.exec(text)?.[1];
  } catch {
    return undefined;
  }
}

// Starts `bead serve --bind 127.0.0.1 --port 0 --db FILE --web-root WEB [...args]`, waits for
// the line `listening on http://127.0.0.1:PORT` on stdout and, unless `login` is false, logs in
// as admin (server.token, server.adminPassword; requests then send the token). `adminPassword`:
// the admin's password when this database is a copy of another one. `tls`: {cert, key} (PEM
// file paths) for `--tls-cert` and `--tls-key`; the server is then https:// and trusted by cert.
export async function startServer({ dbPath, dir, args: extraArgs = [], login = true, adminPassword, tls } = {}) {
  const bin = requiredEnv('BEAD_BIN');
  const web = requiredEnv('BEAD_WEB');
  if (!fs.existsSync(bin)) throw new Error(`BEAD_BIN=${bin} does not exist: build the bead target first`);
  prepareContract();
  // A database of its own in a fresh directory unless told (never /tmp/bead.db, shared by runs).
  if (!dir && !dbPath) {
    // A directory of its own, removed when the test process exits (its log may be read after
    // the server stopped).
    const own = makeTempDir();
    ownDirs.add(own.cleanup);
    dir = own.dir;
  }
  if (!dir) dir = path.dirname(dbPath);
  if (!dbPath) dbPath = path.join(dir, 'bead.db');
  const logPath = path.join(dir, `server-${Date.now()}-${Math.random().toString(16).slice(2, 8)}.log`);
  const log = fs.openSync(logPath, 'a');

  const tlsArgs = tls ? ['--tls-cert', tls.cert, '--tls-key', tls.key] : [];
  const args = ['serve', '--bind', '127.0.0.1', '--port', '0', '--db', dbPath, '--web-root', web, ...tlsArgs, ...extraArgs];
  const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  live.add(child);
  child.once('exit', () => live.delete(child));

  let stdoutText = '';
  let stderrText = '';
  child.stdout.on('data', (c) => {
    stdoutText += c.toString('utf8');
    fs.writeSync(log, c);
  });
  child.stderr.on('data', (c) => {
    stderrText += c.toString('utf8');
    fs.writeSync(log, c);
  });
  child.once('exit', () => {
    try {
      fs.closeSync(log);
    } catch {
      // closed already
    }
  });

  const port = await new Promise((resolve, reject) => {
    const onData = () => {
      const m = /listening on https?:\/\/127\.0\.0\.1:(\d+)/.exec(stdoutText);
      if (m) {
        cleanupWait();
        resolve(Number(m[1]));
      }
    };
    const onExit = (code, signal) => {
      cleanupWait();
      reject(new Error(`bead serve exited before listening (code ${code}, signal ${signal}); ` +
                       `command: ${bin} ${args.join(' ')}\nstdout:\n${stdoutText}\nstderr:\n${stderrText}`));
    };
    const timer = setTimeout(() => {
      cleanupWait();
      child.kill('SIGKILL');
      const onStderr = /listening on/.test(stderrText) ? ' (the line was printed on stderr, not stdout)' : '';
      reject(new Error(`bead serve did not print "listening on http://127.0.0.1:PORT" on stdout within ` +
                       `${STARTUP_TIMEOUT_MS} ms${onStderr}; command: ${bin} ${args.join(' ')}\n` +
                       `stdout:\n${stdoutText}\nstderr:\n${stderrText}`));
    }, STARTUP_TIMEOUT_MS);
    function cleanupWait() {
      clearTimeout(timer);
      child.stdout.off('data', onData);
      child.off('exit', onExit);
    }
    child.stdout.on('data', onData);
    child.once('exit', onExit);
  });
  const server = new BeadServer(child, port, dbPath, logPath, { ca: tls ? fs.readFileSync(tls.cert, 'utf8') : undefined });
  server.adminPassword = adminPassword ?? findAdminPassword(stdoutText, dbPath);
  if (login) {
    try {
      if (!server.adminPassword) {
        throw new Error(`cannot log in to ${server.url}: no first-start password on stdout and no ` +
                        `initial-admin-password.txt beside ${dbPath}`);
      }
      const res = await server.login('admin', server.adminPassword);
      if (res.status !== 200) throw new Error(`admin login failed: HTTP ${res.status} ${res.text}`);
      server.token = res.json.token;
    } catch (e) {
      await server.kill(); // nobody else holds this server to stop it
      throw e;
    }
  }
  return server;
}
