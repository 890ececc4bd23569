"""The hardware protocol robot-core drives, its typed readings and commands, the backend lookup."""

from robot_core.hardware.health import FaultKind, HardwareHealth, ServoFault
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
    "FaultKind",
    "GroundTruth",
    "Hardware",
    "HardwareHealth",
    "HardwareInfo",
    "ImuReading",
    "JointCommand",
    "SceneEditor",
    "SensorFrame",
    "ServoFault",
    "available_backends",
    "create_hardware",
]
