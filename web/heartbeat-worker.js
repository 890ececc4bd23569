// The lease heartbeat in a dedicated worker: its timer is not held up by the page's main
// thread (rendering, a busy 3D view) nor throttled like a background tab's timers.
let clientId = null;
let timer = null;

self.onmessage = (e) => {
  clientId = e.data.clientId;
  clearInterval(timer);
  timer = setInterval(beat, e.data.periodMs);
  beat();
};

async function beat() {
  if (!clientId) return;
  try {
    const r = await fetch("/api/clients/me/heartbeat", { method: "POST", headers: { "X-Client-Id": clientId } });
    if (r.status === 404) self.postMessage({ forgotten: true });
  } catch { /* offline: the page says so */ }
}
