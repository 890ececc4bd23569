"""The recording options of ``hexapod demo``, ``core``, ``scenario`` and ``record``, and the
recorder they describe."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from robot_core.config import RobotConfig

if TYPE_CHECKING:
    from hexapod.recording.recorder import Recorder

DEFAULT_FOXGLOVE_PORT = 8765


def add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--record", metavar="FILE.mcap", default=None, help="record the run to an MCAP file"
    )
    parser.add_argument(
        "--foxglove",
        metavar="PORT",
        nargs="?",
        type=int,
        const=DEFAULT_FOXGLOVE_PORT,
        default=None,
        help=f"serve the same channels live to the Foxglove app (port {DEFAULT_FOXGLOVE_PORT})",
    )
    parser.add_argument(
        "--foxglove-host",
        default="127.0.0.1",
        help="address of the Foxglove server (loopback by default; it has no authentication)",
    )
    parser.add_argument(
        "--split-mb", type=float, default=None, help="start a new file at this size"
    )
    parser.add_argument(
        "--split-minutes", type=float, default=None, help="start a new file after this long"
    )


def wants_recording(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "record", None)) or getattr(args, "foxglove", None) is not None


def recording_argv(args: argparse.Namespace) -> list[str]:
    """The same options, for a child process's command line."""
    argv: list[str] = []
    if args.record:
        argv += ["--record", str(args.record)]
    if args.foxglove is not None:
        argv += ["--foxglove", str(args.foxglove), "--foxglove-host", args.foxglove_host]
    if args.split_mb is not None:
        argv += ["--split-mb", str(args.split_mb)]
    if args.split_minutes is not None:
        argv += ["--split-minutes", str(args.split_minutes)]
    return argv


def recorder_from_args(args: argparse.Namespace, config: RobotConfig, source: str) -> Recorder:
    """The recorder the options ask for (raises ``ValueError``/``ConfigError`` when bad)."""
    from hexapod.recording.recorder import LiveServer, Recorder
    from hexapod.recording.settings import RecordingSettings
    from hexapod.sim.model import robot_urdf

    defaults = RecordingSettings()
    settings = RecordingSettings(
        split_size_mb=args.split_mb if args.split_mb is not None else defaults.split_size_mb,
        split_minutes=(
            args.split_minutes if args.split_minutes is not None else defaults.split_minutes
        ),
    )
    path = Path(args.record) if args.record else None
    if path is not None and path.suffix != ".mcap":
        raise ValueError(f"--record needs a .mcap file name, not {str(path)!r}")
    if path is not None and not path.parent.exists():
        raise ValueError(f"--record: folder {str(path.parent)!r} does not exist")
    live = LiveServer(args.foxglove, args.foxglove_host) if args.foxglove is not None else None
    return Recorder(
        config, path, settings, live, urdf=robot_urdf(config), metadata={"source": source}
    )
