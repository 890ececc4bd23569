"""``hexapod demo --robots N``: N robot-cores, a Zenoh router and one console server.

With more than one robot the demo runs the fleet set-up of docs/deploy.md on loopback: a
router (``python -m robot_core.bus.router``) listens on the demo's Zenoh port, every
robot-core (ids ``<base>-1`` … ``<base>-N``) and the server connect to it as Zenoh clients.
Each robot has its own simulated world (a shared world, where robots see each other as
obstacles, is not built: the sim holds one robot per PyBullet world).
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
    for index, robot_id in enumerate(robot_ids(args.robots, args.robot_id)):
        core = [
            sys.executable, "-m", "robot_core.bus.node", *client, "--robot-id", robot_id,
            "--hardware", args.hardware, "--scene", args.scene, "--seed", str(index), *common,
            *(["--ideal-sensors"] if getattr(args, "ideal_sensors", False) else []),
        ]  # fmt: skip
        commands.append((f"robot-core {robot_id}", core))
    server = [
        sys.executable, "-m", "server", *client, "--host", args.host,
        "--port", str(args.port), "--viser-port", str(args.viser_port), *common,
    ]  # fmt: skip
    commands.append(("server", server))
    return commands
