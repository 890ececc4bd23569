"""Attract mode in real Chromium (issue 15): in the fair scene, after the idle time (short
here) the robot performs on its own and the kiosk view shows the caption; an operator who
takes control on the operator page ends it at once and the robot stops."""

from __future__ import annotations

import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from tests.browser.blocking import block_other_ports
from tests.browser.test_remote import ARGS, CHROMIUM, POLL_MS
from tests.processes import Stack, running_stack, wait_for

pytestmark = [
    pytest.mark.timeout(300),
    pytest.mark.browser,
    pytest.mark.processes,
    pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed"),
]

IDLE_S = 6.0


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    config = tmp_path_factory.mktemp("config") / "robot.toml"
    config.write_text(f"[attract]\nidle_s = {IDLE_S}\n")
    with running_stack(
        tmp_path_factory.mktemp("logs"), scene="fair", config=Path(config)
    ) as started:
        yield started


def _attract(stack: Stack) -> dict[str, Any]:
    status = stack.get_json(f"/api/robots/{stack.robot_id}/attract")
    assert isinstance(status, dict), status
    return status


def test_attract_starts_when_idle_and_ends_when_someone_takes_control(stack: Stack) -> None:
    from playwright.sync_api import sync_playwright

    # the control: a command restarts the idle clock, so it does not start before IDLE_S
    assert stack.request("POST", f"/api/robots/{stack.robot_id}/mode", {"mode": 1})[0] == 202
    commanded = time.monotonic()
    early = _attract(stack)
    assert not early["active"] and early["idle_for_s"] < IDLE_S, early
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            context = browser.new_context(viewport={"width": 1280, "height": 800})
            # the 3D view (another port) is not under test here: blocked to spare the CPU
            block_other_ports(context, stack.http_port)
            kiosk = context.new_page()
            kiosk.goto(stack.url + "/view")
            kiosk.wait_for_function(
                "window.hexapod && window.hexapod.caption !== null",
                timeout=60_000,
                polling=POLL_MS,
            )
            started_after_s = time.monotonic() - commanded
            assert started_after_s >= IDLE_S - 0.5, started_after_s
            status = _attract(stack)
            assert status["active"] and status["act"] == "patrol", status
            caption = kiosk.locator("#k-caption")
            assert caption.is_visible() and "Patrol" in caption.inner_text()
            # the robot is performing: mode 5 with a goal of the patrol
            wait_for(lambda: (stack.state() or {}).get("mode") == 5, 20.0, "the patrol in mode 5")

            booth = context.new_page()
            booth.add_init_script("localStorage.setItem('hexapod.clientName', 'booth laptop')")
            booth.goto(stack.url + "/")
            booth.wait_for_function(
                "window.hexapod && window.hexapod.lease && window.hexapod.lease.view !== null",
                timeout=30_000,
                polling=POLL_MS,
            )
            assert _attract(stack)["active"], "a page that only watches does not end it"
            booth.locator("#lease-take").dispatch_event("click", timeout=90_000)

            def holder() -> str | None:
                lease = stack.get_json(f"/api/robots/{stack.robot_id}/lease") or {}
                return lease.get("holder_name")

            # a page starved by a loaded machine may take a while to send the click
            wait_for(lambda: holder() == "booth laptop", 60.0, "the booth to take control", 0.05)
            granted = time.monotonic()
            stopped = wait_for(
                lambda: (s := _attract(stack)) and not s["active"] and s, 5.0, "attract to end"
            )
            assert time.monotonic() - granted < 1.0, "attract did not end at once"
            assert "lease" in stopped["last_stop"], stopped
            kiosk.wait_for_function(
                "window.hexapod.caption === null", timeout=10_000, polling=POLL_MS
            )

            # the robot stops: no goal and a zero command
            def still() -> bool:
                state = stack.state() or {}
                nav = stack.get_json(f"/api/robots/{stack.robot_id}/nav") or {}
                return (
                    nav.get("goal_xy_m") is None
                    and state.get("command", {}).get("forward_m_s", 1.0) == 0.0
                )

            wait_for(still, 10.0, "the robot to stop after the operator took control")
            # and it stays off while the operator holds the lease, and for IDLE_S after it
            # ends (a page starved by a loaded machine may miss heartbeats and lose it)
            time.sleep(IDLE_S - 1.0)
            held = _attract(stack)
            assert not held["active"], held
            assert held["waiting_because"] in (
                "an operator has control",
                "somebody used the robot recently",
            ), held
        finally:
            browser.close()
