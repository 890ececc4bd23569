"""The six modes of the thesis's remote (Table 3.3), the e-stop above them, and the teleop input."""

from robot_core.modes.behaviours import (
    ModeBehaviour,
    ModeInputs,
    ModeOutput,
    NotAvailable,
    ObstacleStop,
    TeleopWalk,
    default_behaviours,
)
from robot_core.modes.machine import ModeMachine, ModeTransition
from robot_core.modes.teleop import TeleopInput

__all__ = [
    "ModeBehaviour",
    "ModeInputs",
    "ModeMachine",
    "ModeOutput",
    "ModeTransition",
    "NotAvailable",
    "ObstacleStop",
    "TeleopInput",
    "TeleopWalk",
    "default_behaviours",
]
