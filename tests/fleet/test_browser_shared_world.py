"""The overview map of a shared world, in the browser: two robots, each where it truly is.

Runs ``hexapod demo --robots 2 --shared-world --no-camera`` (a router, ONE ``hexapod world``
process with both sim robots in one PyBullet world, the server) and Debian Chromium through
Playwright. Both robots start at the origin of their own odometry frames but 0.8 m apart in
the world: the overview must draw them 0.8 m apart (the control: their odometry poses, which a
map of overlaid frames would draw, coincide). Selecting robot-2 on the overview and driving it
moves robot-2 on the map, in the world's +x, and not robot-1.
"""

from __future__ import annotations

import math
import shutil
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from tests.browser.test_remote import ARGS, CHROMIUM, POLL_MS
from tests.fleet.test_browser_two_robots import Demo, _drive
from tests.processes import free_port, spawn, wait_for

pytestmark = [pytest.mark.browser, pytest.mark.processes]

ROBOTS = ("robot-1", "robot-2")
APART_M = 0.8
"""The demo's start spacing (``sim.start_poses.DEFAULT_SPACING_M``): robot-2 is at y = +0.8 m."""


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Demo]:
    port, viser_port = free_port(), free_port()
    args = [
        "-m", "hexapod", "demo", "--robots", "2", "--shared-world", "--no-camera",
        "--scene", "empty", "--port", str(port), "--viser-port", str(viser_port),
        "--zenoh-port", str(free_port()),
    ]  # fmt: skip
    process = spawn("demo", args, tmp_path_factory.mktemp("logs"))
    started = Demo(process, port, viser_port)
    try:

        def both_placed() -> bool:
            try:
                fleet = started.fleet()
            except httpx.HTTPError:
                return False
            return all(
                fleet.get(r, {}).get("online") and fleet[r]["pose_odom"] and fleet[r]["start_world"]
                for r in ROBOTS
            )

        wait_for(both_placed, 90.0, "both robots online, placed in the shared world", poll_s=0.2)
        yield started
    finally:
        code = process.stop(signal.SIGINT, timeout_s=10.0)
        assert code == 0, process.log()[-3000:]


def test_the_api_places_each_robot_in_the_shared_world(demo: Demo) -> None:
    fleet = demo.fleet()
    assert fleet["robot-1"]["start_world"] == {"x_m": 0.0, "y_m": 0.0, "yaw_rad": 0.0}
    assert fleet["robot-2"]["start_world"] == {"x_m": 0.0, "y_m": APART_M, "yaw_rad": 0.0}
    body = httpx.get(f"{demo.url}/api/fleet", timeout=2).json()
    assert body["frame"].startswith("shared world")

    # The 3D view draws robot-2 where it is in robot-1's frame (robot-1: the first online),
    # though both report their own origin as their pose.
    def drawn(robot_id: str) -> list[float] | None:
        reply = httpx.get(f"{demo.url}/api/robots/{robot_id}/view", timeout=2)
        return reply.json()["position_m"] if reply.status_code == 200 else None

    wait_for(lambda: drawn("robot-1") and drawn("robot-2"), 20.0, "both drawn in the 3D view")
    one, two = drawn("robot-1"), drawn("robot-2")
    assert one is not None and two is not None
    assert two[1] - one[1] == pytest.approx(APART_M, abs=0.05)
    assert two[0] - one[0] == pytest.approx(0.0, abs=0.05)


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
@pytest.mark.skipif(sys.platform != "linux", reason="Linux only")
def test_the_overview_draws_both_robots_where_they_are_and_drives_only_the_selected(
    demo: Demo,
) -> None:
    from playwright.sync_api import sync_playwright

    drawn_js = "() => window.hexapod.fleet && window.hexapod.fleet.drawn"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        try:
            # The 3D view is not under test (tests/browser covers it) and starves the page.
            page.route(f"http://127.0.0.1:{demo.viser_port}/**", lambda route: route.abort())
            page.goto(demo.url + "/")
            page.wait_for_function(
                "() => { const d = window.hexapod.fleet && window.hexapod.fleet.drawn;"
                " return d && d['robot-1'] && d['robot-2']; }",
                timeout=20_000, polling=POLL_MS,
            )  # fmt: skip
            assert page.locator("#fleet-card").is_visible()
            assert page.locator("#fleet-frame").text_content() == "one shared world"
            drawn = page.evaluate(drawn_js)
            # Their odometry poses coincide (both at their own origin) ...
            odom = {r: demo.xy(r) for r in ROBOTS}
            assert math.dist(odom["robot-1"], odom["robot-2"]) < 0.05
            # ... but the overview draws them where they are in the one world.
            assert drawn["robot-2"][1] - drawn["robot-1"][1] == pytest.approx(APART_M, abs=0.05)

            # Select robot-2 on the overview, drive it: it moves on the map, robot-1 does not.
            page.locator("#fleet-list li[data-robot=robot-2]").dispatch_event("click")
            before = page.evaluate(drawn_js)
            _drive(page, demo, "robot-2", "robot-1")
            page.wait_for_timeout(1000)  # the overview polls every 0.5 s
            after = page.evaluate(drawn_js)
            assert after["robot-2"][0] - before["robot-2"][0] > 0.1, (before, after)
            assert abs(after["robot-2"][1] - APART_M) < 0.1, after  # still in its own lane
            assert math.dist(after["robot-1"], before["robot-1"]) < 0.02, (before, after)
            page.screenshot(path=str(Path("artifacts") / "browser_shared_world.png"))
        except Exception:
            page.screenshot(path=str(Path("artifacts") / "browser_shared_world_failed.png"))
            raise
        finally:
            browser.close()
