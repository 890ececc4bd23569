"""Zenoh sessions of the project: peer mode, no multicast scouting, explicit endpoints.

Loopback has no multicast, so two default Zenoh peers on one machine never find each other.
Every process therefore names its endpoints: robot-core *listens* (by default on
``tcp/127.0.0.1:7447``) and consoles *connect* to it. On two machines robot-core listens on the
robot's address (``--listen tcp/0.0.0.0:7447``) and the console connects to it; with a zenohd
router for a fleet every process connects to the router.

For a fleet (docs/deploy.md) a process can also be a Zenoh *client* of a router
(``--mode client --connect tcp/<router>:7447``) and take a Zenoh config file
(``--zenoh-config FILE.json5``, e.g. one of ``deploy/zenoh/``): the file is the base, the
command line's mode and endpoints replace the file's. ``hexapod router``
(:mod:`robot_core.bus.router`) is a session in router mode.
"""

from __future__ import annotations

import argparse
import json
import logging
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Protocol

import zenoh

log = logging.getLogger(__name__)

DEFAULT_PORT = 7447
DEFAULT_ENDPOINT = f"tcp/127.0.0.1:{DEFAULT_PORT}"


class SessionMode(StrEnum):
    """Zenoh's session modes: peers talk directly, clients only through a router, routers
    relay for everyone connected to them."""

    PEER = "peer"
    CLIENT = "client"
    ROUTER = "router"


@dataclass(frozen=True)
class Endpoints:
    """Where a session listens, which peers (or router) it connects to, in which mode, and
    the Zenoh config file it starts from (None: the project's peer defaults)."""

    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()
    mode: SessionMode | None = None
    """None: the config file's mode, else peer."""
    config_file: Path | None = None

    def __post_init__(self) -> None:
        if self.config_file is not None and not self.config_file.is_file():
            raise ValueError(f"--zenoh-config {str(self.config_file)!r}: no such file")
        if self.mode is SessionMode.CLIENT and not self.connect and self.config_file is None:
            raise ValueError(
                "--mode client needs a router to connect to: --connect tcp/<router>:7447 "
                "(or a --zenoh-config file with connect/endpoints)"
            )
        if self.mode is SessionMode.ROUTER and not self.listen and self.config_file is None:
            raise ValueError("a router needs an endpoint to listen on: --listen tcp/<host>:<port>")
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
    add_zenoh_config_arguments(parser, modes=(SessionMode.PEER, SessionMode.CLIENT))


def add_zenoh_config_arguments(
    parser: argparse.ArgumentParser, modes: Sequence[SessionMode]
) -> None:
    """``--zenoh-config FILE.json5`` and (when ``modes`` has several) ``--mode``."""
    parser.add_argument(
        "--zenoh-config",
        default=None,
        metavar="FILE.json5",
        help="Zenoh config file to start from; --mode, --connect and --listen replace its values",
    )
    if len(modes) > 1:
        parser.add_argument(
            "--mode",
            choices=[m.value for m in modes],
            default=None,
            help="Zenoh session mode (default: the config file's, else peer); "
            "client: only through a router (--connect tcp/<router>:7447)",
        )


def endpoints_from_args(args: argparse.Namespace, default: Endpoints) -> Endpoints:
    """The endpoints named on the command line, or ``default`` when none are (and no
    ``--zenoh-config`` file names them instead)."""
    connect: Sequence[str] | None = args.connect
    listen: Sequence[str] | None = args.listen
    file_name: str | None = getattr(args, "zenoh_config", None)
    mode_name: str | None = getattr(args, "mode", None)
    config_file = Path(file_name) if file_name else None
    mode = SessionMode(mode_name) if mode_name else default.mode
    if connect is None and listen is None:
        if config_file is None and mode in (None, SessionMode.PEER):
            return default
        if config_file is None and mode is SessionMode.CLIENT:
            return Endpoints(mode=mode)  # raises: a client needs --connect
        if config_file is None:
            return Endpoints(connect=default.connect, listen=default.listen, mode=mode)
        return Endpoints(mode=mode, config_file=config_file)
    return Endpoints(
        connect=tuple(connect or ()),
        listen=tuple(listen or ()),
        mode=mode,
        config_file=config_file,
    )


def zenoh_config(endpoints: Endpoints) -> zenoh.Config:
    """The session's Zenoh config.

    Without a config file: peer mode (or ``endpoints.mode``), multicast scouting off, the
    given endpoints, and connections that drop retried every 0.25–1 s (a restarted peer or
    router is found again within about a second). With a file: the file, with the mode and
    the endpoints of ``endpoints`` put over it where they are given.
    """
    if endpoints.config_file is not None:
        try:
            config = zenoh.Config.from_file(str(endpoints.config_file))
        except (zenoh.ZError, ValueError) as exc:
            raise ValueError(f"--zenoh-config {str(endpoints.config_file)!r}: {exc}") from exc
        if endpoints.mode is not None:
            config.insert_json5("mode", json.dumps(endpoints.mode.value))
        if endpoints.connect:
            config.insert_json5("connect/endpoints", json.dumps(list(endpoints.connect)))
        if endpoints.listen:
            config.insert_json5("listen/endpoints", json.dumps(list(endpoints.listen)))
        return config
    config = zenoh.Config()
    config.insert_json5("mode", json.dumps((endpoints.mode or SessionMode.PEER).value))
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("connect/endpoints", json.dumps(list(endpoints.connect)))
    config.insert_json5("listen/endpoints", json.dumps(list(endpoints.listen)))
    # A lost peer is retried every 250 ms, not backed off: a supervised robot-core comes back
    # ~1 s after a crash and the console sees it at once (with 250 ms doubling to 1 s, 1.8 s
    # after the kill instead of 1.1–1.3 s, measured). A connect attempt to a closed loopback
    # or LAN port costs nothing.
    config.insert_json5(
        "connect/retry",
        json.dumps({"period_init_ms": 250, "period_max_ms": 250, "period_increase_factor": 1}),
    )
    if endpoints.mode is SessionMode.CLIENT:
        # A client cannot exist without its router: wait for it (a robot started before the
        # router, or the demo's router still starting) instead of failing at once.
        config.insert_json5("connect/timeout_ms", "-1")
    return config


def open_session(endpoints: Endpoints) -> zenoh.Session:
    """Open a Zenoh session; the caller closes it in ``finally``."""
    zenoh.try_init_log_from_env()
    config = zenoh_config(endpoints)
    log.info(
        "zenoh %s%s: listen %s, connect %s",
        json.loads(config.get_json("mode")),
        f" ({endpoints.config_file})" if endpoints.config_file else "",
        ", ".join(endpoints.listen) or "-",
        ", ".join(endpoints.connect) or "-",
    )
    if json.loads(config.get_json("mode")) == SessionMode.CLIENT.value:
        log.info("zenoh client: waiting until a router answers")
    return zenoh.open(config)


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
