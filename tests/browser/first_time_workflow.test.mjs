// A new therapist's first session, scripted as they would do it in the dashboard: log in, create
// a patient, build a plan in the plan builder (no JSON), create and start a session (fast
// pacing), review a trial and open the session report. Each step checks that its page is
// reached and shows what it should; the test counts the user's actions and measures the wall
// time, prints them on one line and writes them to first_time_workflow.json, with a screenshot
// of every step (first-time-N-step.png), in BEAD_ARTIFACTS. Timing is reported, not asserted.
//
// What counts as one action: a click (a button, link, table row or the plan preview's canvas),
// typing into one field (whatever its number of key presses; the key presses are counted
// apart), or choosing an option in a select. Waiting for the page is not an action.
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/first_time_workflow.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';

import { startServer, launchBrowser, waitFor, waitState, logIn, apiAs, watchPage, artifact } from './lib/harness.mjs';

let server;
let browser;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  // The therapist's account is the administrator's work, not part of the workflow.
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  await admin.addUser('newcomer', 'therapist', 'first-day-password-1');
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

/**
 * The user's actions and the steps, with the wall time each step ended at; the time taken by the
 * test's own screenshots is kept apart (shots_s) and left out of the step times.
 */
function recorder() {
  const t0 = performance.now();
  const actions = [];
  const steps = [];
  let shots = 0;
  const since = () => Number(((performance.now() - t0 - shots) / 1000).toFixed(2));
  return {
    actions, steps, since, shots_s: () => Number((shots / 1000).toFixed(2)),
    click: async (page, selector, what, options) => { actions.push({ kind: 'click', what }); await page.click(selector, options); },
    type: async (page, selector, text, what) => {
      actions.push({ kind: 'type', what, keys: text.length });
      await page.fill(selector, text); // (a field with a value is replaced, as select-all and typing would)
    },
    choose: async (page, selector, value, what) => { actions.push({ kind: 'choose', what }); await page.selectOption(selector, value); },
    step: async (page, name, shot = page) => {
      const file = `first-time-${steps.length + 1}-${name}.png`;
      steps.push({ step: name, ended_s: since(), actions: actions.length, screenshot: file });
      const t = performance.now();
      await shot.screenshot({ path: artifact(file), fullPage: shot === page });
      shots += performance.now() - t;
    },
  };
}

test('a first-time therapist: login, patient, plan in the builder, fast session, trial review, report', { timeout: 180_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  fs.rmSync(artifact('first-time-failure.png'), { force: true });
  const r = recorder();
  try {
    // --- log in (logIn's fields and button, counted as the user's)
    await page.goto(`${server.baseUrl}/`);
    await waitFor(page, 'the login page', () => window.__bead?.ready === true && window.__bead.route === 'login');
    await page.waitForSelector('#login-form', { state: 'visible' });
    await r.type(page, '#login-username', 'newcomer', 'username');
    await r.type(page, '#login-password', 'first-day-password-1', 'password');
    await r.click(page, '#login-submit', 'Log in');
    await waitFor(page, 'the dashboard as newcomer', () => window.__bead.user === 'newcomer' && window.__bead.route === 'welcome');
    assert.equal(await page.evaluate(() => window.__bead.patientsListed), 0, 'a new therapist has no patients');
    await r.step(page, 'logged-in');

    // --- create a patient: the form's one required field
    await r.click(page, '#new-patient', 'New patient');
    await page.waitForSelector('#patient-form', { state: 'visible' });
    await r.type(page, '#pf-display-name', 'First Patient', 'patient name');
    await r.click(page, '#pf-submit', 'Save patient');
    await waitFor(page, 'the new patient\u2019s page', () => window.__bead.route === 'patient'
      && document.querySelector('#patient-name')?.textContent === 'First Patient' && window.__bead.patientsListed === 1);
    assert.ok(await page.isVisible('#new-session'), 'the patient page offers a new session');
    await r.step(page, 'patient');

    // --- build the plan in the builder: the demo reach, one repetition, its first target placed
    // by a click on the top view, and a reach over an obstacle added
    await r.click(page, '#new-session', 'New session');
    await waitFor(page, 'the builder with the demo plan previewed', () => window.__bead.route === 'new-session'
      && window.__bead.planPreviewError === null && window.__bead.planMovements === 8);
    await r.type(page, '[data-field="plan.exercises[0].repetitions"] input', '1', 'repetitions');
    await waitFor(page, 'the preview of one repetition', () => window.__bead.planPreviewError === null && window.__bead.planMovements === 4);
    assert.equal(await page.evaluate(() => window.__bead.placing), 'plan.exercises[0].targets[0]', 'a click places the first target');
    const map = (await page.evaluate(() => window.__bead.placeMap)).top;
    // 15 cm toward the robot, 5 cm to the patient's left
    await r.click(page, '#plan-preview', 'top view: place target 1', { position: { x: Math.round(map.ox - 0.05 * map.scale), y: Math.round(map.oy - 0.15 * map.scale) } });
    await r.choose(page, '[data-testid="pb-add-kind"]', 'up_and_over', 'kind to add: up and over');
    await r.click(page, '[data-testid="pb-add"]', '+ Add exercise');
    await waitFor(page, 'the preview of both exercises', () => window.__bead.planPreviewError === null && window.__bead.planMovements === 5);
    const plan = JSON.parse(await page.inputValue('#plan-json'));
    assert.deepEqual(plan.exercises.map((e) => e.kind), ['point_to_point', 'up_and_over']);
    assert.deepEqual(plan.exercises[0].targets[0], [0.15, -0.05, 0], 'the clicked target, in metres');
    assert.equal(plan.exercises[0].repetitions, 1);
    assert.match(await page.textContent('#plan-summary'), /^2 exercises, 5 movements, about [\d.]+ s/);
    await r.choose(page, '#pacing', 'fast', 'pacing: fast');
    await r.step(page, 'plan-built');

    // --- create and start the session
    await r.click(page, '#create-session', 'Create session');
    await waitFor(page, 'the new session, ready', () => window.__bead.route === 'session' && document.querySelector('#state')?.dataset.state === 'created');
    assert.match(await page.textContent('#current-exercise'), /Point to point/);
    await r.step(page, 'session-created');
    await r.click(page, '#start', 'Start');
    await waitState(page, 'completed', 60_000);
    await waitFor(page, 'the five trials in the table', () => document.querySelectorAll('#trials-body tr[data-trial-index]').length === 5, null, 15_000);
    await r.step(page, 'session-completed');

    // --- review a trial: the reach to the clicked target
    await r.click(page, '#trials-body tr[data-trial-index="0"]', 'trial 1');
    await waitFor(page, 'the trial review', () => window.__bead.reviewTrial === 0 && window.__bead.reviewPoints > 20);
    assert.match(await page.textContent('#review-title'), /^Trial 1/);
    assert.ok(await page.isVisible('#review-speed .u-over'), 'the trial\u2019s speed is plotted');
    await r.step(page, 'trial-review', page.locator('#trial-review'));

    // --- the session report, in a new tab
    await waitFor(page, 'the report link', () => !document.querySelector('#exports').hidden && !!document.querySelector('#report-html').href);
    const [report] = await Promise.all([context.waitForEvent('page'), r.click(page, '#report-html', 'Report')]);
    await report.waitForLoadState();
    assert.match(await report.title(), /Session/);
    assert.match(await report.textContent('body'), /First Patient/, 'the report names the patient');
    const wall = r.since();
    await r.step(report, 'report');
    await report.close();

    const count = (kind) => r.actions.filter((a) => a.kind === kind).length;
    const result = {
      wall_s: wall,
      screenshots_s: r.shots_s(),
      wall_counts: 'from opening the login page to the report shown, the test\u2019s screenshots left out',
      actions: r.actions.length,
      clicks: count('click'),
      fields_typed: count('type'),
      choices: count('choose'),
      key_presses: r.actions.reduce((n, a) => n + (a.keys || 0), 0),
      counted_as: 'one action per click, per field typed into (key presses counted apart) and per option chosen in a select',
      steps: r.steps,
      action_list: r.actions,
    };
    fs.writeFileSync(artifact('first_time_workflow.json'), `${JSON.stringify(result, null, 2)}\n`);
    console.log(`first-time workflow: ${result.actions} actions (${result.clicks} clicks, ${result.fields_typed} fields typed with `
      + `${result.key_presses} key presses, ${result.choices} choices) in ${wall.toFixed(1)} s wall time, login page to report `
      + `(screenshots, ${result.screenshots_s.toFixed(1)} s more, left out)`);
    assert.deepEqual(watched.errors, [], `page errors: ${watched.errors.join('\n')}`);
    assert.deepEqual(watched.failed, [], `failed requests: ${watched.failed.join('\n')}`);
  } catch (err) {
    await page.screenshot({ path: artifact('first-time-failure.png'), fullPage: true }).catch(() => {});
    err.message += `\n  screenshot: ${artifact('first-time-failure.png')}\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
});
