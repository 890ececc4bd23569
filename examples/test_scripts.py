"""The example scripts, run against the stack the plugin starts (they run in CI this way)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from record_drive import drive_and_record  # examples/ is on sys.path (rootdir-relative)

from hexapod.client import Robot
from hexapod.recording.readback import load_recording
from robot_core.messages import RobotState


@pytest.mark.hexapod(camera=False)
def test_record_drive_writes_a_replayable_recording(robot: Robot, tmp_path: Path) -> None:
    out = drive_and_record(robot, tmp_path / "run.mcap", forward_s=1.5, turn_s=0.5)
    recording = load_recording(out)
    states = [m for m in recording.messages if isinstance(m, RobotState)]
    assert len(states) >= 40, len(states)  # ≥ 1 s of 40 Hz states
    first, last = states[0].pose_odom, states[-1].pose_odom
    assert math.dist((first.x_m, first.y_m), (last.x_m, last.y_m)) >= 0.05, "it drove"
    assert recording.robot_id == robot.robot_id
