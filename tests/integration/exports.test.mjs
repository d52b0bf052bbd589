// Exports and reports of a 10-minute session against the real server and a real SQLite file:
// the streamed JSON and CSV exports parse back to the same samples, the server's memory stays
// flat while it streams ~350 MB, `bead export` writes the same bytes, and the HTML and PDF
// reports come out.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  LIMP, CSV_HEADER, expectJson, expectError, createPatient, createSession, command,
  waitForState, waitForSettled, runBead, sha256,
} from './lib/bead.mjs';

// 75 repetitions of 2 targets with returns: 300 movements of 2 s, 600 s of session time.
const TEN_MINUTES = {
  exercises: [{
    kind: 'point_to_point', mode: 'passive', targets: [[0.12, 0, 0], [0, 0.1, 0.05]],
    return_to_start: true, duration_s: 1.5, rest_s: 0.5, repetitions: 75,
  }],
};

// Streams a GET to a file: {status, headers, bytes}.
function download(server, urlPath, file) {
  return new Promise((resolve, reject) => {
    http.get(server.url + urlPath, { headers: server.authHeaders() }, (res) => {
      const out = fs.createWriteStream(file);
      res.pipe(out);
      out.on('finish', () => resolve({ status: res.statusCode, headers: res.headers, bytes: fs.statSync(file).size }));
      res.on('error', reject);
    }).on('error', reject);
  });
}

function peakRssMb(pid) {
  const status = fs.readFileSync(`/proc/${pid}/status`, 'utf8');
  return Number(/VmHWM:\s+(\d+) kB/.exec(status)[1]) / 1024;
}

describe('exports and reports of a 10-minute session', () => {
  let tmp;
  let server;
  let patient;
  let session;
  let jsonDoc;

  before(async () => {
    tmp = makeTempDir('bead-it-exports-');
    server = await startServer({ dbPath: path.join(tmp.dir, 'bead.db'), dir: tmp.dir });
    patient = await createPatient(server, { display_name: 'EXPORT <1> & "two"' });
    session = await createSession(server, patient.id, { pacing: 'fast', plan: TEN_MINUTES, patientModel: LIMP });
    await command(server, session.id, 'start');
    await waitForState(server, session.id, ['completed'], 120_000);
    session = await waitForSettled(server, session.id, 60_000);
  });

  after(async () => {
    if (server) await server.stop();
    tmp?.cleanup();
  });

  test('the JSON and CSV exports stream in chunks and parse back to the same 600,600 samples', async () => {
    const rssBefore = peakRssMb(server.child.pid);
    const t0 = Date.now();
    const jsonFile = path.join(tmp.dir, 'export.json');
    const j = await download(server, `/api/sessions/${session.id}/export?format=json`, jsonFile);
    const csvFile = path.join(tmp.dir, 'export.csv');
    const c = await download(server, `/api/sessions/${session.id}/export?format=csv`, csvFile);
    const seconds = (Date.now() - t0) / 1000;
    const rssAfter = peakRssMb(server.child.pid);
    assert.equal(j.status, 200);
    assert.equal(c.status, 200);
    for (const r of [j, c]) {
      assert.equal(r.headers['transfer-encoding'], 'chunked', 'a large export is sent chunked');
      assert.equal(r.headers['content-length'], undefined);
    }
    assert.match(j.headers['content-type'], /^application\/json/);
    assert.match(c.headers['content-disposition'], /attachment; filename="session-\d+-telemetry\.csv"/);
    console.log(`# exported ${((j.bytes + c.bytes) / 1e6).toFixed(0)} MB in ${seconds.toFixed(1)} s; ` +
                `server peak RSS ${rssBefore.toFixed(0)} -> ${rssAfter.toFixed(0)} MB`);
    assert.ok(j.bytes + c.bytes > 200e6, `expected a few hundred MB of export, got ${j.bytes + c.bytes} bytes`);
    assert.ok(rssAfter - rssBefore < 64,
              `streaming: the server's peak memory grew by ${(rssAfter - rssBefore).toFixed(0)} MB while exporting ` +
              `${((j.bytes + c.bytes) / 1e6).toFixed(0)} MB; expected well under 64 MB`);

    jsonDoc = JSON.parse(fs.readFileSync(jsonFile, 'utf8'));
    assert.equal(jsonDoc.format, 'bead-session-export');
    assert.equal(jsonDoc.session.id, session.id);
    assert.equal(jsonDoc.patient.display_name, 'EXPORT <1> & "two"');
    assert.equal(jsonDoc.trials.length, 300);
    assert.ok(jsonDoc.trials.every((t) => t.metrics && t.analysis_version >= 1), 'every trial with its metrics');
    assert.deepEqual(jsonDoc.events.map((e) => e.state).filter(Boolean), ['running', 'completed']);
    const rows = jsonDoc.telemetry.samples;
    assert.deepEqual(jsonDoc.telemetry.columns.join(','), CSV_HEADER);
    // 300 movements of 2 s, each with its few ticks of settling at the target.
    assert.ok(rows.length >= 600_000 && rows.length < 601_500,
              `expected 10 min at 1 kHz and a little settling, 600,000 to 601,500 samples, got ${rows.length}`);

    const lines = fs.readFileSync(csvFile, 'utf8').split('\n');
    assert.equal(lines[0], CSV_HEADER);
    assert.equal(lines.at(-1), '', 'the CSV ends with a newline');
    assert.equal(lines.length - 2, rows.length, 'one CSV row per JSON sample');
    for (let i = 0; i < rows.length; i++) {
      const cells = lines[i + 1].split(',');
      const r = rows[i];
      for (let k = 0; k < 16; k++) {
        if (Number(cells[k]) !== r[k]) assert.fail(`sample ${i}, ${jsonDoc.telemetry.columns[k]}: CSV ${cells[k]} vs JSON ${r[k]}`);
      }
      if (Number(cells[16]) !== r[16] || cells[17] !== r[17] || Number(cells[18]) !== r[18]) {
        assert.fail(`sample ${i}: CSV "${lines[i + 1]}" vs JSON ${JSON.stringify(r)}`);
      }
      if (i > 0 && Math.abs(r[0] - rows[i - 1][0] - 0.001) > 1e-9) assert.fail(`sample ${i}: t_s step ${r[0] - rows[i - 1][0]}`);
    }
    // The stored trials are the API's.
    const api = expectJson(await server.get(`/api/sessions/${session.id}/trials`), 200, 'trials');
    assert.deepEqual(jsonDoc.trials, api.trials);
  });

  test('bead export writes the same bytes as the HTTP export, while the server runs', async () => {
    const out = path.join(tmp.dir, 'cli.csv');
    const r = runBead(['export', '--db', server.dbPath, '--session', String(session.id), '--format', 'csv', '--out', out]);
    assert.equal(r.status, 0, `bead export: ${r.stderr}`);
    assert.equal(sha256(fs.readFileSync(out)), sha256(fs.readFileSync(path.join(tmp.dir, 'export.csv'))));
    assert.ok(fs.readdirSync(tmp.dir).every((f) => !f.startsWith('cli.csv.partial')), 'no partial file left');
    const trials = runBead(['export', '--db', server.dbPath, '--session', String(session.id), '--format', 'csv', '--table', 'trials']);
    assert.equal(trials.status, 0, trials.stderr);
    const header = trials.stdout.split('\n')[0].split(',');
    assert.deepEqual(header.slice(0, 4), ['index', 'exercise', 'repetition', 'kind']);
    assert.ok(header.includes('metrics_sparc'), `trials CSV columns: ${header}`);
    assert.equal(trials.stdout.trim().split('\n').length, 301);

    const missing = runBead(['export', '--db', server.dbPath, '--session', '999', '--format', 'json']);
    assert.equal(missing.status, 2);
    assert.match(missing.stderr, /--session: no session 999/);
    const badFormat = runBead(['export', '--db', server.dbPath, '--session', String(session.id), '--format', 'xml']);
    assert.equal(badFormat.status, 2);
    assert.match(badFormat.stderr, /--format/);
    const noDb = runBead(['export', '--db', path.join(tmp.dir, 'none.db'), '--session', '1']);
    assert.equal(noDb.status, 2);
    assert.ok(!fs.existsSync(path.join(tmp.dir, 'none.db')), 'bead export must not create a database');

    // --device as for bead serve and bead reanalyze: read and checked, its errors naming the field.
    const device = path.join(tmp.dir, 'device.json');
    fs.writeFileSync(device, JSON.stringify({ force_cap_n: 100, arm: { breakaway_force_n: 60 } }));
    const withDevice = runBead(['export', '--db', server.dbPath, '--session', String(session.id), '--format', 'csv', '--table', 'trials', '--device', device]);
    assert.equal(withDevice.status, 0, withDevice.stderr);
    assert.equal(withDevice.stdout, trials.stdout, 'the default device given as a file exports the same trials');
    const badDevice = path.join(tmp.dir, 'bad-device.json');
    fs.writeFileSync(badDevice, JSON.stringify({ force_cap_n: 500 }));
    const bad = runBead(['export', '--db', server.dbPath, '--session', String(session.id), '--out', path.join(tmp.dir, 'bad.json'), '--device', badDevice]);
    assert.equal(bad.status, 2);
    assert.match(bad.stderr, /^bead export: device\.force_cap_n must be between 1\.0 and 100\.0 \(got 500\)/);
    assert.ok(!fs.existsSync(path.join(tmp.dir, 'bad.json')), 'no export written with a bad device file');
  });

  test('bad export requests name the field', async () => {
    expectError(await server.get(`/api/sessions/${session.id}/export?format=xml`), 422, 'invalid_field', 'format', 'format=xml');
    expectError(await server.get(`/api/sessions/${session.id}/export?format=json&table=trials`), 422, 'invalid_field', 'table', 'json with table');
    expectError(await server.get(`/api/sessions/${session.id}/export?format=csv&table=nope`), 422, 'invalid_field', 'table', 'table=nope');
    expectError(await server.get('/api/sessions/987654/export?format=csv'), 404, 'not_found', undefined, 'unknown session');
    expectError(await server.get(`/api/sessions/${session.id}/report?format=docx`), 422, 'invalid_field', 'format', 'report format');
  });

  test('the session and patient reports are printable HTML with plots, and PDF', async () => {
    const s = await server.get(`/api/sessions/${session.id}/report`);
    assert.equal(s.status, 200);
    assert.match(s.headers['content-type'], /^text\/html/);
    for (const part of ['<h2>Plan</h2>', '<h2>Trials</h2>', '<h2>Path and speed</h2>', '<h2>Safety events</h2>']) {
      assert.ok(s.text.includes(part), `session report: expected ${part}`);
    }
    assert.equal((s.text.match(/<svg/g) ?? []).length, 3, 'session report: path top and side views and the speed plot');
    assert.ok(s.text.includes('EXPORT &lt;1&gt; &amp; &quot;two&quot;'), 'the patient name, escaped');
    assert.ok(!s.text.includes('<script'), 'no script in a report');
    assert.equal((s.text.match(/<tr>/g) ?? []).length >= 300, true, 'a row per trial');

    const p = await server.get(`/api/patients/${patient.id}/report`);
    assert.equal(p.status, 200);
    assert.ok(p.text.includes('Progress over sessions'));
    assert.ok((p.text.match(/<svg/g) ?? []).length >= 5, 'patient report: a chart per key metric');

    for (const url of [`/api/sessions/${session.id}/report?format=pdf`, `/api/patients/${patient.id}/report?format=pdf`]) {
      const file = path.join(tmp.dir, 'report.pdf');
      const r = await download(server, url, file);
      assert.equal(r.status, 200, `${url}: ${fs.readFileSync(file, 'utf8').slice(0, 300)}`);
      assert.equal(r.headers['content-type'], 'application/pdf');
      const bytes = fs.readFileSync(file);
      assert.equal(bytes.subarray(0, 5).toString('latin1'), '%PDF-', `${url}: expected a PDF`);
      assert.ok(bytes.length > 10_000, `${url}: a PDF of ${bytes.length} bytes is too small to hold the report`);
    }
    expectError(await server.get('/api/patients/987654/report'), 404, 'not_found', undefined, 'unknown patient');
  });
});
