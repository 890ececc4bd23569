// Replay timeline: shown while the selected robot is a recording played back (`hexapod replay`).
// Play / pause, seek (drag the slider), speed. Talks only to /api/robots/{id}/replay; the rest of
// the page shows the replayed robot as it shows a live one. Robot commands are refused by the
// replay (with the reason, as events).

const POLL_MS = 300;
const STYLE = `
.replay-bar { display: flex; align-items: center; gap: .6rem; padding: .35rem .8rem;
  background: #312e81; color: #e0e7ff; font-size: .9rem; }
.replay-bar[hidden] { display: none; }
.replay-bar .tag { font-weight: 700; letter-spacing: .05em; background: #6366f1; color: white;
  border-radius: .25rem; padding: .05rem .4rem; }
.replay-bar input[type=range] { flex: 1; min-width: 6rem; }
.replay-bar button, .replay-bar select { font: inherit; }
.replay-bar .time { font-variant-numeric: tabular-nums; white-space: nowrap; }
.replay-bar .file { opacity: .8; white-space: nowrap; overflow: hidden; text-overflow: ellipsis;
  max-width: 16rem; }
`;

const bar = document.getElementById("replay-bar");
const state = { status: null, dragging: false, robot: null };

function el(tag, props = {}, ...children) {
  const node = Object.assign(document.createElement(tag), props);
  node.append(...children);
  return node;
}

const play = el("button", { type: "button", id: "replay-play", title: "play / pause" }, "⏸");
const slider = el("input", { type: "range", id: "replay-seek", min: 0, max: 1, step: 0.05, value: 0,
  title: "seek" });
const time = el("span", { className: "time", id: "replay-time" }, "0.0 / 0.0 s");
const speed = el("select", { id: "replay-speed", title: "speed" },
  ...[0.1, 0.25, 0.5, 1, 2, 4].map((s) => new Option(`${s}×`, String(s), s === 1, s === 1)));
const file = el("span", { className: "file", id: "replay-file" });

function selectedRobot() {
  const select = document.getElementById("robot");
  return (select && select.value) || new URLSearchParams(location.search).get("robot");
}

async function send(body) {
  const id = state.robot;
  if (!id) return null;
  const response = await fetch(`/api/robots/${encodeURIComponent(id)}/replay`, {
    method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body),
  });
  if (!response.ok) console.warn("replay:", (await response.json()).detail);
  await poll(true);
  return response.ok;
}

function render() {
  const s = state.status;
  bar.hidden = s === null;
  if (s === null) return;
  play.textContent = s.playing ? "⏸" : "▶";
  slider.max = String(s.duration_s);
  if (!state.dragging) slider.value = String(s.position_s);
  time.textContent = `${s.position_s.toFixed(1)} / ${s.duration_s.toFixed(1)} s`;
  if (document.activeElement !== speed) speed.value = String(s.speed);
  file.textContent = `${s.file} (recorded as ${s.recorded_robot_id})${s.loop ? " · loop" : ""}`;
}

let pollsInFlight = 0;
let generation = 0;

async function poll(force = false) {
  if (pollsInFlight > 0 && !force) return; // a slow server: no pile of requests
  state.robot = selectedRobot();
  if (!state.robot) { state.status = null; render(); return; }
  const mine = ++generation;
  pollsInFlight += 1;
  try {
    const response = await fetch(`/api/robots/${encodeURIComponent(state.robot)}/replay`);
    const status = response.ok ? await response.json() : null;
    if (mine === generation) state.status = status; // an older answer never overwrites a newer
  } catch {
    if (mine === generation) state.status = null;
  } finally {
    pollsInFlight -= 1;
  }
  render();
}

if (bar) {
  document.head.append(el("style", { textContent: STYLE }));
  bar.replaceChildren(el("span", { className: "tag" }, "REPLAY"), play, slider, time, speed, file);
  play.addEventListener("click", async () => {
    if (state.status === null) return;
    const playing = !state.status.playing;
    // Shown at once: a slow status poll must not turn the next click into the same action.
    state.status = { ...state.status, playing };
    render();
    await send({ action: playing ? "play" : "pause" });
  });
  slider.addEventListener("input", () => { state.dragging = true; });
  slider.addEventListener("change", async () => {
    await send({ action: "seek", position_s: Number(slider.value) });
    state.dragging = false;
  });
  speed.addEventListener("change", () => send({ action: "speed", speed: Number(speed.value) }));
  setInterval(poll, POLL_MS);
  poll();
}

// For tests: the latest status and a seek that waits for the answer.
window.hexapodReplay = {
  status: () => state.status,
  seek: (position_s) => send({ action: "seek", position_s }),
};
