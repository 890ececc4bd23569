"""The fair scene (issue 15): the robot stands on the booth stage, and mode 3 walking forward
stops at the stage's open table edge instead of walking off it."""

from __future__ import annotations

import pytest

from robot_core import fair_layout
from robot_core.config import RobotConfig
from robot_core.hardware import create_hardware
from robot_core.messages import ModeCommand, TeleopCommand
from robot_core.runtime.core import RobotCore

CONFIG = RobotConfig()


@pytest.mark.timeout(240)
def test_stands_on_the_stage_and_mode_3_stops_at_the_table_edge() -> None:
    core = RobotCore(CONFIG, create_hardware("sim", CONFIG, scene="fair", camera=False))
    try:
        state = core.reset(seed=0)
        for _ in range(40):
            state = core.tick()
        assert state.pose_truth is not None
        assert state.pose_truth.z_m > fair_layout.STAGE_HEIGHT_M + 0.05  # on the stage
        assert state.tilt_deg < 2.0 and not state.fallen
        core.submit(ModeCommand(mode=3))
        stopped_at = None
        for i in range(40 * 45):
            if i % 8 == 0:
                core.submit(TeleopCommand(forward_m_s=0.1, ttl_s=0.5, seq=i))
            state = core.tick()
            if any(e.kind == "no_ground" for e in core.drain_events()):
                stopped_at = state.pose_truth.x_m if state.pose_truth else None
                break
        assert stopped_at is not None, "mode 3 never found the table edge"
        # the body stops with its front feet (0.23 m ahead) at the edge, on the stage
        assert fair_layout.TABLE_EDGE_X_M - 0.35 < stopped_at < fair_layout.TABLE_EDGE_X_M
        for _ in range(40):
            state = core.tick()
        assert not state.fallen and state.pose_truth is not None
        assert state.pose_truth.z_m > fair_layout.STAGE_HEIGHT_M + 0.05
    finally:
        core.close()
