// Every page of the dashboard, as a therapist's screens show it: no serious or critical
// accessibility violation (axe-core, WCAG 2.1 A and AA) at 1440×900, nothing wider than the
// screen on a 1024×768 laptop or a 768×1024 tablet, and the plan builder one skip link away.
//   BEAD_BIN=build/bead BEAD_WEB=web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/accessibility.test.mjs
// Screenshots: a11y-<page>-<width>x<height>.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import {
  startServer, launchBrowser, waitFor, logIn, apiAs, axeViolations, horizontalOverflow, artifact,
} from './lib/harness.mjs';

let server;
let browser;
let patient;
let session;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  patient = await admin.post('/api/patients', { display_name: 'A. Access', affected_side: 'left', notes: 'for the accessibility check' });
  const { plan } = await admin.get('/api/demo-plan');
  session = await admin.post('/api/sessions', { patient_id: patient.id, plan, pacing: 'fast' });
  await admin.post(`/api/sessions/${session.id}/start`);
  for (let i = 0; i < 100 && (await admin.get(`/api/sessions/${session.id}`)).state !== 'completed'; i++) await new Promise((r) => setTimeout(r, 100));
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

// Each page: its route, and what shows it is drawn.
const PAGES = [
  { name: 'welcome', hash: '#/', ready: () => window.__bead?.route === 'welcome' },
  { name: 'new-patient', hash: '#/patients/new', ready: () => window.__bead?.route === 'new-patient' },
  { name: 'patient', hash: () => `#/patients/${patient.id}`, ready: () => window.__bead?.route === 'patient' && window.__bead?.progressCharts > 0 },
  { name: 'new-session', hash: () => `#/patients/${patient.id}/new-session`, ready: () => window.__bead?.route === 'new-session' && window.__bead?.planPreviews > 0 },
  { name: 'session', hash: () => `#/sessions/${session.id}`, ready: () => window.__bead?.route === 'session' && window.__bead?.trials > 0 },
];

const SIZES = [[1440, 900], [1024, 768], [768, 1024]];

test('every page: no serious or critical accessibility violation, no overflow at laptop and tablet sizes', { timeout: 180_000 }, async () => {
  const problems = [];
  for (const [width, height] of SIZES) {
    const context = await browser.newContext({ viewport: { width, height } });
    const page = await context.newPage();
    try {
      await page.goto(`${server.baseUrl}/`);
      await waitFor(page, 'the login page', () => window.__bead?.ready === true);
      if (width === 1440) {
        for (const v of await axeViolations(page)) problems.push(`login ${width}×${height}: ${v}`);
      }
      await logIn(page, 'admin', server.adminPassword);
      for (const p of PAGES) {
        await page.goto(`${server.baseUrl}/${typeof p.hash === 'function' ? p.hash() : p.hash}`);
        await waitFor(page, `the ${p.name} page`, p.ready, null, 15_000);
        if (p.name === 'session') {
          await page.click('#trials-body tr[data-trial-index="0"]');
          await waitFor(page, 'the trial review', () => window.__bead.reviewPoints > 0);
        }
        await page.waitForTimeout(300);
        await page.screenshot({ path: artifact(`a11y-${p.name}-${width}x${height}.png`), fullPage: true });
        for (const o of await horizontalOverflow(page)) problems.push(`${p.name} ${width}×${height}: wider than the screen: ${o}`);
        if (width === 1440) {
          for (const v of await axeViolations(page)) problems.push(`${p.name} ${width}×${height}: ${v}`);
        }
      }
    } finally {
      await context.close();
    }
  }
  assert.deepEqual(problems, [], `accessibility and layout problems:\n  ${problems.join('\n  ')}`);
});

test('the plan builder is one skip link away', { timeout: 60_000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  try {
    await page.goto(`${server.baseUrl}/`);
    await logIn(page, 'admin', server.adminPassword);
    await page.goto(`${server.baseUrl}/#/patients/${patient.id}/new-session`);
    await waitFor(page, 'the plan builder', () => window.__bead?.route === 'new-session' && document.querySelector('#plan-builder input'));
    // The first Tab stop of the page (nothing has a positive tabindex) is the skip link.
    const first = await page.evaluate(() => [...document.querySelectorAll('a[href], button, input, select, textarea, [tabindex]')]
      .find((n) => n.tabIndex >= 0 && !n.disabled && n.getClientRects().length)?.id);
    assert.equal(first, 'skip-link', 'the first Tab stop is the skip link');
    assert.equal(await page.evaluate(() => document.querySelectorAll('[tabindex]:not([tabindex="0"]):not([tabindex="-1"])').length), 0, 'no positive tabindex');
    await page.focus('#skip-link');
    const box = await page.locator('#skip-link').boundingBox();
    assert.ok(box && box.y >= 0, 'shown on screen when it has the focus');
    await page.keyboard.press('Enter');
    assert.equal(await page.evaluate(() => !!document.activeElement?.closest('#plan-builder')), true,
      `Enter on it puts the focus in the plan builder (focus on ${await page.evaluate(() => document.activeElement?.outerHTML.slice(0, 80))})`);
  } finally {
    await context.close();
  }
});
