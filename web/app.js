// The hexapod remote: mode buttons, e-stop, teleop and the 3D view, driven by the robot's
// reported state (never by the click). Talks to the server's REST API and state WebSocket.
//
// It survives restarts: every failed command gives a toast with the reason; while the server
// or the robot is offline the panels are greyed and cleared, teleop stops (and backs off
// after a failed send); when the server comes back (a new server instance) the embedded 3D
// view is reloaded. While the e-stop is latched the mode buttons are disabled and nothing
// shows "driving": robot-core refuses such commands anyway (409).

import { TeleopController, bindGamepad, bindJoystick, bindKeyboard } from "./teleop.js";
import { WorldPanels } from "./world.js";
import { Lease } from "./lease.js";
import { FleetOverview } from "./fleet.js";
import { view3dUrl } from "./view3d-url.js";

const $ = (id) => document.getElementById(id);
const LEGS = ["RF", "RM", "RR", "LF", "LM", "LR"];
const STALE_S = 1.0;
const RENDER_FALLBACK_MS = 150;
const FSR_THRESHOLD_V = 0.1;
const FSR_FULL_SCALE_V = 2.5;
const LOUD_EVENTS = new Set(["no_ground", "obstacle", "deadman", "estop", "fallen"]);

// Exposed for tests and the latency benchmark.
const hexapod = (window.hexapod = {
  state: null, online: false, rttMs: null, ages: [], sent: 0, conn: "connecting",
  toasts: [], viewLoads: 0, failures: 0, connLog: [],
});

let info = null;
let robotId = null;
let socket = null;
let lastStateAt = 0;
let estop = false;

// --- REST --------------------------------------------------------------------------------------

/** One REST call; never throws: {ok, status, detail, body}. Status 0: no answer at all. */
async function request(method, url, body, quiet = false) {
  try {
    const response = await fetch(url, {
      method,
      headers: { ...lease.headers(), ...(body === undefined ? {} : { "Content-Type": "application/json" }) },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    let data = null;
    try { data = await response.json(); } catch { /* not JSON */ }
    const detail = (data && data.detail) || `HTTP ${response.status}`;
    if (!response.ok) hexapod.failures += 1;
    if (response.status === 401 || response.status === 403) askToken(detail);
    return { ok: response.ok, status: response.status, detail, body: data };
  } catch (err) {
    hexapod.failures += 1;
    if (!quiet) toast(`server unreachable (${err.message || err})`);
    return { ok: false, status: 0, detail: "server unreachable", body: null };
  }
}

/** Off-localhost the server wants its access token: ask once, then reload with it in the URL
 * (the server keeps it in a cookie from then on). */
let tokenAsked = false;
function askToken(why) {
  if (tokenAsked) return;
  tokenAsked = true;
  hexapod.tokenAsked = why;
  const token = window.prompt(`${why}\n\nAccess token:`);
  if (token) {
    const url = new URL(location.href);
    url.searchParams.set("token", token.trim());
    location.href = url.toString();
  }
}

/** A command to the robot: a toast names what failed and why (network, 4xx, 5xx). */
async function post(path, body, what = path) {
  const r = await request("POST", `/api/robots/${encodeURIComponent(robotId)}/${path}`, body ?? {}, true);
  if (!r.ok) toast(r.status === 0 ? `${what} not sent: the server is unreachable` : `${what} refused (${r.status}): ${r.detail}`);
  return r;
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
  hexapod.toasts.push({ text, kind });
  if (hexapod.toasts.length > 100) hexapod.toasts.shift();
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => (el.hidden = true), 4000);
}

const lease = (hexapod.lease = new Lease({ toast }));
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
  if (estop) { toast(`mode ${m.mode} not sent: release the e-stop first`); return; }
  button.classList.add("pending");
  setTimeout(() => button.classList.remove("pending"), 1500);
  const r = await post("mode", { button: m.button }, `mode ${m.mode} (${m.button})`);
  if (!r.ok) button.classList.remove("pending");
}

// --- e-stop ------------------------------------------------------------------------------------

async function engageEstop() {
  teleop.releaseAll();
  teleop.setEnabled(false);
  // Re-send until the robot reports it (the bus is reliable; this covers a lost HTTP request).
  // The operator hears of the first failure at once (one toast, not one per attempt), and
  // of a retry that got through.
  let failed = null;
  let told = false;
  for (let i = 0; i < 5 && !(hexapod.state && hexapod.state.estop); i++) {
    const r = await request("POST", `/api/robots/${encodeURIComponent(robotId)}/estop`, {}, true);
    failed = r.ok ? null : r;
    if (failed && !told) {
      told = true;
      toast(failed.status === 0 ? "E-STOP NOT SENT: the server is unreachable (retrying)" : `E-STOP refused (${failed.status}): ${failed.detail}`);
    }
    if (r.ok && told) { toast("e-stop sent on a retry", "info"); told = false; }
    await new Promise((res) => setTimeout(res, 300));
  }
}

async function releaseEstop() {
  await post("estop/release", {}, "e-stop release");
}

// --- teleop ------------------------------------------------------------------------------------

// Teleop failures: one toast per streak of failures (the controller backs off meanwhile).
let teleopFailing = false;
let lastTeleopOkAt = null;
let sendGapsMs = [];
const teleop = new TeleopController(async (axes) => {
  if (!robotId || !info || estop) return false;
  const l = info.limits;
  hexapod.sent += 1;
  const r = await request("POST", `/api/robots/${encodeURIComponent(robotId)}/teleop`, {
    forward_m_s: axes.forward * l.max_forward_m_s,
    sideways_m_s: axes.sideways * l.max_sideways_m_s,
    yaw_rate_rad_s: axes.yaw * l.max_yaw_rate_rad_s,
    ttl_s: teleop.ttlS,
    source: "web",
  }, true);
  if (r.ok) {
    const now = performance.now();
    if (lastTeleopOkAt !== null) { sendGapsMs.push(now - lastTeleopOkAt); if (sendGapsMs.length > 30) sendGapsMs.shift(); }
    lastTeleopOkAt = now;
    teleopFailing = false;
  } else {
    lastTeleopOkAt = null;
    if (!teleopFailing) toast(r.status === 0 ? "teleop not sent: the server is unreachable (backing off)" : `teleop refused (${r.status}): ${r.detail}`);
    teleopFailing = true;
  }
  return r.ok;
});
teleop.onChange = (_axes, source) => {
  const driving = source !== "idle" && !estop && teleop.enabled;
  if (source === "idle") { lastTeleopOkAt = null; sendGapsMs = []; }
  $("teleop-src").textContent = driving ? `driving: ${source}` : (estop ? "e-stop engaged: not driving" : (teleop.enabled ? "idle" : "offline: not driving"));
  $("teleop-src").classList.toggle("on", driving);
  $("teleop-src").classList.toggle("bad", !driving && (estop || !teleop.enabled));
};

// --- state -------------------------------------------------------------------------------------

const fmt = (v, d = 2) => (v >= 0 ? " " : "") + v.toFixed(d);
const deg = (r) => ((r * 180) / Math.PI).toFixed(1) + "°";

// States arrive at 40 Hz; the page draws the newest one once per animation frame, so a busy
// or slow device skips states instead of queueing work.
let pendingState = null;
function scheduleRender(state) {
  hexapod.state = state;
  setEstop(state.estop);
  if (pendingState === null) {
    // Normally on the next animation frame; a software-rendered 3D iframe can starve those,
    // so a timer draws it too (whichever comes first; the other finds nothing pending).
    const run = () => { if (pendingState === null) return; const s = pendingState; pendingState = null; render(s); };
    requestAnimationFrame(run);
    setTimeout(run, RENDER_FALLBACK_MS);
  }
  pendingState = state;
}

function setEstop(on) {
  if (on !== estop) for (const b of document.querySelectorAll(".mode")) b.disabled = on;
  estop = on;
  teleop.setEnabled(!on && (hexapod.conn === "online" || hexapod.conn === "stale"));
  if (on) teleop.onChange(null, "idle");
}

function render(state) {
  if (state === null || hexapod.conn === "server-offline" || hexapod.conn === "robot-offline") return;  // offline meanwhile: stay cleared
  setEstop(state.estop);
  const modeInfo = info.modes.find((m) => m.mode === state.mode);
  for (const b of document.querySelectorAll(".mode")) {
    const mode = Number(b.dataset.mode);
    b.classList.toggle("active", mode === state.mode);
    const avail = state.modes.find((m) => m.mode === mode);
    b.classList.toggle("unavailable", !!avail && !avail.available);
    b.disabled = state.estop;
    b.title = state.estop ? "release the e-stop first" : (avail && !avail.available ? `not available: ${avail.reason}` : "");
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
  const loc = state.localisation;
  const tl = $("t-loc");
  tl.textContent = loc ? `${loc.status} · ±${fmt(loc.sigma_xy_m, 2)} m (${Math.round(loc.confidence * 100)} %)` : "odometry only (no depth camera)";
  tl.className = loc && loc.confident ? "good" : "bad";
  $("t-imu").textContent = `roll ${deg(state.imu.roll_rad)}  pitch ${deg(state.imu.pitch_rad)}`;
  const dm = $("t-deadman");
  dm.textContent = state.deadman_tripped ? "tripped: teleop went stale" : `ok · send ${teleop.sendPeriodMs} ms, ttl ${teleop.ttlS} s`;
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

const seenEvents = new Set();
const eventKey = (e) => `${e.seq}:${e.stamp_s}:${e.kind}`;

function addEvent(event, live = true) {
  const key = eventKey(event);
  if (seenEvents.has(key)) return;
  seenEvents.add(key);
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
  if (!live) return;  // history from GET /events: listed, not toasted
  const shown = performance.now() - lastToast.at < 3000 && lastToast.text.includes(event.text);
  if (event.kind === "refused" && !shown) toast(event.text);
  if (event.kind === "no_ground" || event.kind === "obstacle" || event.kind === "bump") alertBanner(event);
  if (event.kind === "deadman" && teleop.active()) {
    // A stale stop while a key is held: the link is slower than the time-to-live.
    const worst = sendGapsMs.length ? Math.max(...sendGapsMs) : null;
    const page = worst === null ? "" : ` · page send gaps up to ${Math.round(worst)} ms (every ${teleop.sendPeriodMs} ms planned)`;
    toast(`slow link: ${event.text}${page}`, "warn");
  }
}

async function loadEvents(id) {
  const r = await request("GET", `/api/robots/${encodeURIComponent(id)}/events`, undefined, true);
  if (!r.ok || id !== robotId) return;
  for (const e of r.body.events) addEvent(e, false);
}

// --- connection --------------------------------------------------------------------------------

function setConn() {
  const el = $("conn");
  const fresh = performance.now() / 1000 - lastStateAt < STALE_S;
  const wsOpen = socket && socket.readyState === WebSocket.OPEN;
  let text, cls, conn;
  if (!wsOpen) { text = "server offline"; cls = "offline"; conn = "server-offline"; }
  else if (!hexapod.online) { text = `${robotId}: offline`; cls = "offline"; conn = "robot-offline"; }
  else if (!fresh) { text = `${robotId}: no state`; cls = "stale"; conn = "stale"; }
  else { text = `online · ${hexapod.rttMs === null ? "–" : Math.max(1, Math.round(hexapod.rttMs))} ms`; cls = "online"; conn = "online"; }
  el.className = `conn ${cls}`;
  el.dataset.status = cls;
  $("conn-text").textContent = text;
  if (conn !== hexapod.conn) {
    const was = hexapod.conn;
    hexapod.conn = conn;
    hexapod.connLog.push([Math.round(performance.now()), conn]);
    if (hexapod.connLog.length > 200) hexapod.connLog.shift();
    document.body.dataset.conn = conn;
    // "stale" (online, but no state for a second: a loaded machine) only greys the panels.
    const offline = conn === "server-offline" || conn === "robot-offline";
    teleop.setEnabled(!offline && !estop);  // first: stops sending, no zero to nobody
    if (offline) clearStale(conn);
    if (offline && (was === "online" || was === "stale")) toast(conn === "server-offline" ? "server offline: commands cannot be sent" : `${text}: commands cannot be sent`);
  }
}

/** Offline: nothing on the page may look current. */
function clearStale(conn) {
  teleop.releaseAll();
  hexapod.state = null;
  for (const id of ["ov-mode", "ov-status", "v-fwd", "v-side", "v-yaw", "t-pose", "t-truth", "t-imu", "t-tilt", "t-deadman"]) $(id).textContent = "–";
  $("ov-status").textContent = conn === "server-offline" ? "server offline" : conn === "robot-offline" ? `${robotId} offline` : "no state";
  // Not disabled: a press while offline says so in a toast (greyed by CSS meanwhile).
  for (const b of document.querySelectorAll(".mode")) b.classList.remove("active", "pending");
  $("estop-banner").hidden = true;
  $("estop-release").hidden = true;
  $("estop").classList.remove("engaged");
  $("estop").querySelector(".estop-title").textContent = "E-STOP";
  for (const d of document.querySelectorAll(".foot")) { d.classList.remove("contact"); d.querySelector(".v").textContent = "–"; d.querySelector(".fill").style.height = "0%"; }
  setEstop(false);  // unknown while offline; the next state says
  teleop.onChange(null, "idle");
  world.clearStale();
}

let statesReceived = 0;
let reconnectMs = 500;
function connect() {
  statesReceived = 0;
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/api/robots/${encodeURIComponent(robotId)}/ws`);
  socket = ws;
  ws.onopen = () => { reconnectMs = 500; onServerBack(); loadEvents(robotId); };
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
  ws.onclose = (e) => {
    if (e.code === 1008) askToken(e.reason || "watching needs the access token");
    if (socket === ws) {
      hexapod.online = false;
      setConn();
      setTimeout(connect, reconnectMs);
      reconnectMs = Math.min(4000, reconnectMs * 1.5);  // back off while the server is down
    }
  };
}

/** The WebSocket (re)opened: a restarted server is a new instance with a new 3D view. */
async function onServerBack() {
  const r = await request("GET", "/api/info", undefined, true);
  if (!r.ok) return;
  const fresh = r.body;
  const restarted = info && fresh.server_instance !== info.server_instance;
  info = fresh;
  teleop.configure(Math.round(info.teleop.send_period_s * 1000), info.teleop.ttl_s);
  if (restarted) loadView();  // the first load is main()'s
}

function loadView() {
  if (!info || !info.viser_port) return;
  hexapod.viewLoads += 1;
  $("view3d").src = view3dUrl(info);
}

setInterval(() => {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify({ type: "ping", t: performance.now() }));
  setConn();
}, 1000);

// --- robots ------------------------------------------------------------------------------------

async function refreshRobots() {
  if (hexapod.conn === "server-offline") return;  // no fetch flood while the server is down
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
  card: $("fleet-card"), canvas: $("fleet-map"), list: $("fleet-list"), frameLabel: $("fleet-frame"),
  onSelect: (id) => { pinned = true; selectRobot(id); },
});
hexapod.fleet = fleet; // tests read fleet.drawn (where the overview draws each robot)

function selectRobot(id) {
  fleet.select(id);
  if ([...$("robot").options].some((o) => o.value === id)) $("robot").value = id;
  if (id === robotId) return;
  teleop.releaseAll();
  robotId = id;
  lease.select(id);
  hexapod.state = null;
  const url = new URL(location.href);
  url.searchParams.set("robot", id);
  history.replaceState(null, "", url);
  if (socket) { const old = socket; socket = null; old.close(); }
  $("events").replaceChildren();
  seenEvents.clear();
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

async function fetchInfo() {
  // The server may be down when the page loads: retry, backing off, without a page error.
  for (let wait = 500; ; wait = Math.min(4000, wait * 1.5)) {
    const r = await request("GET", "/api/info", undefined, true);
    if (r.ok) return r.body;
    $("conn-text").textContent = "server offline";
    await new Promise((res) => setTimeout(res, wait));
  }
}

async function main() {
  new ResizeObserver(fitView).observe($("view3d").parentElement);
  fitView();
  const touch = matchMedia("(pointer: coarse)").matches;
  document.body.classList.toggle("touch", touch);
  bindTabs();
  bindViewTools();
  info = await fetchInfo();
  await lease.start();
  teleop.configure(Math.round(info.teleop.send_period_s * 1000), info.teleop.ttl_s);
  buildModes();
  const wanted = new URLSearchParams(location.search).get("robot");
  pinned = !!wanted;
  selectRobot(wanted || info.default_robot_id);
  $("robot").addEventListener("change", (e) => { pinned = true; selectRobot(e.target.value); });
  await refreshRobots();
  setInterval(refreshRobots, 2000);
  fleet.refresh();
  setInterval(() => fleet.refresh(), 500);

  loadView();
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

// --- phone tabs and the 3D view's camera tools ------------------------------------------------

function bindTabs() {
  document.body.dataset.tab = "drive";
  for (const b of document.querySelectorAll("[data-tab-button]")) {
    b.addEventListener("click", () => {
      document.body.dataset.tab = b.dataset.tabButton;
      for (const o of document.querySelectorAll("[data-tab-button]")) o.setAttribute("aria-selected", String(o === b));
      world.resize();
    });
  }
}

function bindViewTools() {
  $("follow").addEventListener("change", async (e) => {
    const r = await request("POST", "/api/view3d", { follow: e.target.checked }, true);
    if (!r.ok) toast(`follow camera: ${r.detail}`);
  });
  $("frame-robot").addEventListener("click", async () => {
    const r = await request("POST", "/api/view3d", { frame_robot: true }, true);
    if (!r.ok) toast(`frame robot: ${r.detail}`);
  });
}
