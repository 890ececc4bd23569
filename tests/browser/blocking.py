"""Keep a test page on the console's own port."""

from __future__ import annotations

import re
from typing import Any


def block_other_ports(target: Any, port: int) -> None:
    """Abort every request of ``target`` (a Playwright context or page) that is not to the
    console's own ``port``: the embedded 3D view (another port) is not under test, and is
    blocked to spare the CPU.

    A regex, not a Python predicate: Playwright matches a regex in its driver, so the page's
    own requests never wait on this process. With a predicate every request of the page went
    through a route callback of the sync API, served only while the test called into
    Playwright: an e-stop posted while the test polled the REST API waited for the poll to
    time out (30 s)."""
    target.route(re.compile(rf"^(?!https?://[^/]*:{port}/)"), lambda route: route.abort())
