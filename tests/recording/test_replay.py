"""``hexapod replay``: a recording on the bus as a robot marked replay, seen by the console."""

from __future__ import annotations

import shutil
import signal
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest

from hexapod.recording.readback import load_recording
from robot_core.messages import RobotState
from tests.processes import Proc, free_port, spawn, wait_for

pytestmark = pytest.mark.processes

CHROMIUM = "/usr/bin/chromium"


@dataclass
class Replay:
    proc: Proc
    url: str
    robot_id: str
    http: httpx.Client

    def get(self, path: str) -> httpx.Response:
        return self.http.get(f"{self.url}/api/robots/{self.robot_id}/{path}")

    def post(self, path: str, body: object = None) -> httpx.Response:
        return self.http.post(f"{self.url}/api/robots/{self.robot_id}/{path}", json=body)

    def status(self) -> dict[str, object] | None:
        response = self.get("replay")
        return response.json() if response.status_code == 200 else None


@pytest.fixture
def replay(walk_recording: Path, tmp_path: Path) -> Iterator[Replay]:
    port = free_port()
    proc = spawn(
        "replay",
        ["-m", "hexapod", "replay", str(walk_recording), "--port", str(port),
         "--viser-port", str(free_port()), "--zenoh-port", str(free_port())],
        tmp_path,
    )  # fmt: skip
    http = httpx.Client(timeout=3.0)
    started = Replay(proc, f"http://127.0.0.1:{port}", "hexapod", http)
    try:
        wait_for(lambda: started.status() if _up(started) else None, 60, "the replay status")
        yield started
    except BaseException:
        print(proc.log())
        raise
    finally:
        http.close()
        assert proc.stop(signal.SIGTERM, timeout_s=15) == 0, proc.log()


def _up(replay: Replay) -> bool:
    if not replay.proc.alive():
        raise AssertionError(f"replay exited:\n{replay.proc.log()}")
    try:
        return replay.http.get(f"{replay.url}/api/info", timeout=0.5).status_code == 200
    except httpx.HTTPError:
        return False


def seek_with_slider(page: object, position_s: float) -> None:
    page.evaluate(  # type: ignore[attr-defined]
        "(p) => { const s = document.getElementById('replay-seek'); s.value = p;"
        " s.dispatchEvent(new Event('change')); }",
        position_s,
    )


def _recorded_x(path: Path, position_s: float) -> float:
    """The odometry x of the newest recorded state at ``position_s``."""
    recording = load_recording(path)
    x = 0.0
    for t, m in zip(recording.times_ns, recording.messages, strict=True):
        if (t - recording.start_ns) / 1e9 > position_s:
            break
        if isinstance(m, RobotState):
            x = m.pose_odom.x_m
    return x


def _x(replay: Replay) -> float:
    state = replay.get("state").json()
    return float(state["pose_odom"]["x_m"])


def test_replay_plays_pauses_seeks_and_refuses_commands(
    replay: Replay, walk_recording: Path
) -> None:
    recording = load_recording(walk_recording)
    status = replay.status()
    assert status is not None and status["file"] == "walk.mcap"
    assert abs(float(status["duration_s"]) - recording.duration_s) < 0.01  # type: ignore[arg-type]
    # It plays: the recorded robot walks forward.
    x0 = wait_for(lambda: replay.get("state").status_code == 200 and _x(replay), 10, "a state")
    wait_for(lambda: _x(replay) > x0 + 0.05, 10, "the replayed robot to move")
    # Pause holds it; seek jumps it to the recorded pose at that time.
    assert replay.post("replay", {"action": "pause"}).status_code == 200
    wait_for(lambda: replay.status()["playing"] is False, 5, "paused")  # type: ignore[index]
    target_s = 1.0
    expected = _recorded_x(walk_recording, target_s)
    assert replay.post("replay", {"action": "seek", "position_s": target_s}).status_code == 200
    wait_for(lambda: abs(_x(replay) - expected) < 1e-4, 5, f"the pose at {target_s} s")
    # Bad controls are refused with a reason.
    bad = replay.post("replay", {"action": "speed", "speed": 50})
    assert bad.status_code == 422, bad.text
    # Robot commands are refused with the reason.
    goal = replay.post("goal", {"x_m": 1.0, "y_m": 0.0})
    assert goal.status_code == 422 and "replay" in goal.json()["detail"], goal.text
    assert replay.post("teleop", {"forward_m_s": 0.05, "ttl_s": 0.3}).status_code == 202

    def refused() -> bool:
        events = replay.get("events").json()["events"]
        return any(e["kind"] == "refused" and "replay" in e["text"] for e in events)

    wait_for(refused, 5, "a 'refused' event for the teleop command")
    # A live robot has no replay controls.
    assert replay.http.get(f"{replay.url}/api/robots/nobody/replay").status_code == 404


@pytest.mark.browser
@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
def test_page_shows_the_replay_and_seek_jumps_the_pose(
    replay: Replay, walk_recording: Path
) -> None:
    from playwright.sync_api import sync_playwright

    from tests.browser.test_remote import ARGS, POLL_MS

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            posts: list[str] = []  # the page's replay commands, shown when a check fails
            page.on(
                "request",
                lambda r: (
                    posts.append(f"{time.monotonic():.2f} {r.post_data}")
                    if r.url.endswith("/replay") and r.method == "POST"
                    else None
                ),
            )
            page.goto(f"{replay.url}/?robot={replay.robot_id}")
            page.wait_for_function(
                "() => !document.getElementById('replay-bar').hidden", timeout=20_000,
                polling=POLL_MS,
            )  # fmt: skip
            assert "walk.mcap" in page.locator("#replay-file").inner_text()

            def shown_x() -> float:
                text = page.locator("#t-pose").inner_text()  # "x 0.12 m  y …"
                return float(text.split()[1])

            page.wait_for_function(
                "() => document.getElementById('t-pose').textContent.startsWith('x ')",
                timeout=20_000, polling=POLL_MS,
            )  # fmt: skip
            # The 4 s recording may be playing still, or have played out, while the page loaded:
            # pause it (a seek keeps a playing replay playing), then back to the start.
            if page.evaluate("() => window.hexapodReplay.status().playing"):
                page.locator("#replay-play").dispatch_event("click")
                wait_for(lambda: (s := replay.status()) is not None and not s["playing"], 10,
                         "paused before the seek to the start")  # fmt: skip
            seek_with_slider(page, 0.0)
            try:
                wait_for(lambda: abs(shown_x()) < 0.02, 30, "the page's pose at the start")
            except AssertionError as exc:
                raise AssertionError(
                    f"{exc}: the page shows {page.locator('#t-pose').inner_text()!r}, the replay "
                    f"is at {replay.status()}, the page's replay commands: {posts}"
                ) from None
            # A tenth of the speed (the page's speed control): 40 s, time to pause it even when
            # the software-rendered page is slow to show the pose.
            page.select_option("#replay-speed", "0.1")
            wait_for(lambda: (s := replay.status()) is not None and s["speed"] == 0.1, 10,
                     "speed 0.1")  # fmt: skip
            if not page.evaluate("() => window.hexapodReplay.status().playing"):
                page.locator("#replay-play").dispatch_event("click")
            wait_for(lambda: shown_x() > 0.02, 40, "the page to show the robot moving")
            status = replay.status()
            assert status is not None
            if status["playing"]:
                page.locator("#replay-play").dispatch_event("click")  # pause
                paused = wait_for(
                    lambda: (s := replay.status()) is not None and not s["playing"] and s, 10,
                    "paused",
                )  # fmt: skip
                assert float(paused["position_s"]) < 4.0, f"ran to the end: {posts}"
            else:
                print("the replay ended before the page showed it moving: pause not clicked")
            # Seek with the slider; the pose jumps to the recorded one each time.
            for position_s in (0.5, 3.5, 1.5):
                seek_with_slider(page, position_s)
                expected = _recorded_x(walk_recording, position_s)
                try:
                    wait_for(
                        lambda expected=expected: abs(shown_x() - expected) < 0.015, 30,
                        f"the page's pose at x = {expected:.3f} after a seek to {position_s} s",
                    )  # fmt: skip
                except AssertionError:
                    print(f"page x {shown_x()}, bus x {_x(replay)}, {replay.status()}", posts)
                    raise
        finally:
            browser.close()
