"""Command-line options of the server (light: importing this does not import the web stack)."""

from __future__ import annotations

import argparse

from robot_core.bus.session import add_endpoint_arguments

DEFAULT_HTTP_PORT = 8000
DEFAULT_VISER_PORT = 8080


def add_server_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``hexapod server`` / ``python -m hexapod.server``."""
    parser.add_argument(
        "--host", default="127.0.0.1", help="HTTP and 3D-view address; 0.0.0.0 to serve a LAN"
    )
    parser.add_argument("--port", type=int, default=DEFAULT_HTTP_PORT, help="HTTP port")
    parser.add_argument("--viser-port", type=int, default=DEFAULT_VISER_PORT, help="3D view port")
    parser.add_argument(
        "--config", default=None, metavar="FILE.toml", help="robot config (limits, geometry)"
    )
    parser.add_argument(
        "--token",
        default=None,
        help="access token off-localhost (default: made up and printed at start)",
    )
    parser.add_argument(
        "--public-view",
        action="store_true",
        help="off-localhost: watching needs no token (control still does)",
    )
    parser.add_argument(
        "--no-attract",
        action="store_true",
        help="no attract mode (the fair scene's show when nobody drives; docs/fair.md)",
    )
    add_endpoint_arguments(parser)
