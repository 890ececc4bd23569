"""Take docs/console.png: the room scene, mode 5 following a path, the map filled in (1280×800).

Starts robot-core (sim, room) and the server as processes, sets mode 5 and a goal over REST,
waits until the robot follows its path, then screenshots the remote in Debian Chromium.
Usage: ``python scripts/console_screenshot.py [--out docs/console.png]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from tests.browser.test_remote import ARGS, CHROMIUM
from tests.processes import REPO, Stack, running_stack, wait_for

CLOSE_NOTIFICATIONS_JS = (
    "document.querySelectorAll('.mantine-Notification-closeButton').forEach(b => b.click())"
)
FIRST_GOALS = ((1.0, -0.25), (0.8, -0.1), (0.6, 0.0))
SECOND_GOALS = ((0.1, 0.1), (0.3, -0.1), (0.5, 0.0))  # back over the walked, seen floor


def _first_accepted(stack: Stack, goals: tuple[tuple[float, float], ...]) -> None:
    for x, y in goals:
        if stack.post("goal", {"x_m": x, "y_m": y}).status_code == 200:
            return
    raise SystemExit(f"none of the goals {goals} was accepted")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default=str(REPO / "docs" / "console.png"))
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    with running_stack(Path(tempfile.mkdtemp(prefix="shot-")), scene="room") as stack:
        assert stack.post("mode", {"mode": 5}).status_code == 202
        wait_for(lambda: (s := stack.state()) and s["mode"] == 5, 5.0, "mode 5")
        time.sleep(2.0)  # a few camera frames
        _first_accepted(stack, FIRST_GOALS)

        def status() -> str:
            return str(stack.get("nav").json()["status"])

        wait_for(lambda: status() == "goal reached", 120.0, "the first goal", poll_s=0.5)
        stack.post("sim/boxes", {"name": "drop-1", "x_m": 1.5, "y_m": -1.0, "height_m": 0.25})
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            try:
                page = browser.new_page(viewport={"width": 1280, "height": 800})
                page.goto(stack.url + "/")
                page.wait_for_function(
                    "window.hexapod && window.hexapod.map.frames > 1", timeout=30_000
                )
                page.frame_locator("#view3d").locator("canvas").first.wait_for(timeout=90_000)
                page.wait_for_function("window.hexapod.depthFrames > 1", timeout=20_000)
                page.wait_for_timeout(4000)  # the 3D view loads its scene
                # Viser warns about software WebGL (no GPU here): close that notification.
                for frame in page.frames[1:]:
                    frame.evaluate(CLOSE_NOTIFICATIONS_JS)
                _first_accepted(stack, SECOND_GOALS)  # a second leg, the map now filled in
                page.wait_for_timeout(6000)  # a few metres of path walked, the map updated
                wait_for(lambda: status() == "following", 20.0, "following", poll_s=0.2)
                page.screenshot(path=args.out, timeout=60_000)
            finally:
                browser.close()
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
