"""``hexapod core --record``: robot-core in the main thread, its recorder beside it.

The recorder is the same bus recorder as ``hexapod record``: it opens its own Zenoh session to
robot-core's endpoint and records what robot-core publishes, so the control loop pays only
for the publishing it does anyway. When the loop ends — SIGINT, SIGTERM or an exception — the
recorder is stopped and the file finished before the process exits.
"""

from __future__ import annotations

import argparse
import logging
import threading
from pathlib import Path

from robot_core.bus.session import Endpoints, endpoints_from_args

log = logging.getLogger(__name__)


def recorder_endpoints(core: Endpoints) -> Endpoints:
    """Connect where robot-core listens (a wildcard address becomes loopback), or else to
    the peers or router robot-core connects to."""
    if core.listen:
        return Endpoints(connect=tuple(e.replace("0.0.0.0", "127.0.0.1") for e in core.listen))
    return Endpoints(connect=core.connect)


def check_recording_arguments(args: argparse.Namespace) -> str | None:
    """What is wrong with ``--record``, or None."""
    if args.record:
        path = Path(args.record)
        if path.suffix != ".mcap":
            return f"--record needs a .mcap file name, not {args.record!r}"
        if not path.parent.exists():
            return f"--record: folder {str(path.parent)!r} does not exist"
    return None


def run_core_recorded(args: argparse.Namespace) -> int:
    from hexapod.recording import __main__ as recording
    from robot_core.bus import node

    problem = check_recording_arguments(args)
    if problem is not None:
        log.error("%s", problem)
        return 2
    endpoints = recorder_endpoints(endpoints_from_args(args, Endpoints.robot_default()))
    rec_args = argparse.Namespace(**vars(args))
    rec_args.connect, rec_args.listen = list(endpoints.connect), None
    stop = threading.Event()
    codes: list[int] = []
    thread = threading.Thread(
        target=lambda: codes.append(recording.run(rec_args, stop)), name="recording"
    )
    thread.start()
    try:
        return node.run(args)
    finally:
        stop.set()
        thread.join(30.0)
        if codes and codes[0] != 0:
            log.error("the recorder stopped with status %d", codes[0])
