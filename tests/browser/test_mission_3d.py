"""A click in the 3D view (Viser, real Chromium) sets the goal; shift-click three waypoints:
each is drafted for this client, and "▶ Start mission (3)" in the view's panel starts them as
one mission, in the order clicked (checked through the REST API's mission progress)."""

from __future__ import annotations

import math
import shutil
from collections.abc import Iterator

import httpx
import pytest

from tests.browser.test_remote import ARGS, CHROMIUM
from tests.processes import Stack, running_stack, wait_for

pytestmark = [pytest.mark.browser, pytest.mark.processes, pytest.mark.timeout(600)]

CLICKS = ((0.35, 0.45), (0.65, 0.45), (0.5, 0.3))
"""Where to shift-click, as fractions of the view (x right, y down): floor around the robot."""


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs"), scene="empty") as started:
        yield started


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
def test_shift_click_three_waypoints_in_the_3d_view_starts_them_as_a_mission(
    stack: Stack,
) -> None:
    from playwright.sync_api import sync_playwright

    api = f"{stack.url}/api/robots/{stack.robot_id}"
    assert stack.request("POST", f"/api/robots/{stack.robot_id}/mode", {"button": "R2"})[0] == 202
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1000, "height": 700})
            page.goto(f"http://127.0.0.1:{stack.ports.viser}/")
            canvas = page.locator("canvas").first
            canvas.wait_for(timeout=60_000)
            # The robot is drawn (the follow camera frames it) before the clicks.
            wait_for(
                lambda: httpx.get(f"{api}/view", timeout=2).json().get("position_m") is not None,
                60.0,
                "the robot in the 3D view",
                poll_s=0.5,
            )
            box = canvas.bounding_box()
            assert box is not None
            start = page.get_by_role("button", name="▶ Start mission")
            # A plain click sets the goal there (control for the shift-clicks below).
            page.mouse.click(box["x"] + 0.5 * box["width"], box["y"] + 0.35 * box["height"])
            goal = wait_for(
                lambda: httpx.get(f"{api}/nav", timeout=2).json().get("goal_xy_m"),
                15.0,
                "the goal clicked in the 3D view",
                poll_s=0.2,
            )
            assert httpx.delete(f"{api}/goal", timeout=5).status_code == 200, goal
            for k, (fx, fy) in enumerate(CLICKS, start=1):
                x, y = box["x"] + fx * box["width"], box["y"] + fy * box["height"]
                page.keyboard.down("Shift")
                page.mouse.click(x, y)
                page.keyboard.up("Shift")
                start.filter(has_text=f"({k})").wait_for(timeout=30_000)
            # control: a shift-click drafts, it does not command (no mission, no goal yet)
            assert not httpx.get(f"{api}/mission", timeout=2).json()["active"]
            start.click(timeout=30_000)
            mission = wait_for(
                lambda: (m := httpx.get(f"{api}/mission", timeout=2).json())["active"] and m,
                15.0,
                "the mission started from the 3D view",
                poll_s=0.2,
            )
            points = mission["waypoints_xy_m"]
            assert len(points) == 3, points
            # three distinct floor points, in the order clicked: the first two lie left and
            # right of the view's centre line, the third farther away than both
            pairs = ((points[0], points[1]), (points[1], points[2]), (points[0], points[2]))
            assert min(math.dist(a, b) for a, b in pairs) > 0.1, points
            robot = httpx.get(f"{api}/state", timeout=2).json()["pose_odom"]
            here = (robot["x_m"], robot["y_m"])
            assert (
                math.dist(points[2], here)
                > max(math.dist(points[0], here), math.dist(points[1], here)) - 0.05
            ), points
            start.filter(has_text="(3)").wait_for(state="detached", timeout=15_000)
        finally:
            browser.close()
