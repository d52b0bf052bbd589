// `bead serve` on a database it must not use: a file that is not SQLite, a Bead database from a
// newer version, a directory it cannot write. Each is refused at start with a clear message and
// the file is left byte for byte as it was.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir, requiredEnv } from './lib/server.mjs';
import { createPatient, sha256 } from './lib/bead.mjs';

function serve(dbPath) {
  const r = spawnSync(requiredEnv('BEAD_BIN'), ['serve', '--port', '0', '--db', dbPath],
                      { encoding: 'utf8', timeout: 20_000 });
  return { status: r.status, stdout: r.stdout, stderr: r.stderr };
}

// Makes `dir` unwritable: chmod for a normal user, the immutable attribute for root. False when
// this machine cannot.
function makeUnwritable(dir, on) {
  if (process.getuid() !== 0) {
    fs.chmodSync(dir, on ? 0o500 : 0o700);
    return true;
  }
  return spawnSync('chattr', [on ? '+i' : '-i', dir]).status === 0;
}

describe('storage: databases bead serve refuses at start', () => {
  let tmp;
  before(() => { tmp = makeTempDir('bead-it-storage-'); });
  after(() => tmp?.cleanup());

  test('a file that is not a SQLite database', () => {
    const file = path.join(tmp.dir, 'notes.db');
    fs.writeFileSync(file, 'patient notes, not a database\n'.repeat(100));
    const before = sha256(fs.readFileSync(file));
    const r = serve(file);
    assert.notEqual(r.status, 0, 'bead serve must refuse it');
    assert.match(r.stderr, /is not an SQLite database/);
    assert.match(r.stderr, /left unchanged/);
    assert.equal(sha256(fs.readFileSync(file)), before, 'the file must not be modified');
    assert.ok(!fs.existsSync(`${file}-wal`), 'no -wal file next to it');
  });

  test('a Bead database of a newer schema version', async () => {
    const file = path.join(tmp.dir, 'newer.db');
    const server = await startServer({ dbPath: file, dir: tmp.dir });
    await createPatient(server, { display_name: 'KEEP-ME' });
    assert.equal((await server.stop()).code, 0);
    // PRAGMA user_version is the big-endian 32-bit number at byte 60 of the file's header.
    const bytes = fs.readFileSync(file);
    bytes.writeUInt32BE(999, 60);
    fs.writeFileSync(file, bytes);
    const before = sha256(fs.readFileSync(file));
    const r = serve(file);
    assert.notEqual(r.status, 0, 'bead serve must refuse a newer schema');
    assert.match(r.stderr, /999/, `the message names the file's version: ${r.stderr}`);
    assert.match(r.stderr, /newer/);
    assert.equal(sha256(fs.readFileSync(file)), before, 'the newer file must not be modified');
  });

  test('a directory it cannot write', (t) => {
    const dir = path.join(tmp.dir, 'locked');
    fs.mkdirSync(dir);
    if (!makeUnwritable(dir, true)) {
      t.skip('cannot make a directory unwritable here');
      return;
    }
    try {
      const r = serve(path.join(dir, 'bead.db'));
      assert.notEqual(r.status, 0);
      assert.match(r.stderr, /cannot open the database/);
      assert.match(r.stderr, /is it writable\?/);
      assert.deepEqual(fs.readdirSync(dir), [], 'nothing created in the directory');
    } finally {
      makeUnwritable(dir, false);
    }
  });
});
