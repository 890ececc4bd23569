"""The remote in a real browser (Debian Chromium via Playwright, no downloaded browser)."""

from __future__ import annotations

import base64
import json
import math
import shutil
import time
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import httpx
import numpy as np
import pytest

from hexapod.chromium import CHROMIUM_PATH, HEADLESS_ARGS

if TYPE_CHECKING:
    from playwright.sync_api import Page

from tests.processes import REPO, Stack, running_stack, wait_for

pytestmark = [pytest.mark.browser, pytest.mark.processes]

CHROMIUM = str(CHROMIUM_PATH)
ARGS = list(HEADLESS_ARGS)
ARTIFACTS = REPO / "artifacts"
POLL_MS = 100
"""Waits poll on a timer: the software-rendered 3D iframe can starve animation frames (the
default polling) to 1–3 per second on a busy machine."""
REPEAT_KEYDOWN_JS = (
    "window.dispatchEvent(new KeyboardEvent('keydown', {code: 'KeyW', key: 'w', repeat: true}))"
)


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs")) as started:
        yield started


def _wait_selector(page: Page, selector: str, timeout_ms: int = 15_000) -> None:
    page.wait_for_function(
        "(s) => document.querySelector(s) !== null", arg=selector, timeout=timeout_ms,
        polling=POLL_MS,
    )  # fmt: skip


def _view_xy(stack: Stack) -> tuple[float, float]:
    response = httpx.get(f"{stack.url}/api/robots/{stack.robot_id}/view", timeout=2)
    assert response.status_code == 200, response.text
    x, y, _ = response.json()["position_m"]
    return (x, y)


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
def test_press_l6_hold_a_key_then_estop(stack: Stack) -> None:
    from playwright.sync_api import sync_playwright

    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            teleop_bodies: list[dict[str, float]] = []
            page.on(
                "request",
                lambda r: (
                    teleop_bodies.append(json.loads(r.post_data or "{}"))
                    if r.url.endswith("/teleop")
                    else None
                ),
            )
            page.goto(stack.url + "/")
            page.wait_for_function(
                "window.hexapod && window.hexapod.state !== null",
                timeout=20_000,
                polling=POLL_MS,
            )
            page.wait_for_function(
                "document.getElementById('conn').dataset.status === 'online'",
                timeout=10_000,
                polling=POLL_MS,
            )
            frame = page.frame_locator("#view3d")
            frame.locator("canvas").first.wait_for(timeout=30_000)

            page.locator(".mode[data-button=L6]").dispatch_event("click")
            _wait_selector(page, ".mode.active[data-button=L6]")
            start_state = page.evaluate("window.hexapod.state.pose_odom")
            start_view = _view_xy(stack)
            before_px = page.locator("#view3d").screenshot(timeout=60_000)

            page.locator("body").dispatch_event("click")
            started = time.monotonic()
            page.keyboard.down("KeyW")
            # Key auto-repeat must not add sends: fire repeats like a held key does.
            for _ in range(10):
                page.evaluate(REPEAT_KEYDOWN_JS)

            def moved() -> float:
                pose = page.evaluate("window.hexapod.state.pose_odom")
                return math.dist(
                    (pose["x_m"], pose["y_m"]), (start_state["x_m"], start_state["y_m"])
                )

            wait_for(lambda: moved() >= 0.2, 15.0, "the reported state to move 0.2 m", poll_s=0.1)
            held_s = time.monotonic() - started
            page.keyboard.up("KeyW")

            def released() -> bool:
                page.wait_for_timeout(50)  # the sync API delivers request events while it runs
                return bool(teleop_bodies) and teleop_bodies[-1]["forward_m_s"] == 0.0

            wait_for(released, 3.0, "the release zero")

            # Press-and-hold: non-zero at a fixed rate while held, exactly one zero on release.
            driving = teleop_bodies[:-1]
            assert all(b["forward_m_s"] > 0 for b in driving)
            assert len(driving) <= held_s / 0.1 + 3, f"{len(driving)} sends in {held_s:.1f} s"
            assert [b["forward_m_s"] for b in teleop_bodies].count(0.0) == 1
            assert all(0 < b["ttl_s"] <= 0.5 for b in teleop_bodies)

            # The 3D view follows: the drawn robot moved and the picture changed.
            wait_for(
                lambda: math.dist(_view_xy(stack), start_view) >= 0.15, 5.0, "the 3D view to move"
            )
            after_px = page.locator("#view3d").screenshot(timeout=60_000)
            assert after_px != before_px

            page.locator("#estop").dispatch_event("click")
            _wait_selector(page, "#estop-banner:not([hidden])")
            wait_for(
                lambda: page.evaluate(
                    "window.hexapod.state.estop && window.hexapod.state.command.forward_m_s === 0"
                ),
                3.0,
                "the robot to report the e-stop and stand still",
            )
            # While engaged, held keys send nothing (the e-stop wins).
            sent = len(teleop_bodies)
            page.keyboard.down("KeyW")
            page.wait_for_timeout(400)
            page.keyboard.up("KeyW")
            assert len(teleop_bodies) == sent
            assert page.evaluate("window.hexapod.state.estop") is True
            page.screenshot(path=str(ARTIFACTS / "browser_remote.png"), timeout=60_000)

            page.locator("#estop-release").dispatch_event("click")
            _wait_selector(page, "#estop-banner[hidden]")
        finally:
            browser.close()
    assert Path(ARTIFACTS / "browser_remote.png").stat().st_size > 10_000


NON_BLANK_JS = """(id) => {
  const c = document.getElementById(id);
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  const seen = new Set();
  for (let i = 0; i < d.length; i += 4 * 7) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
  return seen.size;
}"""


def _free_goal(stack: Stack, robot_xy: tuple[float, float]) -> tuple[float, float]:
    """The centre of a free planning cell (code 0, away from any margin) near the robot."""
    body = httpx.get(f"{stack.url}/api/robots/{stack.robot_id}/map", timeout=2).json()
    plan = body["planning"]
    raw = zlib.decompress(base64.b64decode(plan["data_b64"]))
    grid = np.frombuffer(raw, dtype=np.uint8).reshape(plan["shape"])
    res, lo = plan["resolution_m"], body["grid_min_m"]
    free = grid == 0
    # Only cells whose 3 × 3 neighbourhood is free too: a click lands within a cell of it.
    core = free[1:-1, 1:-1] & free[:-2, 1:-1] & free[2:, 1:-1] & free[1:-1, :-2] & free[1:-1, 2:]
    ix, iy = np.nonzero(core)
    x, y = lo + (ix + 1.5) * res, lo + (iy + 1.5) * res
    d = np.hypot(x - robot_xy[0], y - robot_xy[1])
    ok = (d >= 0.4) & (d <= 0.9)
    assert ok.any(), "no free cell near the robot in the map"
    i = int(np.argmax(np.where(ok, d, -1.0)))
    return (float(x[i]), float(y[i]))


CLICK_AT_JS = """([x, y]) => {
  const c = document.getElementById('map');
  const r = c.getBoundingClientRect();
  const [px, py] = window.hexapod.map.toCss(x, y);
  const at = {clientX: r.left + px, clientY: r.top + py, bubbles: true};
  c.dispatchEvent(new MouseEvent('click', at));
}"""


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
def test_click_on_the_map_sets_the_goal_and_the_panels_render(stack: Stack) -> None:
    from playwright.sync_api import sync_playwright

    ARTIFACTS.mkdir(exist_ok=True)
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(stack.url + "/")
            page.wait_for_function(
                "window.hexapod && window.hexapod.state !== null",
                timeout=20_000,
                polling=POLL_MS,
            )
            page.locator(".mode[data-button=R2]").dispatch_event("click")
            page.wait_for_function(
                "window.hexapod.state.mode === 5", timeout=15_000, polling=POLL_MS
            )
            page.wait_for_function("window.hexapod.map.frames > 2", timeout=20_000, polling=POLL_MS)
            page.wait_for_function(
                "window.hexapod.depthFrames > 0", timeout=20_000, polling=POLL_MS
            )
            # The map and depth canvases show pictures, not a flat fill.
            assert page.evaluate(NON_BLANK_JS, "map") >= 4
            assert page.evaluate(NON_BLANK_JS, "depth") >= 8

            # Click a cell the planning map has free, 0.4–0.9 m from the robot.
            pose = page.evaluate("window.hexapod.state.pose_odom")
            goal = _free_goal(stack, (pose["x_m"], pose["y_m"]))
            # A DOM click on the canvas at that point (Playwright's own click waits for the
            # software-rendered 3D iframe to go idle, which can take seconds on a busy machine).
            page.evaluate(CLICK_AT_JS, list(goal))

            def nav_goal() -> list[float] | None:
                nav = httpx.get(f"{stack.url}/api/robots/{stack.robot_id}/nav", timeout=2).json()
                return nav.get("goal_xy_m")

            toast = page.locator("#toast")
            try:
                clicked = wait_for(nav_goal, 10.0, "the clicked goal in nav", poll_s=0.1)
            except AssertionError:
                raise AssertionError(f"no goal; toast: {toast.text_content()!r}") from None
            assert math.dist(clicked, goal) <= 0.08, (clicked, goal)
            page.wait_for_function(
                "document.getElementById('nav-goal').textContent.includes(',')",
                timeout=15_000,
                polling=POLL_MS,
            )

            # A click that maps outside the map: robot-core refuses, its reason is a toast,
            # and the goal is kept.
            page.evaluate(CLICK_AT_JS, [40.0, 0.0])
            # The page's log of the toasts it showed (a toast is up for 4 s; in-page polling
            # can stall longer than that while the 3D iframe renders in software).
            wait_for(
                lambda: any(
                    "outside the map" in t["text"] for t in page.evaluate("window.hexapod.toasts")
                ),
                15.0,
                "the refusal's toast",
                poll_s=0.1,
            )
            assert nav_goal() == clicked
            page.locator("[data-tool=box]").dispatch_event("click")
            _wait_selector(page, "#map[data-tool=box]")
            page.locator("[data-tool=goal]").dispatch_event("click")
            page.screenshot(path=str(ARTIFACTS / "browser_map.png"), timeout=60_000)
        finally:
            browser.close()
    assert Path(ARTIFACTS / "browser_map.png").stat().st_size > 10_000


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
def test_map_the_room_starts_shows_its_progress_ends_and_stops(stack: Stack) -> None:
    """In the room a turn in place sees the floor (docs/scenarios.md, explore): the exploration
    looks around and ends by itself; pressed again, "Stop mapping" stops it mid-turn."""
    from playwright.sync_api import sync_playwright

    def nav() -> dict[str, Any]:
        return dict(httpx.get(f"{stack.url}/api/robots/{stack.robot_id}/nav", timeout=2).json())

    button = "document.getElementById('explore').textContent"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(stack.url + "/")
            page.wait_for_function(
                "window.hexapod && window.hexapod.state !== null", timeout=20_000,
                polling=POLL_MS,
            )  # fmt: skip
            page.locator(".mode[data-button=R2]").dispatch_event("click")
            page.wait_for_function(
                "window.hexapod.state.mode === 5", timeout=15_000, polling=POLL_MS
            )
            assert not nav()["exploring"]  # control: nothing explores before the press
            page.locator("#explore").dispatch_event("click")
            wait_for(lambda: nav()["exploring"], 10.0, "the exploration to start", poll_s=0.2)
            assert "looking around" in nav()["detail"]
            page.wait_for_function(
                f"{button}.includes('Stop mapping')", timeout=15_000, polling=POLL_MS
            )
            ended = wait_for(
                lambda: (n := nav())["explore_detail"].startswith("done") and n, 60.0,
                "the exploration to end by itself", poll_s=0.5,
            )  # fmt: skip
            assert not ended["exploring"] and ended["known_free_m2"] > 4.0, ended
            page.wait_for_function(
                f"{button}.includes('Map the room')"
                " && document.getElementById('nav-explore').title.startsWith('done')",
                timeout=15_000, polling=POLL_MS,
            )  # fmt: skip
            # Again, and stopped from the page while it looks around.
            page.locator("#explore").dispatch_event("click")
            wait_for(lambda: nav()["exploring"], 10.0, "the second exploration", poll_s=0.2)
            page.wait_for_function(
                f"{button}.includes('Stop mapping')", timeout=15_000, polling=POLL_MS
            )
            page.locator("#explore").dispatch_event("click")
            stopped = wait_for(
                lambda: (n := nav())["exploring"] is False and n, 10.0, "the stop", poll_s=0.2
            )
            assert stopped["goal_xy_m"] is None and stopped["status"] == "idle", stopped
            page.locator(".mode[data-button=L6]").dispatch_event("click")
        finally:
            browser.close()
