// A therapist cannot see another therapist's patients through the dashboard (issue 9): not in
// the list, not by search, not by typing the patient's or the session's address; the admin sees
// them. Against the real server, with the data made through the API as the owning therapist.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer, launchBrowser, waitFor, logIn, apiAs, watchPage, artifact } from './lib/harness.mjs';

let server;
let browser;
let fixture;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  await admin.addUser('anna', 'therapist', 'anna-password-123');
  await admin.addUser('bert', 'therapist', 'bert-password-123');
  const anna = await apiAs(server.baseUrl, 'anna', 'anna-password-123');
  const patient = await anna.post('/api/patients', { display_name: 'ANNA-PATIENT', notes: 'private to anna' });
  const demo = await anna.get('/api/demo-plan');
  const session = await anna.post('/api/sessions', { patient_id: patient.id, plan: demo.plan, pacing: 'fast' });
  const bertsOwn = await (await apiAs(server.baseUrl, 'bert', 'bert-password-123')).post('/api/patients', { display_name: 'BERT-PATIENT' });
  fixture = { patient, session, bertsOwn };
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

test('isolation: bert sees only his own patients; anna\u2019s are not found by list, search or address', { timeout: 60_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await waitFor(page, 'the dashboard', () => window.__bead?.ready === true);
    await logIn(page, 'bert', 'bert-password-123');
    await waitFor(page, 'bert\u2019s list', () => window.__bead.patientsListed === 1);
    assert.deepEqual(await page.$$eval('#patient-list .pl-name', (n) => n.map((x) => x.textContent)), ['BERT-PATIENT']);
    await page.fill('#patient-search', 'ANNA');
    await waitFor(page, 'the search to find nothing of anna\u2019s', () => window.__bead.patientsListed === 0);
    await page.check('#show-disabled');
    await waitFor(page, 'still nothing', () => window.__bead.patientsListed === 0);

    await page.goto(`${server.baseUrl}/#/patients/${fixture.patient.id}`);
    await waitFor(page, 'anna\u2019s patient not found', (id) => document.querySelector('#patient-name')?.textContent === `Patient ${id} not found`, fixture.patient.id);
    assert.equal(await page.isVisible('#new-session'), false, 'no new session for a patient not found');
    assert.doesNotMatch(await page.textContent('main'), /ANNA-PATIENT|private to anna/);
    await page.screenshot({ path: artifact('isolation-patient.png') });

    await page.goto(`${server.baseUrl}/#/patients/${fixture.patient.id}/edit`);
    await waitFor(page, 'the edit form refused', () => /not found/.test(document.querySelector('#patient-form [data-error-for="_form"]')?.textContent || ''));
    assert.equal(await page.inputValue('#pf-display-name'), '', 'nothing of anna\u2019s patient in the form');

    await page.goto(`${server.baseUrl}/#/sessions/${fixture.session.id}`);
    await waitFor(page, 'anna\u2019s session refused', (id) => new RegExp(`Session ${id} does not exist`).test(document.querySelector('#command-error')?.textContent || ''), fixture.session.id);
    assert.doesNotMatch(await page.textContent('body'), /ANNA-PATIENT/);
    await page.screenshot({ path: artifact('isolation-session.png') });

    // the admin sees both patients
    await page.click('#logout');
    await logIn(page, 'admin', server.adminPassword);
    await page.goto(`${server.baseUrl}/#/`);
    await waitFor(page, 'the admin\u2019s list with both', () => window.__bead.patientsListed === 2);
    assert.deepEqual(watched.failed, [], 'no failed static requests or server errors');
    assert.deepEqual(watched.errors, [], 'no errors in the page');
  } catch (err) {
    await page.screenshot({ path: artifact('isolation-failure.png'), fullPage: true }).catch(() => {});
    err.message += `\n  server log:\n${server.log()}`;
    throw err;
  } finally {
    await context.close();
  }
});
