"""``hexapod demo --robots N``: N robot-cores, a Zenoh router and one console server.

With more than one robot the demo runs the fleet set-up of docs/deploy.md on loopback: a
router (``python -m robot_core.bus.router``) listens on the demo's Zenoh port, every
robot-core (ids ``<base>-1`` … ``<base>-N``) and the server connect to it as Zenoh clients.
Each robot has its own simulated world, unless ``--shared-world``: then one ``hexapod world``
process (:mod:`hexapod.shared_world`) runs every robot-core in one PyBullet world, where they
see each other as obstacles.
"""

from __future__ import annotations

import argparse
import sys

MAX_ROBOTS = 20
DEFAULT_BASE_ID = "robot"

Command = tuple[str, list[str]]
"""A part's name and its command line."""


def robot_ids(count: int, base: str | None) -> list[str]:
    """The ids of a demo fleet: ``base-1`` … ``base-count`` (``base`` alone for one robot)."""
    if not 1 <= count <= MAX_ROBOTS:
        raise ValueError(f"--robots must be 1..{MAX_ROBOTS}, not {count}")
    if count == 1 and base:
        return [base]
    prefix = base or DEFAULT_BASE_ID
    return [f"{prefix}-{i}" for i in range(1, count + 1)]


def fleet_commands(args: argparse.Namespace) -> list[Command]:
    """The router, robot-core and server command lines of ``hexapod demo --robots N``."""
    endpoint = f"tcp/127.0.0.1:{args.zenoh_port}"
    client = ["--mode", "client", "--connect", endpoint]
    common = [*(["--config", args.config] if args.config else [])]
    commands: list[Command] = [
        ("router", [sys.executable, "-m", "robot_core.bus.router", "--listen", endpoint])
    ]
    ids = robot_ids(args.robots, args.robot_id)
    if getattr(args, "shared_world", False):
        commands.append(("world", world_command(args, ids, [*client, *common])))
        ids = []
    for index, robot_id in enumerate(ids):
        core = [
            sys.executable, "-m", "robot_core.bus.node", *client, "--robot-id", robot_id,
            "--hardware", args.hardware, "--scene", args.scene, "--seed", str(index), *common,
            *(["--ideal-sensors"] if getattr(args, "ideal_sensors", False) else []),
            *(["--no-camera"] if getattr(args, "no_camera", False) else []),
        ]  # fmt: skip
        commands.append((f"robot-core {robot_id}", core))
    server = [
        sys.executable, "-m", "hexapod.server", *client, "--host", args.host,
        "--port", str(args.port), "--viser-port", str(args.viser_port), *common,
    ]  # fmt: skip
    commands.append(("server", server))
    return commands


def world_command(args: argparse.Namespace, ids: list[str], options: list[str]) -> list[str]:
    """The ``hexapod world`` command line of ``--shared-world`` (sim hardware only)."""
    if args.hardware != "sim":
        raise ValueError(f"--shared-world needs --hardware sim, not {args.hardware!r}")
    return [
        sys.executable, "-m", "hexapod.shared_world", "--robot-ids", ",".join(ids),
        "--scene", args.scene, "--seed", "0", *options,
        *(["--ideal-sensors"] if getattr(args, "ideal_sensors", False) else []),
        *(["--no-camera"] if getattr(args, "no_camera", False) else []),
    ]  # fmt: skip
