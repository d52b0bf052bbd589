// Therapy fitted to the patient, in Chromium against the real server: the therapist calibrates a
// patient's reach (the calibration exercise from the patient page, run, saved as the reach, shown
// in the top and side views), builds a session from two presets of the exercise library (their
// places resolved against that reach), changes the assistance and the guidance stiffness live
// while it runs, and reviews a trial of it.
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/fitted_therapy.test.mjs
// Screenshots: fitted-*.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer, launchBrowser, waitFor, waitState, logIn, apiAs, watchPage, artifact } from './lib/harness.mjs';

let server;
let browser;
let admin;
let patient;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  patient = await admin.post('/api/patients', { display_name: 'Karel Novak', affected_side: 'right' });
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

test('calibrate the reach, build a session from two presets, change the assistance live, review it', { timeout: 240_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1440, height: 1000 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await logIn(page, 'admin', server.adminPassword);

    // --- calibrate: the exercise opened from the patient page, run, saved as the reach
    await page.goto(`${server.baseUrl}/#/patients/${patient.id}`);
    await waitFor(page, 'the patient page without a calibration', () => /No reach calibration yet/.test(document.querySelector('#reach-summary').textContent));
    await page.click('#calibrate-reach');
    await waitFor(page, 'the calibration exercise in the builder', () => window.__bead.route === 'new-session'
      && /movement_timeout_s/.test(document.querySelector('#plan-json').value) && window.__bead.planPreviews > 0, null, 15_000);
    assert.deepEqual(JSON.parse(await page.inputValue('#patient-model-json')), { strength: 1, seed: 1 }, 'a patient who moves');
    await page.selectOption('#pacing', 'fast');
    await page.click('#create-session');
    await waitState(page, 'created');
    await page.click('#start');
    await waitState(page, 'completed', 90_000);
    await waitFor(page, 'the calibration offered', () => !document.querySelector('#calibrate-box').hidden);
    await page.click('#save-calibration');
    await waitFor(page, 'the calibration saved', () => /^Saved as Karel Novak’s reach: forward \d+/.test(document.querySelector('#calibrate-note').textContent), null, 15_000);
    await page.locator('#calibrate-box').screenshot({ path: artifact('fitted-calibration-saved.png') });
    const { latest } = await admin.get(`/api/patients/${patient.id}/calibrations`);
    for (const k of ['forward', 'back', 'left', 'right', 'up', 'down'])
      assert.ok(latest.workspace.reach_m[k] > 0.1, `a healthy reach ${k}: ${latest.workspace.reach_m[k]}`);

    await page.click('[data-testid="calibrate-patient-link"]');
    await waitFor(page, 'the reach on the patient page', () => /^Calibrated \d{4}-\d\d-\d\d by admin: forward \d+/.test(document.querySelector('#reach-summary').textContent)
      && !document.querySelector('#reach-views').hidden && window.__bead.calibrations === 1);
    assert.equal(await page.locator('[data-testid="reach-row"]').count(), 1, 'the calibration in the history');
    await page.locator('#reach-section').screenshot({ path: artifact('fitted-reach.png') });

    // --- a session from two presets, fitted to that reach
    await page.click('#new-session');
    await waitFor(page, 'the exercise library', () => window.__bead.presetsListed >= 7 && document.querySelectorAll('[data-testid="preset-card"] img').length >= 7);
    await waitFor(page, 'the pictures drawn', () => [...document.querySelectorAll('[data-testid="preset-card"] img')].every((img) => img.complete && img.naturalWidth > 0), null, 15_000);
    assert.match(await page.textContent('#library-reach'), /fitted to Karel Novak’s reach calibrated on/);
    await page.check('[data-preset-key="forward_reach"] input[type="checkbox"]');
    await page.check('[data-preset-key="lateral_reach"] input[type="checkbox"]');
    assert.equal(await page.textContent('#library-use'), 'Use the 2 chosen');
    const previews = await page.evaluate(() => window.__bead.planPreviews);
    await page.click('#library-use');
    await waitFor(page, 'the two presets previewed', (n) => window.__bead.planPreviews > n
      && /2 exercises/.test(document.querySelector('#plan-summary').textContent), previews, 15_000);
    assert.match(await page.textContent('#plan-summary'), /5 places set from the patient’s reach calibration/);
    assert.equal(await page.locator(".pb-reach").count(), 5, 'the places shown as shares of reach (start and target of each)');
    await page.locator('#library-box').screenshot({ path: artifact('fitted-library.png') });
    await page.locator('.ns-preview').screenshot({ path: artifact('fitted-preview.png') });

    await page.selectOption('#pacing', 'realtime');
    const [res] = await Promise.all([
      page.waitForResponse((r) => r.url().endsWith('/api/sessions') && r.request().method() === 'POST'),
      page.click('#create-session'),
    ]);
    assert.equal(res.status(), 201, await res.text());
    const created = await res.json();
    assert.equal(created.fitted.calibrated, true);
    assert.deepEqual(created.fitted.warnings, []);
    const forward = created.plan.exercises[0].targets[0];
    assert.ok(Array.isArray(forward) && forward[0] > 0.08, `the forward target resolved to metres: ${JSON.stringify(forward)}`);

    // --- run it, change the assistance live
    await waitState(page, 'created');
    await page.click('#start');
    await waitState(page, 'running');
    await waitFor(page, 'the control at the preset’s 80 %', () => !document.querySelector('#assistance-box').hidden
      && document.querySelector('#assistance-value').textContent === '80 %', null, 15_000);
    await page.fill('#assistance-range', '50');
    await waitFor(page, 'the robot’s answer', () => /now helps at 50 %/.test(document.querySelector('#assistance-status').textContent), null, 10_000);
    await page.fill('#stiffness-range', '60');
    await waitFor(page, 'the robot’s answer on stiffness', () => /now guides at 600 N\/m \(60 % of the plan’s\)/.test(document.querySelector('#stiffness-status').textContent), null, 10_000);
    await waitFor(page, 'both changes listed', () => {
      const items = [...document.querySelectorAll('#events-list li')].map((li) => li.textContent);
      return items.some((x) => /Assistance set to 50 %/.test(x)) && items.some((x) => /Guidance stiffness set to 600 N\/m/.test(x));
    });
    await page.locator('#assistance-box').screenshot({ path: artifact('fitted-live-controls.png') });
    await waitFor(page, 'both marked in both live plots', () => window.__bead.plotMarks === 2);
    await page.waitForTimeout(300);
    await page.locator('#speed-plot').screenshot({ path: artifact('fitted-live-plot.png') });
    await waitFor(page, 'a trial done', () => window.__bead.trials >= 2, null, 30_000);
    await page.screenshot({ path: artifact('fitted-live.png') });
    await page.click('#stop');
    await waitState(page, 'stopped');

    // --- review
    await waitFor(page, 'the trials in the table', () => document.querySelectorAll('#trials-body tr[data-trial-index]').length >= 2, null, 15_000);
    await page.click('#trials-body tr[data-trial-index="0"]');
    await waitFor(page, 'the trial review', () => window.__bead.reviewTrial === 0 && window.__bead.reviewPoints > 20);
    await page.locator('#trial-review').screenshot({ path: artifact('fitted-review.png') });
    const events = (await admin.get(`/api/sessions/${created.id}/events`)).events.filter((e) => e.kind === 'assistance_changed');
    assert.deepEqual(events.map((e) => [e.value, e.by]), [[0.5, 'admin']]);
    const stiffness = (await admin.get(`/api/sessions/${created.id}/events`)).events.filter((e) => e.kind === 'stiffness_changed');
    assert.deepEqual(stiffness.map((e) => [e.value, e.by]), [[600, 'admin']]);
    assert.deepEqual(watched.errors, [], 'no errors in the page');
  } catch (err) {
    await page.screenshot({ path: artifact('fitted-failure.png') }).catch(() => {});
    throw err;
  } finally {
    await context.close();
  }
});
