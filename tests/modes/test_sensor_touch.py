"""Mode 3 behaviour: sensing, backing off at full speed opposite the motion, staying stopped."""

from __future__ import annotations

import math

import pytest

from robot_core.config import GaitConfig, RobotConfig
from robot_core.gait import Twist
from robot_core.messages import Mode
from robot_core.modes import (
    ModeInputs,
    ModeMachine,
    SensorTouch,
    TouchPhase,
    backoff_twist,
    default_behaviours,
)

GAIT = GaitConfig()


@pytest.mark.parametrize(
    ("motion", "expected"),
    [
        (Twist(0.05, 0.0, 0.0), (-GAIT.max_forward_m_s, 0.0)),
        (Twist(0.0, -0.02, 0.0), (0.0, GAIT.max_sideways_m_s)),
        (Twist(-0.1, 0.0, 0.2), (GAIT.max_forward_m_s, 0.0)),
    ],
)
def test_backoff_is_full_speed_opposite_the_motion(
    motion: Twist, expected: tuple[float, float]
) -> None:
    back = backoff_twist(motion, GAIT)
    assert (back.forward_m_s, back.sideways_m_s) == pytest.approx(expected)


def test_diagonal_backoff_stays_within_the_speed_limits() -> None:
    back = backoff_twist(Twist(0.05, 0.05, 0.0), GAIT)
    norm = math.hypot(
        back.forward_m_s / GAIT.max_forward_m_s, back.sideways_m_s / GAIT.max_sideways_m_s
    )
    assert norm == pytest.approx(1.0)
    assert back.forward_m_s < 0 and back.sideways_m_s < 0


def test_pure_turn_backs_off_by_turning_back() -> None:
    back = backoff_twist(Twist(0.0, 0.0, 0.3), GAIT)
    assert back.yaw_rate_rad_s == -GAIT.max_yaw_rate_rad_s


def test_flow_sense_then_back_off_then_stay_stopped_until_a_button() -> None:
    touch = SensorTouch(GAIT, backoff_s=0.25)
    fwd = Twist(0.08, 0.0, 0.0)
    out = touch.step(ModeInputs(0.0, fwd))
    assert out.sense_ground and out.twist == fwd
    out = touch.step(ModeInputs(0.0, fwd, no_ground=(3,)))
    assert touch.phase is TouchPhase.BACKING_OFF and out.twist.forward_m_s < 0
    assert out.events and "LF" in out.events[0][1] and not out.sense_ground
    for _ in range(touch.backoff_ticks):
        out = touch.step(ModeInputs(0.0, fwd))
    assert touch.phase is TouchPhase.STOPPED
    for _ in range(20):  # teleop no longer drives it
        out = touch.step(ModeInputs(0.0, fwd))
        assert out.twist.is_zero() and "press a mode button" in out.status
    machine = ModeMachine(default_behaviours(RobotConfig()))
    machine.behaviours[Mode.SENSOR_TOUCH] = touch
    machine.press(int(Mode.SENSOR_TOUCH))
    assert touch.phase is TouchPhase.SENSING
