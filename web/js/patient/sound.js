// Optional sounds (off until the person turns them on: the toggle's click is the user gesture a
// browser needs for audio): a short tick for each count of the countdown, a higher one for "Go!",
// a rising pair of notes for a success and a soft low note for "Try again". WebAudio tones, no
// files.
const TONES = {
  tick: [[660, 0.09]],
  go: [[990, 0.16]],
  success: [[660, 0.12], [990, 0.2]],
  retry: [[330, 0.22]],
  end: [[523, 0.14], [659, 0.14], [784, 0.26]],
};

export class Sound {
  constructor() {
    this.on = false;
    this.ctx = null;
    this.played = 0;
  }

  /** Turns the sound on or off (call from a click). */
  set(on) {
    this.on = !!on;
    if (this.on && !this.ctx) {
      const Ctx = window.AudioContext || window.webkitAudioContext;
      if (Ctx) {
        try { this.ctx = new Ctx(); } catch { this.ctx = null; }
      }
    }
    if (this.on) this.ctx?.resume?.().catch(() => {});
  }

  play(name) {
    if (!this.on || !this.ctx || !TONES[name]) return;
    const ctx = this.ctx;
    let at = ctx.currentTime + 0.01;
    for (const [freq, dur] of TONES[name]) {
      const osc = ctx.createOscillator();
      const gain = ctx.createGain();
      osc.type = 'sine';
      osc.frequency.value = freq;
      gain.gain.setValueAtTime(0, at);
      gain.gain.linearRampToValueAtTime(0.25, at + 0.015);
      gain.gain.exponentialRampToValueAtTime(0.001, at + dur);
      osc.connect(gain).connect(ctx.destination);
      osc.start(at);
      osc.stop(at + dur + 0.02);
      at += dur * 0.9;
    }
    this.played++;
  }
}
