"""The scene registry and runtime box changes."""

from __future__ import annotations

import math

import pybullet as p
import pytest

from hexapod.sim import Box, Scene, SimHardware, get_scene, register_scene, scene_names
from robot_core.config import RobotConfig
from robot_core.errors import ConfigError
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles

CONFIG = RobotConfig()


def test_registry_lists_builtin_scenes() -> None:
    assert {"empty", "room"} <= set(scene_names())
    assert get_scene("empty").boxes == ()
    with pytest.raises(ConfigError, match="known scenes"):
        get_scene("nowhere")


def test_room_is_walled_and_the_start_is_clear() -> None:
    room = get_scene("room")
    walls = [b for b in room.boxes if b.name.startswith("wall")]
    assert len(walls) == 4
    assert max(abs(b.center_m[0]) for b in walls) == pytest.approx(2.05)
    for box in room.boxes:
        assert box.distance_xy_m(0.0, 0.0) > 1.0, box.name


def test_register_scene_refuses_duplicates() -> None:
    scene = Scene("test_scene_once", boxes=(Box("a", (2.0, 0.0, 0.1), (0.2, 0.2, 0.2)),))
    register_scene(scene)
    assert get_scene("test_scene_once") is scene
    with pytest.raises(ConfigError):
        register_scene(scene)
    with pytest.raises(ConfigError):
        Scene("bad", boxes=(scene.boxes[0], scene.boxes[0]))


def test_box_validation() -> None:
    with pytest.raises(ConfigError):
        Box("flat", (0, 0, 0), (1.0, 0.0, 1.0))
    with pytest.raises(ConfigError):
        Box("neg", (0, 0, 0), (1.0, 1.0, 1.0), mass_kg=-1.0)
    rotated = Box("r", (1.0, 0.0, 0.1), (0.2, 0.2, 0.2), yaw_rad=math.pi / 4)
    assert rotated.distance_xy_m(1.0, 0.0) == 0.0
    assert rotated.distance_xy_m(1.0 + 0.1 * math.sqrt(2) + 0.05, 0.0) == pytest.approx(0.05)


def test_add_and_remove_boxes_at_runtime() -> None:
    with SimHardware(CONFIG, scene="room") as sim:
        world = sim.world
        n_bodies = p.getNumBodies(physicsClientId=sim.client_id)
        body = world.add_box(Box("drop", (1.0, 0.0, 0.5), (0.1, 0.1, 0.1), mass_kg=0.3))
        assert p.getNumBodies(physicsClientId=sim.client_id) == n_bodies + 1
        assert world.name_of(body) == "drop"
        assert "drop" in [b.name for b in world.scene.boxes]
        with pytest.raises(ValueError):
            world.add_box(Box("drop", (1.0, 0.0, 0.5), (0.1, 0.1, 0.1)))
        q = standing_joint_angles(CONFIG)
        sim.reset(q)
        # The box survives a reset (re-created at its spawn pose), and being dynamic it falls.
        assert "drop" in world.box_names()
        assert world.box_pose("drop")[0][2] < 0.5
        for _ in range(40):
            sim.step(JointCommand(0.0, q))
        assert world.box_pose("drop")[0][2] == pytest.approx(0.05, abs=0.005)
        world.remove_box("drop")
        assert p.getNumBodies(physicsClientId=sim.client_id) == n_bodies
        assert "drop" not in world.box_names()
        with pytest.raises(KeyError):
            world.remove_box("drop")
