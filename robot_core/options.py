"""Command-line options every robot-core process takes (``hexapod core`` and ``hexapod world``):
the simulated sensors and where the workers run. One definition, so both say the same."""

from __future__ import annotations

import argparse

from robot_core.config import REALTIME_WORKERS, WORKER_MODES

SIM_CAMERA_MODES = ("process", "thread")
"""Where the sim renders its depth camera (``--sim-camera``): a process of its own, or the
control loop's step. A shared world (``hexapod world``) always renders in its step."""


def add_sensor_and_worker_arguments(parser: argparse.ArgumentParser) -> None:
    """``--no-camera``, ``--sim-camera``, ``--ideal-sensors``, ``--mapping-worker``,
    ``--planning-worker``."""
    parser.add_argument(
        "--no-camera", action="store_true", help="sim without the depth camera (no map, no mode 5)"
    )
    parser.add_argument(
        "--sim-camera",
        choices=SIM_CAMERA_MODES,
        default="process",
        help="where the sim renders its depth camera (default process: the control loop never "
        "waits for it; thread = in the loop's own step)",
    )
    parser.add_argument(
        "--ideal-sensors",
        action="store_true",
        help="sim with exact sensors (no IMU/depth/FSR noise, no servo quantisation)",
    )
    parser.add_argument(
        "--mapping-worker",
        choices=WORKER_MODES,
        default=REALTIME_WORKERS.mapping,
        help=f"where depth → map runs (default {REALTIME_WORKERS.mapping}; inline = in the tick)",
    )
    parser.add_argument(
        "--planning-worker",
        choices=WORKER_MODES,
        default=REALTIME_WORKERS.planning,
        help=f"where mode 5's D* Lite runs (default {REALTIME_WORKERS.planning})",
    )
