// The overhead view of the robot (dissertation 3.2.1, Fig. 3.2): a solid black scene "to avoid
// giving the subject any spatial context", the planar arm seen from above, targets as green
// circles. The page only draws what the server sends: `state.robot.joints_m` (shoulder, elbow,
// hand), `state.robot.command_m` and the activity's target; `scene.view_m` fixes the drawing's
// metres-to-pixels transform (shoulder frame: x to the right, y forward = up on the screen).

const ARM_COLOR = '#9aa3ad';
const JOINT_COLOR = '#d7dde3';
const HAND_COLOR = '#f0f3f6';
const TARGET_COLOR = '#22c55e';
const COMMAND_COLOR = '#38bdf8';
const ESTOP_COLOR = '#ef4444';
const STOPPED_COLOR = '#f59e0b';
const DEFAULT_VIEW_M = [-0.6, 1.0, -0.4, 1.1];
const DEFAULT_TARGET_RADIUS_M = 0.02;
const ARM_WIDTH_M = 0.05;
// The PR2 seen from above, in the right shoulder's frame, for context as in Fig. 3.2 (PR2 URDF:
// shoulder pan joints at +-0.188 m on the torso, torso 0.05 m behind the base's centre, base
// 0.668 m square). Drawn only when the scene is in the shoulder frame.
const BODY_COLOR = '#1f242a';
const PR2_SHOULDER_SPAN_M = 0.376;
const PR2_BASE_SIDE_M = 0.668;
const PR2_BASE_CENTRE_M = [-0.188, 0.05];
const PR2_HEAD_RADIUS_M = 0.11;

function isPoint(p) {
  return Array.isArray(p) && p.length >= 2 && Number.isFinite(p[0]) && Number.isFinite(p[1]);
}

export class OverheadView {
  constructor(canvas) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.scene = null;
    this.cssW = 0;
    this.cssH = 0;
  }

  setScene(scene) {
    this.scene = scene || null;
  }

  /** Match the backing store to the canvas's CSS size times the device pixel ratio. */
  fit() {
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const h = this.canvas.clientHeight;
    if (w !== this.cssW || h !== this.cssH || this.canvas.width !== Math.round(w * dpr)) {
      this.cssW = w;
      this.cssH = h;
      this.canvas.width = Math.round(w * dpr);
      this.canvas.height = Math.round(h * dpr);
    }
    this.ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  }

  /** Uniform metres -> CSS px transform that fits `view_m` in the canvas, centred. */
  transform() {
    const v = (this.scene && Array.isArray(this.scene.view_m)) ? this.scene.view_m : DEFAULT_VIEW_M;
    const [x0, x1, y0, y1] = v;
    const pxPerM = Math.min(this.cssW / (x1 - x0), this.cssH / (y1 - y0));
    const ox = (this.cssW - pxPerM * (x1 - x0)) / 2;
    const oy = (this.cssH - pxPerM * (y1 - y0)) / 2;
    return {
      pxPerM,
      toPx: ([x, y]) => [ox + (x - x0) * pxPerM, oy + (y1 - y) * pxPerM],
    };
  }

  /** @param {object|null} state the latest state; @param {string} idleText shown when there is none */
  draw(state, idleText = '') {
    this.fit();
    const { ctx } = this;
    ctx.fillStyle = '#000';
    ctx.fillRect(0, 0, this.cssW, this.cssH);
    if (state) this.drawState(state);
    if (idleText) this.drawIdle(idleText);
  }

  drawState(state) {
    const tf = this.transform();
    if (!this.scene || this.scene.frame === 'shoulder') this.drawBody(tf);
    this.drawTargets(state, tf);
    const robot = state.robot || {};
    if (Array.isArray(robot.joints_m)) this.drawArm(robot.joints_m.filter(isPoint), tf);
    if (isPoint(robot.command_m)) this.drawCommand(robot.command_m, tf);
    if (state.activity && state.safety && state.safety.estop) this.drawEstop(); // a run's e-stop, not a past one's
    else if (state.activity && state.safety && state.safety.state === 'STOPPED') this.drawStopped(state);
  }

  /** Why the robot is still and what brings it back (runtime/safety.py, console/runner.py). */
  drawStopped(state) {
    const { ctx } = this;
    ctx.fillStyle = STOPPED_COLOR;
    ctx.font = 'bold 16px system-ui, sans-serif';
    let text = 'Robot stopped (your hand was lost): hold and release Clutch (C) to go on';
    if (state.paused) text = 'Robot stopped: waiting for the experimenter to resume';
    else if (state.waiting_for_hand) text = 'Move the pointer over this view: the robot starts when your hand arrives';
    ctx.fillText(text, 16, 28);
  }

  targetRadiusM(state) {
    if (Number.isFinite(state.target_radius_m)) return state.target_radius_m;
    if (this.scene && Number.isFinite(this.scene.target_radius_m)) return this.scene.target_radius_m;
    return DEFAULT_TARGET_RADIUS_M;
  }

  drawBody(tf) {
    const { ctx } = this;
    const half = PR2_BASE_SIDE_M / 2;
    const [cx, cy] = PR2_BASE_CENTRE_M;
    const [x0, y0] = tf.toPx([cx - half, cy + half]);
    const side = PR2_BASE_SIDE_M * tf.pxPerM;
    ctx.fillStyle = BODY_COLOR;
    ctx.beginPath();
    ctx.roundRect(x0, y0, side, side, 0.04 * tf.pxPerM);
    ctx.fill();
    ctx.fillStyle = '#2c333b';
    const [hx, hy] = tf.toPx([-PR2_SHOULDER_SPAN_M / 2, 0]);
    ctx.beginPath();
    ctx.arc(hx, hy, PR2_HEAD_RADIUS_M * tf.pxPerM, 0, 2 * Math.PI);
    ctx.fill();
    for (const x of [0, -PR2_SHOULDER_SPAN_M]) {
      const [sx, sy] = tf.toPx([x, 0]);
      ctx.beginPath();
      ctx.arc(sx, sy, 0.06 * tf.pxPerM, 0, 2 * Math.PI);
      ctx.fill();
    }
  }

  drawTargets(state, tf) {
    const targets = [];
    if (isPoint(state.target_m)) targets.push(state.target_m);
    if (Array.isArray(state.targets_m)) targets.push(...state.targets_m.filter(isPoint));
    const r = Math.max(3, this.targetRadiusM(state) * tf.pxPerM);
    this.ctx.fillStyle = TARGET_COLOR;
    for (const t of targets) {
      const [x, y] = tf.toPx(t);
      this.ctx.beginPath();
      this.ctx.arc(x, y, r, 0, 2 * Math.PI);
      this.ctx.fill();
    }
  }

  drawArm(joints, tf) {
    if (joints.length < 2) return;
    const { ctx } = this;
    const px = joints.map(tf.toPx);
    ctx.lineCap = 'round';
    ctx.lineJoin = 'round';
    ctx.strokeStyle = ARM_COLOR;
    ctx.lineWidth = Math.max(4, ARM_WIDTH_M * tf.pxPerM);
    ctx.beginPath();
    ctx.moveTo(...px[0]);
    for (const p of px.slice(1)) ctx.lineTo(...p);
    ctx.stroke();
    const jointR = Math.max(3, 0.3 * ARM_WIDTH_M * tf.pxPerM);
    px.forEach((p, i) => {
      const last = i === px.length - 1;
      ctx.fillStyle = last ? HAND_COLOR : JOINT_COLOR;
      ctx.beginPath();
      ctx.arc(p[0], p[1], last ? 1.6 * jointR : jointR, 0, 2 * Math.PI);
      ctx.fill();
    });
  }

  drawCommand(point, tf) {
    const [x, y] = tf.toPx(point);
    const { ctx } = this;
    ctx.strokeStyle = COMMAND_COLOR;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(x - 7, y);
    ctx.lineTo(x + 7, y);
    ctx.moveTo(x, y - 7);
    ctx.lineTo(x, y + 7);
    ctx.stroke();
  }

  drawIdle(text) {
    const { ctx } = this;
    ctx.fillStyle = '#7b8794';
    ctx.font = '16px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.fillText(text, this.cssW / 2, this.cssH - 24);
    ctx.textAlign = 'start';
  }

  drawEstop() {
    const { ctx } = this;
    ctx.strokeStyle = ESTOP_COLOR;
    ctx.lineWidth = 6;
    ctx.strokeRect(3, 3, this.cssW - 6, this.cssH - 6);
    ctx.fillStyle = ESTOP_COLOR;
    ctx.font = 'bold 20px system-ui, sans-serif';
    ctx.fillText('E-STOP', 16, 32);
  }
}
