"""The six modes of the thesis's remote (Table 3.3), the e-stop above them, and the teleop input."""

from robot_core.modes.balancing import BalanceConfig, Balancing
from robot_core.modes.behaviours import (
    ModeBehaviour,
    ModeInputs,
    ModeOutput,
    NotAvailable,
    ObstacleStop,
    TeleopWalk,
)
from robot_core.modes.defaults import default_behaviours
from robot_core.modes.machine import (
    ESTOP_LATCHED_REASON,
    SAFE_MODE,
    ModeMachine,
    ModeTransition,
)
from robot_core.modes.sensor_touch import SensorTouch, TouchPhase, backoff_twist
from robot_core.modes.teleop import TeleopInput

__all__ = [
    "ESTOP_LATCHED_REASON",
    "SAFE_MODE",
    "BalanceConfig",
    "Balancing",
    "ModeBehaviour",
    "ModeInputs",
    "ModeMachine",
    "ModeOutput",
    "ModeTransition",
    "NotAvailable",
    "ObstacleStop",
    "SensorTouch",
    "TeleopInput",
    "TeleopWalk",
    "TouchPhase",
    "backoff_twist",
    "default_behaviours",
]
