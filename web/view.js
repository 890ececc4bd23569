// The kiosk view (/view): the 3D view following the robot, the map with path and trail, the
// active mode, status and events in large type, attract-mode captions, and a QR code to the
// operator page. No controls: it only watches (the state WebSocket and GETs).
// ?robot=<id> picks the robot; ?orbit=<rad/s> turns the 3D camera slowly around the robot.

import { drawMap, redrawWhileDirty } from "./map-draw.js";
import { view3dUrl } from "./view3d-url.js";

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const LOUD = new Set(["no_ground", "obstacle", "deadman", "estop", "fallen", "stuck", "recovered"]);
const MAX_EVENTS = 8;
const MAP_FPS = 8;

const kiosk = (window.hexapod = {
  state: null, online: false, nav: null, mapFrames: 0, events: 0, caption: null, attract: null,
  qr: null, viewLoads: 0, errors: [], trail: [],
});

let info = null;
let robotId = params.get("robot");
let socket = null;
let states = 0;
const world = { image: null, bounds: null, nav: null, pose: null, trail: null };
const TRAIL_PERIOD_MS = 2000;
let dirty = true;

async function getJson(url) {
  try {
    const r = await fetch(url);
    return r.ok ? await r.json() : null;
  } catch { return null; }
}

function modeTitle(mode) {
  const m = info && info.modes.find((x) => x.mode === mode);
  return m ? `${m.title} (${m.button})` : `mode ${mode}`;
}

function render(state) {
  kiosk.state = state;
  world.pose = state.pose_odom;
  dirty = true;
  $("k-mode-num").textContent = state.estop ? "!" : String(state.mode);
  $("k-mode-title").textContent = state.estop ? "E-STOP" : modeTitle(state.mode);
  const status = $("k-status");
  status.classList.toggle("estop", state.estop);
  status.textContent = state.estop ? "e-stop engaged: the robot is frozen" : state.mode_status;
}

function addEvent(e) {
  const li = document.createElement("li");
  if (LOUD.has(e.kind)) li.classList.add("loud");
  li.innerHTML = "<b></b><span></span>";
  li.querySelector("b").textContent = e.kind.replace("_", " ");
  li.querySelector("span").textContent = e.text;
  const list = $("k-events");
  list.prepend(li);
  while (list.children.length > MAX_EVENTS) list.lastChild.remove();
  kiosk.events += 1;
}

function onMap(frame) {
  const img = new Image();
  img.onload = () => { world.image = img; world.bounds = frame.bounds_m; dirty = true; kiosk.mapFrames += 1; };
  img.src = frame.image;
}

function connect() {
  const proto = location.protocol === "https:" ? "wss" : "ws";
  const ws = new WebSocket(`${proto}://${location.host}/api/robots/${encodeURIComponent(robotId)}/ws`);
  socket = ws;
  states = 0;
  ws.onopen = () => { document.body.classList.remove("offline"); };
  ws.onmessage = (msg) => {
    const data = JSON.parse(msg.data);
    if (data.type === "state") {
      render(data.state);
      states += 1;
      if (states % 5 === 0) ws.send(JSON.stringify({ type: "ack", n: states }));
    } else if (data.type === "online") {
      kiosk.online = data.online;
      document.body.classList.toggle("offline", !data.online);
    } else if (data.type === "event") {
      addEvent(data.event);
    } else if (data.type === "map") {
      onMap(data);
    } else if (data.type === "nav") {
      world.nav = kiosk.nav = data.nav; dirty = true;
    }
  };
  ws.onclose = () => {
    if (socket !== ws) return;
    document.body.classList.add("offline");
    kiosk.online = false;
    setTimeout(connect, 1000);
  };
}

function resizeMap() {
  const canvas = $("k-map"), box = canvas.parentElement, dpr = window.devicePixelRatio || 1;
  const w = Math.max(100, box.clientWidth), h = Math.max(100, box.clientHeight);
  canvas.style.width = `${w}px`; canvas.style.height = `${h}px`;
  canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
  dirty = true;
}

function drawLoop() {
  const canvas = $("k-map"), ctx = canvas.getContext("2d");
  redrawWhileDirty(MAP_FPS, () => dirty, () => {
    dirty = false;
    drawMap(ctx, canvas, world, window.devicePixelRatio || 1);
  });
}

async function pollAttract() {
  const a = await getJson(`/api/robots/${encodeURIComponent(robotId)}/attract`);
  kiosk.attract = a;
  const caption = a && a.active ? a.caption : null;
  kiosk.caption = caption;
  const el = $("k-caption");
  el.hidden = !caption;
  if (caption) el.textContent = caption;
}

/** The walked trail the server keeps for every mode (the nav trail is mode 5's only). */
async function pollTrail() {
  const f = await getJson("/api/fleet");
  const me = f && f.robots.find((r) => r.robot_id === robotId);
  if (!me) return;
  world.trail = kiosk.trail = me.trail_xy_m;
  dirty = true;
}

async function loadQr() {
  const q = await getJson("/api/kiosk");
  if (!q) return;
  kiosk.qr = q;
  $("k-qr-img").innerHTML = q.qr_svg.slice(q.qr_svg.indexOf("<svg"));
  $("k-url").textContent = q.reachable_from_lan ? q.operator_url : `${q.operator_url} (this machine only)`;
}

async function main() {
  info = await getJson("/api/info");
  while (!info) {
    await new Promise((r) => setTimeout(r, 1000));
    info = await getJson("/api/info");
  }
  robotId = robotId || info.default_robot_id;
  if (info.viser_port) {
    kiosk.viewLoads += 1;
    $("view3d").src = view3dUrl(info);
  }
  const orbit = Number(params.get("orbit") || 0);
  if (orbit) {
    const r = await fetch("/api/view3d", {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ follow: true, orbit_rad_s: orbit }),
    }).catch(() => null);
    if (!r || !r.ok) kiosk.errors.push(`orbit refused: ${r ? r.status : "no answer"}`);
  }
  const history = await getJson(`/api/robots/${encodeURIComponent(robotId)}/events`);
  if (history) for (const e of history.events.slice(-MAX_EVENTS)) addEvent(e);
  new ResizeObserver(resizeMap).observe($("k-map").parentElement);
  resizeMap();
  drawLoop();
  connect();
  loadQr();
  pollAttract();
  setInterval(pollAttract, 1000);
  pollTrail();
  setInterval(pollTrail, TRAIL_PERIOD_MS);
}

main();
