"""The example scripts, run against the stack the plugin starts (they run in CI this way)."""

from __future__ import annotations

import logging
import math
from pathlib import Path

import pytest
from mission import run_mission  # examples/ is on sys.path (rootdir-relative)
from record_drive import drive_and_record

from hexapod.client import MissionOutcome, Robot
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


@pytest.mark.hexapod(scene="empty")
def test_mission_script_walks_its_waypoints_in_order(
    robot: Robot, caplog: pytest.LogCaptureFixture
) -> None:
    start = robot.state().pose_odom
    waypoints = [(start.x_m + 0.5, start.y_m), (start.x_m + 0.5, start.y_m + 0.4)]
    with caplog.at_level(logging.INFO, logger="mission"):
        result = run_mission(robot, waypoints, timeout_s=90.0)
    assert result.outcome is MissionOutcome.COMPLETED, result.reason
    assert result.progress is not None and result.progress.visited == (0, 1)
    lines = [r.getMessage() for r in caplog.records if r.name == "mission"]
    assert lines[:2] == [f"waypoint 1 {waypoints[0]} reached", f"waypoint 2 {waypoints[1]} reached"]
    end = robot.state().pose_odom
    assert math.dist((end.x_m, end.y_m), waypoints[1]) <= 0.3
