"""Command-line shapes of ``hexapod record`` and ``hexapod replay``; each imports its part
(Zenoh, Foxglove, mcap) only when it runs."""

from __future__ import annotations

import argparse

from hexapod.recording.options import add_recording_arguments
from robot_core.bus.session import DEFAULT_PORT, add_endpoint_arguments


def add_record_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--robot-id", default=None, help="robot id (default: from the config)")
    parser.add_argument("--config", default=None, metavar="FILE.toml", help="robot config")
    add_recording_arguments(parser)
    add_endpoint_arguments(parser)


def run_record(args: argparse.Namespace) -> int:
    from hexapod.recording import __main__ as recording

    return recording.run(args)


def add_replay_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE.mcap", help="a recording (hexapod ... --record)")
    parser.add_argument("--speed", type=float, default=1.0, help="playback speed (0.1–10)")
    parser.add_argument("--loop", action="store_true", help="start again at the end")
    parser.add_argument(
        "--robot-id", default=None, help="robot id on the bus (default: the recorded one)"
    )
    parser.add_argument("--no-server", action="store_true", help="publish only, no console")
    parser.add_argument("--host", default="127.0.0.1", help="HTTP address of the console")
    parser.add_argument("--port", type=int, default=8000, help="HTTP port of the console")
    parser.add_argument("--viser-port", type=int, default=8080, help="port of the 3D view")
    parser.add_argument("--zenoh-port", type=int, default=DEFAULT_PORT, help="loopback Zenoh port")
    add_endpoint_arguments(parser)


def run_replay(args: argparse.Namespace) -> int:
    from hexapod.recording.replay_cli import run_replay as run

    return run(args)
