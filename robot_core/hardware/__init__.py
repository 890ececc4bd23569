"""The hardware protocol robot-core drives, its typed readings and commands, the backend lookup."""

from robot_core.hardware.interface import (
    DepthImage,
    GroundTruth,
    Hardware,
    HardwareInfo,
    ImuReading,
    JointCommand,
    SceneEditor,
    SensorFrame,
)
from robot_core.hardware.registry import available_backends, create_hardware

__all__ = [
    "DepthImage",
    "GroundTruth",
    "Hardware",
    "HardwareInfo",
    "ImuReading",
    "JointCommand",
    "SceneEditor",
    "SensorFrame",
    "available_backends",
    "create_hardware",
]
