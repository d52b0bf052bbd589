// The live plots of the session view: hand and bead speed (cm/s), and the interaction force the
// patient exerts on the end effector (N), over the last 10 s (web/js/rolling_plot.js).
import { RollingPlot } from './rolling_plot.js';
import { CM_PER_M } from './dom.js';

export { WINDOW_S } from './rolling_plot.js';

const BEAD_JUMP_M_PER_S = 1.0; // the device's speed cap (docs/safety.md)


export class SpeedPlot extends RollingPlot {
  constructor(container) {
    super(container, {
      height: 170, yLabel: 'speed (cm/s)', unit: 'cm/s', digits: 1, minTop: 20,
      series: [{ label: 'Hand', stroke: '#1d4ed8' }, { label: 'Bead', stroke: '#c05621', width: 1.5, dash: [6, 4] }],
    });
    this.prevBead = null; this.prevT = null;
  }

  reset() {
    super.reset();
    this.prevBead = null; this.prevT = null;
  }

  /** One telemetry frame: t_s[], speed_m_per_s[], bead[[x,y,z]]; the bead's speed from its positions. */
  push(ts, speeds, beads) {
    for (let i = 0; i < ts.length; i++) {
      const t = ts[i];
      const b = beads && beads[i];
      let bs = null;
      if (b && this.prevBead && this.prevT !== null) {
        const dt = t - this.prevT;
        if (dt > 0 && dt < 0.1) bs = Math.hypot(b[0] - this.prevBead[0], b[1] - this.prevBead[1], b[2] - this.prevBead[2]) / dt;
        // Faster than the device lets the hand go is no movement but the bead set anew (from the
        // hand, when the patient starts an assisted movement): a gap, not a spike.
        if (bs !== null && bs > BEAD_JUMP_M_PER_S) bs = null;
      }
      if (b) { this.prevBead = b; this.prevT = t; }
      const hand = speeds?.[i];
      this.pushSample(t, [typeof hand === 'number' ? hand * CM_PER_M : hand, bs === null ? null : bs * CM_PER_M]);
    }
  }
}

export class ForcePlot extends RollingPlot {
  constructor(container) {
    super(container, {
      height: 150, yLabel: 'force (N)', unit: 'N', digits: 1, minTop: 5,
      series: [{ label: 'Interaction |F|', stroke: '#7c3aed' }, { label: 'Vertical |Fz|', stroke: '#9aa5b1', width: 1.2 }],
    });
  }

  /** One telemetry frame: t_s[], force_n[[fx,fy,fz]]. */
  push(ts, forces) {
    for (let i = 0; i < ts.length; i++) {
      const f = forces?.[i];
      this.pushSample(ts[i], f ? [Math.hypot(f[0], f[1], f[2]), Math.abs(f[2])] : [null, null]);
    }
  }
}
