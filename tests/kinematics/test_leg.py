"""Leg IK/FK: golden cases, round trip over the workspace, typed unreachable errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.config import LegGeometry
from robot_core.errors import UnreachableTarget
from robot_core.kinematics import (
    leg_fk,
    leg_ik,
    leg_segment_points,
    legs_fk,
    legs_ik,
    within_limits,
)

GEOM = LegGeometry()
L1, L2, L3 = GEOM.coxa_m, GEOM.femur_m, GEOM.tibia_m


@pytest.mark.parametrize(
    ("q_deg", "expected"),
    [
        # Zero pose: femur horizontal, tibia straight down.
        ((0, 0, 0), (L1 + L2, 0.0, -L3)),
        # Coxa turned 90°: the same point rotated onto +y.
        ((90, 0, 0), (0.0, L1 + L2, -L3)),
        # Knee opened by 90°: the leg is stretched straight out.
        ((0, 0, 90), (L1 + L2 + L3, 0.0, 0.0)),
        # Femur straight up, tibia then points horizontally out.
        ((0, 90, 0), (L1 + L3, 0.0, L2)),
    ],
)
def test_fk_golden(q_deg: tuple[float, float, float], expected: tuple[float, float, float]) -> None:
    p = leg_fk(GEOM, np.radians(q_deg))
    np.testing.assert_allclose(p, expected, atol=1e-12)


def test_ik_golden_standing_foot() -> None:
    # 0.15 m out, 0.09 m below the coxa: the default standing foot.
    q = leg_ik(GEOM, np.array([0.15, 0.0, -0.09]))
    np.testing.assert_allclose(np.degrees(q), [0.0, 33.026, -14.316], atol=0.002)


def test_ik_golden_thesis_trajectory_start() -> None:
    # Thesis Fig. 3.17 start point (120, 60, -70) mm lies within reach.
    p = np.array([0.12, 0.06, -0.07])
    q = leg_ik(GEOM, p)
    assert math.isclose(q[0], math.atan2(0.06, 0.12))
    np.testing.assert_allclose(leg_fk(GEOM, q), p, atol=1e-12)


joint = st.tuples(
    st.floats(*GEOM.coxa_limits_rad),
    st.floats(-1.2, 1.5),
    st.floats(*GEOM.tibia_limits_rad),
)


@settings(max_examples=400, deadline=None)
@given(joint)
def test_fk_then_ik_round_trip(q: tuple[float, float, float]) -> None:
    q_arr = np.array(q)
    p = leg_fk(GEOM, q_arr)
    # The foot's reach along the coxa's own direction: the IK's branch has the foot ahead of
    # the femur joint. A femur folded back can put it behind the coxa axis (q = (0, -1.2,
    # -0.375): x = -0.057 m), where |xy| alone still looks like a foot in front.
    radial = p[0] * math.cos(q[0]) + p[1] * math.sin(q[0])
    if radial < L1 + 0.005 or not within_limits(GEOM, q_arr):
        return  # knee-down, or the foot inside or behind the coxa: not the IK's branch
    q_back = leg_ik(GEOM, p, check_limits=False)
    np.testing.assert_allclose(leg_fk(GEOM, q_back), p, atol=1e-9)
    np.testing.assert_allclose(q_back, q_arr, atol=1e-6)


@settings(max_examples=300, deadline=None)
@given(st.floats(0.08, 0.25), st.floats(-1.2, 1.2), st.floats(-0.15, 0.05))
def test_ik_then_fk_over_workspace(radius: float, angle: float, z: float) -> None:
    p = np.array([radius * math.cos(angle), radius * math.sin(angle), z])
    try:
        q = leg_ik(GEOM, p)
    except UnreachableTarget:
        d = math.hypot(radius - L1, z)
        out_of_reach = d > L2 + L3 or d < abs(L3 - L2)
        limited = abs(angle) > GEOM.coxa_limits_rad[1]
        if not (out_of_reach or limited):
            # Inside the reach sphere: must be a joint-limit refusal of femur or tibia.
            q = leg_ik(GEOM, p, check_limits=False)
            assert not within_limits(GEOM, q)
        return
    assert within_limits(GEOM, q)
    np.testing.assert_allclose(leg_fk(GEOM, q), p, atol=1e-9)


def test_unreachable_is_typed_and_says_why() -> None:
    with pytest.raises(UnreachableTarget, match="reach"):
        leg_ik(GEOM, np.array([0.5, 0.0, 0.0]))
    with pytest.raises(UnreachableTarget, match="coxa axis"):
        leg_ik(GEOM, np.array([0.0, 0.0, -0.1]))
    with pytest.raises(UnreachableTarget, match="not finite"):
        leg_ik(GEOM, np.array([math.nan, 0.0, -0.1]))
    with pytest.raises(UnreachableTarget, match="coxa"):
        leg_ik(GEOM, np.array([-0.15, 0.01, -0.09]))  # behind the mount: coxa past its limit


def test_segment_points_end_at_foot() -> None:
    q = np.radians([20.0, 30.0, -10.0])
    pts = leg_segment_points(GEOM, q)
    assert pts.shape == (4, 3)
    np.testing.assert_allclose(pts[-1], leg_fk(GEOM, q))
    lengths = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    np.testing.assert_allclose(lengths, [L1, L2, L3], atol=1e-12)


def test_legs_ik_names_the_first_refused_leg_and_says_why() -> None:
    feet = np.array([[0.15, 0.02 * i, -0.09] for i in range(6)])
    assert np.array_equal(legs_ik(GEOM, feet), np.array([leg_ik(GEOM, p) for p in feet]))
    feet[4] = [math.nan, 0.0, -0.1]
    feet[5] = [0.5, 0.0, 0.0]
    with pytest.raises(UnreachableTarget, match="not finite") as caught:
        legs_ik(GEOM, feet)
    assert caught.value.leg == 4
    feet[4] = [0.0, 0.0, -0.1]
    with pytest.raises(UnreachableTarget, match="coxa axis") as caught:
        legs_ik(GEOM, feet)
    assert caught.value.leg == 4


def test_legs_fk_is_leg_fk_row_by_row() -> None:
    rng = np.random.default_rng(3)
    lo, hi = np.array(GEOM.limits_rad).T
    q = rng.uniform(lo - 0.3, hi + 0.3, (3000, 3))
    expected = np.array([leg_fk(GEOM, row) for row in q])
    np.testing.assert_allclose(legs_fk(GEOM, q), expected, rtol=0.0, atol=1e-15)
