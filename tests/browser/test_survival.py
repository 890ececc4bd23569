"""The console as an operator meets it (issue 11), in real Chromium against ``hexapod demo``.

One demo (the launcher supervising robot-core and the server) and one browser for the module:
the e-stop's release leaves the robot standing with its goal paused; killing robot-core shows
"hexapod: offline" and the page is online again within 5 s; killing the server gives toasts,
no page errors and no teleop flood, and the embedded 3D view reconnects without a reload;
/docs works with the network blocked; the phone layout shows view, stick and e-stop at once.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import time
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import httpx
import pytest

from hexapod.stack import StackPorts
from tests.browser.test_remote import ARGS, ARTIFACTS, CHROMIUM, POLL_MS, _free_goal
from tests.processes import REPO, Proc, Stack, free_port, spawn, wait_for

if TYPE_CHECKING:
    from playwright.sync_api import Browser, Page

pytestmark = [
    pytest.mark.timeout(600),  # a loaded 2-core machine renders the 3D view in software
    pytest.mark.browser,
    pytest.mark.processes,
    pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed"),
]

DOCS = REPO / "docs"
SCREENSHOTS = DOCS if os.environ.get("HEXAPOD_UPDATE_DOCS_SCREENSHOTS") == "1" else ARTIFACTS
"""Where the phone screenshots go: artifacts/, or docs/ (the README's) when asked for with
HEXAPOD_UPDATE_DOCS_SCREENSHOTS=1 (a test run must not rewrite tracked files)."""
ONLINE_AGAIN_S = 5.0
BACK_ONLINE_JS = """(() => { const log = window.hexapod.connLog.slice(MARK);
  const off = log.findIndex(([, c]) => c === 'robot-offline');
  return off >= 0 && log.slice(off).some(([, c]) => c === 'online'); })()"""
"""Whether the page's status log since entry MARK went "robot-offline" and then "online"."""


class Demo:
    """``hexapod demo`` on free ports, with the pids its supervisor logs."""

    def __init__(self, log_dir: Path) -> None:
        self.http_port, self.viser_port, self.zenoh_port = free_port(), free_port(), free_port()
        self.proc: Proc = spawn(
            "demo",
            ["-m", "hexapod.cli", "demo", "--port", str(self.http_port), "--viser-port",
             str(self.viser_port), "--zenoh-port", str(self.zenoh_port)],
            log_dir,
        )  # fmt: skip
        self.url = f"http://127.0.0.1:{self.http_port}"
        self.http = httpx.Client(timeout=2.0)
        # The e2e helpers' REST shortcuts, pointed at the demo.
        self.stack = Stack(
            log_dir, ports=StackPorts(self.http_port, self.viser_port, self.zenoh_port)
        )

    def pid(self, name: str) -> int:
        return int(re.findall(rf"{name} started \(pid (\d+)\)", self.proc.log())[-1])

    def kill(self, name: str) -> None:
        os.kill(self.pid(name), signal.SIGKILL)

    def hold_restarts(self) -> None:
        """Pause the supervisor (SIGSTOP): a part killed meanwhile stays down."""
        os.kill(self.proc.pid, signal.SIGSTOP)

    def resume_restarts(self) -> None:
        os.kill(self.proc.pid, signal.SIGCONT)

    def state(self) -> dict[str, Any] | None:
        try:
            response = self.http.get(f"{self.url}/api/robots/hexapod/state")
        except httpx.HTTPError:
            return None
        return response.json() if response.status_code == 200 else None

    def nav(self) -> dict[str, Any]:
        return dict(self.http.get(f"{self.url}/api/robots/hexapod/nav").json())


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Demo]:
    started = Demo(tmp_path_factory.mktemp("demo"))
    try:
        wait_for(lambda: "remote ready" in started.proc.log() or not started.proc.alive(), 60.0,
                 "the demo to be ready")  # fmt: skip
        assert started.proc.alive(), started.proc.log()
        wait_for(started.state, 30.0, "the robot's state")
        yield started
    except BaseException:
        print(started.proc.log())
        raise
    finally:
        started.proc.stop()
        started.http.close()
        started.stack.http.close()


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            yield launched
        finally:
            launched.close()


@pytest.fixture(scope="module")
def page(browser: Browser, demo: Demo) -> Iterator[Page]:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    opened = context.new_page()
    opened.page_errors = []  # type: ignore[attr-defined]
    opened.on("pageerror", lambda e: opened.page_errors.append(str(e)))  # type: ignore[attr-defined]
    opened.goto(demo.url + "/")
    _wait_js(opened, "window.hexapod && window.hexapod.state !== null", 30_000)
    _wait_js(opened, "document.getElementById('conn').dataset.status === 'online'", 20_000)
    yield opened
    context.close()


DIAGNOSE_JS = """() => { const h = window.hexapod, s = h.state;
  return {conn: h.conn, toasts: h.toasts.slice(-5), sent: h.sent,
          state: s && {mode: s.mode, estop: s.estop, status: s.mode_status}}; }"""


def _wait_js(page: Page, expression: str, timeout_ms: int = 45_000) -> None:
    """Poll ``expression`` from here (page.evaluate): in-page polling timers can stall for
    many seconds while the software-rendered 3D iframe keeps the renderer busy."""
    deadline = time.monotonic() + timeout_ms / 1000
    while not page.evaluate(f"() => !!({expression})"):
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out on {expression}: {page.evaluate(DIAGNOSE_JS)}")
        page.wait_for_timeout(POLL_MS)


def _conn_text(page: Page) -> str:
    return str(page.evaluate("document.getElementById('conn-text').textContent"))


def _toasts(page: Page) -> list[str]:
    return [str(t["text"]) for t in page.evaluate("window.hexapod.toasts")]


# The tests without the desktop `page` run first: once it is open, its software-rendered 3D
# view keeps both cores busy and a phone page beside it takes three times as long.


def test_docs_list_the_operations_with_the_network_blocked(browser: Browser, demo: Demo) -> None:
    context = browser.new_context()
    external: list[str] = []

    def route(r: Any) -> None:
        if r.request.url.startswith(demo.url):
            r.continue_()
        else:
            external.append(r.request.url)
            r.abort()

    context.route("**/*", route)
    docs = context.new_page()
    try:
        # Locators, not wait_for_function: the docs' CSP forbids eval in the page's world.
        docs.goto(demo.url + "/docs")
        docs.locator(".opblock").nth(17).wait_for(timeout=60_000)
        text = docs.locator("body").inner_text()
        assert "/api/robots/{robot_id}/mode" in text and "WebSocket" in text
        docs.goto(demo.url + "/redoc")
        docs.get_by_text("Press a mode button").first.wait_for(timeout=60_000)
        assert external == [], external
    finally:
        context.close()


RECTS_JS = """(selectors) => Object.fromEntries(selectors.map((s) => {
  const r = document.querySelector(s).getBoundingClientRect();
  return [s, {x: r.x, y: r.y, width: r.width, height: r.height}]; }))"""
VISIBLE_KEYS_JS = "[...document.querySelectorAll('.keys')].filter((e) => e.offsetParent).length"


PHONES = [(390, 844, "console-phone.png"), (844, 390, "console-phone-landscape.png")]


@pytest.mark.parametrize(("width", "height", "name"), PHONES)
def test_phone_shows_the_3d_view_stick_modes_and_estop_at_once(
    browser: Browser, demo: Demo, width: int, height: int, name: str
) -> None:
    context = browser.new_context(
        viewport={"width": width, "height": height}, is_mobile=True, has_touch=True
    )
    phone = context.new_page()
    errors: list[str] = []
    phone.on("pageerror", lambda e: errors.append(str(e)))
    try:
        phone.goto(demo.url + "/")
        _wait_js(phone, "window.hexapod && window.hexapod.state !== null", 30_000)
        phone.frame_locator("#view3d").locator("canvas").first.wait_for(timeout=60_000)
        # One evaluate for every rectangle (locator calls time out while the renderer is busy).
        shown = (".view", "#joystick", "#estop", ".modes")
        touch = ("#estop", ".mode[data-button=L6]", "[data-tab-button=map]")
        rects = phone.evaluate(RECTS_JS, [*shown, *touch])
        for selector in shown:
            box = rects[selector]
            assert box["x"] >= 0 and box["y"] >= 0, selector
            assert box["x"] + box["width"] <= width + 0.5, selector
            assert box["y"] + box["height"] <= height + 0.5, f"{selector} below the fold: {box}"
        assert rects[".view"]["height"] >= 0.3 * height
        for selector in touch:
            box = rects[selector]
            assert min(box["width"], box["height"]) >= 40, f"{selector} too small: {box}"
        # No keyboard hints on a touch screen (control: they exist in the page).
        assert phone.evaluate("document.querySelectorAll('.keys').length") >= 2
        assert phone.evaluate(VISIBLE_KEYS_JS) == 0
        assert phone.evaluate("document.documentElement.scrollHeight") <= height + 1
        phone.evaluate(
            "document.querySelectorAll('.mantine-Notification-closeButton').forEach(b => b.click())"
        )
        SCREENSHOTS.mkdir(exist_ok=True)
        phone.screenshot(path=str(SCREENSHOTS / name), timeout=60_000)
        # The map is one tap away.
        phone.locator("[data-tab-button=map]").dispatch_event("click")
        _wait_js(
            phone, f"document.getElementById('map').getBoundingClientRect().height > {height // 4}"
        )
        assert errors == []
    finally:
        context.close()


def test_release_after_a_latched_estop_leaves_the_robot_standing_with_its_goal_paused(
    page: Page, demo: Demo
) -> None:
    page.locator(".mode[data-button=R2]").dispatch_event("click")
    _wait_js(page, "window.hexapod.state && window.hexapod.state.mode === 5")
    _wait_js(page, "window.hexapod.map.frames > 1", 30_000)
    pose = page.evaluate("window.hexapod.state.pose_odom")
    goal = _free_goal(demo.stack, (pose["x_m"], pose["y_m"]))
    assert demo.stack.post("goal", {"x_m": goal[0], "y_m": goal[1]}).status_code == 200
    wait_for(lambda: demo.nav()["status"] in ("planning", "following"), 10.0, "the goal pursued")

    page.locator("#estop").dispatch_event("click")
    _wait_js(page, "window.hexapod.state && window.hexapod.state.estop === true")
    _wait_js(page, "[...document.querySelectorAll('.mode')].every((b) => b.disabled)")
    # robot-core refuses a mode press while latched; the server answers 409 with its reason.
    answer = page.evaluate(
        """async () => { const r = await fetch('/api/robots/hexapod/mode', {method: 'POST',
           headers: {'Content-Type': 'application/json'}, body: '{"button": "L5"}'});
           return [r.status, (await r.json()).detail]; }"""
    )
    assert answer[0] == 409 and "e-stop is engaged" in answer[1]
    # Holding a key while latched: nothing is sent and nothing says "driving".
    sent = page.evaluate("window.hexapod.sent")
    page.locator("body").dispatch_event("click")
    page.keyboard.down("KeyW")
    page.wait_for_timeout(500)
    src = page.evaluate("document.getElementById('teleop-src').textContent")
    page.keyboard.up("KeyW")
    assert "driving" not in src.replace("not driving", ""), src
    assert page.evaluate("window.hexapod.sent") == sent
    assert page.evaluate("window.hexapod.state.mode") == 5  # the L5 press changed nothing

    page.locator("#estop-release").dispatch_event("click")
    _wait_js(page, "window.hexapod.state && window.hexapod.state.estop === false")
    _wait_js(page, "window.hexapod.state.mode === 1")
    wait_for(lambda: demo.nav()["status"] == "paused", 5.0, "the goal paused")
    assert demo.nav()["goal_xy_m"] == pytest.approx(list(goal))
    released = page.evaluate("window.hexapod.state.pose_odom")
    page.wait_for_timeout(2_000)
    still = page.evaluate("window.hexapod.state")
    moved = math.dist((still["pose_odom"]["x_m"], still["pose_odom"]["y_m"]),
                      (released["x_m"], released["y_m"]))  # fmt: skip
    assert moved < 0.02, f"the robot moved {moved:.3f} m after the release"
    assert still["mode"] == 1 and still["command"]["forward_m_s"] == 0.0
    _wait_js(page, "!document.getElementById('resume-goal').hidden")

    # The operator resumes explicitly: R2 again (the Resume button presses it).
    page.locator("#resume-goal").dispatch_event("click")
    _wait_js(page, "window.hexapod.state.mode === 5")
    wait_for(lambda: demo.nav()["status"] in ("planning", "following", "goal reached"), 10.0,
             "the goal resumed")  # fmt: skip
    demo.stack.delete("goal")
    page.locator(".mode[data-button=L6]").dispatch_event("click")
    _wait_js(page, "window.hexapod.state.mode === 1")
    assert page.page_errors == []  # type: ignore[attr-defined]


def test_killed_robot_core_is_restarted_and_the_page_is_online_within_5_s(
    page: Page, demo: Demo
) -> None:
    old_pid = demo.pid("robot-core")
    mark = page.evaluate("window.hexapod.connLog.length")
    # The page's clock at the kill (read before it, so never late): the outage is measured on
    # the page's own status log. Polling the DOM from here measures this test's round trips
    # instead: a software-rendered 3D view on a loaded machine can hold one for seconds, and a
    # poll can miss a short "online" between "no state" greys.
    killed_page_ms = page.evaluate("performance.now()")
    demo.kill("robot-core")
    _wait_js(page, BACK_ONLINE_JS.replace("MARK", str(mark)), int(ONLINE_AGAIN_S * 1000) + 30_000)
    log = page.evaluate(f"window.hexapod.connLog.slice({mark})")
    offline_at = next(t for t, c in log if c == "robot-offline")
    online_at = next(t for t, c in log if c == "online" and t > offline_at)
    online_after_s = (online_at - killed_page_ms) / 1e3
    print(f"robot-core killed: page 'hexapod: offline' for {(online_at - offline_at) / 1e3:.2f} s,"
          f" online {online_after_s:.2f} s after the kill (page clock); log {log}")  # fmt: skip
    assert any("hexapod: offline" in t for t in _toasts(page))
    assert demo.pid("robot-core") != old_pid
    assert "robot-core exited with -9" in demo.proc.log()
    assert online_after_s <= ONLINE_AGAIN_S
    assert page.page_errors == []  # type: ignore[attr-defined]


def test_server_kill_gives_toasts_no_error_flood_and_the_3d_view_reconnects(
    page: Page, demo: Demo
) -> None:
    page.evaluate("window.__not_reloaded = true")
    loads = page.evaluate("window.hexapod.viewLoads")
    teleop_requests: list[float] = []
    page.on("request", lambda r: teleop_requests.append(time.monotonic())
            if r.url.endswith("/teleop") else None)  # fmt: skip
    page.locator("body").dispatch_event("click")
    page.keyboard.down("KeyW")  # an operator driving when the server dies
    held = False
    try:
        _wait_js(page, "document.getElementById('teleop-src').textContent.startsWith('driving')")
        # The supervisor is paused while the server is down, so the outage lasts until this
        # test has pressed the e-stop (a restart can beat a loaded page's own detection).
        demo.hold_restarts()
        held = True
        demo.kill("server")
        down = time.monotonic()
        _wait_js(page, "document.getElementById('conn-text').textContent === 'server offline'")
        _wait_js(page, "window.hexapod.toasts.some((t) => t.text.includes('server offline'))")
        page.wait_for_timeout(1_500)  # the key still held: the page must not keep posting
        window_end = time.monotonic()
        # A press while the server is down is a toast, not a silent nothing.
        page.locator("#estop").dispatch_event("click")
        _wait_js(page, "window.hexapod.toasts.some((t) => t.text.includes('E-STOP NOT SENT'))")
        assert page.evaluate("document.getElementById('ov-status').textContent") == (
            "server offline"
        )
        assert page.evaluate("document.getElementById('v-fwd').textContent") == "–"
        demo.resume_restarts()
        held = False
        _wait_js(page, "document.getElementById('conn').dataset.status === 'online'", 40_000)
        up = time.monotonic()
    finally:
        if held:
            demo.resume_restarts()
        page.keyboard.up("KeyW")
    outage_s = up - down
    during = [t for t in teleop_requests if down <= t <= window_end]
    print(
        f"server down {outage_s:.1f} s: {len(during)} teleop requests in the first "
        f"{window_end - down:.1f} s with W held (10 Hz would be {10 * (window_end - down):.0f})"
    )
    assert len(during) <= 3, f"{len(during)} teleop requests while the server was down"
    # The 3D view reconnected by itself, to the new server instance, without a reload.
    _wait_js(page, f"window.hexapod.viewLoads > {loads}", 10_000)
    assert page.evaluate("window.__not_reloaded === true")
    frame = page.frame_locator("#view3d")
    frame.locator("canvas").first.wait_for(timeout=60_000)
    wait_for(lambda: httpx.get(f"{demo.url}/api/robots/hexapod/view", timeout=2).status_code
             == 200, 20.0, "the new 3D view to draw the robot")  # fmt: skip
    assert page.page_errors == []  # type: ignore[attr-defined]
    # The e-stop pressed while down latched nothing; release whatever state is there.
    demo.stack.post("estop/release")
