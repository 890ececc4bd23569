"""Mode 6 controller: integral levelling, rate limit, posture limit."""

from __future__ import annotations

import math

from robot_core.modes import BalanceConfig, Balancing, ModeInputs


def test_constant_slope_is_cancelled_exactly_by_integral_action() -> None:
    bal = Balancing()
    slope = math.radians(8.0)
    for _ in range(200):  # the body's tilt is the slope plus its posture over the feet
        tilt = slope + bal.posture.pitch_rad
        out = bal.step(ModeInputs(0.0, None, pitch_rad=tilt))
    assert abs(out.posture.pitch_rad + slope) < 1e-6


def test_posture_changes_at_most_one_step_per_tick_and_stays_within_limits() -> None:
    cfg = BalanceConfig()
    bal = Balancing(cfg)
    previous = 0.0
    for _ in range(100):
        out = bal.step(ModeInputs(0.0, None, roll_rad=math.radians(40.0)))
        assert abs(out.posture.roll_rad - previous) <= cfg.max_step_rad + 1e-12
        previous = out.posture.roll_rad
    assert abs(previous) == cfg.max_posture_rad


def test_reset_levels_the_posture_again() -> None:
    bal = Balancing()
    bal.step(ModeInputs(0.0, None, roll_rad=0.1))
    bal.reset()
    assert bal.posture.roll_rad == 0.0 and bal.posture.pitch_rad == 0.0
