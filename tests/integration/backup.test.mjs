// `bead backup` copies the database while `bead serve` writes to it (a realtime session
// recording), `bead check` finds the copy sound, and a second server started on the copy
// serves the completed session's trials as the first did.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import {
  expectJson, createPatient, createSession, command, getSession, waitForState, waitForSettled,
  runBead, sleep,
} from './lib/bead.mjs';

describe('bead backup and bead check against a running server', () => {
  let tmp;
  let server;
  let copyServer;

  before(() => {
    tmp = makeTempDir('bead-it-backup-');
  });

  after(async () => {
    if (server?.running) await server.stop();
    if (copyServer?.running) await copyServer.stop();
    tmp?.cleanup();
  });

  test('a backup taken while a realtime session records opens as a sound Bead database with the completed session', async (t) => {
    const dbPath = path.join(tmp.dir, 'bead.db');
    const out = path.join(tmp.dir, 'backup', 'bead-copy.db');
    fs.mkdirSync(path.dirname(out));
    server = await startServer({ dbPath, dir: tmp.dir });
    const patient = await createPatient(server, { display_name: 'BACKUP-1', birth_year: 1949, affected_side: 'left' });
    const fast = await createSession(server, patient.id, { pacing: 'fast' });
    await command(server, fast.id, 'start');
    await waitForState(server, fast.id, 'completed', 30_000);
    const done = await waitForSettled(server, fast.id);
    const trials = expectJson(await server.get(`/api/sessions/${fast.id}/trials`), 200, 'GET trials').trials;
    assert.equal(trials.length, 8, `fast session: expected 8 trials, got ${trials.length}`);

    const rt = await createSession(server, patient.id, { pacing: 'realtime' });
    await command(server, rt.id, 'start');
    let live;
    do {
      await sleep(50);
      live = await getSession(server, rt.id);
    } while (live.state === 'running' && live.t_s < 0.5);
    assert.equal(live.state, 'running', `realtime session: expected "running", got ${live.state}`);

    const started = Date.now();
    const backup = runBead(['backup', '--db', dbPath, '--out', out]);
    const wallMs = Date.now() - started;
    assert.equal(backup.status, 0, `bead backup: expected exit 0, got ${backup.status}\nstdout: ${backup.stdout}\nstderr: ${backup.stderr}`);
    const lines = backup.stdout.split('\n').filter((l) => l.length);
    assert.equal(lines.length, 1, `bead backup: expected one line of JSON on stdout, got ${JSON.stringify(backup.stdout)}`);
    const summary = JSON.parse(lines[0]);
    for (const k of ['pages', 'bytes', 'seconds', 'schema_version']) {
      assert.equal(typeof summary[k], 'number', `bead backup summary: expected a number ${k}, got ${lines[0]}`);
    }
    assert.equal(summary.integrity, 'ok', `bead backup summary: ${lines[0]}`);
    assert.equal(summary.bytes, fs.statSync(out).size, `bead backup: expected bytes = the size of ${out}, got ${lines[0]}`);
    assert.ok(summary.pages > 0 && summary.schema_version >= 2, `bead backup summary: ${lines[0]}`);
    assert.deepEqual(fs.readdirSync(path.dirname(out)), ['bead-copy.db'],
                     'bead backup: expected the copy alone in its directory (no temporary or -wal file left)');
    const note = `backup of ${summary.bytes} bytes (${summary.pages} pages) in ${summary.seconds} s ` +
                 `(${wallMs} ms wall for the bead backup process)`;
    t.diagnostic(note);

    // The recording went on meanwhile, not held up.
    const after = await getSession(server, rt.id);
    assert.equal(after.state, 'running', `realtime session after the backup: expected "running", got ${after.state}`);
    assert.ok(after.t_s > live.t_s, `realtime session: expected t_s to advance past ${live.t_s} during the backup, got ${after.t_s}`);

    // An existing --out is refused, naming the option, unless --force.
    const again = runBead(['backup', '--db', dbPath, '--out', out]);
    assert.equal(again.status, 2, `bead backup onto an existing file: expected exit 2, got ${again.status}: ${again.stderr}`);
    assert.match(again.stderr, /--out: .*already exists.*--force/, `bead backup onto an existing file: ${again.stderr}`);
    assert.equal(fs.statSync(out).size, summary.bytes, 'the refused backup must leave the existing file as it was');

    const check = runBead(['check', '--db', out]);
    assert.equal(check.status, 0, `bead check on the copy: expected exit 0, got ${check.status}\nstdout: ${check.stdout}\nstderr: ${check.stderr}`);
    const report = JSON.parse(check.stdout);
    assert.equal(report.integrity, 'ok', `bead check on the copy: ${check.stdout}`);
    assert.equal(report.schema_version, summary.schema_version, `bead check on the copy: ${check.stdout}`);

    await command(server, rt.id, 'stop');

    // A second server on the copy: the completed session as it was; the realtime one, running
    // when the copy was taken, is interrupted there.
    copyServer = await startServer({ dbPath: out, dir: tmp.dir, adminPassword: server.adminPassword });
    const copied = await getSession(copyServer, fast.id);
    assert.equal(copied.state, 'completed', `the copy: expected the fast session completed, got ${copied.state}`);
    assert.equal(copied.trials_completed, done.trials_completed, 'the copy: expected the same trials_completed');
    const copiedTrials = expectJson(await copyServer.get(`/api/sessions/${fast.id}/trials`), 200, 'GET trials on the copy').trials;
    assert.deepEqual(copiedTrials, trials, 'the copy: expected the completed session\'s trials as the first server served them');
    const copiedRt = await getSession(copyServer, rt.id);
    assert.equal(copiedRt.state, 'interrupted', `the copy: expected the realtime session, running at the backup, interrupted; got ${copiedRt.state}`);
  });
});
