// The examples of docs/examples/ (docs/api.md "OpenAPI description") run against a real server:
// session.py (Python 3, standard library) and session.sh (curl and jq) each log in, create a
// patient and a session of the demo plan in fast pacing, start it, follow it, stream its
// telemetry and write its export, and must exit 0 with an export that holds samples.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { startServer, makeTempDir } from './lib/server.mjs';

const REPO = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

function run(command, args, env) {
  return new Promise((resolve, reject) => {
    const child = spawn(command, args, { env: { ...process.env, ...env }, stdio: ['ignore', 'pipe', 'pipe'] });
    let stdout = '';
    let stderr = '';
    child.stdout.on('data', (c) => { stdout += c; });
    child.stderr.on('data', (c) => { stderr += c; });
    const timer = setTimeout(() => child.kill('SIGKILL'), 120_000);
    child.on('error', (e) => {
      clearTimeout(timer);
      reject(new Error(`cannot run ${command}: ${e.message}`));
    });
    child.on('close', (status, signal) => {
      clearTimeout(timer);
      resolve({ status, signal, stdout, stderr });
    });
  });
}

describe('docs/examples: a whole session', () => {
  let tmp;
  let server;

  before(async () => {
    tmp = makeTempDir('bead-it-examples-');
    server = await startServer({ dir: tmp.dir });
  });

  after(async () => {
    if (server) {
      const exit = await server.stop();
      assert.equal(exit.killed, false, `bead serve had to be killed; log:\n${server.logTail()}`);
    }
    tmp?.cleanup();
  });

  for (const [name, command] of [['session.py', 'python3'], ['session.sh', 'bash']]) {
    test(`${name} logs in, runs the demo plan and writes an export with samples`, async () => {
      const out = fs.mkdtempSync(path.join(tmp.dir, `${name}-`));
      const r = await run(command, [path.join(REPO, 'docs', 'examples', name)], {
        BEAD_URL: server.url, BEAD_USERNAME: 'admin', BEAD_PASSWORD: server.adminPassword, BEAD_OUT: out,
      });
      const shown = `exit ${r.status}${r.signal ? ` (${r.signal})` : ''}\nstdout:\n${r.stdout}\nstderr:\n${r.stderr}`;
      assert.equal(r.status, 0, `${name}: ${shown}`);
      assert.match(r.stdout, /^logged in as admin \(admin\)$/m, shown);
      const m = /^telemetry: (\d+) samples, peak hand speed ([\d.]+) m\/s$/m.exec(r.stdout);
      assert.ok(m, `${name} streams the telemetry: ${shown}`);
      const exports = fs.readdirSync(out).filter((f) => /^session-\d+\.json$/.test(f));
      assert.equal(exports.length, 1, `${name} writes one export into BEAD_OUT, found ${exports.join(', ')}`);
      const exported = JSON.parse(fs.readFileSync(path.join(out, exports[0]), 'utf8'));
      assert.equal(exported.format, 'bead-session-export');
      assert.equal(exported.session.state, 'completed');
      assert.equal(exported.session.pacing, 'fast');
      assert.equal(exported.trials.length, exported.session.trials_total);
      assert.ok(exported.telemetry.samples.length > 1000, `the export holds samples: ${exported.telemetry.samples.length}`);
      assert.equal(Number(m[1]), exported.telemetry.samples.length, 'the streamed telemetry has the export\'s samples');
      // The example logged out: its token is revoked (the audit log says so).
      const audit = await server.get('/api/audit?limit=20');
      assert.ok(audit.json.entries.some((e) => e.action === 'logout' && e.resource === 'user:admin'), 'the example logs out');
    });
  }
});
