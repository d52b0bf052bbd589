// A small WebSocket client for the integration suites. Node 20 has no stable global WebSocket,
// so the npm package `ws` is resolved from the web root's node_modules (web/package.json lists
// it in devDependencies).
import { createRequire } from 'node:module';
import path from 'node:path';
import { performance } from 'node:perf_hooks';

import { checkResponse, checkWsFrame, reported } from './contract.mjs';

let WebSocketClass;

function loadWs() {
  if (WebSocketClass) return WebSocketClass;
  const web = process.env.BEAD_WEB;
  if (!web) throw new Error('BEAD_WEB must be set to the web root (the folder whose node_modules holds "ws")');
  const require = createRequire(path.join(path.resolve(web), 'package.json'));
  try {
    WebSocketClass = require('ws');
  } catch (e) {
    throw new Error(`cannot load the npm package "ws" from ${web}/node_modules (run "npm install" in ` +
                    `${web}; "ws" must be in its devDependencies): ${e.message}`);
  }
  return WebSocketClass;
}

export class WsClient {
  // `pathname`: the endpoint's path, whose frames are checked against docs/openapi.json
  // (lib/contract.mjs); a frame that does not match fails the next waitFor() and close().
  constructor(socket, pathname) {
    this.socket = socket;
    this.pathname = pathname;
    this.messages = []; // {at: ms (performance.now()), data: parsed JSON or {unparsed: text}}
    this.errors = [];
    this.contractErrors = [];
    this.waiters = new Set();
    this.closed = new Promise((resolve) => {
      socket.on('close', (code, reason) => {
        this.closeInfo = { code, reason: reason.toString() };
        for (const w of this.waiters) w.check(true);
        resolve(this.closeInfo);
      });
    });
    socket.on('message', (raw, isBinary) => {
      const text = raw.toString('utf8');
      let data;
      try {
        data = JSON.parse(text);
      } catch {
        data = { unparsed: text, binary: isBinary };
      }
      this.messages.push({ at: performance.now(), data, binary: isBinary });
      const violation = this.pathname ? checkWsFrame(this.pathname, data, { binary: isBinary }) : undefined;
      if (violation) this.contractErrors.push(violation);
      for (const w of this.waiters) w.check(false);
    });
    socket.on('error', (e) => this.errors.push(e));
  }

  send(obj) {
    this.socket.send(JSON.stringify(obj));
  }

  // Waits for the first message at index >= from that satisfies pred(data). Resolves with
  // {index, at, data}; rejects after timeoutMs with a message naming `what`.
  waitFor(pred, { from = 0, timeoutMs = 5000, what = 'a matching message' } = {}) {
    return new Promise((resolve, reject) => {
      const waiter = {
        check: (closing) => {
          if (this.contractErrors.length) {
            finish();
            reject(reported(this.contractErrors[0]));
            return;
          }
          for (let i = Math.max(from, waiter.seen); i < this.messages.length; i++) {
            const m = this.messages[i];
            if (pred(m.data)) {
              finish();
              resolve({ index: i, at: m.at, data: m.data });
              return;
            }
          }
          waiter.seen = this.messages.length;
          if (closing) {
            finish();
            reject(new Error(`WebSocket closed (${JSON.stringify(this.closeInfo)}) before ${what} arrived; ` +
                             `last messages: ${this.describeLast()}`));
          }
        },
        seen: from,
      };
      const timer = setTimeout(() => {
        finish();
        reject(new Error(`expected ${what} on the WebSocket within ${timeoutMs} ms; ` +
                         `got ${this.messages.length - from} messages since, last: ${this.describeLast()}`));
      }, timeoutMs);
      const finish = () => {
        clearTimeout(timer);
        this.waiters.delete(waiter);
      };
      this.waiters.add(waiter);
      waiter.check(this.closeInfo !== undefined);
    });
  }

  describeLast(n = 3) {
    return this.messages
      .slice(-n)
      .map((m) => JSON.stringify(m.data).slice(0, 200))
      .join(' | ');
  }

  close() {
    if (this.socket.readyState === this.socket.OPEN || this.socket.readyState === this.socket.CONNECTING) {
      this.socket.close();
    }
    return Promise.race([this.closed, new Promise((r) => setTimeout(r, 2000))]).then(() => {
      if (this.socket.readyState !== this.socket.CLOSED) this.socket.terminate();
      if (this.contractErrors.length) throw reported(this.contractErrors[0]);
    });
  }
}

// Opens a WebSocket; resolves with a WsClient once open. If the server refuses the upgrade,
// rejects with an Error carrying `statusCode` and `body`.
// `headers`: sent with the upgrade request (Authorization, Origin, Cookie).
export function openWs(url, { timeoutMs = 5000, headers = {} } = {}) {
  const WebSocket = loadWs();
  return new Promise((resolve, reject) => {
    const socket = new WebSocket(url, { headers });
    const pathname = new URL(url).pathname;
    const client = new WsClient(socket, pathname); // attach listeners before any message can arrive
    const timer = setTimeout(() => {
      socket.terminate();
      reject(new Error(`WebSocket ${url} did not open within ${timeoutMs} ms`));
    }, timeoutMs);
    socket.once('open', () => {
      clearTimeout(timer);
      resolve(client);
    });
    socket.once('unexpected-response', (req, res) => {
      clearTimeout(timer);
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => {
        const err = new Error(`WebSocket upgrade to ${url} refused with HTTP ${res.statusCode}`);
        err.statusCode = res.statusCode;
        err.body = Buffer.concat(chunks).toString('utf8');
        socket.terminate();
        try {
          checkResponse('GET', pathname, { status: res.statusCode, headers: res.headers, text: err.body });
        } catch (violation) {
          reject(violation);
          return;
        }
        reject(err);
      });
    });
    socket.once('error', (e) => {
      clearTimeout(timer);
      reject(e);
    });
  });
}
