"""PyBullet stand-in for the PhantomX: the URDF, scenes, the world and ``SimHardware``."""

from sim.backend import create_hardware
from sim.hardware import GRAVITY_M_S2, SimHardware
from sim.model import RobotHandles, link_names, load_robot, robot_urdf
from sim.scenes import Box, Scene, get_scene, register_scene, scene_names
from sim.sensors import DEPTH_KEY, JOINT_TORQUE_KEY, SimSensor
from sim.world import FLOOR_NAME, SimWorld

__all__ = [
    "DEPTH_KEY",
    "FLOOR_NAME",
    "GRAVITY_M_S2",
    "JOINT_TORQUE_KEY",
    "Box",
    "RobotHandles",
    "Scene",
    "SimHardware",
    "SimSensor",
    "SimWorld",
    "create_hardware",
    "get_scene",
    "link_names",
    "load_robot",
    "register_scene",
    "robot_urdf",
    "scene_names",
]
