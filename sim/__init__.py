"""PyBullet stand-in for the PhantomX: the URDF, scenes, the world and ``SimHardware``."""

import hexapod.sim.fair  # noqa: F401  (registers the fair scene)
from hexapod.sim.backend import create_hardware
from hexapod.sim.fsr import FSR_ADC_KEY, FsrSensor
from hexapod.sim.hardware import GRAVITY_M_S2, SimHardware
from hexapod.sim.model import RobotHandles, link_names, load_robot, robot_urdf
from hexapod.sim.scenes import (
    Box,
    Platform,
    RockMotion,
    Scene,
    TiltMotion,
    get_scene,
    register_scene,
    scene_names,
)
from hexapod.sim.sensors import (
    JOINT_TORQUE_KEY,
    PLATFORM_RPY_KEY,
    Reading,
    SensorReadings,
    SimSensor,
)
from hexapod.sim.terrain import (
    obstacle_box_scene,
    rock_platform_scene,
    step_down_scene,
    stone_scene,
    table_scene,
    tilt_platform_scene,
)
from hexapod.sim.world import FLOOR_NAME, SimWorld

__all__ = [
    "FLOOR_NAME",
    "FSR_ADC_KEY",
    "GRAVITY_M_S2",
    "JOINT_TORQUE_KEY",
    "PLATFORM_RPY_KEY",
    "Box",
    "FsrSensor",
    "Platform",
    "Reading",
    "RobotHandles",
    "RockMotion",
    "Scene",
    "SensorReadings",
    "SimHardware",
    "SimSensor",
    "SimWorld",
    "TiltMotion",
    "create_hardware",
    "get_scene",
    "link_names",
    "load_robot",
    "obstacle_box_scene",
    "register_scene",
    "robot_urdf",
    "rock_platform_scene",
    "scene_names",
    "step_down_scene",
    "stone_scene",
    "table_scene",
    "tilt_platform_scene",
]
