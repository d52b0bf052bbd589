// Shared by the browser suites: starts `bead serve` on a free loopback port with a fresh
// database, launches Debian's chromium through playwright-core (from web/node_modules), and
// offers waits that say what they waited for, the login, and API calls for fixtures.
//   BEAD_BIN=build/bead BEAD_WEB=web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/X.test.mjs
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const BIN = process.env.BEAD_BIN;
export const WEB = process.env.BEAD_WEB;
export const ARTIFACTS = process.env.BEAD_ARTIFACTS || path.join(os.tmpdir(), 'bead-artifacts');
const CHROMIUM = process.env.BEAD_CHROMIUM || '/usr/bin/chromium';

if (!BIN || !WEB) throw new Error('set BEAD_BIN (the bead binary) and BEAD_WEB (the web/ directory)');
if (!fs.existsSync(BIN)) throw new Error(`BEAD_BIN=${BIN} does not exist; build it first (cmake --build build --target bead)`);
for (const f of ['uPlot.esm.js', 'three/three.module.js']) {
  if (!fs.existsSync(path.join(WEB, 'vendor', f))) throw new Error(`${WEB}/vendor/${f} is missing; run scripts/setup (or node web/tools/vendor.mjs)`);
}

const require = createRequire(path.join(WEB, 'package.json'));
let chromium;
try {
  ({ chromium } = require('playwright-core'));
} catch (err) {
  throw new Error(`playwright-core is not installed in ${WEB}/node_modules; run scripts/setup (${err.message})`);
}

/** Starts `bead serve` with args; resolves when it listens: {child, baseUrl, adminPassword}. */
function spawnServer(args, append, log) {
  const child = spawn(BIN, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  child.stderr.on('data', append);
  let adminPassword = null;
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`bead serve printed no "listening on" line within 15 s:\n${log()}`)), 15_000);
    let buf = '';
    child.stdout.on('data', (d) => {
      append(d);
      buf += d.toString();
      const pw = /first start: created user "admin" with password (\S+)/.exec(buf);
      if (pw) adminPassword = pw[1];
      const m = /listening on (http:\/\/[\d.]+:(\d+))/.exec(buf);
      if (m) { clearTimeout(timer); resolve({ child, baseUrl: m[1], port: Number(m[2]), adminPassword }); }
    });
    child.on('exit', (code, sig) => {
      clearTimeout(timer);
      reject(new Error(`bead serve exited (code ${code}, signal ${sig}) before listening:\n${log()}`));
    });
    child.on('error', (err) => { clearTimeout(timer); reject(new Error(`cannot start ${BIN}: ${err.message}`)); });
  });
}

async function stopChild(child, signal = 'SIGTERM') {
  if (child.exitCode !== null || child.signalCode !== null) return;
  const exited = new Promise((r) => child.once('exit', r));
  child.kill(signal);
  const t = setTimeout(() => child.kill('SIGKILL'), 5000);
  await exited;
  clearTimeout(t);
}

/**
 * A running server: {baseUrl, adminPassword, log(), kill(), restart(), stop()}. kill() ends it
 * at once (SIGKILL), as a crash would; restart() starts it again on the same port and database.
 */
export async function startServer(extraArgs = []) {
  const tmpDir = fs.mkdtempSync(path.join(os.tmpdir(), 'bead-browser-'));
  const args = (port) => ['serve', '--bind', '127.0.0.1', '--port', String(port), '--db', path.join(tmpDir, 'bead.db'), '--web-root', WEB, ...extraArgs];
  let serverLog = '';
  const append = (d) => { serverLog += d.toString(); if (serverLog.length > 100_000) serverLog = serverLog.slice(-50_000); };
  const log = () => (serverLog.length > 4000 ? `…${serverLog.slice(-4000)}` : serverLog);
  let started = await spawnServer(args(0), append, log);
  let { adminPassword } = started;
  const { baseUrl, port } = started;
  if (!adminPassword) {
    const file = path.join(tmpDir, 'initial-admin-password.txt');
    if (fs.existsSync(file)) adminPassword = fs.readFileSync(file, 'utf8').trim();
  }
  return {
    baseUrl, adminPassword, log,
    async kill() { await stopChild(started.child, 'SIGKILL'); },
    async restart() {
      await stopChild(started.child, 'SIGKILL');
      started = await spawnServer(args(port), append, log);
    },
    async stop() {
      await stopChild(started.child);
      fs.rmSync(tmpDir, { recursive: true, force: true });
    },
  };
}

export function launchBrowser() {
  return chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--enable-precise-memory-info'],
  });
}

/** page.waitForFunction with a message that says what was awaited and what the page showed. */
export async function waitFor(page, what, fn, arg, timeout = 10_000) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 50 });
  } catch (err) {
    const hooks = await page.evaluate(() => JSON.stringify(window.__bead ?? null)).catch(() => 'unavailable');
    const errText = await page.evaluate(() => [...document.querySelectorAll('#command-error, .field-error:not([hidden]), .form-error:not([hidden]), #plan-summary')]
      .map((n) => `${n.id || n.className}: ${n.textContent}`).join(' | ')).catch(() => '');
    throw new Error(`timed out after ${timeout / 1000} s waiting for ${what}\n  window.__bead = ${hooks}`
      + (errText ? `\n  messages: ${errText}` : '') + `\n  (${err.message.split('\n')[0]})`);
  }
}

export const waitState = (page, state, timeout = 10_000) => waitFor(page, `session state "${state}" in #state`,
  (s) => document.querySelector('#state')?.dataset.state === s, state, timeout);

export const hooks = (page) => page.evaluate(() => ({ ...window.__bead }));

/** Logs in through the login form; the dashboard then loads. */
export async function logIn(page, username, password) {
  await page.waitForSelector('#login-form', { state: 'visible' });
  await page.fill('#login-username', username);
  await page.fill('#login-password', password);
  await page.click('#login-submit');
  await waitFor(page, `the dashboard as ${username}`, (u) => window.__bead?.user === u && window.__bead?.route !== 'login', username);
}

/** An API client for fixtures, logged in as `username` (Bearer token). */
export async function apiAs(baseUrl, username, password) {
  const call = async (method, p, body, token) => {
    const res = await fetch(`${baseUrl}${p}`, {
      method, headers: { 'Content-Type': 'application/json', ...(token ? { Authorization: `Bearer ${token}` } : {}) },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const text = await res.text();
    let data = null;
    try { data = JSON.parse(text); } catch { data = text; }
    if (!res.ok) throw new Error(`${method} ${p} → ${res.status}: ${text.slice(0, 300)}`);
    return data;
  };
  const { token } = await call('POST', '/api/auth/login', { username, password });
  return {
    get: (p) => call('GET', p, undefined, token),
    post: (p, body) => call('POST', p, body, token),
    addUser: (name, role, pw) => call('POST', '/api/users', { username: name, role, password: pw }, token),
  };
}

/** Collects page errors (console errors but the 4xx answers a test provokes) and failed requests. */
export function watchPage(page) {
  const errors = [];
  const failed = [];
  page.on('pageerror', (err) => errors.push(err.message));
  page.on('console', (msg) => {
    if (msg.type() === 'error' && !/Failed to load resource/.test(msg.text())) errors.push(`console: ${msg.text()}`);
  });
  page.on('response', (res) => {
    if (res.status() >= 500 || (res.status() === 404 && !res.url().includes('/api/'))) failed.push(`${res.status()} ${res.url()}`);
  });
  return { errors, failed };
}

let axeSource = null;
/**
 * The page's accessibility violations of the given impacts (axe-core, WCAG 2.1 A and AA rules),
 * as "rule: help (n nodes: selectors)" lines. Run through the DevTools protocol, so the page's
 * Content-Security-Policy need not allow it.
 */
export async function axeViolations(page, impacts = ['serious', 'critical']) {
  if (!axeSource) axeSource = fs.readFileSync(require.resolve('axe-core/axe.min.js'), 'utf8');
  await page.evaluate(axeSource);
  const found = await page.evaluate(async () => {
    const r = await window.axe.run(document, { runOnly: { type: 'tag', values: ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'] } });
    return r.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.map((n) => n.target.join(' ')) }));
  });
  return found.filter((v) => impacts.includes(v.impact))
    .map((v) => `${v.id} (${v.impact}): ${v.help} (${v.nodes.length} nodes: ${v.nodes.slice(0, 4).join(', ')})`);
}

/** Content wider than the viewport (a horizontal scroll bar): the widest elements, or []. */
export async function horizontalOverflow(page) {
  return page.evaluate(() => {
    const width = document.documentElement.clientWidth;
    if (document.documentElement.scrollWidth <= width + 1) return [];
    return [...document.querySelectorAll('body *')]
      .filter((n) => n.getClientRects().length && n.getBoundingClientRect().right > width + 1)
      .slice(0, 5).map((n) => `${n.tagName.toLowerCase()}${n.id ? `#${n.id}` : ''}${n.className && typeof n.className === 'string' ? `.${n.className.split(' ')[0]}` : ''} → ${Math.round(n.getBoundingClientRect().right)} px`);
  });
}

export function artifact(name) {
  fs.mkdirSync(ARTIFACTS, { recursive: true });
  return path.join(ARTIFACTS, name);
}
