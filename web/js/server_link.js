// Whether the dashboard can reach the server. Every request reports its outcome here (api.js):
// a request that got no answer marks the server unreachable at once, and from then on GET
// /healthz is tried every second until any answer comes back. Listeners hear each change, so the
// page can say that its E-STOP cannot work while it is down and reload what it shows when the
// server is back.
const PROBE_MS = 1000;
const PROBE_TIMEOUT_MS = 2000;

class ServerLink {
  constructor() {
    this.reachable = true;
    this.listeners = new Set();
    this.timer = null;
    this.downSince = null; // performance.now() of the first failure, while unreachable
  }

  /** cb(reachable) on every change. */
  onChange(cb) { this.listeners.add(cb); }

  answered() {
    if (this.reachable) return;
    this.reachable = true;
    this.downSince = null;
    clearTimeout(this.timer); this.timer = null;
    for (const cb of this.listeners) cb(true);
  }

  failed() {
    if (!this.reachable) return;
    this.reachable = false;
    this.downSince = performance.now();
    for (const cb of this.listeners) cb(false);
    this.scheduleProbe();
  }

  /** Asks the server now (e.g. when the live link drops): a refused connection fails at once. */
  async check() {
    try {
      await fetch('/healthz', { cache: 'no-store', signal: AbortSignal.timeout(PROBE_TIMEOUT_MS) });
      this.answered();
    } catch {
      this.failed();
    }
  }

  scheduleProbe() {
    if (this.timer) return;
    this.timer = setTimeout(async () => {
      this.timer = null;
      await this.check();
      if (!this.reachable) this.scheduleProbe();
    }, PROBE_MS);
  }
}

export const serverLink = new ServerLink();
