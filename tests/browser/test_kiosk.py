"""The kiosk view in real Chromium (issue 15): /view shows the robot large in the 3D view,
the map with the walked trail, the active mode and events in large type, no controls, and a
QR code to the operator page. Writes artifacts/kiosk.png (docs/kiosk.png is a copy)."""

from __future__ import annotations

import base64
import io
import shutil
from collections.abc import Iterator

import numpy as np
import pytest

from tests.browser.test_remote import ARGS, ARTIFACTS, CHROMIUM, POLL_MS
from tests.processes import Stack, running_stack, wait_for

pytestmark = [
    pytest.mark.timeout(300),
    pytest.mark.browser,
    pytest.mark.processes,
    pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed"),
]

TIBIA_CONTACT_DRAWN = (165, 218, 192)
"""server.view3d.TIBIA_CONTACT_RGB (46, 200, 110) as Viser's line segments come out on the
screen (measured in a screenshot: lines are drawn lighter): the standing legs' colour, which
nothing else in the scene has (the femurs' drawn colour matches the crates' lit tops)."""


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs")) as started:
        yield started


def robot_extent(png: bytes) -> float:
    """The width of the legs' bounding box as a fraction of the picture's width (0: none)."""
    from PIL import Image

    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    near = np.abs(rgb - np.array(TIBIA_CONTACT_DRAWN)).sum(axis=2) < 30
    if near.sum() < 30:
        return 0.0
    xs = np.nonzero(near)[1]
    lo, hi = np.percentile(xs, [1, 99])
    return float(hi - lo) / rgb.shape[1]


def crop(png: bytes, box: dict[str, float]) -> bytes:
    from PIL import Image

    picture = Image.open(io.BytesIO(png))
    x, y, w, h = (round(box[k]) for k in ("x", "y", "width", "height"))
    out = io.BytesIO()
    picture.crop((x, y, x + w, y + h)).save(out, format="PNG")
    return out.getvalue()


def test_kiosk_shows_robot_map_mode_events_and_qr_without_controls(stack: Stack) -> None:
    from playwright.sync_api import sync_playwright

    ARTIFACTS.mkdir(exist_ok=True)
    # the robot walks first, so the map has a trail and the events list has entries
    assert stack.request("POST", f"/api/robots/{stack.robot_id}/mode", {"mode": 1})[0] == 202
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1600, "height": 900})
            errors: list[str] = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(stack.url + "/view")
            page.wait_for_function(
                "window.hexapod && window.hexapod.state !== null", timeout=30_000, polling=POLL_MS
            )
            # large type, no controls
            assert page.locator("button, input, select").count() == 0
            title_px = page.evaluate(
                "parseFloat(getComputedStyle(document.getElementById('k-mode-title')).fontSize)"
            )
            assert title_px >= 24, title_px
            assert "Normal walking" in page.locator("#k-mode-title").inner_text()
            try:
                page.wait_for_function(
                    "document.querySelector('#k-qr-img svg') !== null",
                    timeout=30_000,
                    polling=POLL_MS,
                )
            except Exception as exc:
                qr_seen = page.evaluate(
                    "[window.hexapod.qr, document.getElementById('k-qr-img').innerHTML.length]"
                )
                raise AssertionError(f"no QR code: {qr_seen}, page errors {errors}") from exc
            qr = page.evaluate("window.hexapod.qr")
            assert qr["operator_url"] == stack.url + "/"

            def walked() -> bool:  # forward until the server's trail has two points
                stack.request(
                    "POST",
                    f"/api/robots/{stack.robot_id}/teleop",
                    {"forward_m_s": 0.1, "ttl_s": 0.5},
                )
                fleet = stack.get_json("/api/fleet") or {"robots": []}
                return any(len(r["trail_xy_m"]) >= 3 for r in fleet["robots"])

            wait_for(walked, 40.0, "the robot to walk a trail", poll_s=0.1)
            seen = "[window.hexapod.mapFrames, window.hexapod.events, window.hexapod.trail]"
            try:
                page.wait_for_function(
                    "window.hexapod.mapFrames > 0 && window.hexapod.events > 0"
                    " && window.hexapod.trail.length >= 2",
                    timeout=90_000,
                    polling=POLL_MS,
                )
            except Exception as exc:
                raise AssertionError(f"map frames, events, trail: {page.evaluate(seen)}") from exc
            frame = page.frame_locator("#view3d")
            frame.locator("canvas").first.wait_for(timeout=60_000)

            measured: list[float] = []

            cdp = page.context.new_cdp_session(page)
            box = page.locator("#view3d").bounding_box()
            assert box is not None

            def grab(b: dict[str, float]) -> bytes:
                """A screenshot of a region now (CDP: no wait for a quiet frame, which the
                software-rendered 3D view under load may not give for a minute)."""
                clip = {"x": b["x"], "y": b["y"], "width": b["width"], "height": b["height"]}
                shot = cdp.send(
                    "Page.captureScreenshot", {"format": "png", "clip": {**clip, "scale": 1}}
                )
                return base64.b64decode(shot["data"])

            def big_enough() -> float:
                shot = grab(box)
                (ARTIFACTS / "kiosk_3d.png").write_bytes(shot)
                measured.append(robot_extent(shot))
                return measured[-1] if measured[-1] >= 0.12 else 0.0

            try:
                extent = wait_for(big_enough, 90.0, "the robot drawn large in the 3D view", 1.0)
            except AssertionError as exc:
                raise AssertionError(f"{exc}: leg extents {measured[-5:]}") from None
            whole = grab({"x": 0.0, "y": 0.0, "width": 1600.0, "height": 900.0})
            (ARTIFACTS / "kiosk.png").write_bytes(whole)
            # the control: the map panel of the same picture (no legs there) measures nothing
            map_box = page.locator(".k-map-box").bounding_box()
            assert map_box is not None
            assert robot_extent(crop(whole, map_box)) == 0.0
            assert extent >= 0.12
            assert not errors, errors
        finally:
            browser.close()
