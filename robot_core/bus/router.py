"""``hexapod router``: a Zenoh session in router mode that relays between robots and consoles.

zenohd (Zenoh's own router binary) is not installable from PyPI or Debian; eclipse-zenoh's
Python API runs a router as an ordinary session with ``mode: "router"`` (the way rmw_zenoh's
``rmw_zenohd`` does). It has no zenohd plugins (no REST on :8000, no storage). It listens on
the configured endpoints (default ``tcp/0.0.0.0:7447``), may connect to other routers
(``--connect tcp/<other-router>:7447``; router-to-router across sites) and logs robots coming
online and going offline (their liveliness tokens) and the peers/routers it is linked to.

Clients and peers connect to it (``hexapod core --mode client --connect tcp/<router>:7447``,
the same for ``hexapod server``); see docs/deploy.md. SIGINT/SIGTERM close the session in
``finally`` (a callback subscriber left open would keep the process alive).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
import threading
from collections.abc import Sequence
from pathlib import Path

import zenoh

from robot_core import keys
from robot_core.bus.session import (
    DEFAULT_PORT,
    Endpoints,
    SessionMode,
    add_zenoh_config_arguments,
    open_session,
    zenoh_config,
)

log = logging.getLogger(__name__)

DEFAULT_ROUTER_ENDPOINT = f"tcp/0.0.0.0:{DEFAULT_PORT}"
LINKS_LOG_PERIOD_S = 1.0


def add_router_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``hexapod router``."""
    parser.add_argument(
        "--listen",
        action="append",
        default=None,
        metavar="ENDPOINT",
        help=f"endpoint to listen on (repeatable; default {DEFAULT_ROUTER_ENDPOINT})",
    )
    parser.add_argument(
        "--connect",
        action="append",
        default=None,
        metavar="ENDPOINT",
        help="another router to connect to, e.g. tcp/10.0.0.2:7447 (repeatable)",
    )
    add_zenoh_config_arguments(parser, modes=(SessionMode.ROUTER,))


def router_endpoints(args: argparse.Namespace) -> Endpoints:
    """The router's endpoints from the command line (the config file's when it names them)."""
    file_name: str | None = args.zenoh_config
    connect: Sequence[str] = args.connect or ()
    listen: Sequence[str] | None = args.listen
    if listen is None and file_name is None:
        listen = (DEFAULT_ROUTER_ENDPOINT,)
    return Endpoints(
        connect=tuple(connect),
        listen=tuple(listen or ()),
        mode=SessionMode.ROUTER,
        config_file=None if file_name is None else Path(file_name),
    )


class RouterWatch:
    """Logs robots' liveliness and the router's links; ``close`` undeclares what it declared."""

    def __init__(self, session: zenoh.Session) -> None:
        self._session = session
        self._links: tuple[set[str], set[str]] = (set(), set())
        self._subscriber = session.liveliness().declare_subscriber(
            keys.liveliness_all(), self._on_liveliness, history=True
        )

    def _on_liveliness(self, sample: zenoh.Sample) -> None:
        try:
            robot_id = keys.robot_id_from_key(str(sample.key_expr))
        except ValueError:
            return
        online = sample.kind == zenoh.SampleKind.PUT
        log.info("robot %s %s", robot_id, "online" if online else "offline")

    def log_links(self) -> None:
        """Log the peers and routers linked to this router when they changed."""
        info = self._session.info
        links = ({str(z) for z in info.peers_zid()}, {str(z) for z in info.routers_zid()})
        if links != self._links:
            log.info("links: %d peer(s), %d other router(s)", len(links[0]), len(links[1]))
            self._links = links

    def close(self) -> None:
        try:
            self._subscriber.undeclare()
        except (zenoh.ZError, RuntimeError) as exc:
            log.debug("undeclare failed: %s", exc)


def run(args: argparse.Namespace, stop: threading.Event | None = None) -> int:
    """Run the router until SIGINT/SIGTERM (or ``stop``); returns the exit code."""
    from robot_core.bus.node import install_stop_signals

    if stop is None:
        stop = threading.Event()
        install_stop_signals(stop)
    try:
        endpoints = router_endpoints(args)
        session = open_session(endpoints)
    except (ValueError, zenoh.ZError) as exc:
        log.error("%s", exc)
        return 2
    watch: RouterWatch | None = None
    try:
        watch = RouterWatch(session)
        listen = json.loads(zenoh_config(endpoints).get_json("listen/endpoints"))
        log.info("router %s listening on %s", session.info.zid(), ", ".join(listen) or "-")
        while not stop.wait(LINKS_LOG_PERIOD_S):
            watch.log_links()
    finally:
        if watch is not None:
            watch.close()
        session.close()
        log.info("router stopped")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hexapod router", description=__doc__)
    add_router_arguments(parser)
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s"
    )
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
