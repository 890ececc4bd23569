"""Body kinematics: mounts, standing pose, posture offsets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robot_core.config import RobotConfig
from robot_core.errors import UnreachableTarget
from robot_core.kinematics import (
    BodyKinematics,
    BodyPosture,
    leg_fk,
    leg_ik,
    standing_joint_angles,
)

CONFIG = RobotConfig()
KIN = BodyKinematics(CONFIG)


def test_standing_pose_is_symmetric_and_within_limits() -> None:
    q = standing_joint_angles(CONFIG).reshape(6, 3)
    np.testing.assert_allclose(q[:, 0], 0.0, atol=1e-12)  # coxas straight out
    np.testing.assert_allclose(
        q[:, 1:], np.broadcast_to(q[0, 1:], (6, 2)), atol=1e-9
    )  # every leg alike
    feet = KIN.neutral_feet
    # Footprint of the thesis: about 45 × 50 cm.
    assert 0.40 <= np.ptp(feet[:, 0]) <= 0.50
    assert 0.45 <= np.ptp(feet[:, 1]) <= 0.55
    np.testing.assert_allclose(feet[:, 2], -CONFIG.stance.body_height_m)


def test_body_leg_frames_round_trip() -> None:
    p = np.array([0.2, -0.1, -0.05])
    for leg in range(6):
        np.testing.assert_allclose(KIN.leg_to_body(leg, KIN.body_to_leg(leg, p)), p, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.17, 0.17), st.floats(-0.17, 0.17), st.floats(-0.02, 0.02))
def test_posture_ik_fk_round_trip(roll: float, pitch: float, dz: float) -> None:
    posture = BodyPosture(roll, pitch, dz)
    q = KIN.ik(KIN.neutral_feet, posture)
    np.testing.assert_allclose(KIN.fk(q, posture), KIN.neutral_feet, atol=1e-9)


def test_tilted_body_moves_downhill_feet_up() -> None:
    # Roll right side down: right feet are closer to the body (higher in the tilted frame).
    q = KIN.ik(KIN.neutral_feet, BodyPosture(roll_rad=0.1))
    feet_in_body = KIN.fk(q)
    assert feet_in_body[0, 2] > feet_in_body[3, 2]


def test_unreachable_names_the_leg() -> None:
    feet = KIN.neutral_feet.copy()
    feet[4, 1] += 0.3
    with pytest.raises(UnreachableTarget) as info:
        KIN.ik(feet)
    assert info.value.leg == 4


def test_ik_and_fk_are_the_per_leg_solutions() -> None:
    """The whole-body solvers batch the six legs; each leg's angles are the ones its own frame
    change and :func:`leg_ik` give, to the last bit (FK to rounding), and a refusal names the
    first leg :func:`leg_ik` refuses, with its message."""
    rng = np.random.default_rng(11)
    solved = refused = 0
    for _ in range(1500):
        feet = KIN.neutral_feet + rng.normal(0.0, 0.03, (6, 3))
        per_leg: list[np.ndarray | UnreachableTarget] = []
        for leg in range(6):
            try:
                per_leg.append(leg_ik(KIN.leg, KIN.body_to_leg(leg, feet[leg])))
            except UnreachableTarget as exc:
                per_leg.append(exc)
        first_bad = next((i for i, r in enumerate(per_leg) if isinstance(r, Exception)), None)
        if first_bad is not None:
            refused += 1
            with pytest.raises(UnreachableTarget) as caught:
                KIN.ik(feet)
            assert caught.value.leg == first_bad
            assert str(caught.value) == f"leg {first_bad}: {per_leg[first_bad]}"
            continue
        solved += 1
        q = KIN.ik(feet)
        assert np.array_equal(q, np.concatenate(per_leg))
        expected_feet = [
            KIN.leg_to_body(leg, leg_fk(KIN.leg, q[3 * leg : 3 * leg + 3])) for leg in range(6)
        ]
        np.testing.assert_allclose(KIN.fk(q), np.array(expected_feet), rtol=0.0, atol=1e-15)
    assert solved > 100 and refused > 100  # both paths were exercised
