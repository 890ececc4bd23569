// The world panels: the 2D map (occupancy, margin, robot, goal, path, trail; click to set the
// goal or drop a box), the mode-5 status line, the depth image and the dropped-box list.
// Everything drawn comes from robot-core (map, nav, scene frames of the WebSocket).

import { redrawWhileDirty } from "./map-draw.js";

const $ = (id) => document.getElementById(id);

const MAP_FPS = 12;
const DROPPED_RGB = "217,140,51";  // sim.hardware.DROPPED_BOX_RGBA as 0–255
const COLORS = {
  path: "#3b82f6", trail: "#10b981", goal: "#ef4444", robot: "#facc15", grid: "rgba(148,163,184,.12)",
};

export class WorldPanels {
  /** api: { request(method, path, body) -> {ok, status, detail, body}, toast(text, kind) } */
  constructor(api) {
    this.api = api;
    this.canvas = $("map");
    this.ctx = this.canvas.getContext("2d");
    this.depthCanvas = $("depth");
    this.mapImage = null;
    this.bounds = null;  // [x0, y0, x1, y1] of the map picture (m)
    this.floor = null;
    this.nav = null;
    this.pose = null;
    this.tool = "goal";
    this.showFloor = false;
    this.initialBoxes = null;
    this.boxes = [];
    this.dirty = true;
    this.shown = null; // the view of the picture on the canvas (the map's bounds may change before the next draw)
    window.hexapod.map = { frames: 0, clicks: 0, toCss: (x, y) => this.toPx(x, y).map((v) => v / (this.scalePx || 1)) };
    window.hexapod.depthFrames = 0;
    this.canvas.addEventListener("click", (e) => this.onClick(e));
    for (const b of document.querySelectorAll("[data-tool]")) {
      b.addEventListener("click", () => this.setTool(b.dataset.tool));
    }
    $("floor-fit").addEventListener("change", (e) => this.setFloor(e.target.checked));
    $("cancel-goal").addEventListener("click", () => this.cancelGoal());
    this.waypoints = []; // shift-clicked, not yet sent
    $("start-mission").addEventListener("click", () => this.startMission());
    $("go-home").addEventListener("click", () => this.goHome());
    $("explore").addEventListener("click", () => this.toggleExplore());
    $("resume-goal").addEventListener("click", () => this.resumeGoal());
    new ResizeObserver(() => this.resize()).observe(this.canvas.parentElement);
    this.resize();
    // Redrawn at most MAP_FPS (the pose arrives at 40 Hz; software-rendered phones and kiosks).
    redrawWhileDirty(MAP_FPS, () => this.dirty, () => this.draw());
  }

  reset() {
    this.mapImage = null; this.bounds = null; this.nav = null; this.initialBoxes = null; this.boxes = [];
    this.replanSamples = [];
    this.renderBoxes(); this.renderNav(); this.dirty = true;
  }

  /** The server or robot went offline: keep the last map picture (greyed by CSS) but drop
   *  everything that claims to be current (pose, path, status, depth ranges). */
  clearStale() {
    this.pose = null; this.nav = null; this.replanSamples = [];
    this.renderNav();
    $("nav-state").textContent = "offline";
    $("nav-detail").textContent = "";
    $("depth-range").textContent = "–";
    this.dirty = true;
  }

  // --- frames from the WebSocket -------------------------------------------------------------

  onMap(frame) {
    const img = new Image();
    img.onload = () => {
      this.mapImage = img; this.bounds = frame.bounds_m; this.floor = frame.floor; this.dirty = true;
      window.hexapod.map.frames += 1;
      this.renderFloor();
    };
    img.src = frame.image;
  }

  onNav(nav) {
    this.nav = nav;
    const now = performance.now() / 1000;
    this.replanSamples = (this.replanSamples || []).filter(([t]) => now - t <= 5);
    this.replanSamples.push([now, nav.replans]);
    this.renderNav(); this.dirty = true;
  }

  /** Replans per second over the last 5 s (the raw counter means nothing to an operator). */
  replanRate() {
    const s = this.replanSamples || [];
    if (s.length < 2) return null;
    const [t0, r0] = s[0], [t1, r1] = s[s.length - 1];
    return t1 - t0 >= 1 ? Math.max(0, (r1 - r0) / (t1 - t0)) : null;
  }

  onState(state) { this.pose = state.pose_odom; this.dirty = true; }

  onDepth(frame) {
    const img = new Image();
    img.onload = () => {
      const c = this.depthCanvas, ctx = c.getContext("2d");
      ctx.imageSmoothingEnabled = true;
      ctx.drawImage(img, 0, 0, c.width, c.height);
      window.hexapod.depthFrames += 1;
      const [near, far] = frame.shown_m || [frame.min_range_m, frame.max_range_m];
      $("depth-near").textContent = `${near.toFixed(1)} m`;
      $("depth-far").textContent = `${far.toFixed(1)} m`;
      $("depth-range").textContent = `sensor ${frame.min_range_m.toFixed(1)}–${frame.max_range_m.toFixed(1)} m`;
    };
    img.src = frame.image;
  }

  onScene(scene) {
    if (this.initialBoxes === null) this.initialBoxes = new Set(scene.boxes.map((b) => b.name));
    // Dropped boxes: not in the scene as first seen, or in the sim's colour for dropped boxes.
    const dropped = (b) => b.color_rgb.join() === DROPPED_RGB || !this.initialBoxes.has(b.name);
    this.boxes = scene.boxes.filter(dropped);
    this.renderBoxes();
  }

  // --- status line, floor fit, box list --------------------------------------------------

  renderNav() {
    const n = this.nav;
    const el = $("nav-status");
    const status = n ? n.status : "idle";
    el.dataset.status = status;
    $("nav-state").textContent = status;
    $("nav-detail").textContent = n && n.detail ? n.detail : (n && n.goal_xy_m ? "" : "click the map to set a goal");
    $("nav-goal").textContent = n && n.goal_xy_m ? `${n.goal_xy_m[0].toFixed(2)}, ${n.goal_xy_m[1].toFixed(2)} m` : "–";
    // Remaining path only while there is one to walk (not after arrival or cancel).
    const walking = n && n.goal_xy_m && n.path_length_m > 0 && (status === "following" || status === "planning");
    $("nav-length").textContent = walking ? `${n.path_length_m.toFixed(2)} m` : "–";
    const rate = this.replanRate();
    $("nav-replans").textContent = n ? `${n.route_changes} · ${rate === null ? "–" : rate.toFixed(1)}/s` : "–";
    $("nav-replans").title = n ? `${n.route_changes} route changes; ${n.replans} replans in all` : "";
    $("cancel-goal").disabled = !(n && n.goal_xy_m);
    $("resume-goal").hidden = status !== "paused";
    const exploring = !!(n && n.exploring);
    $("explore").textContent = exploring ? "■ Stop mapping" : "⬚ Map the room";
    $("explore").classList.toggle("on", exploring);
    $("nav-explore").textContent = n && n.explore_detail
      ? `${n.explore_goals} goals · ${n.explore_frontiers} left · ${n.known_free_m2.toFixed(1)} m²`
      : "–";
    $("nav-explore").title = n && n.explore_detail ? n.explore_detail : "";
  }

  renderFloor() {
    const f = this.floor;
    const el = $("floor-info");
    if (!this.showFloor || !f) { el.hidden = true; return; }
    el.hidden = false;
    const tilt = (Math.acos(Math.min(1, Math.abs(f.normal[2]))) * 180) / Math.PI;
    el.textContent = f.found ? `floor fit: tilt ${tilt.toFixed(1)}°, offset ${f.offset_m.toFixed(3)} m` : "floor fit: no floor found";
  }

  renderBoxes() {
    const list = $("boxes");
    list.replaceChildren(...this.boxes.map((b) => {
      const li = document.createElement("li");
      li.innerHTML = `<span class="swatch"></span><span class="name"></span><span class="pos"></span><button type="button" title="remove">✕</button>`;
      li.querySelector(".name").textContent = b.name;
      li.querySelector(".pos").textContent = `${b.center_m[0].toFixed(2)}, ${b.center_m[1].toFixed(2)}`;
      li.querySelector("button").addEventListener("click", () => this.removeBox(b.name));
      return li;
    }));
    $("boxes-empty").hidden = this.boxes.length > 0;
  }

  // --- tools ---------------------------------------------------------------------------------

  setTool(tool) {
    this.tool = tool;
    for (const b of document.querySelectorAll("[data-tool]")) b.classList.toggle("on", b.dataset.tool === tool);
    this.canvas.dataset.tool = tool;
    $("tool-hint").textContent = tool === "box" ? "drop a box" : "set the goal";
    this.viewOption({ click_tool: tool });
  }

  async viewOption(body) {
    const r = await this.api.request("POST", "/api/view3d", body, true);
    // 503 = this server runs without the 3D view: nothing to tell the operator.
    if (!r.ok && r.status !== 503) this.api.toast(`3D view option not set: ${r.detail}`);
  }

  setFloor(on) {
    this.showFloor = on;
    this.renderFloor();
    this.viewOption({ show_floor_fit: on });
  }

  async onClick(e) {
    const xy = this.toWorld(e.offsetX, e.offsetY);
    if (!xy) return;
    window.hexapod.map.clicks += 1;
    const [x, y] = xy.map((v) => Math.round(v * 100) / 100);
    if (e.shiftKey) {
      // Shift-click: one more waypoint of a mission (sent with "Start mission").
      this.waypoints.push([x, y]);
      $("start-mission").disabled = false;
      $("start-mission").textContent = `▶ Start mission (${this.waypoints.length})`;
      this.dirty = true;
      return;
    }
    if (this.tool === "box") {
      const r = await this.api.robotRequest("POST", "sim/boxes", { x_m: x, y_m: y, size_m: 0.3, height_m: 0.3 });
      if (r.ok) this.api.toast(`box ${r.body.name} dropped at (${x.toFixed(2)}, ${y.toFixed(2)})`, "info");
      else this.api.toast(`Box refused: ${r.detail}`);
    } else {
      const r = await this.api.robotRequest("POST", "goal", { x_m: x, y_m: y });
      if (!r.ok) this.api.toast(`Goal refused: ${r.detail}`);
    }
  }

  async startMission() {
    if (!this.waypoints.length) return;
    const loop = $("mission-loop").checked;
    const r = await this.api.robotRequest("POST", "mission", { waypoints_xy_m: this.waypoints, loop });
    if (!r.ok) { this.api.toast(`Mission refused: ${r.detail}`); return; }
    this.api.toast(`${loop ? "looping " : ""}mission of ${this.waypoints.length} waypoints started`, "info");
    this.waypoints = [];
    $("start-mission").disabled = true;
    $("start-mission").textContent = "▶ Start mission";
    this.dirty = true;
  }

  async toggleExplore() {
    // "Map the room" (mode 5): robot-core walks from frontier to frontier until none is left.
    if (this.nav && this.nav.exploring) {
      const r = await this.api.robotRequest("DELETE", "explore");
      if (!r.ok) this.api.toast(`Stop refused: ${r.detail}`);
      return;
    }
    const r = await this.api.robotRequest("POST", "explore");
    if (!r.ok) { this.api.toast(`Map the room refused: ${r.detail}`); return; }
    const inMode5 = window.hexapod.state && window.hexapod.state.mode === 5;
    this.api.toast(inMode5 ? "mapping the room" : "mapping the room: press R2 (mode 5) to start walking", "info");
  }

  async goHome() {
    // Back to the start: the world frame's origin is where the robot started.
    const r = await this.api.robotRequest("POST", "goal", { x_m: 0, y_m: 0 });
    if (!r.ok) this.api.toast(`Go home refused: ${r.detail}`);
  }

  drawWaypoints(ctx, points, s, color) {
    if (!points || !points.length) return;
    this.polyline(ctx, points, color, 2 * s, [3 * s, 4 * s]);
    ctx.save();
    ctx.font = `${11 * s}px sans-serif`; ctx.textAlign = "center"; ctx.textBaseline = "middle";
    points.forEach(([x, y], i) => {
      const [px, py] = this.toPx(x, y);
      ctx.fillStyle = color; ctx.beginPath(); ctx.arc(px, py, 8 * s, 0, 2 * Math.PI); ctx.fill();
      ctx.fillStyle = "#0b1220"; ctx.fillText(String(i + 1), px, py);
    });
    ctx.restore();
  }

  async resumeGoal() {
    // The explicit resume after an e-stop: pressing R2 (mode 5) again.
    const r = await this.api.robotRequest("POST", "mode", { button: "R2" });
    if (!r.ok) this.api.toast(`Resume refused: ${r.detail}`);
  }

  async cancelGoal() {
    const r = await this.api.robotRequest("DELETE", "goal");
    if (!r.ok) this.api.toast(`Cancel failed: ${r.detail}`);
  }

  async removeBox(name) {
    const r = await this.api.robotRequest("DELETE", `sim/boxes/${encodeURIComponent(name)}`);
    if (!r.ok) this.api.toast(`Remove failed: ${r.detail}`);
  }

  // --- drawing -------------------------------------------------------------------------------

  resize() {
    // The canvas fills its card (not a square inside it); view() fits the map into it.
    const box = this.canvas.parentElement;
    const w = Math.max(120, Math.floor(box.clientWidth));
    const h = Math.max(120, Math.floor(box.clientHeight || box.clientWidth));
    const dpr = window.devicePixelRatio || 1;
    this.canvas.style.width = `${w}px`;
    this.canvas.style.height = `${h}px`;
    this.canvas.width = Math.round(w * dpr);
    this.canvas.height = Math.round(h * dpr);
    this.scalePx = dpr;
    this.dirty = true;
  }

  view() {
    const b = this.bounds || [-2, -2, 2, 2];
    const c = this.canvas;
    const side = Math.max(b[2] - b[0], b[3] - b[1]);
    const k = Math.min(c.width, c.height) / side;
    const cx = (b[0] + b[2]) / 2, cy = (b[1] + b[3]) / 2;
    return { x0: cx - c.width / (2 * k), y1: cy + c.height / (2 * k), k };
  }

  /** The view of the picture on the canvas (set at each draw): what a click lands on, not a
   *  view not drawn yet. */
  shownView() { return this.shown || this.view(); }

  toPx(x, y) { const v = this.shownView(); return [(x - v.x0) * v.k, (v.y1 - y) * v.k]; }

  toWorld(cssX, cssY) {
    const v = this.shownView(), s = this.scalePx || 1;
    return [v.x0 + (cssX * s) / v.k, v.y1 - (cssY * s) / v.k];
  }

  draw() {
    this.dirty = false;
    this.shown = this.view();
    const ctx = this.ctx, c = this.canvas, s = this.scalePx || 1;
    ctx.fillStyle = "#1e2942";
    ctx.fillRect(0, 0, c.width, c.height);
    if (this.mapImage && this.bounds) {
      const [x0, y0, x1, y1] = this.bounds;
      const [px0, py0] = this.toPx(x0, y1), [px1, py1] = this.toPx(x1, y0);
      ctx.imageSmoothingEnabled = false;
      ctx.drawImage(this.mapImage, px0, py0, px1 - px0, py1 - py0);
    }
    this.drawGrid(ctx);
    const n = this.nav;
    if (n) {
      this.polyline(ctx, n.trail_xy_m, COLORS.trail, 2.5 * s, []);
      this.polyline(ctx, n.path_xy_m, COLORS.path, 3 * s, [7 * s, 5 * s]);
      if (n.goal_xy_m) this.drawGoal(ctx, n.goal_xy_m, s);
      this.drawWaypoints(ctx, n.mission_waypoints_xy_m, s, COLORS.path);
    }
    this.drawWaypoints(ctx, this.waypoints, s, "#facc15");
    window.hexapod.map.waypoints = this.waypoints.length + (n && n.mission_waypoints_xy_m ? n.mission_waypoints_xy_m.length : 0);
    if (this.pose) this.drawRobot(ctx, this.pose, s);
  }

  drawGrid(ctx) {
    const v = this.view(), w = this.canvas.width / v.k, h = this.canvas.height / v.k;
    ctx.strokeStyle = COLORS.grid; ctx.lineWidth = 1;
    ctx.beginPath();
    for (let g = Math.ceil(v.x0); g < v.x0 + w; g++) { const [px] = this.toPx(g, 0); ctx.moveTo(px, 0); ctx.lineTo(px, this.canvas.height); }
    for (let g = Math.ceil(v.y1 - h); g < v.y1; g++) { const [, py] = this.toPx(0, g); ctx.moveTo(0, py); ctx.lineTo(this.canvas.width, py); }
    ctx.stroke();
  }

  polyline(ctx, points, color, width, dash) {
    if (!points || points.length < 2) return;
    ctx.save();
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineJoin = "round"; ctx.lineCap = "round"; ctx.setLineDash(dash);
    ctx.beginPath();
    points.forEach(([x, y], i) => { const [px, py] = this.toPx(x, y); if (i) ctx.lineTo(px, py); else ctx.moveTo(px, py); });
    ctx.stroke();
    ctx.restore();
  }

  drawGoal(ctx, [x, y], s) {
    const [px, py] = this.toPx(x, y);
    ctx.save();
    ctx.strokeStyle = COLORS.goal; ctx.fillStyle = "rgba(239,68,68,.25)"; ctx.lineWidth = 2.5 * s;
    ctx.beginPath(); ctx.arc(px, py, 9 * s, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(px - 5 * s, py); ctx.lineTo(px + 5 * s, py); ctx.moveTo(px, py - 5 * s); ctx.lineTo(px, py + 5 * s); ctx.stroke();
    ctx.restore();
  }

  drawRobot(ctx, pose, s) {
    const [px, py] = this.toPx(pose.x_m, pose.y_m);
    const v = this.view();
    const r = Math.max(8 * s, 0.14 * v.k);
    ctx.save();
    ctx.translate(px, py); ctx.rotate(-pose.yaw_rad);
    ctx.fillStyle = COLORS.robot; ctx.strokeStyle = "#0b1220"; ctx.lineWidth = 1.5 * s;
    ctx.beginPath(); ctx.moveTo(r, 0); ctx.lineTo(-0.7 * r, 0.62 * r); ctx.lineTo(-0.4 * r, 0); ctx.lineTo(-0.7 * r, -0.62 * r); ctx.closePath();
    ctx.fill(); ctx.stroke();
    ctx.restore();
  }
}
