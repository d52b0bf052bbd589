// The plan builder is built from the server's plan schema (GET /api/schema/plan): with one
// exercise of every kind and mode in the builder, every field the schema gives that exercise is
// on its card with its help and its default (a number's placeholder, the data-default of the
// others); the plan's own fields too. A screenshot of the builder goes to BEAD_ARTIFACTS.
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
