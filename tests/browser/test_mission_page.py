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

# The walk of the three waypoints alone may take 240 s on a loaded machine.
pytestmark = [pytest.mark.browser, pytest.mark.processes, pytest.mark.timeout(600)]

SHIFT_CLICK_AT_JS = """([x, y]) => {
  const c = document.getElementById('map');
  const r = c.getBoundingClientRect();
  const [px, py] = window.hexapod.map.toCss(x, y);
  const at = {clientX: r.left + px, clientY: r.top + py, bubbles: true, shiftKey: true};
  c.dispatchEvent(new MouseEvent('click', at));
}"""
# How many of 12 canvas pixels on a ring of 6 px (CSS) around a world point are close to an RGB
# colour: a numbered marker (a filled 8-px disc) covers the whole ring; the dashed route and
# path lines that pass through a marker cover at most a few of its pixels.
RING_MATCHES_JS = """([x, y, rgb]) => {
  const c = document.getElementById('map');
  const ctx = c.getContext('2d');
  const dpr = c.width / c.getBoundingClientRect().width;
  const [px, py] = window.hexapod.map.toCss(x, y);
  let n = 0;
  for (let k = 0; k < 12; k++) {
    const a = (2 * Math.PI * k) / 12;
    const d = ctx.getImageData(Math.round((px + 6 * Math.cos(a)) * dpr),
                               Math.round((py + 6 * Math.sin(a)) * dpr), 1, 1).data;
    if (Math.abs(d[0] - rgb[0]) + Math.abs(d[1] - rgb[1]) + Math.abs(d[2] - rgb[2]) < 60) n++;
  }
  return n;
}"""
EMPTY_SPOT_JS = """([robot, marks]) => {
  // A floor point at least 30 CSS px from the robot and from every marker, inside the map.
  const toCss = window.hexapod.map.toCss, c = document.getElementById('map');
  const far = (p) => [robot, ...marks].every((q) => {
    const [a, b] = toCss(p[0], p[1]), [u, v] = toCss(q[0], q[1]);
    return Math.hypot(a - u, b - v) >= 30;
  });
  const inside = (p) => { const [a, b] = toCss(p[0], p[1]);
    return a > 10 && b > 10 && a < c.clientWidth - 10 && b < c.clientHeight - 10; };
  for (const r of [0.3, 0.45, 0.6, 0.9, 1.2, 1.6, 2.0])
    for (let k = 0; k < 16; k++) {
      const a = (k * Math.PI) / 8, p = [robot[0] + r * Math.cos(a), robot[1] + r * Math.sin(a)];
      if (far(p) && inside(p)) return p;
    }
  return null;
}"""
DRAFT_RGB = [0xFA, 0xCC, 0x15]  # web/world.js: waypoints shift-clicked, not yet sent
MISSION_RGB = [0x3B, 0x82, 0xF6]  # web/world.js COLORS.path: the mission from the nav status
WAYPOINTS = [(0.6, 0.0), (0.6, 0.6), (0.0, 0.6)]


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs"), scene="empty") as started:
        yield started


@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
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
                "window.hexapod && window.hexapod.state !== null",
                timeout=60_000,
                polling=POLL_MS,
            )
            page.locator(".mode[data-button=R2]").dispatch_event("click")
            page.wait_for_function(
                "window.hexapod.state.mode === 5", timeout=30_000, polling=POLL_MS
            )
            page.wait_for_function("window.hexapod.map.frames > 2", timeout=30_000, polling=POLL_MS)
            for wp in WAYPOINTS:
                page.evaluate(SHIFT_CLICK_AT_JS, list(wp))
            page.wait_for_function(
                "document.getElementById('start-mission').textContent.includes('(3)')",
                timeout=30_000,
                polling=POLL_MS,
            )
            # The drafts are drawn as markers; control: no mission marker is drawn yet.
            page.wait_for_function(
                "window.hexapod.map.waypoints === 3", timeout=30_000, polling=POLL_MS
            )
            # (≥ 9 of 12, as for the mission's markers below: the robot's icon, drawn on top
            # with a dark outline, can cover part of the ring of the marker next to it — 10 of
            # 12 at (0.6, 0) once in CI; its amber alone never fills more than a few)
            for wp in WAYPOINTS:
                assert page.evaluate(RING_MATCHES_JS, [*wp, DRAFT_RGB]) >= 9, wp
                assert page.evaluate(RING_MATCHES_JS, [*wp, MISSION_RGB]) <= 4, wp
            # control for the ring test: empty floor away from the markers and from the robot's
            # icon (drawn in the same amber, at a fixed size in pixels whatever the map's zoom)
            # is neither colour
            pose = page.evaluate("window.hexapod.state.pose_odom")
            empty = page.evaluate(EMPTY_SPOT_JS, [[pose["x_m"], pose["y_m"]], WAYPOINTS])
            assert empty is not None, "no floor 30 px clear of the robot and the markers"
            assert page.evaluate(RING_MATCHES_JS, [*empty, DRAFT_RGB]) == 0, empty
            assert page.evaluate(RING_MATCHES_JS, [*empty, MISSION_RGB]) <= 4, empty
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

            # The route is drawn from the nav status: three numbered markers in the mission's
            # colour where the drafts were (the drafts are gone once sent).
            def rings(rgb: list[int]) -> list[int]:
                return [page.evaluate(RING_MATCHES_JS, [*wp, rgb]) for wp in WAYPOINTS]

            # (≥ 9 of 12: the robot's icon, walking to the first one, can cover part of a ring;
            # before the start at most 4 of 12 were this colour at each waypoint)
            wait_for(
                lambda: min(rings(MISSION_RGB)) >= 9, 30.0, "the mission's markers", poll_s=0.2
            )
            assert rings(DRAFT_RGB) == [0, 0, 0]
            assert page.evaluate("window.hexapod.map.waypoints") == 3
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
