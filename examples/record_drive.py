"""Drive a robot through the console's API and record the run to MCAP while it drives.

    python examples/record_drive.py http://127.0.0.1:8000 run.mcap

The recording takes what the robot's WebSocket streams — every state, event, navigation status
and scene — into the project's one recorder (docs/recording.md), so the file opens in Foxglove
and plays back with ``hexapod replay run.mcap``. (The WebSocket's map and depth frames are
pictures, not the bus's arrays, so this file has no map channels; ``hexapod record`` on the
Zenoh bus records those too.)
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import time
from pathlib import Path

from hexapod.client import (
    Console,
    EventFrame,
    EventStream,
    NavFrame,
    Robot,
    SceneFrame,
    StateFrame,
    Timeout,
    Unreachable,
)
from hexapod.recording.recorder import Recorder
from robot_core.config import RobotConfig
from robot_core.messages import Message

log = logging.getLogger("record_drive")


def _pump(frames: EventStream, recorder: Recorder, stop: threading.Event) -> None:
    """Record every typed frame until ``stop`` is set (log time: its arrival here)."""
    while not stop.is_set():
        try:
            frame = frames.next(timeout_s=0.2)
        except Timeout:
            continue
        except Unreachable:
            return
        message: Message | None = None
        if isinstance(frame, StateFrame):
            message = frame.state
        elif isinstance(frame, EventFrame):
            message = frame.event
        elif isinstance(frame, NavFrame):
            message = frame.nav
        elif isinstance(frame, SceneFrame):
            message = frame.scene
        if message is not None:
            recorder.record(message, time.time_ns())


def drive_and_record(robot: Robot, out: Path, forward_s: float = 2.0, turn_s: float = 1.0) -> Path:
    """Walk forward, turn, stop — recorded to ``out``; returns ``out``."""
    stop = threading.Event()
    with Recorder(RobotConfig(robot_id=robot.robot_id), path=out) as recorder:
        with robot.events() as frames:
            pump = threading.Thread(target=_pump, args=(frames, recorder, stop), daemon=True)
            pump.start()
            try:
                robot.mode(1)
                robot.teleop(forward_m_s=0.1, for_s=forward_s)
                robot.teleop(yaw_rate_rad_s=0.3, for_s=turn_s)
                robot.wait_for(lambda s: s.command.forward_m_s == 0.0, 5.0, "the stop")
            finally:
                stop.set()
                pump.join(5.0)
        log.info("recorded %s", ", ".join(f"{k} {v}" for k, v in sorted(recorder.counts.items())))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("url", help="the console server, e.g. http://127.0.0.1:8000")
    parser.add_argument("out", type=Path, help="the MCAP file to write")
    parser.add_argument("--robot-id", default=None)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    with Console(args.url) as console:
        drive_and_record(console.robot(args.robot_id), args.out)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
