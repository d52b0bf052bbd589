// The plan builder is built from the server's plan schema (GET /api/schema/plan): with one
// exercise of every kind and mode in the builder, every field the schema gives that exercise is
// on its card with its help and its default (a number's placeholder, the data-default of the
// others); the plan's own fields too. Points are placed by clicking the preview's top and side
// views (a click outside the robot's reach refused in words), and a range error of a field typed
// in cm is said in cm with the field's label. Screenshots go to BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer, launchBrowser, waitFor, logIn, apiAs, watchPage, artifact } from './lib/harness.mjs';
import { PlanFields } from '../../web/js/plan_fields.js';

let server;
let browser;
let therapist;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  await admin.addUser('builder', 'therapist', 'therapist-password-2');
  therapist = await apiAs(server.baseUrl, 'builder', 'therapist-password-2');
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

test('builder: every field of the plan schema, with its default and help, for every kind and mode', { timeout: 120_000 }, async () => {
  const schema = await therapist.get('/api/schema/plan');
  const fields = new PlanFields(schema);
  // One exercise per kind and mode, and a superposition in its target-switch form.
  const exercises = [];
  for (const { name } of fields.kinds) for (const mode of fields.modesFor(name)) exercises.push(fields.newExercise(name, mode));
  exercises.push({ kind: 'superposition', mode: 'passive', target: [0.12, 0, 0], switch_at_s: 0.5, new_target: [0.06, 0.08, 0] });
  assert.equal(exercises.length, 15);
  const patient = await therapist.post('/api/patients', { display_name: 'PB-001' });

  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await context.newPage();
  const watched = watchPage(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await waitFor(page, 'the dashboard to load', () => window.__bead?.ready === true);
    await logIn(page, 'builder', 'therapist-password-2');
    await page.goto(`${server.baseUrl}/#/patients/${patient.id}/new-session`);
    await waitFor(page, 'the plan schema loaded into the builder', () => window.__bead.planSchemaLoaded === true
      && document.querySelectorAll('[data-testid="pb-exercise"]').length > 0);

    await page.click('#plan-json-box summary');
    await page.fill('#plan-json', JSON.stringify({ exercises }));
    await waitFor(page, 'the builder to show the 15 exercises', () => document.querySelectorAll('[data-testid="pb-exercise"]').length === 15);

    const shown = await page.evaluate(() => [...document.querySelectorAll('#plan-builder [data-field]')].map((n) => ({
      field: n.dataset.field,
      help: n.querySelector(':scope > .pb-help')?.textContent ?? null,
      placeholder: n.querySelector(':scope > label > input[type="number"]')?.placeholder ?? null,
      dataDefault: n.dataset.default ?? null,
    })));
    const byField = new Map(shown.map((s) => [s.field, s]));
    const missing = [];
    const check = (path, f) => {
      const s = byField.get(path);
      if (!s) { missing.push(`${path}: not in the builder`); return; }
      if (s.help !== f.help) missing.push(`${path}: help ${JSON.stringify(s.help)}, the schema's ${JSON.stringify(f.help)}`);
      if (f.default === undefined) return;
      if (f.type === 'number' || f.type === 'integer') {
        // lengths and speeds are shown in cm and cm/s (the plan keeps metres)
        const shownDefault = f.unit === 'm' || f.unit === 'm/s' ? Math.round(f.default * 100 * 1e6) / 1e6 : f.default;
        if (s.placeholder !== String(shownDefault)) missing.push(`${path}: placeholder ${JSON.stringify(s.placeholder)}, default ${f.default} ${f.unit}`);
      } else if (s.dataDefault !== JSON.stringify(f.default)) {
        missing.push(`${path}: data-default ${s.dataDefault}, default ${JSON.stringify(f.default)}`);
      }
    };
    let checked = 0;
    exercises.forEach((ex, i) => {
      const switching = ex.switch_at_s !== undefined;
      for (const f of fields.fields(ex.kind, ex.mode)) {
        // A superposition shows its later movements or its target switch, as its plan has it.
        const switchField = f.key === 'switch_at_s' || f.key === 'new_target';
        if (ex.kind === 'superposition' && (switching ? f.key === 'parts' : switchField)) continue;
        check(`plan.exercises[${i}].${f.key}`, f);
        checked += 1;
      }
    });
    for (const f of fields.planFields()) { check(`plan.${f.key}`, f); checked += 1; }
    assert.deepEqual(missing, [], missing.join('\n'));
    assert.ok(checked >= 200, `checked ${checked} fields`);

    // Every field definition of the schema was among those checked.
    const used = new Set(schema.$defs.exercise.oneOf.flatMap((v) => Object.values(v.properties).map((p) => p.$ref).filter(Boolean)));
    const fieldDefs = Object.keys(schema.$defs).filter((k) => schema.$defs[k]['x-group']);
    assert.deepEqual(fieldDefs.filter((k) => !used.has(`#/$defs/${k}`)), [], 'field definitions no variant uses');

    // Changing the mode rebuilds the card from the schema: an active reach has a corridor.
    const first = page.locator('[data-testid="pb-exercise"]').first();
    await first.locator('[data-testid="pb-mode"]').selectOption('active');
    await waitFor(page, 'the corridor field of the active reach', () => !!document.querySelector('[data-field="plan.exercises[0].corridor_m"] input'));
    assert.equal(await page.getAttribute('[data-field="plan.exercises[0].corridor_m"] input', 'placeholder'), '2', 'the corridor in cm (0.02 m)');

    // The settings a therapist rarely changes are folded into the card's "Advanced" section.
    const folded = await page.evaluate(() => ['stiffness_n_per_m', 'damping_ns_per_m', 'target_radius_m', 'time_map']
      .map((k) => document.querySelector(`[data-field="plan.exercises[0].${k}"]`)?.closest('details.pb-advanced')?.open ?? null));
    assert.deepEqual(folded, [false, false, false, false], 'stiffness, damping, target radius and time map are in a closed Advanced section');
    assert.equal(await page.evaluate(() => !!document.querySelector('[data-field="plan.exercises[0].assistance"]')?.closest('details')), false,
      'assistance is not folded away');
    // A target typed in cm is a point in metres in the plan.
    const coords = first.locator('[data-field="plan.exercises[0].targets[0]"] input.pb-coord');
    await coords.nth(0).fill('15');
    await coords.nth(1).fill('-4.5');
    await waitFor(page, 'the target in metres in the plan JSON', () => {
      try { const t = JSON.parse(document.querySelector('#plan-json').value).exercises[0].targets[0]; return t[0] === 0.15 && t[1] === -0.045; } catch { return false; }
    });

    await page.locator('#plan-builder').screenshot({ path: artifact('plan_builder.png') });
    await first.screenshot({ path: artifact('plan_builder_active_reach.png') });
    await page.locator('[data-testid="pb-exercise"]').nth(14).screenshot({ path: artifact('plan_builder_target_switch.png') });
    assert.deepEqual(watched.errors, [], `page errors: ${watched.errors.join('\n')}`);
    assert.deepEqual(watched.failed, [], `failed requests: ${watched.failed.join('\n')}`);
  } finally {
    await context.close();
  }
});

/** Logs in and opens the new-session page of a new patient, with the demo plan previewed. */
async function openBuilder(name, viewport = { width: 1440, height: 900 }) {
  const patient = await therapist.post('/api/patients', { display_name: name });
  const context = await browser.newContext({ viewport });
  const page = await context.newPage();
  const watched = watchPage(page);
  await page.goto(`${server.baseUrl}/`);
  await waitFor(page, 'the dashboard to load', () => window.__bead?.ready === true);
  await logIn(page, 'builder', 'therapist-password-2');
  await page.goto(`${server.baseUrl}/#/patients/${patient.id}/new-session`);
  await waitFor(page, 'the demo plan previewed', () => window.__bead.planPreviews >= 1 && window.__bead.planPreviewError === null
    && window.__bead.planMovements === 8);
  return { context, page, watched };
}

const planJson = async (page) => JSON.parse(await page.inputValue('#plan-json'));
const coords = (page, path) => page.locator(`[data-field="${path}"] input.pb-coord`);
const shownPoint = async (page, path) => Promise.all([0, 1, 2].map((k) => coords(page, path).nth(k).inputValue()));

/**
 * The canvas pixel (CSS, from its padding box; whole, as a mouse gives them) of world point p in
 * the preview's top or side view, as the page maps it (about 0.4 cm a pixel, 0.5 cm steps).
 */
async function pixelOf(page, view, p) {
  const { ox, oy, scale } = (await page.evaluate(() => window.__bead.placeMap))[view];
  const [u, v] = view === 'top' ? [p[1], p[0]] : [p[0], p[2]];
  return { x: Math.round(ox + u * scale), y: Math.round(oy - v * scale) };
}

test('builder: points placed by clicking the top and side views, in cm, refused outside the reach', { timeout: 120_000 }, async () => {
  const { context, page, watched } = await openBuilder('PB-002');
  try {
    const target = 'plan.exercises[0].targets[0]';
    // A click places the first target unless another point is chosen; the views say so.
    assert.equal(await page.evaluate(() => window.__bead.placing), target);
    assert.equal(await page.inputValue('#place-select'), target);
    assert.equal(await page.$eval('#place-select', (s) => s.selectedOptions[0].textContent), 'Exercise 1: Target 1');
    assert.match(await page.textContent('#place-hint'), /^Click the top view to set x and y of Exercise 1: Target 1, now at \(12, 0, 0\) cm; the side view sets x and z\./);
    assert.deepEqual(await page.$$eval('#plan-preview, #plan-preview-side', (cs) => cs.map((c) => getComputedStyle(c).cursor)), ['crosshair', 'crosshair']);
    assert.deepEqual(await page.$$eval('#place-select option', (os) => os.map((o) => o.textContent)),
      ['Exercise 1: Start', 'Exercise 1: Target 1', 'Exercise 1: Target 2']);

    // The target's z typed in cm; a click on the top view sets x and y and keeps it.
    await coords(page, target).nth(2).fill('3');
    const previews = await page.evaluate(() => window.__bead.planPreviews);
    await page.click('#plan-preview', { position: await pixelOf(page, 'top', [0.15, -0.05, 0]) });
    assert.deepEqual(await shownPoint(page, target), ['15', '-5', '3'], 'the target field in cm');
    assert.deepEqual((await planJson(page)).exercises[0].targets[0], [0.15, -0.05, 0.03], 'the plan in metres');
    assert.equal(await page.textContent('#place-message'), 'Exercise 1: Target 1 placed at (15, -5, 3) cm.');
    await waitFor(page, 'the preview of the placed target', (n) => window.__bead.planPreviews > n && window.__bead.planPreviewError === null, previews);
    await page.locator('.ns-preview').screenshot({ path: artifact('plan_builder_placed_top.png') });

    // The side view sets x and z and keeps y.
    await page.click('#plan-preview-side', { position: await pixelOf(page, 'side', [0.1, 0, 0.08]) });
    assert.deepEqual(await shownPoint(page, target), ['10', '-5', '8']);
    assert.deepEqual((await planJson(page)).exercises[0].targets[0], [0.1, -0.05, 0.08]);

    // The point field last focused is the one a click places: the start.
    await coords(page, 'plan.exercises[0].start').nth(0).focus();
    assert.equal(await page.evaluate(() => window.__bead.placing), 'plan.exercises[0].start');
    assert.equal(await page.inputValue('#place-select'), 'plan.exercises[0].start');
    await page.click('#plan-preview', { position: await pixelOf(page, 'top', [-0.05, 0.02, 0]) });
    assert.deepEqual((await planJson(page)).exercises[0].start, [-0.05, 0.02, 0]);
    assert.deepEqual(await shownPoint(page, target), ['10', '-5', '8'], 'the target stays');

    // Outside the reach (36° to the side, the robot turns ±28°): refused in words, nothing written.
    const before = await page.inputValue('#plan-json');
    await page.click('#plan-preview', { position: await pixelOf(page, 'top', [0, 0.33, 0]) });
    const refusal = await page.textContent('#place-message');
    assert.match(refusal, /^Not placed: \(0, 33, 0\) cm is outside the robot's reach: it needs the robot to turn 36°, and the robot turns at most ±28°\. Exercise 1: Start stays at \(-5, 2, 0\) cm\.$/);
    assert.equal(await page.getAttribute('#place-message', 'data-refused'), 'true');
    assert.equal(await page.inputValue('#plan-json'), before, 'the plan is unchanged');
    assert.deepEqual(await shownPoint(page, 'plan.exercises[0].start'), ['-5', '2', '0']);
    // too far toward the patient, from the side view
    await page.click('#plan-preview-side', { position: await pixelOf(page, 'side', [-0.21, 0, 0]) });
    assert.match(await page.textContent('#place-message'), /is 67\.0 cm from the robot's column axis; the robot reaches 29\.0 to 63\.0 cm from it/);
    assert.equal(await page.evaluate(() => window.__bead.placeRefusals), 2);
    await page.locator('.ns-preview').screenshot({ path: artifact('plan_builder_place_refused.png') });

    // A fork's offered targets, chosen from the list; typing still works as before.
    await page.selectOption('[data-testid="pb-add-kind"]', 'fork');
    await page.click('[data-testid="pb-add"]');
    await page.selectOption('#place-select', 'plan.exercises[1].targets[1]');
    assert.match(await page.textContent('#place-hint'), /Exercise 2: Target 2/);
    await page.click('#plan-preview', { position: await pixelOf(page, 'top', [0.08, 0.12, 0]) });
    assert.deepEqual((await planJson(page)).exercises[1].targets[1], [0.08, 0.12, 0]);
    await coords(page, 'plan.exercises[1].targets[1]').nth(1).fill('10');
    assert.deepEqual((await planJson(page)).exercises[1].targets[1], [0.08, 0.1, 0], 'typing after a click keeps the clicked x');
    await waitFor(page, 'the preview of both exercises', () => window.__bead.planPreviewError === null && window.__bead.planMovements === 10);
    assert.equal(await page.evaluate(() => window.__bead.pointsPlaced), 4);
    await page.screenshot({ path: artifact('plan_builder_place.png'), fullPage: true });
    assert.deepEqual(watched.errors, [], `page errors: ${watched.errors.join('\n')}`);
  } finally {
    await context.close();
  }
});

test('builder: a range error of a field typed in cm is said in cm with its label', { timeout: 120_000 }, async () => {
  const { context, page, watched } = await openBuilder('PB-003');
  try {
    await page.selectOption('[data-testid="pb-add-kind"]', 'up_and_over');
    await page.click('[data-testid="pb-add"]');
    const height = '[data-field="plan.exercises[1].height_m"]';
    await page.fill(`${height} input`, '50');
    const expected = 'Lift height must be between 1 and 30 cm (it is 50 cm)';
    await waitFor(page, 'the preview\u2019s range error in cm beside the lift height', (want) => {
      const e = document.querySelector('[data-field="plan.exercises[1].height_m"] > .field-error');
      return e && !e.hidden && e.textContent === want && window.__bead.planFieldError === 'plan.exercises[1].height_m';
    }, expected);
    assert.equal(await page.textContent('#plan-summary'), `The plan cannot run yet: ${expected}`);
    // the API's message stays in SI, naming the field's path
    assert.match(await page.evaluate(() => window.__bead.planPreviewError), /^plan\.exercises\[1\]\.height_m must be between 0\.01 and 0\.3 \(got 0\.5\)/);
    // submitting the plan: the 422 of POST /api/sessions said the same way
    await page.evaluate(() => { const e = document.querySelector('[data-field="plan.exercises[1].height_m"] > .field-error'); e.textContent = ''; e.hidden = true; });
    const [res] = await Promise.all([page.waitForResponse((r) => r.url().endsWith('/api/sessions') && r.request().method() === 'POST'), page.click('#create-session')]);
    assert.equal(res.status(), 422);
    assert.equal((await res.json()).error.field, 'plan.exercises[1].height_m');
    await waitFor(page, 'the submit\u2019s range error in cm', (want) => {
      const e = document.querySelector('[data-field="plan.exercises[1].height_m"] > .field-error');
      return e && !e.hidden && e.textContent === want;
    }, expected);
    assert.match(page.url(), /new-session$/, 'the plan stays on the form');
    await page.locator('[data-testid="pb-exercise"]').nth(1).screenshot({ path: artifact('plan_builder_range_error_cm.png') });
    // a folded length (target radius, in Advanced) too; a field in seconds keeps the server's words
    await page.fill(`${height} input`, '8');
    await page.click('[data-advanced-for="plan.exercises[1]"] > summary');
    await page.fill('[data-field="plan.exercises[1].target_radius_m"] input', '20');
    await waitFor(page, 'the target radius range in cm', () => {
      const e = document.querySelector('[data-field="plan.exercises[1].target_radius_m"] > .field-error');
      return e && !e.hidden && e.textContent === 'Target radius must be between 0.5 and 10 cm (it is 20 cm)'
        && e.closest('details').open;
    });
    await page.fill('[data-field="plan.exercises[1].target_radius_m"] input', '');
    await page.fill('[data-field="plan.exercises[1].duration_s"] input', '40');
    await waitFor(page, 'the duration\u2019s range as the server says it', () => {
      const e = document.querySelector('[data-field="plan.exercises[1].duration_s"] > .field-error');
      return e && !e.hidden && /duration_s must be between 0\.2 and 30/.test(e.textContent);
    });
    assert.deepEqual(watched.errors, [], `page errors: ${watched.errors.join('\n')}`);
  } finally {
    await context.close();
  }
});
