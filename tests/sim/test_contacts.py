"""``non_foot_contacts`` reports a body on the floor or a leg in a box, and nothing else."""

from __future__ import annotations

import numpy as np

from hexapod.sim import Box, SimHardware
from robot_core.config import RobotConfig
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles

CONFIG = RobotConfig()


def test_standing_touches_only_with_the_feet() -> None:
    with SimHardware(CONFIG) as sim:
        q = standing_joint_angles(CONFIG)
        frame = sim.reset(q)
        assert frame.ground_truth.non_foot_contacts == ()
        for _ in range(40):
            frame = sim.step(JointCommand(0.0, q))
            assert frame.ground_truth.non_foot_contacts == ()


def test_folded_legs_put_the_body_on_the_floor() -> None:
    with SimHardware(CONFIG) as sim:
        q = standing_joint_angles(CONFIG)
        sim.reset(q)
        folded = np.tile([0.0, 1.4, 0.67], 6)  # femurs up, knees open: feet in the air
        touched: set[str] = set()
        for _ in range(80):
            frame = sim.step(JointCommand(0.0, folded))
            touched |= set(frame.ground_truth.non_foot_contacts)
        assert "body" in touched
        assert frame.foot_force_n.sum() < 1.0


def test_box_next_to_the_robot_is_a_collision() -> None:
    with SimHardware(CONFIG) as sim:
        q = standing_joint_angles(CONFIG)
        sim.reset(q)
        # A static crate appears against the front of the body, between the front legs.
        sim.world.add_box(Box("crate", (0.17, 0.0, 0.1), (0.1, 0.16, 0.2)))
        touched: set[str] = set()
        for _ in range(5):
            touched |= set(sim.step(JointCommand(0.0, q)).ground_truth.non_foot_contacts)
        assert "body" in touched
        sim.world.remove_box("crate")
        frame = sim.reset(q)
        assert frame.ground_truth.non_foot_contacts == ()


def test_dropped_box_is_seen_when_it_lands_on_the_robot() -> None:
    with SimHardware(CONFIG) as sim:
        q = standing_joint_angles(CONFIG)
        sim.reset(q)
        sim.world.add_box(Box("brick", (0.0, 0.0, 0.4), (0.1, 0.1, 0.05), mass_kg=0.2))
        touched: set[str] = set()
        for _ in range(20):
            touched |= set(sim.step(JointCommand(0.0, q)).ground_truth.non_foot_contacts)
        assert "body" in touched
