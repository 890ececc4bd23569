// The control lease on the page: the server gives this page a client id (POST /api/clients),
// the page sends it as X-Client-Id on every request, keeps the lease alive with a heartbeat,
// and shows who has control with a "Take control" button (docs/api.md, "The control lease").

const $ = (id) => document.getElementById(id);
const NAME_KEY = "hexapod.clientName";
const POLL_MS = 1000;

export class Lease {
  constructor({ toast, periodMs = 500 }) {
    this.toast = toast;
    this.periodMs = periodMs;
    this.clientId = null;
    this.robotId = null;
    this.view = null;
    this.onChange = () => {};
  }

  /** Headers every request of this page carries. */
  headers() {
    return this.clientId ? { "X-Client-Id": this.clientId } : {};
  }

  get name() {
    return localStorage.getItem(NAME_KEY) || "booth laptop";
  }

  async register() {
    try {
      const r = await fetch("/api/clients", {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify({ name: this.name }),
      });
      if (r.ok) {
        this.clientId = (await r.json()).client_id;
        if (this.worker) this.worker.postMessage({ clientId: this.clientId, periodMs: this.periodMs });
      }
    } catch { /* server offline: retried by the heartbeat */ }
  }

  async start() {
    this.worker = new Worker("heartbeat-worker.js");
    await this.register();
    $("lease-name").value = this.name;
    $("lease-name").addEventListener("change", (e) => this.rename(e.target.value));
    $("lease-take").addEventListener("click", () => this.take());
    $("lease-release").addEventListener("click", () => this.call("DELETE", "lease"));
    $("lease-grant").addEventListener("click", () => this.call("POST", "lease/answer", { grant: true }));
    $("lease-deny").addEventListener("click", () => this.call("POST", "lease/answer", { grant: false }));
    this.worker.onmessage = () => this.register();  // forgotten (server restarted): a new id
    setInterval(() => { if (!this.clientId) this.register(); }, 2000);
    setInterval(() => this.poll(), POLL_MS);
  }

  select(robotId) {
    this.robotId = robotId;
    this.poll();
  }

  async rename(name) {
    localStorage.setItem(NAME_KEY, name.trim() || "booth laptop");
    const r = await fetch("/api/clients/me", {
      method: "PUT",
      headers: { "Content-Type": "application/json", ...this.headers() },
      body: JSON.stringify({ name: this.name }),
    });
    if (!r.ok) this.toast(`name refused (${r.status}): ${(await r.json()).detail}`);
    this.poll();
  }

  async call(method, path, body) {
    if (!this.robotId) return null;
    const r = await fetch(`/api/robots/${encodeURIComponent(this.robotId)}/${path}`, {
      method,
      headers: { "Content-Type": "application/json", ...this.headers() },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    const data = await r.json().catch(() => null);
    if (!r.ok) this.toast(`${path} refused (${r.status}): ${(data && data.detail) || r.status}`);
    else this.show(data);
    return data;
  }

  async take() {
    const view = await this.call("POST", "lease");
    if (view && view.outcome === "asked") this.toast(`asked ${view.holder_name} for control; waiting`, "warn");
  }

  async poll() {
    if (!this.robotId) return;
    try {
      const r = await fetch(`/api/robots/${encodeURIComponent(this.robotId)}/lease`, { headers: this.headers() });
      this.show(r.ok ? await r.json() : null);
    } catch { this.show(null); }
  }

  /** True when this page may drive: it holds the lease, or nobody does. */
  get mayDrive() {
    return !this.view || this.view.you_hold || this.view.holder_name === null;
  }

  show(view) {
    this.view = view;
    const holder = view && view.holder_name;
    const text = !view ? "control: ?" : view.you_hold ? `you (${holder}) have control` : holder ? `${holder} has control` : "nobody has control";
    $("lease-holder").textContent = text;
    document.body.classList.toggle("watching", !!holder && !view.you_hold);
    document.body.classList.toggle("in-control", !!(view && view.you_hold));
    $("lease-take").hidden = !!(view && view.you_hold);
    $("lease-release").hidden = !(view && view.you_hold);
    const asking = view && view.you_hold && view.requested_by;
    $("lease-ask").hidden = !asking;
    if (asking) $("lease-ask-text").textContent = `${view.requested_by} asks for control`;
    this.onChange(view);
  }
}
