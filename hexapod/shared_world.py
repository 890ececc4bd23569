"""``hexapod world``: several robot-cores in ONE simulated world, each its own robot on the bus.

``hexapod demo --robots N --shared-world`` runs this process instead of N ``hexapod core``s: one
:class:`sim.shared.SharedWorld` (one PyBullet client, one scene) holds every robot's body, and
each robot has what a ``hexapod core`` has — its own config and id, its own
:class:`~robot_core.runtime.core.RobotCore` behind its own hardware interface
(:class:`sim.shared.SharedSimRobot`), its own 40 Hz control loop on its own thread and its own
:class:`~robot_core.bus.node.RobotNode` (keys ``hexapod/<id>/…``, liveliness token). The console
cannot tell them from robots in separate processes. Because they share the world, each robot's
depth camera sees the others and their contacts are real; the world steps in lockstep, at the
pace of the slowest loop (:mod:`sim.shared`).

Why one process rather than a sim process serving each robot-core's hardware over the bus: the
sim already runs in robot-core's process, stepped in lockstep with the control loop
(docs/architecture.md); keeping it so needs no hardware-over-the-bus protocol (joint commands
and 77 kB depth frames each tick through Zenoh) and keeps the world deterministic for a test.
The cost: the robots share one Python process (one GIL) — measured in docs/deploy.md.

This module joins the simulator and robot-core's runtime, as the scenarios do; neither of them
imports the other (the layer rules stay as they are).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
import threading
from typing import TYPE_CHECKING

from robot_core.bus.session import add_endpoint_arguments
from robot_core.config import (
    RobotConfig,
    WorkersConfig,
    load_config,
    with_ideal_sensors,
)
from robot_core.options import add_sensor_and_worker_arguments

if TYPE_CHECKING:  # the simulator and the runtime are imported only when the world runs
    import zenoh

    from robot_core.bus.node import RobotNode
    from robot_core.runtime.core import RobotCore
    from robot_core.runtime.loop import ControlLoop

DEFAULT_SPACING_M = 0.8
"""Sideways gap (m) between the robots' starts (``sim.start_poses.DEFAULT_SPACING_M``)."""

log = logging.getLogger(__name__)

JOIN_TIMEOUT_S = 5.0
"""How long the stop waits for each robot's loop thread."""


def add_world_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``hexapod world`` (shared with the launcher's CLI)."""
    parser.add_argument(
        "--robot-ids",
        required=True,
        help="comma-separated robot ids, one robot each (e.g. robot-1,robot-2,robot-3)",
    )
    parser.add_argument("--config", default=None, metavar="FILE.toml", help="robot config")
    parser.add_argument("--scene", default="room", help="sim scene")
    parser.add_argument("--seed", type=int, default=None, help="sim seed (robot k gets seed + k)")
    parser.add_argument(
        "--spacing-m",
        type=float,
        default=DEFAULT_SPACING_M,
        help=f"sideways gap between the robots' starts (default {DEFAULT_SPACING_M} m; the "
        "first at the origin, the others alternately left and right, all facing +x)",
    )
    add_sensor_and_worker_arguments(parser)
    add_endpoint_arguments(parser)


def parse_robot_ids(text: str) -> list[str]:
    """The ids of ``--robot-ids``: non-empty, distinct (``ValueError`` naming the problem)."""
    ids = [part.strip() for part in text.split(",")]
    if not ids or any(not i for i in ids):
        raise ValueError(f"--robot-ids needs comma-separated non-empty ids, not {text!r}")
    twice = sorted({i for i in ids if ids.count(i) > 1})
    if twice:
        raise ValueError(f"--robot-ids names {', '.join(twice)} more than once")
    return ids


def robot_configs(args: argparse.Namespace) -> list[RobotConfig]:
    """One config per robot id: the file's (or the defaults), its id and the run's options."""
    base = load_config(args.config)
    if args.ideal_sensors:
        base = with_ideal_sensors(base)
    workers = WorkersConfig(mapping=args.mapping_worker, planning=args.planning_worker)
    base = dataclasses.replace(base, workers=workers)
    return [dataclasses.replace(base, robot_id=i) for i in parse_robot_ids(args.robot_ids)]


@dataclasses.dataclass
class HostedRobot:
    """One robot of the world: its core, loop, bus node and loop thread."""

    core: RobotCore
    loop: ControlLoop
    node: RobotNode | None = None
    thread: threading.Thread | None = None


def run(args: argparse.Namespace) -> int:
    """Run every robot of the shared world until SIGINT/SIGTERM; returns the exit code."""
    from hexapod.sim.backend import sim_plugins
    from hexapod.sim.shared import SharedWorld
    from hexapod.sim.start_poses import row_starts
    from robot_core.bus.node import install_stop_signals, log_timing
    from robot_core.bus.session import Endpoints, endpoints_from_args, open_session
    from robot_core.errors import HexapodError
    from robot_core.runtime.core import RobotCore
    from robot_core.runtime.loop import ControlLoop

    stop = threading.Event()
    install_stop_signals(stop)
    try:
        configs = robot_configs(args)
        starts = row_starts(len(configs), args.spacing_m)
        endpoints = endpoints_from_args(args, Endpoints.robot_default())
        world = SharedWorld(configs[0], args.scene)
    except (HexapodError, ValueError) as exc:
        log.error("%s", exc)
        return 2
    robots: list[HostedRobot] = []
    session: zenoh.Session | None = None
    loop_died = False
    try:
        for k, (config, start) in enumerate(zip(configs, starts, strict=True)):
            seed = None if args.seed is None else args.seed + k
            plugins = sim_plugins(config, camera=not args.no_camera)
            hardware = world.add_robot(config, start, plugins, seed=seed)
            core = RobotCore(config, hardware)
            robots.append(HostedRobot(core, ControlLoop(core, realtime=True)))
            core.reset(seed=seed)
        session = open_session(endpoints)
        for robot in robots:
            robot.node = _node(session, robot)
        for robot in robots:
            node = robot.node
            assert node is not None
            robot.thread = threading.Thread(
                target=robot.loop.run,
                args=(stop, node.on_tick),
                name=f"loop {node.robot_id}",
                daemon=True,
            )
            robot.thread.start()
        log.info(
            "shared world (%s): %s running", args.scene, ", ".join(c.robot_id for c in configs)
        )
        while not stop.is_set():
            if any(r.thread is not None and not r.thread.is_alive() for r in robots):
                log.error("a robot's control loop ended: stopping the shared world")
                loop_died = True
                stop.set()
            stop.wait(0.2)
    finally:
        stop.set()
        world.stop_waiting()
        for robot in robots:
            if robot.thread is not None:
                robot.thread.join(timeout=JOIN_TIMEOUT_S)
        for robot in robots:
            if robot.node is not None:
                log_timing(robot.loop, robot.node)
                robot.node.close()
        if session is not None:
            session.close()
        _close_all([robot.core for robot in robots])
        world.close()
        log.info("shared world stopped (%d ticks left a late robot behind)", world.left_behind)
    return 1 if loop_died else 0


def _close_all(cores: list[RobotCore]) -> None:
    """Close the cores side by side (each waits for its worker processes to end), as separate
    robot-core processes would; the last closes alone, so it stops the resource tracker."""
    threads = [threading.Thread(target=core.close, name="close") for core in cores[:-1]]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=JOIN_TIMEOUT_S)
    if cores:
        cores[-1].close()


def _node(session: zenoh.Session, robot: HostedRobot) -> RobotNode:
    from hexapod.sim.shared import SharedSimRobot
    from robot_core.bus.node import RobotNode
    from robot_core.bus.scene import scene_info

    hardware = robot.core.hardware
    assert isinstance(hardware, SharedSimRobot)
    robot_id = robot.core.config.robot_id
    return RobotNode(session, robot_id, robot.loop, lambda: scene_info(hardware, robot_id),
                     core=robot.core)  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hexapod world",
        description="Run several robot-cores in one shared simulated world on the Zenoh bus.",
    )
    add_world_arguments(parser)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s"
    )
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
