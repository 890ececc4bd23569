// The fleet overview: every robot the console knows on one small map (each robot's odometry
// frame), its walked trail and planned path, and a list to select a robot. Shown only when
// the console knows more than one robot. Polls GET /api/fleet.

const COLORS = ["#38bdf8", "#f472b6", "#a3e635", "#fbbf24", "#c084fc", "#f87171", "#2dd4bf"];
const MIN_SPAN_M = 2.0;

export class FleetOverview {
  constructor({ card, canvas, list, onSelect }) {
    this.card = card;
    this.canvas = canvas;
    this.list = list;
    this.onSelect = onSelect;
    this.selected = null;
    this.robots = [];
    this.colors = new Map();
  }

  color(id) {
    if (!this.colors.has(id)) this.colors.set(id, COLORS[this.colors.size % COLORS.length]);
    return this.colors.get(id);
  }

  async refresh() {
    try {
      const response = await fetch("/api/fleet");
      if (!response.ok) return;
      this.robots = (await response.json()).robots;
    } catch { return; /* server offline: the status pill says so */ }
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

  draw() {
    const c = this.canvas;
    const w = (c.width = c.clientWidth || 280);
    const h = (c.height = c.clientHeight || 160);
    const g = c.getContext("2d");
    g.fillStyle = "#0b1220";
    g.fillRect(0, 0, w, h);
    const pts = this.robots.flatMap((r) => [
      ...r.trail_xy_m, ...r.path_xy_m, ...(r.pose_odom ? [[r.pose_odom.x_m, r.pose_odom.y_m]] : []),
    ]);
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
    for (const r of this.robots) {
      const color = this.color(r.robot_id);
      line(r.trail_xy_m, color, []);
      line(r.path_xy_m, color, [4, 3]);
      if (!r.pose_odom) continue;
      const [x, y] = px([r.pose_odom.x_m, r.pose_odom.y_m]);
      const yaw = r.pose_odom.yaw_rad;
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
