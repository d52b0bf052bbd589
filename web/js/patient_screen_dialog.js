// The session page's "Patient screen" dialog: makes a patient screen (a display, docs/api.md
// "Patient screens (displays)") for the open session and shows what the patient's screen needs
// to join it: the 6-character code, big enough to read out, the address with a Copy button, and
// a QR code of that address, drawn here on a canvas (qrcode-generator, vendored: no network).
// Below, the session's screens (connected or not, ended), each with "End screen".
//
// Opening the dialog shows the code made here last while it is unused and valid; otherwise, when
// no screen of the session is in use, it makes one. "Make a new code" makes another (a session
// has at most 4 at once). Closing the dialog keeps the screens. While the session runs the modal
// dialog covers the session bar, so it carries an E-STOP of its own (and F9 works throughout).
import { api } from './api.js';
import { $, el, ACTIVE_STATES, TERMINAL_STATES } from './dom.js';
import qrcode from '/vendor/qrcode-generator.esm.js';

const OPEN_STATES = new Set(['created', 'running', 'paused']); // a screen can be made for these
const POLL_MS = 2000;        // the screens' list, read again while the dialog is open
const QR_MARGIN = 4;         // modules of white around the code (the QR standard's quiet zone)
const QR_CSS_PX = 208;       // about this wide on screen

/**
 * Draws `text` as a QR code (error correction M) on `canvas`, whole device pixels per module.
 * Returns the number of modules a side; the canvas carries it in data-modules (and the margin in
 * data-margin) so a test can read the modules back.
 */
export function drawQr(canvas, text, cssPx = QR_CSS_PX) {
  const qr = qrcode(0, 'M');
  qr.addData(text);
  qr.make();
  const count = qr.getModuleCount();
  const side = count + 2 * QR_MARGIN;
  const dpr = window.devicePixelRatio || 1;
  const cell = Math.max(2, Math.floor((cssPx * dpr) / side));
  canvas.width = side * cell;
  canvas.height = side * cell;
  canvas.style.width = `${(side * cell) / dpr}px`;
  canvas.style.height = `${(side * cell) / dpr}px`;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#ffffff';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = '#000000';
  for (let r = 0; r < count; r++) {
    for (let c = 0; c < count; c++) {
      if (qr.isDark(r, c)) ctx.fillRect((c + QR_MARGIN) * cell, (r + QR_MARGIN) * cell, cell, cell);
    }
  }
  canvas.dataset.modules = String(count);
  canvas.dataset.margin = String(QR_MARGIN);
  return count;
}

const clock = (ms) => new Date(ms).toLocaleTimeString([], { hour: '2-digit', minute: '2-digit' });

export class PatientScreenDialog {
  /** onEstop(): the session controller's E-STOP (the dialog's own button). */
  constructor({ onEstop }) {
    this.dialog = $('#patient-screen-dialog');
    this.button = $('#patient-screen');
    this.onEstop = onEstop;
    this.sessionId = null;
    this.state = null;
    this.pending = null; // the screen made here whose code is shown: {id, sessionId, code, url, validMs, expiresAt}
    this.displays = [];  // GET /api/sessions/{id}/displays, in the order made
    this.listed = false; // the list has been read since the dialog opened
    this.busy = false;
    this.notice = null;  // {text, kind}
    this.pollTimer = null;
    this.opener = null;
    this.restoreFocus = true;

    this.button.addEventListener('click', () => this.open());
    $('#psd-close').addEventListener('click', () => this.dialog.close());
    $('#psd-new-code').addEventListener('click', () => this.create());
    $('#psd-copy').addEventListener('click', () => this.copy());
    $('#psd-list').addEventListener('click', (e) => {
      const b = e.target.closest('button[data-display-id]');
      if (b) this.end(b.dataset.displayId, b);
    });
    const estop = $('#psd-estop');
    estop.addEventListener('pointerdown', (e) => { if (e.button === 0) this.onEstop(); });
    estop.addEventListener('click', () => this.onEstop());
    // The login expired: the login form must not sit under a modal dialog.
    window.addEventListener('bead:unauthorized', () => this.hide());
    this.dialog.addEventListener('close', () => {
      clearInterval(this.pollTimer);
      this.pollTimer = null;
      // Back to the button that opened it, unless the page moved on (another session, a route, the login).
      if (this.restoreFocus) (this.opener && !this.opener.hidden ? this.opener : $('#main')).focus();
    });
  }

  /** The open session and its state; the session controller calls this on every change. */
  setSession(id, state) {
    if (id !== this.sessionId) {
      this.hide();
      this.sessionId = id;
      this.pending = null;
      this.displays = [];
      this.notice = null;
    }
    const was = this.state;
    this.state = state;
    this.button.hidden = !(id && OPEN_STATES.has(state));
    if (!this.dialog.open) return;
    if (TERMINAL_STATES.has(state) && !TERMINAL_STATES.has(was)) {
      this.pending = null;
      this.notice = { text: 'The session has ended, and with it its patient screens: they show nothing more.', kind: 'ended' };
      this.refresh();
    }
    this.render();
  }

  /** The session page is no longer shown: nothing of it stays over another page. */
  hide() {
    if (!this.dialog.open) return;
    this.restoreFocus = false;
    this.dialog.close();
  }

  async open() {
    if (!this.sessionId || this.dialog.open) return;
    const id = this.sessionId;
    this.opener = document.activeElement;
    this.restoreFocus = true;
    this.listed = false;
    this.notice = null;
    this.showError(null);
    $('#psd-copy-status').textContent = '';
    $('#psd-origin').textContent = `${location.origin}/patient`;
    this.render();
    this.dialog.showModal();
    $('#psd-title').focus();
    this.pollTimer = setInterval(() => this.refresh(), POLL_MS);
    await this.refresh();
    if (id !== this.sessionId || !this.dialog.open || !this.listed) return;
    const inUse = this.displays.some((d) => d.active && (d.code_used || d.connected));
    if (!this.codeShown() && !inUse && OPEN_STATES.has(this.state)) await this.create();
  }

  /** The pending code, when it can still be typed: its screen is on, the code unused and valid. */
  codeShown() {
    const p = this.pending;
    if (!p || p.sessionId !== this.sessionId) return false;
    const d = this.displays.find((x) => x.id === p.id);
    return !!d && d.active && !d.code_used && Date.now() < p.expiresAt;
  }

  async create() {
    if (this.busy || !this.sessionId) return;
    const id = this.sessionId;
    this.busy = true;
    this.notice = null;
    this.showError(null);
    this.render();
    try {
      const d = await api.createDisplay(id);
      if (id !== this.sessionId) return;
      // How long the code is good for, by the server's clock; counted from now on this one.
      const validMs = Math.max(0, Date.parse(d.code_expires_at) - Date.parse(d.created_at)) || 10 * 60_000;
      this.pending = { id: d.id, sessionId: id, code: d.code, url: new URL(d.url, location.origin).href, validMs, expiresAt: Date.now() + validMs };
      this.displays = [...this.displays.filter((x) => x.id !== d.id),
        { id: d.id, created_at: d.created_at, expires_at: d.expires_at, active: true, revoked: false, code_used: false, connected: false }];
      $('#psd-copy-status').textContent = '';
    } catch (err) {
      if (id === this.sessionId) this.showError(this.createError(err));
    } finally {
      this.busy = false;
    }
    await this.refresh();
  }

  createError(err) {
    if (err.status === 409) {
      if (TERMINAL_STATES.has(this.state) || /has ended/.test(err.message)) {
        return 'No patient screen can be made: the session has ended.';
      }
      const on = this.displays.filter((d) => d.active).length;
      return `This session has ${on >= 4 ? '4 patient screens' : 'as many patient screens as it may have'} already, the most at once. `
        + 'End one of them below (“End screen”), then make a new code.';
    }
    if (err.status === 404) return 'No patient screen can be made: the session was not found (it may have been removed, or is not yours).';
    if (err.status === 0) return `No patient screen was made: the server did not answer. Try again. (${err.message})`;
    return `No patient screen was made: ${err.message}`;
  }

  /** Reads the session's screens again. */
  async refresh() {
    const id = this.sessionId;
    if (!id) return;
    try {
      const displays = await api.displays(id);
      if (id !== this.sessionId) return;
      this.displays = displays;
      this.listed = true;
      this.listError = null;
    } catch (err) {
      if (id !== this.sessionId) return;
      this.listError = `The list of screens could not be read: ${err.message}`;
    }
    this.render();
  }

  async end(displayId, button) {
    const id = this.sessionId;
    const name = this.screenName(displayId);
    button.disabled = true;
    this.showError(null);
    try {
      await api.revokeDisplay(id, displayId);
      if (id !== this.sessionId) return;
      if (this.pending?.id === displayId) this.pending = null;
      this.notice = { text: `${name} ended: its code and address no longer work, and it shows nothing more.`, kind: 'info' };
      const d = this.displays.find((x) => x.id === displayId);
      if (d) Object.assign(d, { active: false, revoked: true, connected: false });
    } catch (err) {
      if (id !== this.sessionId) return;
      this.showError(err.status === 404 ? `${name} is not one of this session’s screens any more.`
        : `${name} could not be ended: ${err.message}`);
      button.disabled = false;
    }
    this.render();
    $('#psd-list-heading').focus(); // its button is gone: keep the focus in the dialog, at the list
    await this.refresh();
  }

  screenName(displayId) {
    const k = this.displays.findIndex((d) => d.id === displayId);
    return k >= 0 ? `Screen ${k + 1}` : 'The screen';
  }

  async copy() {
    const node = $('#psd-url');
    const status = $('#psd-copy-status');
    let ok = false;
    try {
      if (navigator.clipboard && window.isSecureContext) { await navigator.clipboard.writeText(node.textContent); ok = true; }
    } catch { ok = false; }
    if (!ok) { // plain http on the clinic's network has no clipboard API: copy the selection
      const range = document.createRange();
      range.selectNodeContents(node);
      const selection = window.getSelection();
      selection.removeAllRanges();
      selection.addRange(range);
      try { ok = document.execCommand('copy'); } catch { ok = false; }
    }
    status.textContent = ok ? 'Address copied.' : 'Could not copy: the address is selected, press Ctrl+C to copy it.';
  }

  showError(msg) {
    const node = $('#psd-error');
    node.textContent = msg || '';
    node.hidden = !msg;
  }

  render() {
    const ended = TERMINAL_STATES.has(this.state);
    const shown = this.codeShown();
    const join = $('#psd-join');
    const p = this.pending;
    if (shown) {
      if ($('#psd-code').textContent !== p.code) {
        $('#psd-code').textContent = p.code;
        $('#psd-url').textContent = p.url;
        drawQr($('#psd-qr'), p.url);
      }
      const minutes = Math.round(p.validMs / 60_000);
      $('#psd-expiry').textContent = `Code valid for ${minutes} minute${minutes === 1 ? '' : 's'} (until ${clock(p.expiresAt)}), once.`;
    } else {
      $('#psd-code').textContent = '';
    }
    join.hidden = !shown;

    // What became of the code shown last, or what is being done.
    let notice = this.notice;
    if (!notice && p && p.sessionId === this.sessionId && !shown && !ended) {
      const d = this.displays.find((x) => x.id === p.id);
      const name = this.screenName(p.id);
      if (d?.code_used) notice = { text: `${name} has joined with the code ${p.code}. A code works once: for another screen, make a new code.`, kind: 'info' };
      else if (d?.active && Date.now() >= p.expiresAt) notice = { text: `The code ${p.code} has expired (a code is valid for ${Math.round(p.validMs / 60_000)} minutes). Make a new code.`, kind: 'info' };
    }
    if (!notice && this.busy) notice = { text: 'Making a code…', kind: 'info' };
    if (!notice && !shown && !ended && this.listed && this.displays.some((d) => d.active && (d.code_used || d.connected))) {
      notice = { text: 'A patient screen is on. For another screen, make a new code.', kind: 'info' };
    }
    const noticeNode = $('#psd-notice');
    noticeNode.textContent = notice ? notice.text : '';
    noticeNode.dataset.kind = notice ? notice.kind : '';
    noticeNode.hidden = !notice;

    const newCode = $('#psd-new-code');
    newCode.hidden = ended;
    newCode.disabled = this.busy;
    $('#psd-estop').hidden = !ACTIVE_STATES.has(this.state);
    $('#psd-intro').hidden = ended; // how to join: nothing to join any more
    $('#psd-close-note').hidden = ended;

    const rows = this.displays.map((d, k) => {
      let status; let label; let tag;
      if (d.revoked) { status = 'revoked'; label = 'Ended by you (revoked)'; tag = 'tag-off'; }
      // A session's screens end with it (the list may still call them active for a while).
      else if (!d.active || ended) { status = 'ended'; label = 'Ended'; tag = 'tag-off'; }
      else if (d.connected) { status = 'connected'; label = 'Connected'; tag = 'tag-live'; }
      else if (d.code_used) { status = 'joined'; label = 'Joined, not connected now'; tag = 'tag-wait'; }
      else { status = 'waiting'; label = p?.id === d.id && shown ? 'Waiting for the code above' : 'Waiting for its code'; tag = 'tag-wait'; }
      const made = Date.parse(d.created_at);
      return el('li', { dataset: { displayId: d.id, status, testid: 'psd-screen' } },
        el('span', { class: 'psd-screen-name' }, `Screen ${k + 1}`),
        el('span', { class: `tag ${tag}`, dataset: { testid: 'psd-screen-status' } }, label),
        el('span', { class: 'psd-screen-made' }, Number.isNaN(made) ? '' : `made at ${clock(made)}`),
        d.active && !ended ? el('button', { type: 'button', class: 'btn btn-small', dataset: { displayId: d.id, testid: 'psd-end' },
          'aria-label': `End screen ${k + 1}` }, 'End screen') : null);
    });
    const list = $('#psd-list');
    // Keep the focused End button when nothing about it changed (the list is read every 2 s).
    const focusedId = list.contains(document.activeElement) ? document.activeElement.dataset.displayId : null;
    list.replaceChildren(...rows);
    if (focusedId) list.querySelector(`button[data-display-id="${CSS.escape(focusedId)}"]`)?.focus();
    $('#psd-list-empty').hidden = rows.length > 0 || !this.listed;
    $('#psd-list-empty').textContent = this.listError || 'No patient screens yet.';
    if (this.listError) $('#psd-list-empty').hidden = false;
  }
}
