"""Zenoh sessions of the project: peer mode, no multicast scouting, explicit endpoints.

Loopback has no multicast, so two default Zenoh peers on one machine never find each other.
Every process therefore names its endpoints: robot-core *listens* (by default on
``tcp/127.0.0.1:7447``) and consoles *connect* to it. On two machines robot-core listens on the
robot's address (``--listen tcp/0.0.0.0:7447``) and the console connects to it; with a zenohd
router for a fleet every process connects to the router.
"""

from __future__ import annotations

import argparse
import json
import logging
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import zenoh

log = logging.getLogger(__name__)

DEFAULT_PORT = 7447
DEFAULT_ENDPOINT = f"tcp/127.0.0.1:{DEFAULT_PORT}"


@dataclass(frozen=True)
class Endpoints:
    """Where a session listens and which peers (or router) it connects to."""

    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for endpoint in (*self.connect, *self.listen):
            proto, sep, address = endpoint.partition("/")
            if not sep or not proto or ":" not in address:
                raise ValueError(
                    f"endpoint {endpoint!r} must look like 'tcp/<host>:<port>' "
                    "(e.g. tcp/127.0.0.1:7447)"
                )

    @classmethod
    def robot_default(cls) -> Endpoints:
        """robot-core on its own: listen on the loopback default endpoint."""
        return cls(listen=(DEFAULT_ENDPOINT,))

    @classmethod
    def console_default(cls) -> Endpoints:
        """A console on the robot's machine: connect to the loopback default endpoint."""
        return cls(connect=(DEFAULT_ENDPOINT,))


def add_endpoint_arguments(parser: argparse.ArgumentParser) -> None:
    """``--connect`` and ``--listen`` (each repeatable) on ``parser``."""
    parser.add_argument(
        "--connect",
        action="append",
        default=None,
        metavar="ENDPOINT",
        help="Zenoh endpoint to connect to, e.g. tcp/192.168.1.20:7447 (repeatable)",
    )
    parser.add_argument(
        "--listen",
        action="append",
        default=None,
        metavar="ENDPOINT",
        help="Zenoh endpoint to listen on, e.g. tcp/0.0.0.0:7447 (repeatable)",
    )


def endpoints_from_args(args: argparse.Namespace, default: Endpoints) -> Endpoints:
    """The endpoints named on the command line, or ``default`` when none are."""
    connect: Sequence[str] | None = args.connect
    listen: Sequence[str] | None = args.listen
    if connect is None and listen is None:
        return default
    return Endpoints(connect=tuple(connect or ()), listen=tuple(listen or ()))


def zenoh_config(endpoints: Endpoints) -> zenoh.Config:
    """A peer-mode Zenoh config with multicast scouting off and the given endpoints.

    Connections that drop are retried every 0.25–1 s, so a restarted peer is found again
    within about a second.
    """
    config = zenoh.Config()
    config.insert_json5("mode", json.dumps("peer"))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("connect/endpoints", json.dumps(list(endpoints.connect)))
    config.insert_json5("listen/endpoints", json.dumps(list(endpoints.listen)))
    config.insert_json5(
        "connect/retry",
        json.dumps({"period_init_ms": 250, "period_max_ms": 1000, "period_increase_factor": 2}),
    )
    return config


def open_session(endpoints: Endpoints) -> zenoh.Session:
    """Open a Zenoh session; the caller closes it in ``finally``."""
    zenoh.try_init_log_from_env()
    log.info(
        "zenoh peer: listen %s, connect %s",
        ", ".join(endpoints.listen) or "-",
        ", ".join(endpoints.connect) or "-",
    )
    return zenoh.open(zenoh_config(endpoints))


class Undeclarable(Protocol):
    """A Zenoh entity: publisher, subscriber, liveliness token."""

    def undeclare(self) -> None: ...


def undeclare_all(entities: Iterable[Undeclarable]) -> None:
    """Undeclare each entity; one that fails (its session already closed) is only logged."""
    for entity in entities:
        try:
            entity.undeclare()
        except (zenoh.ZError, RuntimeError) as exc:  # closed session, or in use by a callback
            log.debug("undeclare failed: %s", exc)
