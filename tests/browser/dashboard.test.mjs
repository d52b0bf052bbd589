// Browser test of the dashboard against the real server.
//   BEAD_BIN=build/bead BEAD_WEB=web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/dashboard.test.mjs
// Starts `bead serve` on a free loopback port with a fresh database, drives Debian's chromium
// through playwright-core (from web/node_modules), and walks a therapist's path: create a
// patient (with a server field error first), plan a session from the demo plan (with a 422 first),
// start it, watch the live views, pause, resume, E-STOP; then two more sessions stopped with the
// F9 key, from the focused Pause button and from the search box (safety_edges.test.mjs: Space
// and Escape keep their own meaning). Screenshots go to $BEAD_ARTIFACTS (dashboard.png, dashboard-running.png, and
// dashboard-failure.png when a step fails).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer, launchBrowser, waitFor, waitState, hooks, logIn, watchPage, artifact } from './lib/harness.mjs';

let server;
let baseUrl;
let adminPassword;
let browser;

before(async () => {
  server = await startServer();
  ({ baseUrl, adminPassword } = server);
  browser = await launchBrowser();
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

async function createSessionFromDemo(page, patientUrl) {
  await page.goto(patientUrl);
  await page.click('#new-session');
  await waitFor(page, 'the demo plan in #plan-json', () => /point_to_point/.test(document.querySelector('#plan-json')?.value || ''));
  await page.click('#create-session');
  await waitFor(page, 'the session view', () => /^#\/sessions\/\d+$/.test(location.hash) && window.__bead?.route === 'session'
    && document.querySelector('#state')?.dataset.state === 'created');
}

test('dashboard: patient, session from the demo plan, live view, pause, resume, E-STOP', { timeout: 90_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const { errors: pageErrors, failed: failedRequests } = watchPage(page);

  try {
    await page.goto(`${baseUrl}/`);
    await waitFor(page, 'the dashboard to load (window.__bead.ready)', () => window.__bead?.ready === true);

    // --- the login page first; a wrong password is refused with the server's message
    assert.equal(await hooks(page).then((h) => h.route), 'login', 'not logged in: the login page');
    assert.equal(await page.isVisible('#patient-list'), false, 'no patient list before the login');
    await page.fill('#login-username', 'admin');
    await page.fill('#login-password', 'not-the-password');
    await page.click('#login-submit');
    await waitFor(page, 'the login error', () => /wrong username or password/.test(document.querySelector('[data-testid="login-error"]')?.textContent || ''));
    await page.screenshot({ path: artifact('dashboard-login.png') });
    await logIn(page, 'admin', adminPassword);
    assert.equal(await page.textContent('#user-name'), 'admin', 'the user name is shown');
    assert.equal(await page.textContent('#user-role'), 'admin', 'and the role');

    // --- a patient; the server's field error is shown next to its field first
    await page.click('#new-patient');
    await page.waitForSelector('#patient-form', { state: 'visible' });
    await page.click('#pf-submit');
    await waitFor(page, 'the server error next to display_name', () => {
      const e = document.querySelector('[data-error-for="display_name"]');
      return e && !e.hidden && e.textContent.trim().length > 0;
    });
    await page.fill('#pf-display-name', 'P-014');
    await page.fill('#pf-birth-year', '1958');
    await page.selectOption('#pf-affected-side', 'left');
    await page.fill('#pf-notes', 'MCA stroke; browser test');
    await page.click('#pf-submit');
    await waitFor(page, 'the new patient page', () => /^#\/patients\/\d+$/.test(location.hash)
      && document.querySelector('#patient-name')?.textContent === 'P-014');
    const patientUrl = page.url();
    assert.equal(await page.locator('#patient-list [data-testid="patient-item"]').count(), 1, 'the patient list shows the new patient');

    // --- a session: a plan with a point outside the workspace gets a 422 shown at the plan
    await page.click('#new-session');
    await waitFor(page, 'the demo plan in #plan-json', () => /point_to_point/.test(document.querySelector('#plan-json')?.value || ''));
    assert.equal(await page.inputValue('#pacing'), 'realtime', 'pacing defaults to realtime');
    const demoPlan = JSON.parse(await page.inputValue('#plan-json'));
    // The engine samples the planned movements: paths and the planned speed profile.
    await waitFor(page, 'the server preview of the demo plan', () => window.__bead.planPreviews >= 1
      && window.__bead.planSpeedPoints > 100 && window.__bead.planPreviewError === null);
    // The plan as JSON (the builder's other face): a time map the mode cannot take is named by
    // the server's preview, beside the builder's time-map field.
    await page.click('#plan-json-box summary');
    const steep = structuredClone(demoPlan);
    steep.exercises[0].time_map = { kind: 'quadratic', b_per_s: 5 };
    await page.fill('#plan-json', JSON.stringify(steep, null, 2));
    await waitFor(page, 'the preview naming the time map field', () => {
      const s = document.querySelector('#plan-summary');
      const slot = document.querySelector('[data-field="plan.exercises[0].time_map"] .field-error');
      return /b_per_s: 5 is outside \[0, 2\.66/.test(s?.textContent || '') && s.classList.contains('bad')
        && slot && !slot.hidden && /b_per_s/.test(slot.textContent);
    });
    const bad = structuredClone(demoPlan);
    bad.exercises[0].targets[1] = [0.9, 0, 0];
    await page.fill('#plan-json', JSON.stringify(bad, null, 2));
    await page.click('#create-session');
    await waitFor(page, 'the 422 for the target outside the workspace, beside that target', () => {
      const e = document.querySelector('[data-field="plan.exercises[0].targets[1]"] .field-error');
      return e && !e.hidden && e.textContent.length > 10;
    });
    assert.match(page.url(), /new-session$/, 'a rejected plan stays on the form');
    await page.click('#reset-plan');
    await waitFor(page, 'the demo plan back in #plan-json', (t) => {
      try { return JSON.stringify(JSON.parse(document.querySelector('#plan-json').value)) === t; } catch { return false; }
    }, JSON.stringify(demoPlan));
    await page.selectOption('#pacing', 'realtime');
    await page.click('#create-session');
    await waitFor(page, 'the session view of the new session', () => /^#\/sessions\/\d+$/.test(location.hash)
      && window.__bead?.route === 'session' && document.querySelector('#state')?.dataset.state === 'created');

    assert.equal(await page.isEnabled('#start'), true, 'Start is enabled for a created session');
    assert.equal(await page.isEnabled('#pause'), false, 'Pause is disabled before the start');
    assert.equal(await page.isVisible('#estop'), true, 'the E-STOP is visible');
    assert.match(await page.textContent('#estop'), /F9/, 'the E-STOP names its keyboard shortcut');

    // --- start and watch the live views
    await page.click('#start');
    await waitState(page, 'running');
    assert.equal(await page.isEnabled('#estop'), true, 'the E-STOP is enabled while running');
    await waitFor(page, 'the socket to be live', () => window.__bead?.socket === 'live');
    await waitFor(page, 'the speed plot to be fed telemetry (window.__bead.speedSamples > 40)',
      () => window.__bead?.speedSamples > 40 && window.__bead?.plotPoints > 40 && window.__bead?.plotUpdates >= 3);
    const p1 = (await hooks(page)).plotUpdates;
    await waitFor(page, 'the speed plot to keep updating', (n) => window.__bead.plotUpdates > n + 5, p1);
    // uPlot's own data agrees with the hook
    const uplotLen = await page.evaluate(() => document.querySelectorAll('#speed-plot .u-over').length);
    assert.equal(uplotLen, 1, 'uPlot rendered into #speed-plot');

    await waitFor(page, 'a drawn hand position (window.__bead.hand)', () => window.__bead?.hand?.top);
    const hand0 = (await hooks(page)).hand;
    await waitFor(page, 'the hand to move up or down the top-view canvas (along x) by 15 px', (h0) => {
      const h = window.__bead.hand;
      return h && Math.abs(h.top.py - h0.top.py) > 15;
    }, hand0, 8000);
    const hand1 = (await hooks(page)).hand;
    // (which way it went depends on when the first drawn hand was caught on a loaded machine)
    assert.ok(Math.abs(hand1.x - hand0.x) > 0.005, `the hand moves along x: ${hand0.x} → ${hand1.x}`);
    assert.equal(Math.sign(hand1.top.py - hand0.top.py), -Math.sign(hand1.x - hand0.x), 'forward (+x) is up on the top view');
    assert.match(await page.textContent('#force'), /N$/, 'the force magnitude is shown');
    assert.match(await page.textContent('#trial-counter'), /of 8/, 'trial n of N is shown');

    await waitFor(page, 'the first trial row from a trial frame', () => document.querySelectorAll('#trials-body tr').length >= 1, null, 8000);
    const row = await page.textContent('#trials-body tr');
    assert.match(row, /\d\.\d/, `the trial row shows numbers: ${row}`);
    await page.screenshot({ path: artifact('dashboard-running.png') });

    // --- pause: the state shows "paused" and, once the bead has eased to a standstill (0.3 s,
    // docs/api.md), the hand holds still
    await page.click('#pause');
    await waitState(page, 'paused');
    assert.equal(await page.isEnabled('#resume'), true, 'Resume is enabled while paused');
    assert.equal(await page.isEnabled('#pause'), false, 'Pause is disabled while paused');
    assert.equal(await page.isEnabled('#estop'), true, 'the E-STOP is enabled while paused');
    await page.waitForTimeout(500);
    const hp = (await hooks(page)).hand;
    await page.waitForTimeout(600);
    const hp2 = (await hooks(page)).hand;
    const held = Math.hypot(hp2.x - hp.x, hp2.y - hp.y, hp2.z - hp.z);
    assert.ok(held < 0.002, `the hand holds still while paused (moved ${(held * 1000).toFixed(1)} mm)`);

    // --- resume: telemetry flows again
    await page.click('#resume');
    await waitState(page, 'running');
    const s1 = (await hooks(page)).speedSamples;
    await waitFor(page, 'telemetry after the resume', (n) => window.__bead.speedSamples > n + 20, s1);

    // --- E-STOP button
    await page.click('#estop');
    await waitState(page, 'aborted', 5000);
    assert.equal(await page.isEnabled('#resume'), false, 'no Resume after an E-STOP');
    assert.equal(await page.isEnabled('#start'), false, 'no Start after an E-STOP');
    const csv = page.locator('#telemetry-csv');
    await csv.waitFor({ state: 'visible', timeout: 5000 });
    const href = await csv.getAttribute('href');
    assert.match(href, /\/api\/sessions\/\d+\/telemetry\?format=csv$/, 'the CSV link points at the telemetry export');
    const res = await page.request.get(new URL(href, baseUrl).href);
    assert.equal(res.status(), 200, 'the telemetry CSV downloads');
    assert.match(res.headers()['content-type'] || '', /text\/csv/, 'the telemetry is text/csv');
    assert.match((await res.text()).split('\n')[0], /^t_s,x_m,y_m,z_m/, 'the CSV has its header row');
    // Every export and report link of the ended session downloads what it says.
    for (const [sel, type, start] of [['#trials-csv', /text\/csv/, /^index,exercise,/],
      ['#export-json', /application\/json/, /^\{"format":"bead-session-export"/],
      ['#report-html', /text\/html/, /^<!DOCTYPE html>/], ['#report-pdf', /application\/pdf/, /^%PDF-/]]) {
      const link = page.locator(sel);
      assert.equal(await link.isVisible(), true, `${sel} is shown after the end`);
      const r = await page.request.get(new URL(await link.getAttribute('href'), baseUrl).href);
      assert.equal(r.status(), 200, `${sel} downloads`);
      assert.match(r.headers()['content-type'] || '', type, `${sel} content type`);
      assert.match((await r.body()).subarray(0, 40).toString('latin1'), start, `${sel} content`);
    }
    await waitFor(page, 'the trials table after the end', () => document.querySelectorAll('#trials-body tr').length >= 1);
    await page.waitForTimeout(300); // let the last frame draw
    await page.screenshot({ path: artifact('dashboard.png'), fullPage: true });

    // --- two more sessions, stopped with the keyboard shortcut while the Pause button or the
    // search box has focus: the key triggers the E-STOP and does nothing else.
    for (const focus of ['#pause', '#patient-search']) {
      await createSessionFromDemo(page, patientUrl);
      await page.click('#start');
      await waitState(page, 'running');
      await waitFor(page, `telemetry before the F9 E-STOP from ${focus}`, () => window.__bead?.speedSamples > 10);
      await page.focus(focus);
      const key = `F9 from ${focus}`;
      await page.keyboard.press('F9');
      await waitState(page, 'aborted', 5000);
      await page.waitForTimeout(200);
      assert.equal(await page.isHidden('#command-error'), true,
        `${key} sent only the E-STOP (command error: ${await page.textContent('#command-error')})`);
    }

    // the patient's sessions list shows all three, aborted
    await page.goto(patientUrl);
    await waitFor(page, 'three sessions in the patient\u2019s list', () => document.querySelectorAll('#sessions-body tr').length === 3);
    const states = await page.$$eval('#sessions-body .badge', (b) => b.map((x) => x.dataset.state));
    assert.deepEqual(states, ['aborted', 'aborted', 'aborted'], 'all sessions are listed as aborted');
    const report = page.locator('#patient-report');
    assert.equal(await report.isVisible(), true, 'the patient page links the progress report');
    const reportRes = await page.request.get(new URL(await report.getAttribute('href'), baseUrl).href);
    assert.equal(reportRes.status(), 200, 'the progress report opens');
    assert.match(await reportRes.text(), /Progress report/, 'the progress report is the patient\u2019s');

    assert.deepEqual(failedRequests, [], 'no failed static requests or server errors');
    assert.deepEqual(pageErrors, [], 'no errors in the page');
  } catch (err) {
    await page.screenshot({ path: artifact('dashboard-failure.png'), fullPage: true }).catch(() => {});
    err.message += `\n  screenshot: ${artifact('dashboard-failure.png')}\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
});
