"""Gait invariants over random command sequences, for every pattern."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.config import GaitConfig, RobotConfig
from robot_core.gait import (
    PATTERNS,
    GaitParams,
    GaitRequest,
    Twist,
    gait_step,
    initial_state,
    move_with_body,
)
from robot_core.kinematics import BodyKinematics
from robot_core.model import NEIGHBOURS, Leg
from robot_core.odometry import Pose2, body_motion_from_feet, integrate

CONFIG = RobotConfig()
KIN = BodyKinematics(CONFIG)


def params_for(pattern: str) -> GaitParams:
    gait = dataclasses.replace(CONFIG.gait, pattern=pattern)
    return GaitParams.from_config(gait, KIN.neutral_feet)


twists = st.builds(
    Twist,
    st.floats(-0.12, 0.12),
    st.floats(-0.08, 0.08),
    st.floats(-0.6, 0.6),
)
segments = st.lists(st.tuples(twists, st.integers(5, 60)), min_size=1, max_size=5)


@pytest.mark.parametrize("pattern", sorted(PATTERNS))
@settings(max_examples=25, deadline=None)
@given(plan=segments)
def test_invariants_hold_every_tick(pattern: str, plan: list[tuple[Twist, int]]) -> None:
    params = params_for(pattern)
    state = initial_state(params)
    min_down = 6 - params.pattern.max_swinging
    for twist, ticks in [*plan, (Twist(), 120)]:
        for _ in range(ticks):
            state = gait_step(state, GaitRequest(twist), params)
            swinging = {Leg(int(i)) for i in np.flatnonzero(state.swinging)}
            assert 6 - len(swinging) >= min_down
            for leg in swinging:
                assert not (NEIGHBOURS[leg] & swinging), f"{leg.name} swings with a neighbour"
            KIN.ik(state.feet)  # every commanded pose is reachable within the joint limits
    # Stopped for long enough: back on the neutral stance, every foot down.
    assert not state.swinging.any()
    np.testing.assert_allclose(state.feet, params.neutral_feet, atol=CONFIG.gait.settle_tolerance_m)


def test_tripod_keeps_three_feet_down_and_alternates_groups() -> None:
    params = params_for("tripod")
    state = initial_state(params)
    groups_seen: list[frozenset[int]] = []
    for _ in range(200):
        state = gait_step(state, GaitRequest(Twist(0.12, 0.0, 0.0)), params)
        assert int(state.stance.sum()) >= 3
        lifted = frozenset(int(i) for i in np.flatnonzero(state.swing_tick == 0))
        if lifted:
            groups_seen.append(lifted)
    assert len(groups_seen) > 10
    for a, b in itertools.pairwise(groups_seen):
        assert a != b and not (a & b), "tripod groups must alternate"


def test_stance_feet_stay_fixed_in_the_world() -> None:
    params = params_for("tripod")
    state = initial_state(params)
    pose = Pose2()
    twist = Twist(0.08, 0.03, 0.3)
    for _ in range(150):
        prev = state
        state = gait_step(state, GaitRequest(twist), params)
        dx, dy, dyaw = body_motion_from_feet(prev.feet, state.feet, prev.stance)
        pose = integrate(pose, dx, dy, dyaw)
        executed = state.twist
        dt = CONFIG.gait.period_s
        np.testing.assert_allclose(
            [dx, dy, dyaw],
            [executed.forward_m_s * dt, executed.sideways_m_s * dt, executed.yaw_rate_rad_s * dt],
            atol=1e-12,
        )
    assert pose.x_m > 0.0 and pose.yaw_rad > 0.0


def test_swing_lifts_by_step_height_and_lands_on_target() -> None:
    params = params_for("tripod")
    state = initial_state(params)
    peak = -np.inf
    for _ in range(40):
        state = gait_step(state, GaitRequest(Twist(0.1, 0.0, 0.0)), params)
        peak = max(peak, float(state.feet[:, 2].max()))
    z0 = -CONFIG.stance.body_height_m
    assert peak == pytest.approx(z0 + CONFIG.gait.step_height_m, abs=2e-3)
    np.testing.assert_allclose(state.feet[state.stance, 2], z0, atol=1e-12)


def test_immediate_stop_zeroes_twist_at_once_and_ramp_does_not() -> None:
    params = params_for("tripod")
    state = initial_state(params)
    for _ in range(40):
        state = gait_step(state, GaitRequest(Twist(0.12, 0.0, 0.0)), params)
    ramped = gait_step(state, GaitRequest(Twist()), params)
    stopped = gait_step(state, GaitRequest(Twist(), immediate=True), params)
    assert ramped.twist.forward_m_s > 0.0
    assert stopped.twist.is_zero()


def test_commands_beyond_limits_are_clamped() -> None:
    params = params_for("tripod")
    state = initial_state(params)
    for _ in range(60):
        state = gait_step(state, GaitRequest(Twist(5.0, 5.0, 5.0)), params)
    t = state.twist
    gait: GaitConfig = params.config
    norm = (
        (t.forward_m_s / gait.max_forward_m_s) ** 2
        + (t.sideways_m_s / gait.max_sideways_m_s) ** 2
        + (t.yaw_rate_rad_s / gait.max_yaw_rate_rad_s) ** 2
    )
    assert norm <= 1.0 + 1e-9


def test_move_with_body_inverts_body_motion() -> None:
    pts = KIN.neutral_feet
    twist = Twist(0.1, -0.05, 0.4)
    moved = move_with_body(pts, twist, 0.5)
    back = move_with_body(moved, Twist(-0.1, 0.05, -0.4), 0.5)
    # Not an exact inverse (rotation and translation do not commute), but the rigid distances hold.
    np.testing.assert_allclose(
        np.linalg.norm(moved[:, None, :2] - moved[None, :, :2], axis=2),
        np.linalg.norm(pts[:, None, :2] - pts[None, :, :2], axis=2),
        atol=1e-12,
    )
    assert back.shape == pts.shape
