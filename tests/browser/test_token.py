"""Off-localhost in real Chromium: the page asks for the token when refused (401), and works
after the URL gave it once (then from the cookie)."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.browser.blocking import block_other_ports
from tests.browser.test_remote import ARGS, CHROMIUM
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
                "window.hexapod && window.hexapod.state !== null", timeout=40_000
            )
            assert asked and "access token" in asked[0]
            assert "token=fair-2026" in page.url
            cookies = {c["name"]: c["value"] for c in context.cookies()}
            assert cookies.get("hexapod_token") == "fair-2026"
        finally:
            browser.close()
