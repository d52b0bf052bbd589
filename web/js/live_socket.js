// WebSocket to /ws/sessions/{id} that reconnects (with backoff) until close() is called.
export class LiveSocket {
  constructor(url, { onMessage, onStatus }) {
    this.url = url;
    this.onMessage = onMessage;
    this.onStatus = onStatus || (() => {});
    this.ws = null;
    this.closed = false;
    this.delay = 500;
    this.timer = null;
    this.connects = 0;
    this.connect();
  }

  connect() {
    if (this.closed) return;
    this.onStatus(this.connects ? 'reconnecting' : 'connecting');
    let ws;
    try { ws = new WebSocket(this.url); } catch { this.retry(); return; }
    this.ws = ws;
    ws.onopen = () => {
      this.connects++;
      this.delay = 500;
      this.onStatus('live');
    };
    ws.onmessage = (ev) => {
      let msg;
      try { msg = JSON.parse(ev.data); } catch { return; }
      this.onMessage(msg);
    };
    ws.onclose = () => {
      if (this.ws === ws) this.ws = null;
      this.retry();
    };
    ws.onerror = () => { /* onclose follows */ };
  }

  retry() {
    if (this.closed || this.timer) return;
    this.onStatus('reconnecting');
    this.timer = setTimeout(() => { this.timer = null; this.connect(); }, this.delay);
    this.delay = Math.min(5000, this.delay * 2);
  }

  /** Tries at once instead of waiting out the backoff (the server is known to be back). */
  reconnectNow() {
    if (this.closed || this.open || (this.ws && this.ws.readyState === WebSocket.CONNECTING)) return;
    clearTimeout(this.timer); this.timer = null;
    this.delay = 500;
    this.connect();
  }

  get open() { return !!this.ws && this.ws.readyState === WebSocket.OPEN; }

  send(obj) {
    if (!this.open) return false;
    this.ws.send(JSON.stringify(obj));
    return true;
  }

  close() {
    this.closed = true;
    clearTimeout(this.timer); this.timer = null;
    if (this.ws) { const ws = this.ws; this.ws = null; ws.onclose = null; ws.close(); }
    this.onStatus('closed');
  }
}
