// The map as the console draws it — map picture, 1 m grid, trail, planned path, goal, robot —
// on any canvas, for the kiosk view (the operator page's WorldPanels draws the same picture).

export const MAP_COLORS = {
  background: "#1e2942", path: "#3b82f6", trail: "#10b981", goal: "#ef4444", robot: "#facc15",
  grid: "rgba(148,163,184,.12)",
};

/** Call `draw()` while `isDirty()`, at most `fps` times a second: on animation frames, and on
 *  a timer when those do not come (a software-rendered 3D iframe can starve them: one in 3 s
 *  measured in headless Chromium with SwiftShader). `draw` clears what `isDirty` reads. */
export function redrawWhileDirty(fps, isDirty, draw) {
  let last = -Infinity;
  const drawIfDue = () => {
    const now = performance.now();
    if (isDirty() && now - last >= 1000 / fps) { last = now; draw(); }
  };
  const frame = () => { drawIfDue(); requestAnimationFrame(frame); };
  requestAnimationFrame(frame);
  setInterval(drawIfDue, 2000 / fps);
}

/** Map world metres to canvas pixels: the square of `bounds` [x0, y0, x1, y1] fitted in. */
export function mapView(canvas, bounds) {
  const b = bounds || [-2, -2, 2, 2];
  const side = Math.max(b[2] - b[0], b[3] - b[1]);
  const k = Math.min(canvas.width, canvas.height) / side;
  const cx = (b[0] + b[2]) / 2, cy = (b[1] + b[3]) / 2;
  const x0 = cx - canvas.width / (2 * k), y1 = cy + canvas.height / (2 * k);
  return { k, x0, y1, toPx: (x, y) => [(x - x0) * k, (y1 - y) * k] };
}

/** Draw `{image, bounds, nav, pose, trail}` (any may be null; `trail` [[x, y], ...] is drawn
 *  instead of the nav's when given); `s` is the device pixel ratio. */
export function drawMap(ctx, canvas, world, s = 1) {
  const v = mapView(canvas, world.bounds);
  ctx.fillStyle = MAP_COLORS.background;
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  if (world.image && world.bounds) {
    const [x0, y0, x1, y1] = world.bounds;
    const [px0, py0] = v.toPx(x0, y1), [px1, py1] = v.toPx(x1, y0);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(world.image, px0, py0, px1 - px0, py1 - py0);
  }
  ctx.strokeStyle = MAP_COLORS.grid; ctx.lineWidth = 1;
  ctx.beginPath();
  const w = canvas.width / v.k, h = canvas.height / v.k;
  for (let g = Math.ceil(v.x0); g < v.x0 + w; g++) { const [px] = v.toPx(g, 0); ctx.moveTo(px, 0); ctx.lineTo(px, canvas.height); }
  for (let g = Math.ceil(v.y1 - h); g < v.y1; g++) { const [, py] = v.toPx(0, g); ctx.moveTo(0, py); ctx.lineTo(canvas.width, py); }
  ctx.stroke();
  const n = world.nav;
  polyline(ctx, v, world.trail || (n && n.trail_xy_m), MAP_COLORS.trail, 3 * s, []);
  if (n) {
    polyline(ctx, v, n.path_xy_m, MAP_COLORS.path, 4 * s, [9 * s, 6 * s]);
    if (n.goal_xy_m) {
      const [px, py] = v.toPx(n.goal_xy_m[0], n.goal_xy_m[1]);
      ctx.strokeStyle = MAP_COLORS.goal; ctx.fillStyle = "rgba(239,68,68,.25)"; ctx.lineWidth = 3 * s;
      ctx.beginPath(); ctx.arc(px, py, 12 * s, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
  }
  if (world.pose) {
    const [px, py] = v.toPx(world.pose.x_m, world.pose.y_m);
    const r = Math.max(11 * s, 0.14 * v.k);
    ctx.save();
    ctx.translate(px, py); ctx.rotate(-world.pose.yaw_rad);
    ctx.fillStyle = MAP_COLORS.robot; ctx.strokeStyle = "#0b1220"; ctx.lineWidth = 2 * s;
    ctx.beginPath(); ctx.moveTo(r, 0); ctx.lineTo(-0.7 * r, 0.62 * r); ctx.lineTo(-0.4 * r, 0); ctx.lineTo(-0.7 * r, -0.62 * r); ctx.closePath();
    ctx.fill(); ctx.stroke();
    ctx.restore();
  }
}

function polyline(ctx, v, points, color, width, dash) {
  if (!points || points.length < 2) return;
  ctx.save();
  ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineJoin = "round"; ctx.lineCap = "round"; ctx.setLineDash(dash);
  ctx.beginPath();
  points.forEach(([x, y], i) => { const [px, py] = v.toPx(x, y); if (i) ctx.lineTo(px, py); else ctx.moveTo(px, py); });
  ctx.stroke();
  ctx.restore();
}
