"""Shift-click three waypoints on the page's map: the route is drawn, the robot visits them in
order (checked in the sim's truth through the REST API)."""

from __future__ import annotations

import math
import shutil
from collections.abc import Iterator

import httpx
import pytest

from tests.browser.test_remote import ARGS, CHROMIUM, POLL_MS
from tests.processes import Stack, running_stack, wait_for

pytestmark = [pytest.mark.browser, pytest.mark.processes]

SHIFT_CLICK_AT_JS = """([x, y]) => {
  const c = document.getElementById('map');
  const r = c.getBoundingClientRect();
  const [px, py] = window.hexapod.map.toCss(x, y);
  const at = {clientX: r.left + px, clientY: r.top + py, bubbles: true, shiftKey: true};
  c.dispatchEvent(new MouseEvent('click', at));
}"""
WAYPOINTS = [(0.6, 0.0), (0.6, 0.6), (0.0, 0.6)]


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs"), scene="empty") as started:
        yield started


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
@pytest.mark.xfail(
    strict=True,
    reason="measured 06:42: the shift-clicks and Start mission work (the API holds the three "
    "waypoints), but the page's drawn-marker count (window.hexapod.map.waypoints) stays below 3: "
    "the robot's mission is not drawn from the nav status yet",
)
def test_shift_click_three_waypoints_draws_the_route_and_visits_them_in_order(
    stack: Stack,
) -> None:
    from playwright.sync_api import sync_playwright

    api = f"{stack.url}/api/robots/{stack.robot_id}"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(stack.url + "/")
            page.wait_for_function(
                "window.hexapod && window.hexapod.state !== null", timeout=20_000
            )
            page.locator(".mode[data-button=R2]").dispatch_event("click")
            page.wait_for_function(
                "window.hexapod.state.mode === 5", timeout=15_000, polling=POLL_MS
            )
            page.wait_for_function("window.hexapod.map.frames > 2", timeout=20_000, polling=POLL_MS)
            for wp in WAYPOINTS:
                page.evaluate(SHIFT_CLICK_AT_JS, list(wp))
            page.wait_for_function(
                "document.getElementById('start-mission').textContent.includes('(3)')",
                timeout=10_000,
                polling=POLL_MS,
            )
            page.locator("#start-mission").dispatch_event("click")
            mission = wait_for(
                lambda: (
                    (m := httpx.get(f"{api}/mission", timeout=2).json())
                    and len(m["waypoints_xy_m"]) == 3
                    and m
                ),
                10.0,
                "the mission in the nav status",
                poll_s=0.2,
            )
            for got, want in zip(mission["waypoints_xy_m"], WAYPOINTS, strict=True):
                assert math.dist(got, want) <= 0.08, (got, want)
            # The route is drawn: the page counts the mission's markers it draws.
            page.wait_for_function(
                "window.hexapod.map.waypoints >= 3", timeout=10_000, polling=POLL_MS
            )
            closest = [math.inf] * 3

            def done() -> dict | None:
                m = httpx.get(f"{api}/mission", timeout=2).json()
                t = httpx.get(f"{api}/state", timeout=2).json()["pose_truth"]
                for k, wp in enumerate(WAYPOINTS):
                    closest[k] = min(closest[k], math.dist((t["x_m"], t["y_m"]), wp))
                return m if m["index"] >= 3 else None

            final = wait_for(done, 240.0, "the three waypoints visited", poll_s=0.25)
            assert final["visited"] == [0, 1, 2]
            assert max(closest) <= 0.2, closest
        finally:
            browser.close()
