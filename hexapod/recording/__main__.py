"""``python -m hexapod.recording`` / ``hexapod record``: record one robot from the Zenoh bus.

Runs until SIGINT or SIGTERM (or until writing fails), then finishes the file. ``hexapod demo
--record`` starts it as its third process; on a laptop it records a real robot
(``hexapod record run.mcap --connect tcp/<robot>:7447``).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
import threading

from hexapod.recording.arguments import add_record_arguments
from hexapod.recording.bus_source import BusFeed
from hexapod.recording.options import recorder_from_args
from robot_core.bus.node import install_stop_signals
from robot_core.bus.session import Endpoints, endpoints_from_args, open_session
from robot_core.config import load_config
from robot_core.errors import HexapodError

log = logging.getLogger("hexapod.recording")


add_arguments = add_record_arguments


def run(args: argparse.Namespace, stop: threading.Event | None = None) -> int:
    """Record until ``stop`` is set (default: until SIGINT/SIGTERM)."""
    if stop is None:
        stop = threading.Event()
        install_stop_signals(stop)
    try:
        config = load_config(args.config)
        if args.robot_id:
            config = dataclasses.replace(config, robot_id=args.robot_id)
        if not args.record and args.foxglove is None:
            raise ValueError("say where to record: --record FILE.mcap and/or --foxglove [PORT]")
        endpoints = endpoints_from_args(args, Endpoints.console_default())
        recorder = recorder_from_args(args, config, source="bus")
    except (HexapodError, ValueError, OSError) as exc:
        log.error("%s", exc)
        return 2
    session = None
    feed = None
    try:
        session = open_session(endpoints)
        feed = BusFeed(session, config.robot_id, recorder)
        while not stop.is_set() and not feed.failed.is_set():
            stop.wait(0.2)
        return 1 if feed.failed.is_set() else 0
    finally:
        if feed is not None:
            feed.close()
        if session is not None:
            session.close()
        recorder.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hexapod record", description=__doc__)
    add_arguments(parser)
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s"
    )
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
