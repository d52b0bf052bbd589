// The therapist's whole workflow in the browser (issue 9), against the real server and database:
// log in as a therapist, create, search and edit patients, build a plan with every exercise
// kind in the plan builder (with a field error from the server beside its field), preview it
// (3D, top and side views, planned speed), save it, run it in realtime and watch the live view
// (3D scene, plots, the ball of the intercept), E-STOP from the keyboard (F9), review a trial against
// its plan and minimum-jerk fit, download every export, see the progress charts, disable a
// patient; screenshots of each page at 1440×900, 1280×800 and a tablet's 768×1024.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';

import { startServer, launchBrowser, waitFor, waitState, hooks, logIn, apiAs, watchPage, artifact } from './lib/harness.mjs';

let server;
let browser;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  await admin.addUser('thera', 'therapist', 'therapist-password-1');
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

const card = (page, i) => page.locator('[data-testid="pb-exercise"]').nth(i);
const field = (page, path) => page.locator(`[data-field="${path}"]`);

async function addExercise(page, kind) {
  await page.selectOption('[data-testid="pb-add-kind"]', kind);
  await page.click('[data-testid="pb-add"]');
}

const planJson = async (page) => JSON.parse(await page.inputValue('#plan-json'));

/** Waits for the server's preview of the plan now in the builder. */
async function previewed(page, what, movements) {
  await waitFor(page, `the preview of ${what}`, (n) => window.__bead.planPreviewError === null
    && window.__bead.planMovements === n && window.__bead.planFieldError === null, movements, 10_000);
}

/** No horizontal scrolling: the page fits the window's width. */
async function fitsWidth(page, what) {
  const { scroll, inner } = await page.evaluate(() => ({ scroll: document.documentElement.scrollWidth, inner: window.innerWidth }));
  assert.ok(scroll <= inner + 1, `${what}: the page is ${scroll} px wide in a ${inner} px window`);
}

test('workflow: patients, plan builder with every kind, realtime run, keyboard E-STOP, review, exports, progress', { timeout: 240_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 }, acceptDownloads: true });
  const page = await context.newPage();
  const watched = watchPage(page);
  page.on('dialog', (d) => d.accept());
  try {
    await page.goto(`${server.baseUrl}/`);
    await waitFor(page, 'the dashboard to load', () => window.__bead?.ready === true);
    await logIn(page, 'thera', 'therapist-password-1');
    assert.equal(await page.textContent('#user-role'), 'therapist');

    // --- patients: create two, search, edit one
    for (const [name, year, notes] of [['W-001', '1961', 'left MCA'], ['W-002', '1970', 'right hemiparesis']]) {
      await page.click('#new-patient');
      await page.waitForSelector('#patient-form', { state: 'visible' });
      await page.fill('#pf-display-name', name);
      await page.fill('#pf-birth-year', year);
      await page.fill('#pf-notes', notes);
      await page.click('#pf-submit');
      await waitFor(page, `the page of ${name}`, (n) => document.querySelector('#patient-name')?.textContent === n, name);
    }
    await waitFor(page, 'both patients listed', () => window.__bead.patientsListed === 2);
    await page.fill('#patient-search', 'hemip');
    await waitFor(page, 'the search to find W-002 by its notes', () => window.__bead.patientsListed === 1
      && document.querySelector('#patient-list .pl-name')?.textContent === 'W-002');
    await page.fill('#patient-search', 'zzz-nobody');
    await waitFor(page, 'no match', () => window.__bead.patientsListed === 0 && !document.querySelector('#patient-list-empty').hidden);
    await page.fill('#patient-search', '');
    await waitFor(page, 'both back', () => window.__bead.patientsListed === 2);
    await page.click('#patient-list a:has-text("W-001")');
    await waitFor(page, 'W-001', () => document.querySelector('#patient-name')?.textContent === 'W-001');
    const patientUrl = page.url();
    await page.click('#edit-patient');
    await waitFor(page, 'the edit form filled in', () => document.querySelector('#pf-display-name')?.value === 'W-001'
      && document.querySelector('#pf-birth-year')?.value === '1961');
    await page.fill('#pf-birth-year', '1890');
    await page.click('#pf-submit');
    await waitFor(page, 'the server error beside birth_year', () => {
      const e = document.querySelector('[data-error-for="birth_year"]');
      return e && !e.hidden && /birth_year/.test(e.textContent);
    });
    await page.fill('#pf-birth-year', '1962');
    await page.fill('#pf-notes', 'left MCA; edited in the browser');
    await page.selectOption('#pf-affected-side', 'left');
    await page.click('#pf-submit');
    await waitFor(page, 'the edited patient', () => /edited in the browser/.test(document.querySelector('#patient-notes')?.textContent || '')
      && /born 1962/.test(document.querySelector('#patient-details')?.textContent || ''));

    // --- the plan builder: the demo plan, then one exercise of every other kind
    await page.click('#new-session');
    await previewed(page, 'the demo plan', 8);
    await page.fill(`[data-field="plan.exercises[0].repetitions"] input`, '1');
    await previewed(page, 'one repetition of the demo plan', 4);
    for (const kind of ['up_and_over', 'superposition', 'intercept', 'fork']) await addExercise(page, kind);
    await previewed(page, 'every kind (and the three moves between exercises)', 11);
    // the fork: active-assisted; the limp simulated patient never pushes, so the robot waits for
    // the patient for initiation_timeout_s (12 s here): the time the test E-STOPs in
    assert.equal(await card(page, 4).locator('[data-testid="pb-mode"]').inputValue(), 'active_assisted', 'a fork starts active-assisted');
    await field(page, 'plan.exercises[4].initiation_timeout_s').locator('input').fill('12');
    // the up-and-over's lift height beyond its range (typed in cm): the server's range beside
    // that field, in cm and with the field's label
    await field(page, 'plan.exercises[1].height_m').locator('input').fill('50');
    await waitFor(page, 'the server error beside height_m', () => {
      const e = document.querySelector('[data-field="plan.exercises[1].height_m"] .field-error');
      return e && !e.hidden && /^Lift height must be between 1 and 30 cm/.test(e.textContent) && window.__bead.planFieldError === 'plan.exercises[1].height_m';
    });
    await field(page, 'plan.exercises[1].height_m').locator('input').fill('8');
    await previewed(page, 'every kind, fixed', 11);
    // reorder: the fork up one place and back
    await card(page, 4).getByRole('button', { name: /Move up/ }).click();
    assert.deepEqual((await planJson(page)).exercises.map((e) => e.kind),
      ['point_to_point', 'up_and_over', 'superposition', 'fork', 'intercept'], 'moved up');
    await card(page, 3).getByRole('button', { name: /Move down/ }).click();
    const plan = await planJson(page);
    assert.deepEqual(plan.exercises.map((e) => e.kind), ['point_to_point', 'up_and_over', 'superposition', 'intercept', 'fork']);
    assert.equal(plan.exercises[4].initiation_timeout_s, 12);
    await previewed(page, 'the final plan', 11);
    await waitFor(page, 'the 3D preview drawn', () => window.__bead.planSceneRenders > 0 && window.__bead.planSpeedPoints > 100);
    assert.equal(await page.locator('#plan-3d canvas').count(), 1, 'three.js drew into the preview');
    await page.screenshot({ path: artifact('workflow-plan-builder.png'), fullPage: true });

    // --- save the plan, load it back (a copy), and create the session from the saved plan
    await page.fill('#plan-name', 'Every kind');
    await page.click('#save-plan');
    await waitFor(page, 'the saved plan in the list', () => window.__bead.savedPlans === 1
      && /Saved as/.test(document.querySelector('#save-plan-status').textContent));
    await page.fill(`[data-field="plan.exercises[0].rest_s"] input`, '0.3');
    await page.selectOption('#saved-plan-select', { index: 1 });
    assert.match(await page.$eval('#saved-plan-select', (s) => s.selectedOptions[0].textContent), /^Every kind \(11 movements\)/);
    await page.click('#load-plan');
    assert.equal((await planJson(page)).exercises[0].rest_s, 0.5, 'loading the saved plan (its normal form) replaces the edit');
    await page.selectOption('#pacing', 'realtime');
    await page.click('#create-session');
    await waitFor(page, 'the new session', () => window.__bead.route === 'session' && document.querySelector('#state')?.dataset.state === 'created');
    const sessionUrl = page.url();

    // --- run it in realtime and watch the live view
    await page.click('#start');
    await waitState(page, 'running');
    await waitFor(page, 'the live link', () => window.__bead.socket === 'live');
    await waitFor(page, 'the 3D scene and plots updating', () => window.__bead.sceneRenders > 20 && window.__bead.trailPoints > 20
      && window.__bead.plotUpdates > 10, null, 10_000);
    assert.equal(await page.locator('#live-3d canvas').count(), 1, 'three.js drew the live scene');
    assert.match(await page.textContent('#current-exercise'), /1\/5 Point to point · Passive/);
    const r0 = (await hooks(page)).sceneRenders;
    await page.waitForTimeout(1000);
    const h1 = await hooks(page);
    // (loose bounds: CI machines are shared, and chromium draws WebGL on the CPU here)
    assert.ok(h1.sceneRenders - r0 >= 10, `the 3D scene redraws with the telemetry (${h1.sceneRenders - r0} renders in 1 s)`);
    assert.ok(h1.fps >= 5, `the page keeps drawing (${h1.fps} frames per second; the soak test measures it)`);
    await page.screenshot({ path: artifact('workflow-live.png') });
    // the intercept: its ball flies in the live view (it is in the air for about half a second)
    await waitFor(page, 'the intercept trial with its ball', () => Array.isArray(window.__bead.ball)
      && /4\/5 Intercept/.test(document.querySelector('#current-exercise').textContent), null, 60_000);
    const ballA = (await hooks(page)).ball;
    await page.waitForTimeout(100);
    const ballB = (await hooks(page)).ball;
    assert.ok(ballB && Math.hypot(ballB[0] - ballA[0], ballB[1] - ballA[1], ballB[2] - ballA[2]) > 0.01, `the ball moves: ${ballA} → ${ballB}`);
    await page.screenshot({ path: artifact('workflow-live-intercept.png') });

    // --- E-STOP from the keyboard (F9), with the focus on a form control, while the robot
    // waits for the patient to choose a fork target
    await waitFor(page, 'the fork', () => /5\/5 Fork/.test(document.querySelector('#current-exercise').textContent), null, 20_000);
    await page.screenshot({ path: artifact('workflow-live-fork.png') });
    await page.focus('#pause');
    await page.keyboard.press('F9');
    await waitState(page, 'aborted', 3000);
    assert.equal((await hooks(page)).estopRequests, 1);

    // --- review: the trials, one trial's path against its plan and minimum-jerk fit
    await waitFor(page, 'the stored trials', () => document.querySelectorAll('#trials-body tr').length >= 10, null, 10_000);
    await page.click('#trials-body tr[data-trial-index="0"]');
    await waitFor(page, 'the trial review', () => window.__bead.reviewTrial === 0 && window.__bead.reviewPoints > 50);
    assert.match(await page.textContent('#review-summary'), /minimum-jerk fit residual [\d.]+ cm²/);
    assert.equal(await page.locator('#review-speed .u-over').count(), 1, 'the speed of the trial is plotted');
    await page.keyboard.press('Tab'); // keyboard: a trial row opens with Enter
    await page.focus('#trials-body tr[data-trial-index="4"]');
    await page.keyboard.press('Enter');
    await waitFor(page, 'the review of trial 5 (up and over)', () => window.__bead.reviewTrial === 4);
    assert.match(await page.textContent('#review-title'), /^Trial 5: up_and_over/);
    await page.screenshot({ path: artifact('workflow-review.png'), fullPage: true });

    // --- every export downloads
    const downloads = { '#telemetry-csv': /^t_s,x_m/, '#trials-csv': /^index,exercise,/, '#export-json': /^\{"format":"bead-session-export"/, '#report-pdf': /^%PDF-/ };
    // The PDF link says it is being made while the server prints it.
    await page.evaluate(() => {
      const link = document.querySelector('#report-pdf');
      new MutationObserver(() => { if (/Making the PDF/.test(link.textContent)) window.__pdfProgressShown = true; })
        .observe(link, { childList: true, characterData: true, subtree: true });
    });
    for (const [sel, start] of Object.entries(downloads)) {
      const [download] = await Promise.all([page.waitForEvent('download', { timeout: 60_000 }), page.click(sel)]);
      const file = artifact(`workflow-${download.suggestedFilename()}`);
      await download.saveAs(file);
      const head = fs.readFileSync(file).subarray(0, 40).toString('latin1');
      assert.match(head, start, `${sel} downloads ${download.suggestedFilename()}`);
    }
    assert.equal(await page.evaluate(() => window.__pdfProgressShown === true), true, 'the PDF link said "Making the PDF…" while it was made');
    assert.equal(await page.textContent('#report-pdf'), 'Report (PDF)', 'and its label is back after');
    const [report] = await Promise.all([context.waitForEvent('page'), page.click('#report-html')]);
    await report.waitForLoadState();
    assert.match(await report.title(), /Session/, 'the HTML report opens in a new tab');
    await report.screenshot({ path: artifact('workflow-report.png') });
    await report.close();

    // --- the patient's page: the session, progress charts; then other window sizes
    await page.goto(patientUrl);
    await waitFor(page, 'the progress charts', () => window.__bead.progressCharts >= 3);
    assert.match(await page.textContent('#sessions-body'), /Every kind/, 'the session names its saved plan');
    await page.screenshot({ path: artifact('workflow-patient.png'), fullPage: true });
    for (const [w, h] of [[1280, 800], [768, 1024]]) {
      await page.setViewportSize({ width: w, height: h });
      await page.goto(sessionUrl);
      await waitFor(page, 'the session page', () => window.__bead.route === 'session' && document.querySelector('#state')?.dataset.state === 'aborted');
      await page.waitForTimeout(300);
      await fitsWidth(page, `the session page at ${w}×${h}`);
      assert.ok(await page.isVisible('#estop'), `the E-STOP is on screen at ${w}×${h}`);
      await page.screenshot({ path: artifact(`workflow-session-${w}x${h}.png`) });
      await page.goto(patientUrl);
      await waitFor(page, 'the patient page', () => window.__bead.route === 'patient' && window.__bead.progressCharts >= 3);
      await fitsWidth(page, `the patient page at ${w}×${h}`);
      await page.screenshot({ path: artifact(`workflow-patient-${w}x${h}.png`) });
    }
    await page.setViewportSize({ width: 1440, height: 900 });

    // --- disable W-002: hidden from the list, shown with "Show disabled", no new sessions
    await page.click('#patient-list a:has-text("W-002")');
    await waitFor(page, 'W-002', () => document.querySelector('#patient-name')?.textContent === 'W-002');
    await page.click('#toggle-patient');
    await waitFor(page, 'W-002 disabled', () => !document.querySelector('#patient-disabled-badge').hidden
      && document.querySelector('#new-session').hidden && window.__bead.patientsListed === 1);
    await page.check('#show-disabled');
    await waitFor(page, 'the disabled patient listed on request', () => window.__bead.patientsListed === 2
      && /disabled/.test(document.querySelector('#patient-list').textContent));
    await page.click('#toggle-patient');
    await waitFor(page, 'W-002 enabled again', () => document.querySelector('#patient-disabled-badge').hidden
      && !document.querySelector('#new-session').hidden);

    assert.deepEqual(watched.failed, [], 'no failed static requests or server errors');
    assert.deepEqual(watched.errors, [], 'no errors in the page');
  } catch (err) {
    await page.screenshot({ path: artifact('workflow-failure.png'), fullPage: true }).catch(() => {});
    err.message += `\n  screenshot: ${artifact('workflow-failure.png')}\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
});
