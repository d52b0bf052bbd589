// Browser test of the security headers against the real server and Debian's chromium:
//   BEAD_BIN=build/bead BEAD_WEB=web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/security_headers.test.mjs
// The dashboard page carries its Content-Security-Policy (its import map allowed by hash,
// frame-ancestors 'none'), nosniff and a Referrer-Policy, and still works under it: the login,
// the plan preview (three.js through the import map), a realtime session in the live view
// (WebSocket, uPlot, the 3D scene) with no CSP violation reported by the page or the console.
// The HTML report carries its own script-free policy and renders; a page of another origin
// cannot frame the dashboard. Screenshots: security-headers-dashboard.png,
// security-headers-report.png (and security-headers-failure.png when a step fails).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';

import { startServer, launchBrowser, waitFor, waitState, logIn, watchPage, artifact, apiAs } from './lib/harness.mjs';

const REPORT_POLICY = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

let server;
let browser;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

// Every CSP violation of a page: the securitypolicyviolation events (listened for before any
// script of the page runs) and chromium's console lines about them.
async function watchCsp(context, page) {
  await context.addInitScript(() => {
    if (window.__cspViolations) return; // installed by an earlier call for this context
    window.__cspViolations = [];
    document.addEventListener('securitypolicyviolation', (e) => {
      window.__cspViolations.push(`${e.violatedDirective} blocked ${e.blockedURI || '(inline)'} at ${e.sourceFile}:${e.lineNumber}`);
    });
  });
  const console = [];
  page.on('console', (msg) => {
    if (/Content Security Policy|Refused to/i.test(msg.text())) console.push(msg.text());
  });
  return {
    console,
    events: () => page.evaluate(() => window.__cspViolations ?? ['(the listener was not installed)']),
  };
}

function directives(csp) {
  return new Map((csp ?? '').split(';').map((d) => d.trim().split(/\s+/)).map(([k, ...v]) => [k, v]));
}

test('the dashboard works under its CSP; the report has its own; nothing may frame the dashboard', { timeout: 120_000 }, async () => {
  const { baseUrl, adminPassword } = server;
  const api = await apiAs(baseUrl, 'admin', adminPassword);
  const patient = await api.post('/api/patients', { display_name: 'CSP-1' });
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const { errors, failed } = watchPage(page);
  const csp = await watchCsp(context, page);

  try {
    // --- the page's headers
    const response = await page.goto(`${baseUrl}/`);
    const headers = response.headers();
    const policy = directives(headers['content-security-policy']);
    assert.deepEqual(policy.get('frame-ancestors'), ["'none'"], `frame-ancestors: ${headers['content-security-policy']}`);
    assert.equal(policy.get('script-src')?.[0], "'self'", 'scripts from the server itself');
    assert.equal(policy.get('script-src')?.length, 2, 'and one inline script by its hash (the import map)');
    assert.match(policy.get('script-src')[1], /^'sha256-[A-Za-z0-9+/]{43}='$/);
    assert.equal(headers['x-content-type-options'], 'nosniff');
    assert.equal(headers['referrer-policy'], 'same-origin');
    assert.equal(headers['strict-transport-security'], undefined, 'no HSTS over plain HTTP');

    // --- it works: login, the plan preview in 3D, a live session
    await waitFor(page, 'the dashboard to load (window.__bead.ready)', () => window.__bead?.ready === true);
    await logIn(page, 'admin', adminPassword);
    await page.goto(`${baseUrl}/#/patients/${patient.id}/new-session`);
    await waitFor(page, 'the server preview of the demo plan drawn in 3D', () => window.__bead?.planPreviews >= 1
      && window.__bead?.planSceneRenders >= 1 && window.__bead?.planPreviewError === null, null, 15_000);
    await page.click('#create-session');
    await waitFor(page, 'the session view', () => window.__bead?.route === 'session'
      && document.querySelector('#state')?.dataset.state === 'created');
    await page.click('#start');
    await waitState(page, 'running');
    await waitFor(page, 'the socket to be live', () => window.__bead?.socket === 'live');
    await waitFor(page, 'telemetry in the plots and the 3D scene', () => window.__bead?.framesReceived > 20
      && window.__bead?.plotPoints > 20 && window.__bead?.sceneRenders > 5 && window.__bead?.hand?.top, null, 15_000);
    await page.waitForTimeout(300);
    await page.screenshot({ path: artifact('security-headers-dashboard.png') });
    await page.click('#estop');
    await waitState(page, 'aborted', 5000);
    const sessionId = await page.evaluate(() => window.__bead.sessionId);

    assert.deepEqual(await csp.events(), [], 'no CSP violation on the dashboard');
    assert.deepEqual(csp.console, [], 'no CSP message on the console');
    assert.deepEqual(errors, [], `no page errors: ${errors.join('\n')}`);
    assert.deepEqual(failed, [], `no failed requests: ${failed.join('\n')}`);

    // --- the HTML report (the dashboard's link, with the login cookie)
    const reportPage = await context.newPage();
    const reportCsp = await watchCsp(context, reportPage);
    const report = await reportPage.goto(`${baseUrl}/api/sessions/${sessionId}/report?format=html`);
    assert.equal(report.status(), 200);
    assert.equal(report.headers()['content-security-policy'], REPORT_POLICY);
    assert.equal(report.headers()['x-content-type-options'], 'nosniff');
    // Its inline style applies (allowed), and it shows the session.
    const shown = await reportPage.evaluate(() => ({
      text: document.body.innerText,
      sheets: document.styleSheets.length,
      svgs: document.querySelectorAll('svg').length,
    }));
    assert.match(shown.text, /CSP-1/, 'the report names the patient');
    assert.ok(shown.svgs >= 1, 'with its plots');
    assert.ok(shown.sheets >= 1, 'styled by its inline <style> (a blocked one makes no style sheet)');
    await reportPage.screenshot({ path: artifact('security-headers-report.png'), fullPage: true });
    assert.deepEqual(await reportCsp.events(), [], 'no CSP violation on the report');
    assert.deepEqual(reportCsp.console, [], 'no CSP message on the report\'s console');
    await reportPage.close();

    // --- another origin's page cannot frame the dashboard
    const other = http.createServer((req, res) => {
      res.writeHead(200, { 'Content-Type': 'text/html' });
      res.end(`<!doctype html><iframe id="f" src="${baseUrl}/" width="400" height="300"></iframe>`);
    });
    await new Promise((resolve) => other.listen(0, '127.0.0.1', resolve));
    try {
      const framer = await context.newPage();
      const blocked = [];
      framer.on('console', (msg) => {
        if (/frame-ancestors/.test(msg.text())) blocked.push(msg.text());
      });
      await framer.goto(`http://localhost:${other.address().port}/`);
      await framer.waitForTimeout(1000);
      const frame = framer.frames().find((f) => f !== framer.mainFrame());
      const framed = frame ? await frame.evaluate(() => !!window.__bead).catch(() => false) : false;
      assert.equal(framed, false, 'the dashboard did not load in the frame');
      assert.equal(blocked.length, 1, `chromium refused the frame for frame-ancestors: ${blocked.join('\n')}`);
      await framer.close();
    } finally {
      other.close();
    }
  } catch (err) {
    await page.screenshot({ path: artifact('security-headers-failure.png') }).catch(() => {});
    throw new Error(`${err.message}\nserver log:\n${server.log()}`, { cause: err });
  } finally {
    await context.close();
  }
});
