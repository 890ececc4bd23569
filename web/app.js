// The hexapod remote: mode buttons, e-stop, teleop and the 3D view, driven by the robot's
// reported state (never by the click). Talks to the server's REST API and state WebSocket.

import { TeleopController, TTL_S, bindGamepad, bindJoystick, bindKeyboard } from "./teleop.js";
import { WorldPanels } from "./world.js";
import { FleetOverview } from "./fleet.js";

const $ = (id) => document.getElementById(id);
const LEGS = ["RF", "RM", "RR", "LF", "LM", "LR"];
const STALE_S = 1.0;
const FSR_THRESHOLD_V = 0.1;
const FSR_FULL_SCALE_V = 2.5;
const LOUD_EVENTS = new Set(["no_ground", "obstacle", "deadman", "estop", "fallen"]);

// Exposed for tests and the latency benchmark.
const hexapod = (window.hexapod = { state: null, online: false, rttMs: null, ages: [], sent: 0 });

let info = null;
let robotId = null;
let socket = null;
let lastStateAt = 0;
let estop = false;

// --- REST --------------------------------------------------------------------------------------

async function post(path, body) {
  const response = await fetch(`/api/robots/${encodeURIComponent(robotId)}/${path}`, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body ?? {}),
    keepalive: true,
  });
  if (!response.ok) {
    let detail = `${response.status}`;
    try { detail = (await response.json()).detail ?? detail; } catch { /* not JSON */ }
    toast(`${path}: ${detail}`);
  }
  return response.ok;
}

/** One REST call; never throws: {ok, status, detail, body}. */
async function request(method, url, body, quiet = false) {
  try {
    const response = await fetch(url, {
      method,
      headers: body === undefined ? {} : { "Content-Type": "application/json" },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    let data = null;
    try { data = await response.json(); } catch { /* not JSON */ }
    const detail = (data && data.detail) || `${response.status}`;
    return { ok: response.ok, status: response.status, detail, body: data };
  } catch (err) {
    if (!quiet) toast(`server unreachable: ${err}`);
    return { ok: false, status: 0, detail: "server unreachable", body: null };
  }
}

const robotRequest = (method, path, body) =>
  request(method, `/api/robots/${encodeURIComponent(robotId)}/${path}`, body);

let toastTimer = null;
let lastToast = { text: "", at: 0 };
function toast(text, kind = "error") {
  const el = $("toast");
  el.textContent = text;
  el.dataset.kind = kind;
  el.hidden = false;
  lastToast = { text, at: performance.now() };
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => (el.hidden = true), 4000);
}

const world = new WorldPanels({ request, robotRequest, toast });

// --- modes -------------------------------------------------------------------------------------

function buildModes() {
  const pad = $("modes");
  pad.replaceChildren();
  // Left column L6 L5 L4, right column R3 R2 R1, as on the thesis's remote.
  for (const m of info.modes) {
    const b = document.createElement("button");
    b.type = "button";
    b.className = "mode";
    b.dataset.mode = m.mode;
    b.dataset.button = m.button;
    b.innerHTML = `<span class="btn">${m.button}</span><span class="num">mode ${m.mode}</span><span class="name">${m.title}</span>`;
    b.addEventListener("click", () => pressMode(m, b));
    pad.append(b);
  }
}

async function pressMode(m, button) {
  button.classList.add("pending");
  setTimeout(() => button.classList.remove("pending"), 1500);
  await post("mode", { button: m.button });
}

// --- e-stop ------------------------------------------------------------------------------------

async function engageEstop() {
  teleop.enabled = false;
  teleop.releaseAll();
  // Re-send until the robot reports it (the bus is reliable; this covers a lost HTTP request).
  for (let i = 0; i < 5 && !(hexapod.state && hexapod.state.estop); i++) {
    await post("estop");
    await new Promise((r) => setTimeout(r, 300));
  }
}

async function releaseEstop() {
  await post("estop/release");
}

// --- teleop ------------------------------------------------------------------------------------

const teleop = new TeleopController((axes) => {
  if (!robotId || !info || estop) return;
  const l = info.limits;
  hexapod.sent += 1;
  post("teleop", {
    forward_m_s: axes.forward * l.max_forward_m_s,
    sideways_m_s: axes.sideways * l.max_sideways_m_s,
    yaw_rate_rad_s: axes.yaw * l.max_yaw_rate_rad_s,
    ttl_s: TTL_S,
    source: "web",
  });
});
teleop.onChange = (_axes, source) => {
  $("teleop-src").textContent = source === "idle" ? "idle" : `driving: ${source}`;
  $("teleop-src").classList.toggle("on", source !== "idle");
};

// --- state -------------------------------------------------------------------------------------

const fmt = (v, d = 2) => (v >= 0 ? " " : "") + v.toFixed(d);
const deg = (r) => ((r * 180) / Math.PI).toFixed(1) + "°";

// States arrive at 40 Hz; the page draws the newest one once per animation frame, so a busy
// or slow device skips states instead of queueing work.
let pendingState = null;
function scheduleRender(state) {
  hexapod.state = state;
  estop = state.estop;
  teleop.enabled = !estop;
  if (pendingState === null) requestAnimationFrame(() => { const s = pendingState; pendingState = null; render(s); });
  pendingState = state;
}

function render(state) {
  estop = state.estop;
  teleop.enabled = !estop;
  const modeInfo = info.modes.find((m) => m.mode === state.mode);
  for (const b of document.querySelectorAll(".mode")) {
    const mode = Number(b.dataset.mode);
    b.classList.toggle("active", mode === state.mode);
    const avail = state.modes.find((m) => m.mode === mode);
    b.classList.toggle("unavailable", !!avail && !avail.available);
    b.title = avail && !avail.available ? `not available: ${avail.reason}` : "";
    if (mode === state.mode) b.classList.remove("pending");
  }
  $("ov-mode").textContent = modeInfo ? `${modeInfo.button} · ${state.mode} · ${modeInfo.title}` : `${state.mode}`;
  // A real robot reports its supply voltage; a fault or a low battery is in mode_status.
  const battery = state.battery_v == null ? "" : ` · battery ${state.battery_v.toFixed(1)} V`;
  $("ov-status").textContent = state.mode_status + battery;
  $("ov-status").classList.toggle("fault", (state.faults || []).length > 0 || !!state.battery_low);

  $("estop-banner").hidden = !state.estop;
  $("estop").classList.toggle("engaged", state.estop);
  $("estop").querySelector(".estop-title").textContent = state.estop ? "ENGAGED" : "E-STOP";
  $("estop-release").hidden = !state.estop;

  $("v-fwd").textContent = fmt(state.command.forward_m_s);
  $("v-side").textContent = fmt(state.command.sideways_m_s);
  $("v-yaw").textContent = fmt(state.command.yaw_rate_rad_s);

  const o = state.pose_odom;
  $("t-pose").textContent = `x ${fmt(o.x_m)} m  y ${fmt(o.y_m)} m  yaw ${deg(o.yaw_rad)}`;
  const t = state.pose_truth;
  $("t-truth").textContent = t ? `x ${fmt(t.x_m)} m  y ${fmt(t.y_m)} m  z ${fmt(t.z_m, 3)} m` : "–";
  $("t-imu").textContent = `roll ${deg(state.imu.roll_rad)}  pitch ${deg(state.imu.pitch_rad)}`;
  const dm = $("t-deadman");
  dm.textContent = state.deadman_tripped ? "tripped: teleop went stale" : "ok";
  dm.className = state.deadman_tripped ? "bad" : "good";
  $("t-tilt").textContent = `${state.tilt_deg.toFixed(1)}°`;
  $("t-tilt-bar").style.width = `${Math.min(100, (state.tilt_deg / 15) * 100)}%`;
  $("t-tilt-bar").classList.toggle("warn", state.tilt_deg > 5);
  renderFeet(state);
  world.onState(state);
}

function renderFeet(state) {
  const feet = $("feet");
  if (!feet.children.length) {
    for (const name of LEGS) {
      const d = document.createElement("div");
      d.className = "foot";
      d.innerHTML = `<div class="bar"><i class="fill"></i><i class="thr"></i></div><div class="v">–</div><div class="name">${name}</div><div class="ms" title="mode-3 moving state">–</div>`;
      d.querySelector(".thr").style.bottom = `${(FSR_THRESHOLD_V / FSR_FULL_SCALE_V) * 100}%`;
      feet.append(d);
    }
  }
  const volts = state.fsr_voltage_v || [];
  const moving = state.moving_state || [];
  [...feet.children].forEach((d, i) => {
    const v = volts.length > i ? volts[i] : null;
    const contact = v !== null ? v >= FSR_THRESHOLD_V : !!state.foot_contacts[i];
    d.classList.toggle("contact", contact);
    d.querySelector(".fill").style.height = v === null ? "0%" : `${Math.min(100, (v / FSR_FULL_SCALE_V) * 100)}%`;
    d.querySelector(".v").textContent = v === null ? "–" : `${v.toFixed(2)}`;
    const ms = moving.length > i ? moving[i] : -1;
    const msEl = d.querySelector(".ms");
    msEl.textContent = ms >= 0 ? `MS${ms}` : "·";
    msEl.classList.toggle("on", ms >= 0);
  });
}

let alertTimer = null;
function alertBanner(event) {
  const el = $("alert");
  el.textContent = `${event.kind.replace("_", " ").toUpperCase()} — ${event.text}`;
  el.dataset.kind = event.kind;
  el.hidden = false;
  clearTimeout(alertTimer);
  alertTimer = setTimeout(() => (el.hidden = true), 4000);
}

function addEvent(event) {
  const li = document.createElement("li");
  li.dataset.kind = event.kind;
  if (LOUD_EVENTS.has(event.kind)) li.classList.add("loud");
  li.innerHTML = `<b></b><span></span>`;
  li.querySelector("b").textContent = event.kind;
  li.querySelector("span").textContent = event.text;
  const list = $("events");
  list.prepend(li);
  while (list.children.length > 30) list.lastChild.remove();
  // A refusal the page just showed (422 of its own request) is not toasted twice.
  const shown = performance.now() - lastToast.at < 3000 && lastToast.text.includes(event.text);
  if (event.kind === "refused" && !shown) toast(event.text);
  if (event.kind === "no_ground" || event.kind === "obstacle") alertBanner(event);
}

// --- connection --------------------------------------------------------------------------------

function setConn() {
  const el = $("conn");
  const fresh = performance.now() / 1000 - lastStateAt < STALE_S;
  const wsOpen = socket && socket.readyState === WebSocket.OPEN;
  let text, cls;
  if (!wsOpen) { text = "server offline"; cls = "offline"; }
  else if (!hexapod.online) { text = `${robotId}: offline`; cls = "offline"; }
  else if (!fresh) { text = `${robotId}: no state`; cls = "stale"; }
  else { text = `online · ${hexapod.rttMs === null ? "–" : Math.max(1, Math.round(hexapod.rttMs))} ms`; cls = "online"; }
  el.className = `conn ${cls}`;
  el.dataset.status = cls;
  $("conn-text").textContent = text;
}

let statesReceived = 0;
function connect() {
  statesReceived = 0;
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/api/robots/${encodeURIComponent(robotId)}/ws`);
  socket = ws;
  ws.onmessage = (msg) => {
    const data = JSON.parse(msg.data);
    if (data.type === "state") {
      lastStateAt = performance.now() / 1000;
      if (data.published_s) {
        hexapod.ages.push(Date.now() / 1000 - data.published_s);
        if (hexapod.ages.length > 5000) hexapod.ages.splice(0, 1000);
      }
      scheduleRender(data.state);
      statesReceived += 1;
      // Flow control: the server keeps at most 20 states in flight to this page.
      if (statesReceived % 5 === 0) ws.send(JSON.stringify({ type: "ack", n: statesReceived }));
    } else if (data.type === "online") {
      hexapod.online = data.online;
    } else if (data.type === "event") {
      addEvent(data.event);
    } else if (data.type === "map") {
      world.onMap(data);
    } else if (data.type === "nav") {
      world.onNav(data.nav);
    } else if (data.type === "depth") {
      world.onDepth(data);
    } else if (data.type === "scene") {
      world.onScene(data.scene);
    } else if (data.type === "pong") {
      hexapod.rttMs = performance.now() - data.t;
    }
    setConn();
  };
  ws.onclose = () => {
    if (socket === ws) { hexapod.online = false; setConn(); setTimeout(connect, 700); }
  };
}

setInterval(() => {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: "ping", t: performance.now() }));
  setConn();
}, 1000);

// --- robots ------------------------------------------------------------------------------------

async function refreshRobots() {
  try {
    const { robots } = await (await fetch("/api/robots")).json();
    const select = $("robot");
    const ids = robots.map((r) => r.robot_id);
    // No robot asked for in the URL and the config's default is not on the bus (a fleet):
    // select the first robot online.
    if (!pinned && ids.length && !ids.includes(robotId)) selectRobot(ids[0]);
    if (robotId && !ids.includes(robotId)) ids.unshift(robotId);
    if ([...select.options].map((o) => o.value).join() !== ids.join()) {
      select.replaceChildren(...ids.map((id) => new Option(id, id, false, id === robotId)));
    }
    select.value = robotId;
  } catch { /* server offline: the WebSocket status says so */ }
}

let pinned = false; // the robot came from ?robot= or from the user's choice
const fleet = new FleetOverview({
  card: $("fleet-card"), canvas: $("fleet-map"), list: $("fleet-list"),
  onSelect: (id) => { pinned = true; selectRobot(id); },
});

function selectRobot(id) {
  fleet.select(id);
  if ([...$("robot").options].some((o) => o.value === id)) $("robot").value = id;
  if (id === robotId) return;
  teleop.releaseAll();
  robotId = id;
  hexapod.state = null;
  teleop.enabled = false; // until the new robot's own state says whether its e-stop is engaged
  const url = new URL(location.href);
  url.searchParams.set("robot", id);
  history.replaceState(null, "", url);
  if (socket) { const old = socket; socket = null; old.close(); }
  $("events").replaceChildren();
  world.reset();
  connect();
}

// Viser switches to a bottom-sheet layout below 576 px that covers the scene; on narrow
// screens the iframe is laid out 600 px wide and scaled down to fit instead.
const VIEW_MIN_WIDTH_PX = 600;
function fitView() {
  const frame = $("view3d");
  const box = frame.parentElement;
  const scale = Math.min(1, box.clientWidth / VIEW_MIN_WIDTH_PX);
  frame.style.width = `${box.clientWidth / scale}px`;
  frame.style.height = `${box.clientHeight / scale}px`;
  frame.style.transform = scale < 1 ? `scale(${scale})` : "";
}

async function main() {
  new ResizeObserver(fitView).observe($("view3d").parentElement);
  fitView();
  info = await (await fetch("/api/info")).json();
  buildModes();
  const wanted = new URLSearchParams(location.search).get("robot");
  pinned = !!wanted;
  selectRobot(wanted || info.default_robot_id);
  $("robot").addEventListener("change", (e) => { pinned = true; selectRobot(e.target.value); });
  await refreshRobots();
  setInterval(refreshRobots, 2000);
  fleet.refresh();
  setInterval(() => fleet.refresh(), 500);

  if (info.viser_port) {
    $("view3d").src = `${location.protocol}//${location.hostname}:${info.viser_port}/`;
  }
  $("estop").addEventListener("click", engageEstop);
  $("estop-release").addEventListener("click", releaseEstop);
  window.addEventListener("keydown", (e) => {
    if (e.code === "Space" && !e.repeat) { e.preventDefault(); engageEstop(); }
  });
  bindKeyboard(teleop);
  bindJoystick(teleop, $("joystick"), $("strafe"));
  bindGamepad(teleop, (id) => {
    $("gamepad").textContent = id ? `gamepad: ${id.slice(0, 28)}` : "no gamepad";
    $("gamepad").classList.toggle("on", !!id);
  }, engageEstop);
}

main();
