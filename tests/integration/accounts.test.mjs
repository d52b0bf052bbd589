// Accounts (issue 8, database side): the first start of `bead serve` creates the "admin" user
// with a generated password, printed once and written to a file only its owner can read; a
// restart does not do it again; `bead user add|list|passwd|disable` work on the database while
// the server runs on it.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import { startServer, makeTempDir } from './lib/server.mjs';
import { expectJson, runBead } from './lib/bead.mjs';

const FIRST_START =
  /first start: created user "admin" with password (\S+) \(also written to (.+), mode 0600\); change it with: bead user passwd --db (\S+) --username admin --password-stdin\n/;

function jsonLines(stdout, what) {
  const lines = stdout.split('\n').filter((l) => l.length);
  return lines.map((l) => {
    try {
      return JSON.parse(l);
    } catch {
      return assert.fail(`${what}: expected JSON lines on stdout, got ${JSON.stringify(stdout)}`);
    }
  });
}

function user(args, input) {
  const r = runBead(['user', ...args], input);
  return { ...r, what: `bead user ${args.join(' ')}` };
}

function expectOk(r) {
  assert.equal(r.status, 0, `${r.what}: expected exit 0, got ${r.status}\nstdout: ${r.stdout}\nstderr: ${r.stderr}`);
  assert.equal(r.stderr, '', `${r.what}: expected nothing on stderr`);
  return jsonLines(r.stdout, r.what);
}

function expectRefused(r, pattern) {
  assert.equal(r.status, 2, `${r.what}: expected exit 2, got ${r.status}\nstdout: ${r.stdout}\nstderr: ${r.stderr}`);
  assert.equal(r.stdout, '', `${r.what}: expected nothing on stdout`);
  assert.match(r.stderr, pattern, `${r.what}: stderr`);
}

describe('accounts: first start and bead user', () => {
  let tmp;
  let server;
  let dbPath;
  let passwordFile;
  let firstPassword;

  before(() => {
    tmp = makeTempDir('bead-it-accounts-');
    dbPath = path.join(tmp.dir, 'bead.db');
    passwordFile = path.join(tmp.dir, 'initial-admin-password.txt');
  });

  after(async () => {
    if (server?.running) await server.stop();
    tmp?.cleanup();
  });

  test('the first start creates "admin" with a generated password, printed once before "listening on"', async () => {
    server = await startServer({ dbPath, dir: tmp.dir });
    const log = server.log();
    const m = FIRST_START.exec(log);
    assert.ok(m, `expected the first-start line on stdout, got:\n${log}`);
    const [, password, file, db] = m;
    firstPassword = password;
    assert.equal(file, passwordFile, 'the password file is beside the database');
    assert.equal(db, dbPath, 'the command to change it names the database');
    assert.match(password, /^[a-km-zA-HJ-NP-Z2-9]{24}$/, `expected 24 unambiguous characters, got ${password}`);
    assert.ok(log.indexOf(m[0]) < log.indexOf('listening on http://127.0.0.1:'),
              `the first-start line must come before "listening on":\n${log}`);
    assert.equal(log.split('first start:').length - 1, 1, 'printed once');

    const st = fs.statSync(passwordFile);
    assert.equal(st.mode & 0o777, 0o600, `expected mode 0600, got ${(st.mode & 0o777).toString(8)}`);
    assert.equal(fs.readFileSync(passwordFile, 'utf8'), `username: admin\npassword: ${password}\n`);

    // The HTTP API is still open (tokens come with the login routes).
    expectJson(await server.get('/api/patients'), 200, 'GET /api/patients');
  });

  test('bead user add, list, passwd and disable work while the server runs', () => {
    assert.ok(server?.running, 'the server of the first test runs');
    let users = expectOk(user(['list', '--db', dbPath]));
    assert.equal(users.length, 1, `expected the admin alone, got ${JSON.stringify(users)}`);
    assert.deepEqual(Object.keys(users[0]).sort(),
                     ['created_at', 'disabled', 'id', 'password_changed_at', 'role', 'username']);
    assert.equal(users[0].username, 'admin');
    assert.equal(users[0].role, 'admin');
    assert.equal(users[0].disabled, false);

    const [alice] = expectOk(user(['add', '--db', dbPath, '--username', 'alice', '--role', 'therapist',
      '--password-stdin'], 'alice has a long password\n'));
    assert.equal(alice.username, 'alice');
    assert.equal(alice.role, 'therapist');
    assert.ok(alice.id > users[0].id, `a new id, got ${JSON.stringify(alice)}`);

    users = expectOk(user(['list', '--db', dbPath]));
    assert.deepEqual(users.map((u) => u.username), ['admin', 'alice']);
    const listed = user(['list', '--db', dbPath]).stdout;
    assert.ok(!listed.includes('argon2') && !listed.includes('alice has a long password'),
              `bead user list must never print a hash or a password: ${listed}`);

    expectRefused(user(['add', '--db', dbPath, '--username', 'alice', '--role', 'admin', '--password-stdin'],
      'another long password\n'), /--username: user 'alice' exists already/);
    expectRefused(user(['add', '--db', dbPath, '--username', 'bob', '--role', 'therapist', '--password-stdin'],
      'short\n'), /--password-stdin: .*12/);
    expectRefused(user(['add', '--db', dbPath, '--username', 'bob', '--role', 'therapist'], 'a long password here\n'),
      /--password-stdin: required/);
    expectRefused(user(['add', '--db', dbPath, '--username', 'Bob', '--role', 'therapist', '--password-stdin'],
      'a long password here\n'), /--username: /);
    const badRole = user(['add', '--db', dbPath, '--username', 'bob', '--role', 'root', '--password-stdin'],
      'a long password here\n');
    assert.equal(badRole.status, 2, `${badRole.what}: ${badRole.stderr}`);
    assert.match(badRole.stderr, /--role/);

    const [changed] = expectOk(user(['passwd', '--db', dbPath, '--username', 'alice', '--password-stdin'],
      'alice changed her password\n'));
    assert.equal(changed.username, 'alice');
    assert.ok(changed.password_changed_at >= alice.password_changed_at);
    expectRefused(user(['passwd', '--db', dbPath, '--username', 'nobody', '--password-stdin'], 'a long password here\n'),
      /--username: user 'nobody' does not exist/);

    const [disabled] = expectOk(user(['disable', '--db', dbPath, '--username', 'alice']));
    assert.equal(disabled.disabled, true);
    users = expectOk(user(['list', '--db', dbPath]));
    assert.deepEqual(users.map((u) => [u.username, u.disabled]), [['admin', false], ['alice', true]]);

    // A database that does not exist is refused, never created.
    const absent = path.join(tmp.dir, 'absent.db');
    for (const args of [['list'], ['disable', '--username', 'alice'],
      ['add', '--username', 'x', '--role', 'admin', '--password-stdin'],
      ['passwd', '--username', 'x', '--password-stdin']]) {
      expectRefused(user([...args, '--db', absent], 'a long password here\n'), /--db: .*does not exist/);
      assert.ok(!fs.existsSync(absent), `${args[0]}: the missing database must not be created`);
    }
  });

  test('a restart creates no second admin and leaves the password file as it was', async () => {
    assert.equal((await server.stop()).code, 0);
    const before = fs.readFileSync(passwordFile, 'utf8');
    server = await startServer({ dbPath, dir: tmp.dir });
    const log = server.log();
    assert.ok(!log.includes('first start'), `expected no first-start line at a restart, got:\n${log}`);
    assert.ok(!log.includes(firstPassword), 'the password is never printed again');
    assert.equal(fs.readFileSync(passwordFile, 'utf8'), before);
    const users = expectOk(user(['list', '--db', dbPath]));
    assert.deepEqual(users.map((u) => u.username), ['admin', 'alice']);
  });

  test('a fresh database beside a leftover password file is refused at start, naming the file', () => {
    const dir = path.join(tmp.dir, 'leftover');
    fs.mkdirSync(dir);
    const file = path.join(dir, 'initial-admin-password.txt');
    fs.writeFileSync(file, 'username: admin\npassword: from an earlier start\n', { mode: 0o600 });
    const r = runBead(['serve', '--port', '0', '--db', path.join(dir, 'bead.db')]);
    assert.equal(r.status, 1, `bead serve: expected exit 1, got ${r.status}\nstdout: ${r.stdout}\nstderr: ${r.stderr}`);
    assert.ok(r.stderr.includes(file), `the message names the file: ${r.stderr}`);
    assert.match(r.stderr, /exists already/);
    assert.ok(!r.stdout.includes('listening on'), 'the server does not start');
    assert.equal(fs.readFileSync(file, 'utf8'), 'username: admin\npassword: from an earlier start\n');
  });
});
