// The dashboard's WebSocket takes pages of the server's own origin only, and "own" means a Host
// that names this server: a page of another site whose name resolves to this machine (DNS
// rebinding) sends its own name as Origin and Host alike, and is refused.
import { describe, test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { startServer, makeTempDir } from './lib/server.mjs';
import { createPatient, createSession } from './lib/bead.mjs';

describe('origin: the own-origin check needs a Host of ours', () => {
  let tmp; let server; let session;
  before(async () => {
    tmp = makeTempDir('bead-it-origin-');
    server = await startServer({ dir: tmp.dir, args: ['--public-host', 'clinic.example'] });
    session = await createSession(server, (await createPatient(server)).id);
  });
  after(async () => { await server?.stop(); tmp?.cleanup(); });

  const upgrade = (host) => server.openWs(`/ws/sessions/${session.id}`, {
    headers: { Host: `${host}:${server.port}`, Origin: `http://${host}:${server.port}` },
  });

  test('the server reached by its address, localhost or a public name', async () => {
    for (const host of ['127.0.0.1', 'localhost', 'clinic.example']) {
      const ws = await upgrade(host);
      ws.close();
    }
  });

  test('another name (DNS rebinding) is refused with 403', async () => {
    await assert.rejects(upgrade('rebind.attacker.example'), /403/);
  });
});
