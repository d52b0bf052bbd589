// The patient screen's link, off the page's main thread (link_worker.js; in the page itself
// where a worker cannot be made): the WebSocket (js/live_socket.js, reconnecting with backoff)
// or the demo standing in for it, and the 100 Hz input frames. A busy main thread (a slow or
// software renderer) delays its timers, never these. Commands from the page:
//   {cmd: 'open', url}       the session's socket
//   {cmd: 'demo', demo}      the demo ({scene, side})
//   {cmd: 'input', force, active}  the person's force (robot frame, N) and whether to send it
//   {cmd: 'close'}
// Messages to the page: {type: 'frame', frame} (a server frame), {type: 'status', status}
// (live_socket's), {type: 'sent', count, last} (input frames sent so far, the last force).
import { LiveSocket } from '../live_socket.js';
import { DemoServer } from './demo.js';

export const RATE_HZ = 100;
const REPORT_MS = 50;

/** post(message) to the page; returns the command handler. */
export function createLinkHost(post) {
  let link = null;
  let force = [0, 0, 0];
  let active = false;
  let sending = false;
  let seq = 0;
  let sent = 0;
  let last = [0, 0, 0];
  let reported = -1;

  const send = (f) => {
    if (!link?.open) return;
    if (link.send({ type: 'input', seq: ++seq, force_n: f })) { sent++; last = f; }
  };
  const tick = () => {
    if (active && link?.open) {
      sending = true;
      send(force);
    } else if (sending) {
      sending = false;
      send([0, 0, 0]); // one zero when input stops
    }
  };
  const report = () => {
    if (sent === reported) return;
    reported = sent;
    post({ type: 'sent', count: sent, last });
  };
  const timers = [setInterval(tick, 1000 / RATE_HZ), setInterval(report, REPORT_MS)];

  return (m) => {
    switch (m?.cmd) {
      case 'open':
        link?.close();
        link = new LiveSocket(m.url, {
          onMessage: (frame) => post({ type: 'frame', frame }),
          onStatus: (status) => post({ type: 'status', status }),
        });
        break;
      case 'demo':
        link?.close();
        link = new DemoServer({ ...m.demo, onMessage: (frame) => post({ type: 'frame', frame }) });
        link.start();
        post({ type: 'status', status: 'live' });
        break;
      case 'input': {
        const was = active;
        force = Array.isArray(m.force) ? m.force.map((v) => (Number.isFinite(v) ? v : 0)) : [0, 0, 0];
        active = !!m.active;
        if (was && !active) { tick(); report(); } // the zero goes at once, not at the next tick
        break;
      }
      case 'close':
        active = false;
        tick();
        report();
        link?.close();
        link = null;
        break;
      case 'stop':
        for (const t of timers) clearInterval(t);
        link?.close();
        link = null;
        break;
      default:
        break;
    }
  };
}
