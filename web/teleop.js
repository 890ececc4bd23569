// Teleop inputs with press-and-hold semantics.
//
// Every input (keyboard, on-screen joystick, gamepad) sets an axis triple in [-1, 1]. The
// controller merges them; while the result is non-zero it sends a command every sendPeriodMs
// with a time-to-live of ttlS (both from the robot config via /api/info: the robot's dead-man
// stops it if the commands stop coming), and when the result returns to zero it sends exactly
// one zero. Keyboard auto-repeat is ignored. While disabled (e-stop latched, server or robot
// offline) it sends nothing; after a failed send it backs off (doubling, up to MAX_BACKOFF_MS).

const DEADZONE = 0.15;
const FIRST_BACKOFF_MS = 250;
const MAX_BACKOFF_MS = 4000;

const clamp = (v) => Math.max(-1, Math.min(1, v));
const isZero = (a) => a.forward === 0 && a.sideways === 0 && a.yaw === 0;
const ZERO = Object.freeze({ forward: 0, sideways: 0, yaw: 0 });

export class TeleopController {
  /** send(axes, source) publishes one command (axes are fractions of the robot's limits)
   *  and resolves to true when the server took it, false when it failed. */
  constructor(send, sendPeriodMs = 100, ttlS = 0.5) {
    this.send = send;
    this.sendPeriodMs = sendPeriodMs;
    this.ttlS = ttlS;
    this.inputs = new Map();
    this.timer = null;
    this.enabled = true;
    this.backoffMs = 0;
    this.pausedUntil = 0;
    this.inFlight = false;
    this.onChange = () => {};
  }

  configure(sendPeriodMs, ttlS) { this.sendPeriodMs = sendPeriodMs; this.ttlS = ttlS; }

  /** Allow or forbid sending; forbidding stops the timer without a zero (nothing is listening). */
  setEnabled(on) {
    if (on === this.enabled) return;
    this.enabled = on;
    if (!on && this.timer !== null) { clearInterval(this.timer); this.timer = null; }
    this.update(true);
  }

  active() { return this.enabled && !isZero(this.merged()); }

  /** One send, unless backing off or one is still in flight (a slow link never queues sends). */
  async emit(axes, source) {
    const now = performance.now();
    if (now < this.pausedUntil || this.inFlight) return;
    this.inFlight = true;
    let ok = false;
    try { ok = await this.send(axes, source); } finally { this.inFlight = false; }
    if (ok) { this.backoffMs = 0; this.pausedUntil = 0; return; }
    this.backoffMs = this.backoffMs ? Math.min(MAX_BACKOFF_MS, this.backoffMs * 2) : FIRST_BACKOFF_MS;
    this.pausedUntil = performance.now() + this.backoffMs;
  }

  merged() {
    let forward = 0, sideways = 0, yaw = 0;
    for (const a of this.inputs.values()) { forward += a.forward; sideways += a.sideways; yaw += a.yaw; }
    return { forward: clamp(forward), sideways: clamp(sideways), yaw: clamp(yaw) };
  }

  source() {
    const active = [...this.inputs.entries()].filter(([, a]) => !isZero(a)).map(([name]) => name);
    return active.length ? active.join("+") : "idle";
  }

  /** Set the axes of one input; `immediate` sends at once (a key went down or up). */
  set(name, axes, immediate = false) {
    if (isZero(axes)) this.inputs.delete(name); else this.inputs.set(name, axes);
    this.update(immediate);
  }

  update(immediate) {
    const axes = this.enabled ? this.merged() : ZERO;
    this.onChange(axes, this.enabled ? this.source() : "idle");
    if (!isZero(axes)) {
      if (this.timer === null) {
        this.emit(axes, this.source());
        this.timer = setInterval(() => this.tick(), this.sendPeriodMs);
      } else if (immediate) {
        this.emit(axes, this.source());
      }
    } else if (this.timer !== null) {
      clearInterval(this.timer);
      this.timer = null;
      this.send(ZERO, "release");  // exactly one zero on release
    }
  }

  tick() {
    const axes = this.enabled ? this.merged() : ZERO;
    if (isZero(axes)) { this.update(false); return; }
    this.emit(axes, this.source());
  }

  /** Drop every input (window lost focus, e-stop engaged). */
  releaseAll() {
    this.inputs.clear();
    this.update(true);
  }
}

// --- keyboard --------------------------------------------------------------------------------

const KEYS = {
  KeyW: ["forward", 1], ArrowUp: ["forward", 1],
  KeyS: ["forward", -1], ArrowDown: ["forward", -1],
  KeyA: ["sideways", 1], KeyD: ["sideways", -1],
  KeyQ: ["yaw", 1], ArrowLeft: ["yaw", 1],
  KeyE: ["yaw", -1], ArrowRight: ["yaw", -1],
};

export function bindKeyboard(controller, target = window) {
  const held = new Set();
  const axes = () => {
    const a = { forward: 0, sideways: 0, yaw: 0 };
    for (const code of held) { const [axis, sign] = KEYS[code]; a[axis] += sign; }
    return a;
  };
  const typing = (e) => e.target instanceof HTMLElement && e.target.matches("input[type=text], textarea, select");
  target.addEventListener("keydown", (e) => {
    if (!(e.code in KEYS) || typing(e) || e.ctrlKey || e.metaKey || e.altKey) return;
    e.preventDefault();
    if (e.repeat || held.has(e.code)) return;  // auto-repeat: nothing new
    held.add(e.code);
    controller.set("keyboard", axes(), true);
  });
  target.addEventListener("keyup", (e) => {
    if (!held.delete(e.code)) return;
    e.preventDefault();
    controller.set("keyboard", axes(), true);
  });
  const releaseAll = () => { if (held.size) { held.clear(); controller.set("keyboard", axes(), true); } };
  window.addEventListener("blur", releaseAll);
  document.addEventListener("visibilitychange", () => { if (document.hidden) releaseAll(); });
}

// --- on-screen joystick ----------------------------------------------------------------------

export function bindJoystick(controller, pad, strafeToggle) {
  const knob = pad.querySelector(".knob");
  let pointer = null;
  const move = (e) => {
    const r = pad.getBoundingClientRect();
    const radius = r.width / 2;
    let x = (e.clientX - r.left - radius) / radius;
    let y = (e.clientY - r.top - radius) / radius;
    const len = Math.hypot(x, y);
    if (len > 1) { x /= len; y /= len; }
    knob.style.transform = `translate(${x * radius * 0.62}px, ${y * radius * 0.62}px)`;
    const dz = (v) => (Math.abs(v) < DEADZONE ? 0 : v);
    const strafe = strafeToggle && strafeToggle.checked;
    controller.set("joystick", {
      forward: dz(-y),
      sideways: strafe ? dz(-x) : 0,
      yaw: strafe ? 0 : dz(-x),
    });
  };
  const end = (e) => {
    if (pointer !== e.pointerId) return;
    pointer = null;
    pad.classList.remove("held");
    knob.style.transform = "";
    controller.set("joystick", ZERO, true);
  };
  pad.addEventListener("pointerdown", (e) => {
    if (pointer !== null) return;
    pointer = e.pointerId;
    pad.setPointerCapture(e.pointerId);
    pad.classList.add("held");
    move(e);
    e.preventDefault();
  });
  pad.addEventListener("pointermove", (e) => { if (pointer === e.pointerId) move(e); });
  pad.addEventListener("pointerup", end);
  pad.addEventListener("pointercancel", end);
  pad.addEventListener("lostpointercapture", end);
}

// --- gamepad ---------------------------------------------------------------------------------

/** Left stick drives and strafes, right stick turns; button B (1) engages the e-stop. */
export function bindGamepad(controller, onStatus, onEstop) {
  let timer = null;
  let estopWasDown = false;
  const dz = (v) => (Math.abs(v) < DEADZONE ? 0 : v);
  const poll = () => {
    const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
    if (!pads.length) { controller.set("gamepad", ZERO, true); return; }
    const gp = pads[0];
    const ax = (i) => (gp.axes.length > i ? dz(gp.axes[i]) : 0);
    controller.set("gamepad", { forward: -ax(1), sideways: -ax(0), yaw: -ax(2) });
    const estopDown = gp.buttons.length > 1 && gp.buttons[1].pressed;
    if (estopDown && !estopWasDown) onEstop();
    estopWasDown = estopDown;
  };
  const refresh = () => {
    const pads = navigator.getGamepads ? [...navigator.getGamepads()].filter(Boolean) : [];
    onStatus(pads.length ? pads[0].id : null);
    if (pads.length && timer === null) timer = setInterval(poll, 50);
    if (!pads.length && timer !== null) { clearInterval(timer); timer = null; controller.set("gamepad", ZERO, true); }
  };
  window.addEventListener("gamepadconnected", refresh);
  window.addEventListener("gamepaddisconnected", refresh);
  refresh();
}
