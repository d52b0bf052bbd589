// The live view over a long realtime session: frames per second and the JS heap after
// BEAD_SOAK_SECONDS (default 60; the ten-minute figure of docs/benchmarks.md is
// BEAD_SOAK_SECONDS=600) of 50 Hz telemetry, measured in Debian's chromium.
// Fails when the heap grows (the plot buffers and the 3D path are bounded) or the page stops
// keeping up. Prints the figures and writes them to $BEAD_ARTIFACTS/soak.json.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';

import { startServer, launchBrowser, waitFor, waitState, hooks, logIn, apiAs, artifact } from './lib/harness.mjs';

const SOAK_S = Number(process.env.BEAD_SOAK_SECONDS || 60);
const WARM_S = Math.min(60, SOAK_S / 4);

let server;
let browser;
let session;

before(async () => {
  server = await startServer();
  browser = await launchBrowser();
  const admin = await apiAs(server.baseUrl, 'admin', server.adminPassword);
  const patient = await admin.post('/api/patients', { display_name: 'SOAK-1' });
  // long enough for the soak: 4 movements of 2.5 s per repetition, up to 100 repetitions
  const plan = { exercises: [{ kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0], [0.05, 0.1, 0.05]],
    return_to_start: true, duration_s: 2, rest_s: 0.5, repetitions: Math.min(100, Math.ceil(SOAK_S / 10) + 2) }] };
  session = await admin.post('/api/sessions', { patient_id: patient.id, plan, patient_model: { strength: 0, seed: 3 }, pacing: 'realtime' });
});

after(async () => {
  if (browser) await browser.close().catch(() => {});
  if (server) await server.stop();
});

/** JS heap in use after a full garbage collection (CDP), in MB. */
async function heapMb(cdp) {
  await cdp.send('HeapProfiler.collectGarbage');
  const { usedSize } = await cdp.send('Runtime.getHeapUsage');
  return usedSize / 1e6;
}

/** Mean frames per second and telemetry frames per second over `seconds`. */
async function rates(page, seconds) {
  const a = await hooks(page);
  const t0 = Date.now();
  const fpsSamples = [];
  while (Date.now() - t0 < seconds * 1000) {
    await page.waitForTimeout(1000);
    fpsSamples.push((await hooks(page)).fps);
  }
  const b = await hooks(page);
  const dt = (Date.now() - t0) / 1000;
  return {
    fps: fpsSamples.reduce((x, y) => x + y, 0) / fpsSamples.length,
    fpsMin: Math.min(...fpsSamples),
    renderMsMax: b.renderMsMax,
    telemetryFps: (b.framesReceived - a.framesReceived) / dt,
    sceneRendersPerS: (b.sceneRenders - a.sceneRenders) / dt,
  };
}

test(`soak: the live view over ${SOAK_S} s of a realtime session`, { timeout: (SOAK_S + 180) * 1000 }, async () => {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  const cdp = await context.newCDPSession(page);
  try {
    await page.goto(`${server.baseUrl}/`);
    await waitFor(page, 'the dashboard', () => window.__bead?.ready === true);
    await logIn(page, 'admin', server.adminPassword);
    await page.goto(`${server.baseUrl}/#/sessions/${session.id}`);
    await waitState(page, 'created');
    await page.click('#start');
    await waitState(page, 'running');
    await waitFor(page, 'the live link', () => window.__bead.socket === 'live' && window.__bead.sceneRenders > 10);
    const started = Date.now();
    await page.waitForTimeout(WARM_S * 1000);
    const warm = { t_s: (Date.now() - started) / 1000, heapMb: await heapMb(cdp), ...(await rates(page, 10)) };
    while (Date.now() - started < SOAK_S * 1000) await page.waitForTimeout(Math.min(30_000, SOAK_S * 1000 - (Date.now() - started)));
    const end = { t_s: (Date.now() - started) / 1000, ...(await rates(page, 10)), heapMb: await heapMb(cdp) };
    const h = await hooks(page);
    const dom = await page.evaluate(() => document.getElementsByTagName('*').length);
    const figures = { soak_s: SOAK_S, warm, end, state: h.state, framesReceived: h.framesReceived, plotPoints: h.plotPoints,
      trailPoints: h.trailPoints, trials: h.trials, domNodes: dom, heapGrowthMb: end.heapMb - warm.heapMb };
    fs.writeFileSync(artifact('soak.json'), `${JSON.stringify(figures, null, 2)}\n`);
    console.log(`soak: after ${end.t_s.toFixed(0)} s: ${end.fps.toFixed(1)} fps (min ${end.fpsMin}), `
      + `${end.telemetryFps.toFixed(1)} telemetry frames/s, JS heap ${end.heapMb.toFixed(1)} MB `
      + `(${warm.heapMb.toFixed(1)} MB at ${warm.t_s.toFixed(0)} s), ${dom} DOM nodes, longest frame ${end.renderMsMax} ms`);
    await page.screenshot({ path: artifact('soak-live.png') });
    assert.equal(h.state, 'running', 'the session still runs at the end of the soak');
    assert.ok(end.telemetryFps > 40, `the telemetry keeps arriving at about 50 Hz (${end.telemetryFps.toFixed(1)})`);
    // (a loose bound: chromium draws WebGL on the CPU here, and CI machines are shared)
    assert.ok(end.fps >= 10, `the page keeps drawing at 10 fps or more (${end.fps.toFixed(1)})`);
    assert.ok(end.heapMb < warm.heapMb + 10, `the JS heap stays flat: ${warm.heapMb.toFixed(1)} → ${end.heapMb.toFixed(1)} MB`);
    assert.ok(h.plotPoints < 2500, `the speed plot holds its window only (${h.plotPoints} points)`);
    await page.click('#stop');
    await waitState(page, 'stopped');
  } finally {
    await context.close();
  }
});
