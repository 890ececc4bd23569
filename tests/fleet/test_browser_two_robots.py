"""Must-show of issue 19: two robots in one console; select each, drive it, the other stays.

Runs ``hexapod demo --robots 2 --hardware fake`` (a router, two fake-hardware robot-cores as
Zenoh clients, the server) and Debian Chromium through Playwright.
"""

from __future__ import annotations

import math
import shutil
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import httpx
import pytest

from tests.browser.test_remote import ARGS, CHROMIUM, POLL_MS
from tests.processes import Proc, free_port, spawn, wait_for

if TYPE_CHECKING:
    from playwright.sync_api import Page

pytestmark = [pytest.mark.browser, pytest.mark.processes]

ROBOTS = ("robot-1", "robot-2")
DRIVE_M = 0.15
STILL_M = 0.02


class Demo:
    def __init__(self, process: Proc, port: int, viser_port: int) -> None:
        self.process = process
        self.viser_port = viser_port
        self.url = f"http://127.0.0.1:{port}"

    def fleet(self) -> dict[str, dict[str, object]]:
        body = httpx.get(f"{self.url}/api/fleet", timeout=2).json()
        return {r["robot_id"]: r for r in body["robots"]}

    def xy(self, robot_id: str) -> tuple[float, float]:
        pose = self.fleet()[robot_id]["pose_odom"]
        assert isinstance(pose, dict)
        return (float(pose["x_m"]), float(pose["y_m"]))


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Demo]:
    port, viser_port = free_port(), free_port()
    args = [
        "-m", "hexapod", "demo", "--robots", "2", "--hardware", "fake",
        "--port", str(port), "--viser-port", str(viser_port), "--zenoh-port", str(free_port()),
    ]  # fmt: skip
    process = spawn("demo", args, tmp_path_factory.mktemp("logs"))
    started = Demo(process, port, viser_port)
    try:

        def both_online() -> bool:
            try:
                fleet = started.fleet()
            except httpx.HTTPError:
                return False
            return all(fleet.get(r, {}).get("online") and fleet[r]["pose_odom"] for r in ROBOTS)

        wait_for(both_online, 60.0, "both robots online with a state", poll_s=0.2)
        yield started
    finally:
        code = process.stop(signal.SIGINT, timeout_s=10.0)
        assert code == 0, process.log()[-3000:]


def _drive(page: Page, demo: Demo, robot_id: str, other: str) -> None:
    page.wait_for_function(
        "(id) => window.hexapod.state && window.hexapod.state.robot_id === id",
        arg=robot_id, timeout=15_000, polling=POLL_MS,
    )  # fmt: skip
    assert page.locator("#robot").input_value() == robot_id
    # Both robots start in mode 1 (L6, normal walking: teleop drives it).
    assert demo.fleet()[robot_id]["mode"] == 1
    start, other_start = demo.xy(robot_id), demo.xy(other)
    page.locator("body").dispatch_event("click")
    page.keyboard.down("KeyW")
    try:
        wait_for(
            lambda: math.dist(demo.xy(robot_id), start) >= DRIVE_M,
            30.0, f"{robot_id} to walk {DRIVE_M} m", poll_s=0.2,
        )  # fmt: skip
    finally:
        page.keyboard.up("KeyW")
    page.wait_for_timeout(600)
    assert math.dist(demo.xy(other), other_start) < STILL_M, f"{other} moved too"


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
@pytest.mark.skipif(sys.platform != "linux", reason="Linux only")
def test_select_each_robot_drive_it_and_the_other_does_not_move(demo: Demo) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            teleop_urls: list[str] = []
            statuses: list[int] = []
            page.on(
                "response",
                lambda r: statuses.append(r.status) if r.url.endswith("/teleop") else None,
            )
            page.on(
                "request",
                lambda r: teleop_urls.append(r.url) if r.url.endswith("/teleop") else None,
            )
            # Not under test here, and the software-rendered 3D view starves the page on a
            # loaded 2-core machine (and takes the focus, dropping held keys, when it loads):
            # its iframe is not loaded. tests/browser covers the 3D view.
            page.route(f"http://127.0.0.1:{demo.viser_port}/**", lambda route: route.abort())
            page.goto(demo.url + "/")
            # The overview lists both robots (the card shows with two or more).
            page.wait_for_function(
                "() => document.querySelectorAll('#fleet-list li').length === 2",
                timeout=15_000, polling=POLL_MS,
            )  # fmt: skip
            assert page.locator("#fleet-card").is_visible()
            # Separate worlds: the overview overlays odometry frames, and says so.
            assert page.locator("#fleet-frame").text_content() == "odometry frames"
            assert all(demo.fleet()[r]["start_world"] is None for r in ROBOTS)

            page.locator("#fleet-list li[data-robot=robot-1]").dispatch_event("click")
            _drive(page, demo, "robot-1", "robot-2")
            sent_to_1 = list(teleop_urls)
            assert sent_to_1 and all("/robots/robot-1/" in u for u in sent_to_1)

            page.locator("#robot").select_option("robot-2")
            _drive(page, demo, "robot-2", "robot-1")
            sent_to_2 = teleop_urls[len(sent_to_1) :]
            # The release zero of robot-1 may go out as the selection changes; every drive
            # command after it goes to robot-2 only.
            assert sent_to_2 and all("/robots/robot-2/" in u for u in sent_to_2[1:])

            # The overview draws both trails.
            trails = {r: len(demo.fleet()[r]["trail_xy_m"]) for r in ROBOTS}  # type: ignore[arg-type]
            assert all(n >= 2 for n in trails.values()), trails
            page.screenshot(path=str(Path("artifacts") / "browser_two_robots.png"))
        except Exception:
            page.screenshot(path=str(Path("artifacts") / "browser_two_robots_failed.png"))
            print("teleop statuses:", statuses[-40:])
            print(
                "toasts:",
                page.evaluate("window.hexapod.toasts"),
                page.evaluate("window.hexapod.connLog"),
            )
            raise
        finally:
            browser.close()
