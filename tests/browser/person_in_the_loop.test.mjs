// A person in the loop, in Chromium against the real server: the therapist opens "Patient
// screen" on a session of a human patient (the dashboard's dialog gives the code), the patient
// screen joins with it, the session starts, and a scripted person moves the arm with the
// pointer, as a patient at a touch screen would:
// - a fork (active-assisted): pointing at the left target selects the left one, pointing at the
//   right target the right one;
// - a reach in active-assisted mode: the movement waits for the person (3 s without a push, no
//   start) and starts when they push;
// - the person's path is in the stored telemetry (the hand goes where they pointed) and in the
//   trial metrics (the robot's share of the work is below all of it).
//   BEAD_BIN=build/bead BEAD_WEB=$PWD/web BEAD_ARTIFACTS=/tmp/bead-art node --test tests/browser/person_in_the_loop.test.mjs
// Screenshots: person-*.png in $BEAD_ARTIFACTS.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import {
  startServer, launchBrowser, waitFor, waitState, logIn, apiAs, watchPage, artifact,
} from './lib/harness.mjs';

const LEFT = [0.12, -0.12, 0];
const RIGHT = [0.12, 0.12, 0];
const AHEAD = [0.14, 0, 0];
const WAIT_BEFORE_PUSH_S = 3;

// Two forks (each followed by the way back), then a reach the person must start.
const PLAN = {
  exercises: [
    {
      kind: 'fork', mode: 'active_assisted', start: [0, 0, 0], targets: [LEFT, RIGHT],
      return_to_start: true, repetitions: 2, rest_s: 1.5, duration_s: 2, initiation_timeout_s: 4,
    },
    {
      kind: 'point_to_point', mode: 'active_assisted', start: [0, 0, 0], targets: [AHEAD],
      rest_s: 1.5, duration_s: 2, initiation_timeout_s: 30,
    },
  ],
};

let server;
let browser;
let admin;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

/** page.waitForFunction on the patient screen's hook, saying what it held on a timeout. */
async function waitScreen(page, what, fn, arg, timeout = 20_000) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 20 });
  } catch (err) {
    const h = await page.evaluate(() => JSON.stringify({ ...window.__patientScreen })).catch(() => 'unavailable');
    throw new Error(`timed out after ${timeout / 1000} s waiting for ${what}\n  __patientScreen = ${h.slice(0, 1500)}\n  (${err.message.split('\n')[0]})`);
  }
}

/** The client point of the room over robot-frame point p (as drawn now), and what is there. */
async function screenPointOf(page, p) {
  return page.evaluate((target) => {
    const hook = window.__patientScreen;
    const shown = hook.targets.find((t) => Math.hypot(t.p[0] - target[0], t.p[1] - target[1], t.p[2] - target[2]) < 1e-6);
    if (!shown) return { error: `no target drawn at ${JSON.stringify(target)}; drawn: ${JSON.stringify(hook.targets.map((t) => t.p))}` };
    const box = document.getElementById('room').getBoundingClientRect();
    const x = box.left + shown.screen[0];
    const y = box.top + shown.screen[1];
    const under = document.elementFromPoint(x, y);
    return { x, y, onRoom: !!under?.closest('#room'), under: under ? `${under.tagName}#${under.id}.${under.className}` : null };
  }, p);
}

/** The scripted person: presses on the room at the target and keeps pointing there for `ms`. */
async function pointAt(page, target, ms) {
  const at = await screenPointOf(page, target);
  assert.ok(!at.error, at.error);
  assert.ok(at.onRoom, `the target's point on the screen is on the room, not under ${at.under}`);
  await page.mouse.move(at.x, at.y);
  await page.mouse.down();
  const end = Date.now() + ms;
  // A finger is never quite still: small moves around the point.
  for (let i = 0; Date.now() < end; i++) {
    await page.mouse.move(at.x + (i % 2 ? 1 : -1), at.y);
    await page.waitForTimeout(50);
  }
  await page.mouse.up();
}

async function trials(sessionId) {
  return (await admin.get(`/api/sessions/${sessionId}/trials`)).trials;
}

async function until(what, fn, timeout = 20_000) {
  const end = Date.now() + timeout;
  let last;
  while (!(last = await fn())) {
    if (Date.now() > end) throw new Error(`timed out after ${timeout / 1000} s waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 100));
  }
  return last;
}

test('a person drives a fork left and right, and starts an active-assisted reach by pushing', { timeout: 240_000 }, async () => {
  const patient = await admin.post('/api/patients', { display_name: 'Jonas Weber', affected_side: 'right' });
  const session = await admin.post('/api/sessions', {
    patient_id: patient.id, plan: PLAN, patient_model: { kind: 'human' }, pacing: 'realtime',
  });

  // The therapist: the session page, "Patient screen", the code.
  const therapistContext = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const therapist = await therapistContext.newPage();
  const therapistWatch = watchPage(therapist);
  const screenContext = await browser.newContext({ viewport: { width: 1280, height: 720 } });
  const screen = await screenContext.newPage();
  const screenWatch = watchPage(screen);
  try {
    await therapist.goto(`${server.baseUrl}/`);
    await logIn(therapist, 'admin', server.adminPassword);
    await therapist.goto(`${server.baseUrl}/#/sessions/${session.id}`);
    await waitState(therapist, 'created');
    await therapist.click('#patient-screen');
    await waitFor(therapist, 'a code in the dialog', () => /^[A-Z2-9]{6}$/.test(document.querySelector('#psd-code')?.textContent || ''));
    const code = await therapist.textContent('#psd-code');

    // The patient's screen joins with the code.
    await screen.goto(`${server.baseUrl}/patient?code=${code}`);
    await waitScreen(screen, 'the joined screen', () => window.__patientScreen.mode === 'live' && window.__patientScreen.socket === 'live');
    await waitScreen(screen, 'the hello screen', () => window.__patientScreen.overlay === 'waiting');
    await waitFor(therapist, 'the screen listed as connected', () => [...document.querySelectorAll('#psd-list li')].some((li) => li.dataset.status === 'connected'));
    await therapist.keyboard.press('Escape');

    await admin.post(`/api/sessions/${session.id}/start`);
    await waitState(therapist, 'running');

    // The first fork: the person points at the left target as soon as the movement is cued.
    await waitScreen(screen, 'the first fork cued', () => window.__patientScreen.trial === 0 && window.__patientScreen.targets.length === 2);
    await screen.screenshot({ path: artifact('person-fork-cued.png') });
    await pointAt(screen, LEFT, 1500);
    await screen.screenshot({ path: artifact('person-fork-left.png') });
    let done = await until('the first fork stored', async () => { const t = await trials(session.id); return t.length >= 1 && t; });
    assert.equal(done[0].kind, 'fork');
    assert.equal(done[0].selected_target, 0, `pointing left selected the left target: ${JSON.stringify(done[0])}`);
    assert.equal(done[0].robot_initiated, false, 'the person started it, not the robot');

    // The way back (the robot starts it after 4 s), then the second fork: the right target.
    await waitScreen(screen, 'the second fork cued', () => window.__patientScreen.trial === 2 && window.__patientScreen.targets.length === 2, null, 30_000);
    await pointAt(screen, RIGHT, 1500);
    done = await until('the second fork stored', async () => { const t = await trials(session.id); return t.length >= 3 && t; });
    assert.equal(done[2].selected_target, 1, `pointing right selected the right target: ${JSON.stringify(done[2])}`);
    assert.equal(done[2].robot_initiated, false);

    // The reach: cued, and the person waits before pushing; it must not start meanwhile.
    const reachIndex = await until('the reach cued', async () => {
      const h = await screen.evaluate(() => ({ trial: window.__patientScreen.trial, targets: window.__patientScreen.targets.map((t) => t.p) }));
      return h.trial >= 4 && h.targets.length === 1 && Math.abs(h.targets[0][0] - AHEAD[0]) < 1e-6 && h.trial;
    }, 40_000);
    await screen.waitForTimeout(WAIT_BEFORE_PUSH_S * 1000);
    await screen.screenshot({ path: artifact('person-reach-waiting.png') });
    await pointAt(screen, AHEAD, 2500);
    done = await until('the reach stored', async () => { const t = await trials(session.id); return t.find((x) => x.index === reachIndex); });
    assert.equal(done.robot_initiated, false, `the person started the reach: ${JSON.stringify(done)}`);
    assert.ok(done.initiation_s >= WAIT_BEFORE_PUSH_S - 0.5, `the reach waited for the push: initiation after ${done.initiation_s} s`);
    assert.equal(done.outcome, 'reached', `the reach reached its target: ${JSON.stringify(done)}`);

    // That was the plan's last movement: the session completes, on both screens.
    await waitState(therapist, 'completed');
    await waitScreen(screen, 'the end screen', () => window.__patientScreen.overlay === 'end', null, 10_000);

    // The person's path in the stored telemetry and the trial metrics.
    const all = await trials(session.id);
    const pathOf = (t) => admin.get(`/api/sessions/${session.id}/trials/${t.index}/path?rate_hz=100`);
    for (const [index, target, side] of [[0, LEFT, 'left'], [2, RIGHT, 'right']]) {
      const path = await pathOf(all[index]);
      assert.ok(path.position.length > 50, `telemetry of the ${side} fork (${path.position.length} samples)`);
      const end = path.position.at(-1);
      assert.ok(Math.hypot(end[0] - target[0], end[1] - target[1]) < 0.03, `the hand went to the ${side} target: ${JSON.stringify(end)}`);
      const ratio = all[index].metrics?.assistance_ratio;
      assert.ok(Number.isFinite(ratio) && ratio < 0.95, `the person did part of the ${side} fork's work (robot's share ${ratio})`);
    }
    const reach = all.find((t) => t.index === reachIndex);
    const path = await pathOf(reach);
    const pushedAt = reach.start_s + reach.initiation_s;
    const before = path.position.filter((p, i) => path.t[i] < pushedAt - 0.05);
    assert.ok(before.length > 100, `telemetry of the wait before the push (${before.length} samples)`);
    const drift = Math.max(...before.map((p) => Math.hypot(p[0] - reach.from[0], p[1] - reach.from[1], p[2] - reach.from[2])));
    assert.ok(drift < 0.01, `the hand stayed at the start until the push (moved ${(drift * 1000).toFixed(1)} mm)`);
    assert.ok(Number.isFinite(reach.metrics?.assistance_ratio), 'the reach has its metrics');

    assert.deepEqual(screenWatch.errors, [], 'no errors on the patient screen');
    assert.deepEqual(therapistWatch.errors, [], 'no errors on the therapist\u2019s page');
  } catch (err) {
    await screen.screenshot({ path: artifact('person-failure-screen.png') }).catch(() => {});
    await therapist.screenshot({ path: artifact('person-failure-therapist.png') }).catch(() => {});
    err.message += `\n  screenshots: ${artifact('person-failure-*.png')}\n  server log:\n${server.log().slice(-3000)}`;
    throw err;
  } finally {
    await screenContext.close();
    await therapistContext.close();
  }
});
