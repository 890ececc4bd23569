"""Off-localhost in real Chromium: the page asks for the token when refused (401), and works
after the URL gave it once (then from the cookie); the 3D view comes through the server's relay
behind the same token and draws the robot."""

from __future__ import annotations

import shutil
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from hexapod.server.view3d_proxy import CLIENT_PATH
from tests.browser.blocking import block_other_ports
from tests.browser.test_kiosk import robot_extent
from tests.browser.test_remote import ARGS, CHROMIUM, POLL_MS
from tests.processes import Stack, running_stack

pytestmark = [
    pytest.mark.timeout(300),
    pytest.mark.browser,
    pytest.mark.processes,
    pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed"),
]


@pytest.fixture(scope="module")
def stack(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Stack]:
    with running_stack(Path(tmp_path_factory.mktemp("logs")), token="fair-2026") as started:
        yield started


def test_the_page_asks_for_the_token_and_works_with_it(stack: Stack) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            context = browser.new_context()
            block_other_ports(context, stack.http_port)
            page = context.new_page()
            asked: list[str] = []

            def answer(dialog: object) -> None:
                asked.append(dialog.message)  # type: ignore[attr-defined]
                dialog.accept("fair-2026")  # type: ignore[attr-defined]

            page.on("dialog", answer)
            page.goto(stack.url + "/")
            page.wait_for_function(
                "window.hexapod && window.hexapod.state !== null",
                timeout=40_000,
                polling=POLL_MS,
            )
            assert asked and "access token" in asked[0]
            assert "token=fair-2026" in page.url
            cookies = {c["name"]: c["value"] for c in context.cookies()}
            assert cookies.get("hexapod_token") == "fair-2026"
            # The 3D view: relayed through the page's own port (the others are blocked here),
            # its WebSocket behind the cookie; the robot's standing legs show up in it.
            view = page.locator("#view3d")
            assert (view.get_attribute("src") or "").startswith(CLIENT_PATH)
            deadline = time.monotonic() + 90.0
            extent = 0.0
            while extent == 0.0 and time.monotonic() < deadline:
                extent = robot_extent(view.screenshot(timeout=60_000))
            assert extent > 0.0, "the relayed 3D view drew no robot in 90 s"
        finally:
            browser.close()
