// The session page's "Patient screen" dialog, as a therapist uses it:
// - opened from the keyboard, it makes a patient screen: the 6-character code, the address (with
//   Copy) and a QR code of that address (read back from the canvas module by module and compared
//   with the library's own encoding of the address), how long the code is valid, and the screen
//   listed; the code is real (exchanged from here, once); closing keeps the screen and opening
//   again shows the same code; "Make a new code" makes another; "End screen" revokes it (the list
//   and the API agree); axe-core finds nothing serious with the dialog open (1440×900, 768×1024);
// - a session with 4 screens already says so in words, and the next code works once one ended;
// - the dialog's own E-STOP, and F9 with the dialog open, stop a running session; its screens end.
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/patient_screen_dialog.test.mjs
// Screenshots: patient-screen-dialog*.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import {
  WEB, startServer, launchBrowser, waitFor, waitState, hooks, logIn, apiAs, watchPage, axeViolations,
  horizontalOverflow, artifact,
} from './lib/harness.mjs';

const CODE = /^[ABCDEFGHJKMNPQRSTUVWXYZ23456789]{6}$/;
const { default: qrcode } = await import(pathToFileURL(path.resolve(WEB, 'node_modules/qrcode-generator/dist/qrcode.mjs')).href);

let server;
let browser;
let admin;
let patient;
let longPlan;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  patient = await admin.post('/api/patients', { display_name: 'Greta Lind', affected_side: 'right' });
  longPlan = (await admin.get('/api/demo-plan')).plan;
  for (const e of longPlan.exercises) e.repetitions = 6; // long enough to stay running
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

async function withPage(name, fn) {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  await context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: server.baseUrl });
  const page = await context.newPage();
  const watched = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await logIn(page, 'admin', server.adminPassword);
    await fn(page, watched);
    assert.deepEqual(watched.errors, [], 'no errors in the page');
    assert.deepEqual(watched.failed, [], 'no failed requests');
  } catch (err) {
    await page.screenshot({ path: artifact(`patient-screen-dialog-${name}-failure.png`) }).catch(() => {});
    err.message += `\n  screenshot: ${artifact(`patient-screen-dialog-${name}-failure.png`)}\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
}

async function openSession(page, pacing = 'realtime') {
  const s = await admin.post('/api/sessions', { patient_id: patient.id, plan: longPlan, pacing });
  await page.goto(`${server.baseUrl}/#/sessions/${s.id}`);
  await waitState(page, 'created');
  return s;
}

const displaysOf = async (id) => (await admin.get(`/api/sessions/${id}/displays`)).displays;

async function exchange(code) {
  const res = await fetch(`${server.baseUrl}/api/displays/exchange`, {
    method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ code }),
  });
  return { status: res.status, body: await res.json().catch(() => null) };
}

const codeShown = (page) => waitFor(page, 'a code in the patient screen dialog',
  (re) => new RegExp(re).test(document.querySelector('#psd-code')?.textContent || '') && !document.querySelector('#psd-join').hidden, CODE.source);

/** The QR code on the canvas, module by module (true = dark), read at each module's centre. */
async function qrOnCanvas(page) {
  return page.evaluate(() => {
    const c = document.querySelector('#psd-qr');
    const n = Number(c.dataset.modules);
    const margin = Number(c.dataset.margin);
    const cell = c.width / (n + 2 * margin);
    const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const dark = (x, y) => data[(Math.floor(y) * c.width + Math.floor(x)) * 4] < 128;
    const rows = [];
    for (let r = 0; r < n; r++) {
      const row = [];
      for (let col = 0; col < n; col++) row.push(dark((col + margin + 0.5) * cell, (r + margin + 0.5) * cell));
      rows.push(row);
    }
    let quietDark = 0; // the quiet zone around the code is white
    for (let x = 0; x < c.width; x += 1) if (dark(x, cell / 2) || dark(x, c.height - cell / 2)) quietDark++;
    const box = c.getBoundingClientRect();
    return { n, margin, width: c.width, cssWidth: box.width, rows, quietDark };
  });
}

function qrOf(text) {
  const qr = qrcode(0, 'M');
  qr.addData(text);
  qr.make();
  const n = qr.getModuleCount();
  return Array.from({ length: n }, (_, r) => Array.from({ length: n }, (__, c) => qr.isDark(r, c)));
}

async function assertQrOf(page, url) {
  const drawn = await qrOnCanvas(page);
  const want = qrOf(url);
  assert.equal(drawn.n, want.length, 'the QR code has the modules of the address');
  assert.ok(drawn.cssWidth >= 150, `the QR code is big enough to scan (${drawn.cssWidth} px)`);
  assert.equal(drawn.quietDark, 0, 'a white margin around the QR code');
  const wrong = drawn.rows.flatMap((row, r) => row.map((v, c) => (v === want[r][c] ? null : `${r},${c}`))).filter(Boolean);
  assert.deepEqual(wrong, [], 'every module of the QR code drawn as the library encodes the address');
  assert.ok(drawn.rows.flat().filter(Boolean).length > drawn.n, 'the QR code is drawn (dark modules)');
}

const statuses = (page) => page.$$eval('#psd-list li', (lis) => lis.map((li) => ({ id: li.dataset.displayId, status: li.dataset.status, text: li.textContent })));

test('the dialog: code, address, QR code, the screens listed; the code is real; closing keeps it; End screen revokes', { timeout: 120_000 }, async () => {
  await withPage('main', async (page) => {
    const s = await openSession(page);
    assert.equal(await page.isVisible('#patient-screen'), true, 'a "Patient screen" button on a created session');

    // From the keyboard: the button, Enter
    await page.focus('#patient-screen');
    await page.keyboard.press('Enter');
    await page.waitForSelector('#patient-screen-dialog', { state: 'visible' });
    assert.equal(await page.evaluate(() => !!document.activeElement?.closest('#patient-screen-dialog')), true, 'the focus is in the dialog');
    await codeShown(page);
    const code = await page.textContent('#psd-code');
    assert.match(code, CODE, 'the code: 6 characters of the alphabet');
    const url = await page.textContent('#psd-url');
    assert.equal(url, `${server.baseUrl}/patient?code=${code}`, 'the full address of the patient screen');
    assert.match(await page.textContent('#psd-expiry'), /Code valid for 10 minutes \(until \d{1,2}[:.]\d\d\b.*\), once\./);
    assert.match(await page.textContent('#psd-intro'), new RegExp(`${server.baseUrl}/patient`), 'where to type the code');
    assert.match(await page.textContent('[data-testid="psd-safety"]'), /E-STOP stays on your screen/);
    const codeSize = await page.$eval('#psd-code', (n) => parseFloat(getComputedStyle(n).fontSize));
    assert.ok(codeSize >= 40, `the code is big (${codeSize} px)`);
    await assertQrOf(page, url);

    let listed = await statuses(page);
    assert.equal(listed.length, 1, 'the new screen listed');
    assert.equal(listed[0].status, 'waiting');
    let api = await displaysOf(s.id);
    assert.equal(api.length, 1);
    assert.equal(api[0].id, listed[0].id, 'the listed screen is the server\u2019s');
    assert.equal(api[0].active, true);
    assert.equal(api[0].code_used, false);
    const first = api[0].id;

    assert.deepEqual(await axeViolations(page), [], 'no serious or critical accessibility violation with the dialog open');
    assert.deepEqual(await horizontalOverflow(page), [], 'nothing wider than the window');
    await page.screenshot({ path: artifact('patient-screen-dialog.png') });

    // Copy
    await page.click('#psd-copy');
    await waitFor(page, 'the copy confirmed', () => /copied/i.test(document.querySelector('#psd-copy-status').textContent));
    assert.equal(await page.evaluate(() => navigator.clipboard.readText()), url, 'the address on the clipboard');

    // Escape closes it; the screen stays; the focus goes back to the button
    await page.keyboard.press('Escape');
    await page.waitForSelector('#patient-screen-dialog', { state: 'hidden' });
    assert.equal(await page.evaluate(() => document.activeElement?.id), 'patient-screen', 'the focus back on the button');
    api = await displaysOf(s.id);
    assert.equal(api.length, 1, 'closing keeps the screen');
    assert.equal(api[0].active, true);

    // Opened again: the same code, no second screen
    await page.click('#patient-screen');
    await codeShown(page);
    assert.equal(await page.textContent('#psd-code'), code, 'the unused code shown again');
    assert.equal((await displaysOf(s.id)).length, 1, 'no new screen made for it');

    // The code is real: exchanged once, then refused
    const ex = await exchange(code.toLowerCase());
    assert.equal(ex.status, 200, `the code exchanged: ${JSON.stringify(ex.body)}`);
    assert.equal(ex.body.session_id, s.id);
    assert.equal(ex.body.display_id, first);
    assert.equal(ex.body.first_name, 'Greta');
    assert.equal((await exchange(code)).status, 404, 'a code works once');
    await waitFor(page, 'the screen listed as joined', () => document.querySelector('#psd-list li')?.dataset.status === 'joined');
    assert.equal(await page.isVisible('#psd-join'), false, 'the used code no longer shown');
    assert.match(await page.textContent('#psd-notice'), new RegExp(`Screen 1 has joined with the code ${code}`));

    // Another screen
    await page.click('#psd-new-code');
    await waitFor(page, 'a second code', (c) => /^[A-Z2-9]{6}$/.test(document.querySelector('#psd-code').textContent)
      && document.querySelector('#psd-code').textContent !== c && !document.querySelector('#psd-join').hidden, code);
    const code2 = await page.textContent('#psd-code');
    assert.match(code2, CODE);
    const url2 = await page.textContent('#psd-url');
    assert.equal(url2, `${server.baseUrl}/patient?code=${code2}`);
    await assertQrOf(page, url2);
    listed = await statuses(page);
    assert.deepEqual(listed.map((d) => d.status), ['joined', 'waiting']);

    // End screen 1: revoked, in the list and on the server
    await page.click(`#psd-list li[data-display-id="${first}"] [data-testid="psd-end"]`);
    await waitFor(page, 'screen 1 revoked in the list', (id) => document.querySelector(`#psd-list li[data-display-id="${id}"]`)?.dataset.status === 'revoked', first);
    listed = await statuses(page);
    assert.match(listed[0].text, /revoked/i, 'the list says revoked');
    assert.equal(await page.$(`#psd-list li[data-display-id="${first}"] button`), null, 'no End screen on an ended screen');
    assert.equal(await page.evaluate(() => !!document.activeElement?.closest('#patient-screen-dialog')), true, 'the focus stays in the dialog');
    assert.match(await page.textContent('#psd-notice'), /Screen 1 ended/);
    api = await displaysOf(s.id);
    const one = api.find((d) => d.id === first);
    assert.equal(one.revoked, true, 'the server says revoked');
    assert.equal(one.active, false);
    assert.equal(api.find((d) => d.id !== first).active, true, 'the other screen is still on');
    assert.equal(await page.isVisible('#psd-join'), true, 'screen 2\u2019s code still shown');

    // End screen 2, the one whose code is shown: the code goes
    const second = api.find((d) => d.id !== first).id;
    await page.click(`#psd-list li[data-display-id="${second}"] [data-testid="psd-end"]`);
    await waitFor(page, 'screen 2 revoked', (id) => document.querySelector(`#psd-list li[data-display-id="${id}"]`)?.dataset.status === 'revoked', second);
    assert.equal(await page.isVisible('#psd-join'), false, 'the ended screen\u2019s code no longer shown');
    assert.equal((await exchange(code2)).status, 404, 'and it no longer works');

    // A tablet: the dialog fits
    await page.setViewportSize({ width: 768, height: 1024 });
    await page.click('#psd-new-code');
    await codeShown(page);
    assert.deepEqual(await horizontalOverflow(page), [], 'nothing wider than a 768 px window');
    const box = await page.$eval('#patient-screen-dialog', (d) => { const r = d.getBoundingClientRect(); return { left: r.left, right: r.right }; });
    assert.ok(box.left >= 0 && box.right <= 768, `the dialog within the window (${box.left}–${box.right})`);
    assert.deepEqual(await axeViolations(page), [], 'no serious or critical accessibility violation at 768×1024');
    await page.screenshot({ path: artifact('patient-screen-dialog-768x1024.png') });
    await page.click('#psd-close');
    await page.waitForSelector('#patient-screen-dialog', { state: 'hidden' });
  });
});

test('4 screens at most, said in words; the dialog\u2019s E-STOP stops the session and its screens end', { timeout: 120_000 }, async () => {
  await withPage('limit', async (page) => {
    const s = await openSession(page);
    for (let i = 0; i < 4; i++) await admin.post(`/api/sessions/${s.id}/displays`);
    await page.click('#patient-screen');
    await waitFor(page, 'the refusal in words', () => !document.querySelector('#psd-error').hidden);
    assert.match(await page.textContent('#psd-error'), /4 patient screens already.*End one of them/);
    assert.equal(await page.isVisible('#psd-join'), false, 'no code');
    await waitFor(page, 'the 4 screens listed', () => document.querySelectorAll('#psd-list li[data-status="waiting"]').length === 4);
    await page.screenshot({ path: artifact('patient-screen-dialog-limit.png') });

    // End one; a new code then works
    await page.click('#psd-list li:first-child [data-testid="psd-end"]');
    await waitFor(page, 'one ended', () => document.querySelector('#psd-list li:first-child')?.dataset.status === 'revoked');
    await page.click('#psd-new-code');
    await codeShown(page);
    assert.equal(await page.isVisible('#psd-error'), false, 'the error gone');
    const code = await page.textContent('#psd-code');

    // Running: the dialog covers the session bar, so it has an E-STOP of its own
    assert.equal(await page.isVisible('#psd-estop'), false, 'no E-STOP before the session runs');
    await admin.post(`/api/sessions/${s.id}/start`);
    await waitState(page, 'running');
    await page.waitForSelector('#psd-estop', { state: 'visible' });
    await page.click('#psd-estop');
    await waitState(page, 'aborted', 3000);
    assert.equal((await hooks(page)).estopRequests, 1, 'one E-STOP sent');
    await waitFor(page, 'the ended session said in the dialog', () => /session has ended/.test(document.querySelector('#psd-notice').textContent));
    await waitFor(page, 'every screen ended', () => [...document.querySelectorAll('#psd-list li')].every((li) => ['ended', 'revoked'].includes(li.dataset.status)));
    assert.equal(await page.isVisible('#psd-join'), false, 'no code for an ended session');
    assert.equal(await page.isVisible('#psd-new-code'), false, 'no new code for an ended session');
    assert.equal(await page.isVisible('#psd-estop'), false);
    assert.equal((await exchange(code)).status, 404, 'the code of an ended session works no more');
    await page.screenshot({ path: artifact('patient-screen-dialog-ended.png') });
    await page.click('#psd-close');
    assert.equal(await page.isVisible('#patient-screen'), false, 'no Patient screen button on an ended session');
  });
});

test('F9 with the dialog open stops the session', { timeout: 60_000 }, async () => {
  await withPage('f9', async (page) => {
    const s = await openSession(page);
    await admin.post(`/api/sessions/${s.id}/start`);
    await waitState(page, 'running');
    await page.click('#patient-screen');
    await codeShown(page);
    await page.focus('#psd-copy');
    await page.keyboard.press('F9');
    await waitState(page, 'aborted', 3000);
    assert.equal((await hooks(page)).estopRequests, 1);
  });
});
