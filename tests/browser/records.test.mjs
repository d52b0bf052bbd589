// The patient's record in the browser, against the real server and database: a patient with a
// diagnosis, onset date and dominant hand made through the form (and a bad onset date shown
// beside its field); clinical scores added through the form (FMA-UE, a MAS "1+" of the elbow
// flexors), a bad one (FMA-UE 70) shown beside the score field, one deleted; the session history
// with the therapist, active time, success rate and assistance of a run, and an E-STOPped one
// marked; session notes written on the session page and seen in the history; progress charts by
// date with a series per mode, the ended-early session as its own points and the healthy
// reference band; no accessibility violation and nothing wider than 1024×768 or 768×1024.
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/records.test.mjs
// Screenshots: records-*.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import {
  startServer, launchBrowser, waitFor, logIn, apiAs, watchPage, axeViolations, horizontalOverflow, artifact,
} from './lib/harness.mjs';

let server;
let browser;
let thera;

const MONTHS = ['Jan', 'Feb', 'Mar', 'Apr', 'May', 'Jun', 'Jul', 'Aug', 'Sep', 'Oct', 'Nov', 'Dec'];
const iso = (d) => `${d.getFullYear()}-${String(d.getMonth() + 1).padStart(2, '0')}-${String(d.getDate()).padStart(2, '0')}`;
const now = new Date();
// The 1st of the month nine months ago: "9 months ago" whatever today's day is.
const onset = new Date(now.getFullYear(), now.getMonth() - 9, 1, 12);
const earlier = new Date(now.getFullYear(), now.getMonth(), now.getDate() - 30, 12);

// Passive, active-assisted and active reaches, so the charts have a series per mode.
const plan = (repetitions) => ({
  exercises: [
    { kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0]], return_to_start: true, duration_s: 1.5, repetitions },
    { kind: 'point_to_point', mode: 'active_assisted', targets: [[0.12, 0, 0]], return_to_start: true, duration_s: 1.5, repetitions },
    { kind: 'point_to_point', mode: 'active', targets: [[0, 0.1, 0.05]], return_to_start: true, duration_s: 1.5, repetitions },
  ],
});
const PATIENT_MODEL = { strength: 0.7, seed: 3 };

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  await admin.addUser('thera', 'therapist', 'therapist-password-1');
  thera = await apiAs(server.baseUrl, 'thera', 'therapist-password-1');
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

async function until(what, fn, timeoutMs = 20_000) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 50));
  }
}

const visibleError = (page, field) => page.evaluate((f) => {
  const n = document.querySelector(`#score-form [data-error-for="${f}"], #patient-form [data-error-for="${f}"]`);
  return n && !n.hidden ? n.textContent : null;
}, field);

test('records: patient details, clinical scores, session history and notes, progress by date', { timeout: 240_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  const dialogs = [];
  page.on('dialog', (d) => { dialogs.push(d.message()); d.accept(); });
  try {
    await page.goto(`${server.baseUrl}/`);
    await waitFor(page, 'the dashboard to load', () => window.__bead?.ready === true);
    await logIn(page, 'thera', 'therapist-password-1');

    // --- the patient form: the new fields, a bad onset date beside its field, then saved
    await page.click('#new-patient');
    await page.waitForSelector('#patient-form', { state: 'visible' });
    await page.fill('#pf-display-name', 'R-001');
    await page.fill('#pf-diagnosis', 'Ischaemic stroke, right MCA');
    await page.fill('#pf-onset-date', '2099-01-01');
    await page.selectOption('#pf-affected-side', 'left');
    await page.selectOption('#pf-dominant-hand', 'right');
    await page.click('#pf-submit');
    await waitFor(page, 'the server error beside onset_date', () => {
      const e = document.querySelector('#patient-form [data-error-for="onset_date"]');
      return e && !e.hidden && /onset_date/.test(e.textContent) && document.querySelector('#pf-onset-date').getAttribute('aria-invalid') === 'true';
    });
    await page.screenshot({ path: artifact('records-patient-form-error.png') });
    await page.fill('#pf-onset-date', iso(onset));
    await page.click('#pf-submit');
    await waitFor(page, 'the page of R-001', () => document.querySelector('#patient-name')?.textContent === 'R-001'
      && !document.querySelector('#patient-facts').hidden);
    const patientUrl = page.url();
    const patientId = Number(/patients\/(\d+)/.exec(patientUrl)[1]);
    assert.equal(await page.textContent('#patient-diagnosis'), 'Ischaemic stroke, right MCA');
    assert.equal(await page.textContent('#patient-onset'), `1 ${MONTHS[onset.getMonth()]} ${onset.getFullYear()}, 9 months ago`);
    assert.equal(await page.textContent('#patient-side'), 'Left');
    assert.equal(await page.textContent('#patient-hand'), 'Right');
    const stored = await thera.get(`/api/patients/${patientId}`);
    assert.deepEqual([stored.diagnosis, stored.onset_date, stored.dominant_hand, stored.affected_side],
      ['Ischaemic stroke, right MCA', iso(onset), 'right', 'left']);

    // the edit form has them; clearing the onset date clears it (PATCH null), then it is set again
    await page.click('#edit-patient');
    await waitFor(page, 'the edit form filled in', (d) => document.querySelector('#pf-onset-date')?.value === d
      && document.querySelector('#pf-diagnosis')?.value === 'Ischaemic stroke, right MCA'
      && document.querySelector('#pf-dominant-hand')?.value === 'right', iso(onset));
    await page.fill('#pf-onset-date', '');
    await page.click('#pf-submit');
    await waitFor(page, 'the onset cleared', () => document.querySelector('#patient-onset')?.textContent === 'not recorded');
    assert.equal((await thera.get(`/api/patients/${patientId}`)).onset_date, null);
    await page.click('#edit-patient');
    await waitFor(page, 'the edit form', () => window.__bead.route === 'new-patient' && document.querySelector('#pf-display-name')?.value === 'R-001');
    await page.fill('#pf-onset-date', iso(onset));
    await page.click('#pf-submit');
    await waitFor(page, 'the onset back', () => /9 months ago/.test(document.querySelector('#patient-onset')?.textContent || ''));

    // --- clinical scores: the form built from the server's scales
    await waitFor(page, 'the score form', () => document.querySelectorAll('#sf-scale option').length >= 4);
    assert.equal(await page.inputValue('#sf-date'), iso(now), 'the date is today by default');
    await page.selectOption('#sf-scale', 'fm_ue');
    assert.match(await page.textContent('#sf-score-range'), /0–66 points/);
    assert.equal(await page.isVisible('#sf-part'), false, 'the FMA-UE has no parts');
    await page.fill('#sf-date', iso(earlier));
    await page.fill('#sf-score', '38');
    await page.fill('#sf-notes', 'baseline');
    await page.click('#sf-submit');
    await waitFor(page, 'the first FMA-UE score', () => window.__bead.scores === 1);
    await page.fill('#sf-date', iso(now));
    await page.fill('#sf-score', '45');
    await page.click('#sf-submit');
    await waitFor(page, 'the second FMA-UE score', () => window.__bead.scores === 2);
    assert.match(await page.textContent('#scores-body tr:first-child'), /45 \/ 66/, 'the newest first, as "45 / 66"');
    assert.match(await page.textContent('#scores-body tr:first-child'), /thera/, 'with who recorded it');

    // a MAS grade by muscle group: a grade select and a part select
    await page.selectOption('#sf-scale', 'mas');
    assert.equal(await page.isVisible('#sf-score'), false, 'no number for a graded scale');
    assert.equal(await page.isVisible('#sf-grade'), true);
    assert.equal(await page.textContent('#sf-part-label'), 'Muscle group');
    await page.selectOption('#sf-grade', '2');
    await page.click('#sf-submit');
    await waitFor(page, 'the server error beside the muscle group', () => {
      const e = document.querySelector('#score-form [data-error-for="part"]');
      return e && !e.hidden && /part/.test(e.textContent);
    });
    await page.selectOption('#sf-part', 'elbow_flexors');
    await page.selectOption('#sf-grade', '1+');
    await page.click('#sf-submit');
    await waitFor(page, 'the MAS score', () => window.__bead.scores === 3);
    const mas = page.locator('#scores-body tr[data-scale="mas"]');
    assert.match(await mas.textContent(), /Elbow flexors/);
    assert.equal(await mas.locator('[data-testid="score-value"]').textContent(), '1+');

    // an FMA-UE of 70: the server's error beside the score field, nothing stored
    await page.selectOption('#sf-scale', 'fm_ue');
    await page.fill('#sf-score', '70');
    await page.click('#sf-submit');
    await waitFor(page, 'the server error beside the score', () => {
      const e = document.querySelector('#score-form [data-error-for="score"]');
      return e && !e.hidden && /66/.test(e.textContent) && document.querySelector('#sf-score').getAttribute('aria-invalid') === 'true';
    });
    assert.match(await visibleError(page, 'score'), /score/);
    await page.locator('#score-form').screenshot({ path: artifact('records-score-error.png') });
    assert.equal((await thera.get(`/api/patients/${patientId}/scores`)).scores.length, 3, 'the bad score is not stored');

    // an ARAT entered by mistake, deleted (after a confirm)
    await page.selectOption('#sf-scale', 'arat');
    await page.fill('#sf-score', '20');
    await page.click('#sf-submit');
    await waitFor(page, 'the ARAT score', () => window.__bead.scores === 4);
    await page.click('#scores-body tr[data-scale="arat"] [data-testid="delete-score"]');
    await waitFor(page, 'the ARAT score deleted', () => window.__bead.scores === 3 && !document.querySelector('#scores-body tr[data-scale="arat"]'));
    assert.match(dialogs.at(-1), /Delete the ARAT score 20 \/ 57/, 'asked first');
    assert.deepEqual((await thera.get(`/api/patients/${patientId}/scores`)).scores.map((c) => c.scale).sort(), ['fm_ue', 'fm_ue', 'mas']);
    await waitFor(page, 'a chart per scale', () => window.__bead.scoreCharts === 2);
    assert.equal(await page.getAttribute('[data-testid="score-chart"][data-scale="mas"]', 'data-series'), 'elbow_flexors');

    // --- two sessions for the patient (set up over the API): one run to its end, one E-STOPped
    const done = await thera.post('/api/sessions', { patient_id: patientId, plan: plan(2), patient_model: PATIENT_MODEL, pacing: 'fast' });
    await thera.post(`/api/sessions/${done.id}/start`);
    await until('the first session to complete', async () => (await thera.get(`/api/sessions/${done.id}`)).state === 'completed');
    const cut = await thera.post('/api/sessions', { patient_id: patientId, plan: plan(20), patient_model: PATIENT_MODEL, pacing: 'fast' });
    await thera.post(`/api/sessions/${cut.id}/start`);
    await until('reaches in the second session', async () => (await thera.get(`/api/sessions/${cut.id}`)).trials_completed >= 4);
    await thera.post(`/api/sessions/${cut.id}/estop`);
    await until('the second session aborted', async () => (await thera.get(`/api/sessions/${cut.id}`)).state === 'aborted');

    await page.reload();
    await waitFor(page, 'the history of two sessions', () => document.querySelectorAll('#sessions-body tr[data-testid="session-row"]').length === 2);
    const row = page.locator(`#sessions-body tr[data-session-id="${done.id}"]`);
    const summary = await thera.get(`/api/sessions/${done.id}`);
    assert.equal(await row.locator('[data-testid="history-therapist"]').textContent(), 'thera');
    assert.match(await row.locator('[data-testid="history-active"]').textContent(), /^\d+:\d\d$/, 'active time as m:ss');
    assert.equal(await row.locator('[data-testid="history-reaches"]').textContent(),
      `${summary.reaches_reached} / ${summary.reaches_done} (${Math.round((100 * summary.reaches_reached) / summary.reaches_done)} %)`);
    assert.match(await row.locator('[data-testid="history-assistance"]').textContent(), /^robot did \d+ % of the work$/);
    assert.match(await row.locator('[data-testid="history-exercises"]').textContent(), /Passive.*Active/);
    const aborted = page.locator(`#sessions-body tr[data-session-id="${cut.id}"]`);
    assert.match(await aborted.getAttribute('class'), /ended-early/, 'the E-STOPped session is marked');
    assert.match(await aborted.locator('[data-testid="history-ended-early"]').textContent(), /ended early/);
    assert.equal(await page.locator('#sessions-body tr').first().getAttribute('data-session-id'), String(cut.id), 'newest first');

    // --- session notes: written on the session page, seen in the history (cut short, whole on hover)
    await row.locator('a').click();
    await waitFor(page, 'the session page with its notes', () => window.__bead.route === 'session'
      && !document.querySelector('#session-notes-box').hidden);
    const notes = 'Tired after the second set; no shoulder pain. Next time: more active reaches to the right.';
    await page.fill('#session-notes', notes);
    assert.equal(await page.textContent('#session-notes-status'), 'Not saved yet');
    await page.click('#save-session-notes');
    await waitFor(page, '"Saved"', () => document.querySelector('#session-notes-status')?.textContent === 'Saved');
    assert.equal((await thera.get(`/api/sessions/${done.id}`)).notes, notes);
    await page.locator('#session-notes-box').screenshot({ path: artifact('records-session-notes.png') });
    await page.reload();
    await waitFor(page, 'the notes read back', (n) => document.querySelector('#session-notes')?.value === n, notes);
    await page.goto(patientUrl);
    await waitFor(page, 'the notes in the history', (id) => /Tired after the second set/.test(
      document.querySelector(`#sessions-body tr[data-session-id="${id}"] [data-testid="history-notes"]`)?.textContent || ''), done.id);
    const cell = row.locator('[data-testid="history-notes"] details');
    assert.equal(await cell.getAttribute('title'), notes, 'the whole notes on hover');
    const closed = (await cell.boundingBox()).height;
    await cell.locator('summary').click();
    assert.equal(await cell.evaluate((d) => d.open), true, 'opened');
    assert.ok((await cell.boundingBox()).height > closed, 'cut short, and whole when opened');
    assert.equal(await cell.locator('.h-notes-text').textContent(), notes);
    assert.equal(await page.evaluate(() => window.__bead.route), 'patient', 'opening the notes does not open the session');

    // --- progress by date: a series per mode, the ended-early session apart, the reference band
    await waitFor(page, 'the progress charts', () => window.__bead.progressCharts >= 3 && window.__bead.scoreCharts === 2);
    const charts = await page.$$eval('[data-testid="progress-chart"]', (f) => f.map((n) => ({ ...n.dataset })));
    const time = charts.find((c) => c.metric === 'movement_time_s');
    assert.ok(time, 'a movement time chart');
    assert.equal(time.series, 'active active_assisted passive', 'active, active-assisted and passive as separate series');
    assert.equal(time.reference, 'band', 'the healthy reference band behind it');
    assert.equal(time.endedEarly, '1', 'the aborted session counted apart');
    const legend = await page.$$eval('#progress-legend [data-testid="legend-item"]', (l) => l.map((n) => [n.dataset.series, n.textContent]));
    assert.deepEqual(legend.map(([s]) => s), ['active', 'active_assisted', 'passive', 'ended_early', 'reference']);
    assert.match(legend.at(-1)[1], /[Hh]ealthy simulated patients/);
    const note = await page.textContent('#progress-note');
    assert.match(note, /Passive reaches show the robot/);
    assert.match(note, /not measured people/);
    // the x axis is the date: the sessions' and the scores' charts share it
    const ranges = await page.$$eval('[data-testid="progress-chart"], [data-testid="score-chart"]', (f) => f.map((n) => n.dataset.xRange));
    const [from, to] = ranges[0].split(' ').map(Number);
    assert.ok(ranges.every((r) => r === ranges[0]), `one date axis for every chart (${[...new Set(ranges)].join(' | ')})`);
    assert.ok(from * 1000 <= earlier.getTime() && to * 1000 >= Date.parse(summary.started_at),
      'from the first score (30 days ago) to the last session');
    await page.screenshot({ path: artifact('records-patient.png'), fullPage: true });
    await page.locator('#sessions-heading').locator('xpath=..').screenshot({ path: artifact('records-sessions.png') });
    await page.locator('#progress-heading').scrollIntoViewIfNeeded();
    await page.locator('#progress-heading').locator('xpath=..').screenshot({ path: artifact('records-progress.png') });

    // --- the filled page: no serious or critical accessibility violation; tablet and laptop sizes
    assert.deepEqual(await axeViolations(page), [], 'the patient page with its records');
    for (const [w, h] of [[1024, 768], [768, 1024]]) {
      await page.setViewportSize({ width: w, height: h });
      await page.goto(patientUrl);
      await waitFor(page, 'the patient page', () => window.__bead.route === 'patient' && window.__bead.progressCharts >= 3 && window.__bead.scoreCharts === 2);
      await page.waitForTimeout(400);
      assert.deepEqual(await horizontalOverflow(page), [], `nothing wider than ${w}×${h}`);
      await page.screenshot({ path: artifact(`records-patient-${w}x${h}.png`), fullPage: true });
      await page.locator('#sessions-heading').locator('xpath=..').screenshot({ path: artifact(`records-sessions-${w}x${h}.png`) });
      await page.locator('#scores-section').screenshot({ path: artifact(`records-scores-${w}x${h}.png`) });
    }
    await page.goto(`${server.baseUrl}/#/sessions/${done.id}`);
    await waitFor(page, 'the session page', () => window.__bead.route === 'session' && !document.querySelector('#session-notes-box').hidden);
    assert.deepEqual(await horizontalOverflow(page), [], 'the session page with its notes at 768×1024');

    assert.deepEqual(watched.failed, [], 'no failed static requests or server errors');
    assert.deepEqual(watched.errors, [], 'no errors in the page');
  } catch (err) {
    await page.screenshot({ path: artifact('records-failure.png'), fullPage: true }).catch(() => {});
    err.message += `\n  screenshot: ${artifact('records-failure.png')}\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
});
