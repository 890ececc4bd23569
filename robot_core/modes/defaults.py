"""The behaviours of the six modes in this build."""

from __future__ import annotations

from robot_core.config import RobotConfig
from robot_core.messages import Mode
from robot_core.modes.balancing import Balancing
from robot_core.modes.behaviours import ModeBehaviour, NotAvailable, ObstacleStop, TeleopWalk
from robot_core.modes.sensor_touch import SensorTouch


def default_behaviours(
    config: RobotConfig, has_foot_sensors: bool = True
) -> dict[Mode, ModeBehaviour]:
    sensor_touch: ModeBehaviour = (
        SensorTouch(config.gait)
        if has_foot_sensors
        else NotAvailable("this hardware has no foot force sensors")
    )
    return {
        Mode.WALK: TeleopWalk(),
        Mode.OBSTACLE_CHECK: NotAvailable("needs the depth camera and obstacle detection"),
        Mode.SENSOR_TOUCH: sensor_touch,
        Mode.OBSTACLE_STOP: ObstacleStop(),
        Mode.PLANNING: NotAvailable("needs mapping and the D* Lite planner"),
        Mode.BALANCING: Balancing(),
    }
