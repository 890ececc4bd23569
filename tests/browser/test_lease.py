"""The control lease in real Chromium (issue 15): two pages, one takes control, the other
sees the holder's name and cannot drive (a 409 toast), and the watcher's e-stop stops the
robot and ends the lease."""

from __future__ import annotations

import shutil
import time
from collections.abc import Iterator
from typing import TYPE_CHECKING

import pytest

from tests.browser.blocking import block_other_ports
from tests.browser.test_remote import ARGS, CHROMIUM, POLL_MS
from tests.processes import Stack, running_stack, wait_for

if TYPE_CHECKING:
    from playwright.sync_api import Browser, Page

pytestmark = [
    pytest.mark.timeout(300),
    pytest.mark.browser,
    pytest.mark.processes,
    pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed"),
]


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(tmp_path_factory.mktemp("logs")) as started:
        yield started


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        launched = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            yield launched
        finally:
            launched.close()


def _open(browser: Browser, stack: Stack, name: str) -> Page:
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    # The embedded 3D view (another port) is not under test: blocked to spare the CPU.
    block_other_ports(context, stack.http_port)
    context.add_init_script(f"localStorage.setItem('hexapod.clientName', {name!r})")
    page = context.new_page()
    page.goto(stack.url + "/")
    _wait_js(page, "window.hexapod && window.hexapod.state !== null", 30_000)
    _wait_js(page, "window.hexapod.lease && window.hexapod.lease.view !== null", 10_000)
    return page


def _wait_js(page: Page, expression: str, timeout_ms: int = 15_000) -> None:
    deadline = time.monotonic() + timeout_ms / 1000
    while not page.evaluate(f"() => !!({expression})"):
        if time.monotonic() > deadline:
            seen = page.evaluate(
                "window.hexapod && [window.hexapod.toasts.slice(-5), window.hexapod.lease.view]"
            )
            raise AssertionError(f"timed out on {expression}; toasts, lease: {seen}")
        page.wait_for_timeout(POLL_MS)


def _holder_text(page: Page) -> str:
    return str(page.evaluate("document.getElementById('lease-holder').textContent"))


def test_one_page_takes_control_the_other_watches_and_its_estop_stops_the_robot(
    stack: Stack, browser: Browser
) -> None:
    booth = _open(browser, stack, "booth laptop")
    phone = _open(browser, stack, "visitor phone")
    try:
        booth.locator("#lease-take").dispatch_event("click")
        _wait_js(booth, "document.body.classList.contains('in-control')")
        _wait_js(phone, "document.body.classList.contains('watching')")
        assert _holder_text(phone) == "booth laptop has control"
        assert _holder_text(booth) == "you (booth laptop) have control"

        # The watcher presses R1 (mode 6): refused, a toast names the holder, no mode change.
        phone.locator(".mode[data-button=R1]").dispatch_event("click")
        _wait_js(phone, "window.hexapod.toasts.some(t => t.text.includes('409'))")
        toast = [t["text"] for t in phone.evaluate("window.hexapod.toasts") if "409" in t["text"]]
        assert "'booth laptop' has control" in toast[-1], toast
        time.sleep(0.5)
        assert stack.state()["mode"] != 6

        # Control: the holder's press goes through.
        booth.locator(".mode[data-button=R1]").dispatch_event("click")
        wait_for(
            lambda: stack.state()["mode"] == 6,
            10.0,
            f"mode 6 from the holder; {booth.evaluate('window.hexapod.toasts')}",
        )

        # The watcher's e-stop stops the robot and ends the lease.
        phone.locator("#estop").dispatch_event("click")
        try:
            wait_for(lambda: stack.state()["estop"], 30.0, "the watcher's e-stop")
        except AssertionError as exc:
            toasts = phone.evaluate("window.hexapod.toasts.slice(-5)")
            state = stack.state() or {}
            seen = {k: state.get(k) for k in ("stamp_s", "seq", "mode", "mode_status", "estop")}
            message = f"{exc}; the watcher's toasts {toasts}; the state {seen}"
            raise AssertionError(message) from None
        _wait_js(
            booth, "document.getElementById('lease-holder').textContent === 'nobody has control'"
        )
    finally:
        booth.context.close()
        phone.context.close()
