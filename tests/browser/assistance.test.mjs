// The robot's assistance in the therapist's hands, in Chromium against the real server:
// - the plan builder's "Assist as needed" (in an exercise's Advanced settings) puts an
//   adaptation rule in the plan the session is created with;
// - on a running session's page the "Robot assistance" control changes the assistance: the
//   robot applies it (the page says so, the event list has it, the API has who set it), and it
//   is hidden once the session has ended.
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/assistance.test.mjs
// Screenshots: assistance-*.png in $BEAD_ARTIFACTS.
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
  patient = await admin.post('/api/patients', { display_name: 'Ines Moreau', affected_side: 'right' });
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

async function withPage(name, fn) {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await logIn(page, 'admin', server.adminPassword);
    await fn(page);
    assert.deepEqual(watched.errors, [], 'no errors in the page');
  } catch (err) {
    await page.screenshot({ path: artifact(`assistance-${name}-failure.png`) }).catch(() => {});
    throw err;
  } finally {
    await context.close();
  }
}

test('the builder\u2019s "Assist as needed" puts the rule in the session\u2019s plan', { timeout: 90_000 }, async () => {
  await withPage('builder', async (page) => {
    await page.goto(`${server.baseUrl}/#/patients/${patient.id}/new-session`);
    await waitFor(page, 'the builder', () => window.__bead.planSchemaLoaded === true && document.querySelectorAll('[data-testid="pb-exercise"]').length > 0);
    await page.click('#plan-json-box summary');
    await page.fill('#plan-json', JSON.stringify({ exercises: [{ kind: 'point_to_point', mode: 'active_assisted', targets: [[0.12, 0, 0]], repetitions: 4 }] }));
    await waitFor(page, 'the exercise in the builder', () => !!document.querySelector('[data-field="plan.exercises[0].adaptation"]'));
    await page.click('[data-advanced-for="plan.exercises[0]"] > summary');
    const field = '[data-field="plan.exercises[0].adaptation"]';
    assert.equal(await page.isVisible(`${field} [data-field="plan.exercises[0].adaptation.step"]`), false, 'its settings folded away until it is on');
    await page.check(`${field} input[type="checkbox"]`);
    await page.fill(`${field} [data-field="plan.exercises[0].adaptation.step"] input`, '0.2');
    await page.fill(`${field} [data-field="plan.exercises[0].adaptation.min_assistance"] input`, '0.4');
    await page.locator(field).screenshot({ path: artifact('assistance-builder.png') });
    const [res] = await Promise.all([
      page.waitForResponse((r) => r.url().endsWith('/api/sessions') && r.request().method() === 'POST'),
      page.click('#create-session'),
    ]);
    assert.equal(res.status(), 201, await res.text());
    const created = await res.json();
    assert.deepEqual(created.plan.exercises[0].adaptation,
      { kind: 'assist_as_needed', step: 0.2, min_assistance: 0.4, max_assistance: 1, successes_to_lower: 3, max_endpoint_error_m: 0.02, max_time_ratio: 1.5 });
  });
});

test('the "Robot assistance" control changes a running session\u2019s assistance', { timeout: 90_000 }, async () => {
  const plan = { exercises: [{ kind: 'point_to_point', mode: 'passive', targets: [[0.14, 0.06, 0]], return_to_start: true, repetitions: 3, duration_s: 3, assistance: 0.9 }] };
  const session = await admin.post('/api/sessions', { patient_id: patient.id, plan, pacing: 'realtime' });
  await withPage('live', async (page) => {
    await page.goto(`${server.baseUrl}/#/sessions/${session.id}`);
    await waitState(page, 'created');
    assert.equal(await page.isVisible('#assistance-box'), false, 'no assistance control before the start');
    await page.click('#start');
    await waitState(page, 'running');
    await waitFor(page, 'the control at the exercise\u2019s 90 %', () => !document.querySelector('#assistance-box').hidden
      && document.querySelector('#assistance-value').textContent === '90 %');
    await page.fill('#assistance-range', '40');
    await waitFor(page, 'the robot\u2019s answer', () => /now helps at 40 %/.test(document.querySelector('#assistance-status').textContent), null, 10_000);
    await waitFor(page, 'the event listed', () => [...document.querySelectorAll('#events-list li')].some((li) => /Assistance set to 40 %/.test(li.textContent)));
    assert.equal(await page.isVisible('#safety-banner'), false, 'an assistance change is not flashed as a safety event');
    await page.screenshot({ path: artifact('assistance-live.png') });
    const events = (await admin.get(`/api/sessions/${session.id}/events`)).events.filter((e) => e.kind === 'assistance_changed');
    assert.deepEqual(events.map((e) => [e.value, e.by]), [[0.4, 'admin']]);
    await page.click('#stop');
    await waitState(page, 'stopped');
    await waitFor(page, 'the control hidden once the session ended', () => document.querySelector('#assistance-box').hidden);
  });
});
