// The fleet overview: every robot the console knows on one small map, its walked trail and
// planned path, and a list to select a robot. Shown only when the console knows more than one
// robot. Polls GET /api/fleet. Each robot's pose, trail and path are in its own odometry frame;
// a robot of a shared world has `start_world` (that frame in the world) and is drawn there, so
// the map is the shared world; robots without it overlay their frames at the origin.

const COLORS = ["#38bdf8", "#f472b6", "#a3e635", "#fbbf24", "#c084fc", "#f87171", "#2dd4bf"];
const MIN_SPAN_M = 2.0;

export class FleetOverview {
  constructor({ card, canvas, list, onSelect, frameLabel = null }) {
    this.frameLabel = frameLabel;
    this.card = card;
    this.canvas = canvas;
    this.list = list;
    this.onSelect = onSelect;
    this.selected = null;
    this.robots = [];
    this.colors = new Map();
    this.drawn = {};
  }

  color(id) {
    if (!this.colors.has(id)) this.colors.set(id, COLORS[this.colors.size % COLORS.length]);
    return this.colors.get(id);
  }

  async refresh() {
    try {
      const response = await fetch("/api/fleet");
      if (!response.ok) return;
      const body = await response.json();
      this.robots = body.robots;
      this.shared = body.robots.length > 0 && body.robots.every((r) => r.start_world);
    } catch { return; /* server offline: the status pill says so */ }
    if (this.frameLabel) this.frameLabel.textContent = this.shared ? "one shared world" : "odometry frames";
    this.card.hidden = this.robots.length < 2;
    if (this.card.hidden) return; // one robot: nothing to draw, no layout work
    this.renderList();
    this.draw();
  }

  select(id) {
    this.selected = id;
    if (this.card.hidden) return;
    this.renderList();
    this.draw();
  }

  // Items are kept per robot and updated in place, so a click is never lost to a re-render.
  renderList() {
    const ids = this.robots.map((r) => r.robot_id);
    for (const li of [...this.list.children]) if (!ids.includes(li.dataset.robot)) li.remove();
    this.robots.forEach((r, i) => {
      let li = this.list.querySelector(`li[data-robot="${CSS.escape(r.robot_id)}"]`);
      if (!li) {
        li = document.createElement("li");
        li.dataset.robot = r.robot_id;
        li.innerHTML = `<i class="dot"></i><b></b><span class="muted"></span>`;
        li.querySelector(".dot").style.background = this.color(r.robot_id);
        li.querySelector("b").textContent = r.robot_id;
        li.addEventListener("click", () => this.onSelect(r.robot_id));
      }
      if (this.list.children[i] !== li) this.list.insertBefore(li, this.list.children[i] ?? null);
      li.dataset.online = r.online ? "1" : "0";
      li.classList.toggle("selected", r.robot_id === this.selected);
      const p = r.pose_odom;
      const where = p ? `x ${p.x_m.toFixed(2)} y ${p.y_m.toFixed(2)}` : "no state";
      li.querySelector("span").textContent = ` ${r.online ? "" : "offline · "}mode ${r.mode ?? "–"} · ${where}`;
    });
  }

  // A robot's odometry-frame point in the overview's frame (the shared world if it has one).
  static placed(r, [x, y]) {
    const s = r.start_world;
    if (!s) return [x, y];
    const c = Math.cos(s.yaw_rad), n = Math.sin(s.yaw_rad);
    return [s.x_m + c * x - n * y, s.y_m + n * x + c * y];
  }

  draw() {
    const c = this.canvas;
    const w = (c.width = c.clientWidth || 280);
    const h = (c.height = c.clientHeight || 160);
    const g = c.getContext("2d");
    g.fillStyle = "#0b1220";
    g.fillRect(0, 0, w, h);
    const placed = this.robots.map((r) => {
      const at = (p) => FleetOverview.placed(r, p);
      const pose = r.pose_odom && {
        xy: at([r.pose_odom.x_m, r.pose_odom.y_m]),
        yaw: r.pose_odom.yaw_rad + (r.start_world ? r.start_world.yaw_rad : 0),
      };
      return { r, trail: r.trail_xy_m.map(at), path: r.path_xy_m.map(at), pose };
    });
    // Where each robot is drawn (overview frame, m): for tests and the curious.
    this.drawn = Object.fromEntries(placed.filter((d) => d.pose).map((d) => [d.r.robot_id, d.pose.xy]));
    const pts = placed.flatMap((d) => [...d.trail, ...d.path, ...(d.pose ? [d.pose.xy] : [])]);
    if (!pts.length) return;
    const xs = pts.map((p) => p[0]), ys = pts.map((p) => p[1]);
    const cx = (Math.min(...xs) + Math.max(...xs)) / 2, cy = (Math.min(...ys) + Math.max(...ys)) / 2;
    const span = Math.max(MIN_SPAN_M, Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys)) * 1.2;
    const scale = Math.min(w, h) / span;
    const px = ([x, y]) => [w / 2 + (x - cx) * scale, h / 2 - (y - cy) * scale];
    const line = (points, style, dash) => {
      if (points.length < 2) return;
      g.strokeStyle = style; g.setLineDash(dash); g.lineWidth = 1.5; g.beginPath();
      points.forEach((p, i) => { const [x, y] = px(p); i ? g.lineTo(x, y) : g.moveTo(x, y); });
      g.stroke();
    };
    for (const { r, trail, path, pose } of placed) {
      const color = this.color(r.robot_id);
      line(trail, color, []);
      line(path, color, [4, 3]);
      if (!pose) continue;
      const [x, y] = px(pose.xy);
      const yaw = pose.yaw;
      g.setLineDash([]);
      g.fillStyle = r.online ? color : "#475569";
      g.beginPath();
      g.arc(x, y, r.robot_id === this.selected ? 6 : 4, 0, 2 * Math.PI);
      g.fill();
      g.strokeStyle = g.fillStyle;
      g.beginPath(); g.moveTo(x, y); g.lineTo(x + 10 * Math.cos(yaw), y - 10 * Math.sin(yaw)); g.stroke();
    }
  }
}
