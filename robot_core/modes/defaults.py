"""The behaviours of the six modes, given what the hardware can do."""

from __future__ import annotations

from robot_core.config import RobotConfig
from robot_core.messages import Mode
from robot_core.modes.balancing import Balancing
from robot_core.modes.behaviours import ModeBehaviour, NotAvailable, ObstacleStop, TeleopWalk
from robot_core.modes.obstacle_check import ObstacleCheck
from robot_core.modes.planning import PlanningMode
from robot_core.modes.sensor_touch import SensorTouch
from robot_core.navigation import Navigator


def default_behaviours(
    config: RobotConfig,
    has_foot_sensors: bool = True,
    has_depth_camera: bool = False,
    navigator: Navigator | None = None,
) -> dict[Mode, ModeBehaviour]:
    """Modes the hardware cannot support are :class:`NotAvailable` and say why."""
    no_camera = "this hardware has no depth camera"
    return {
        Mode.WALK: TeleopWalk(),
        Mode.OBSTACLE_CHECK: ObstacleCheck(config.obstacle_check)
        if has_depth_camera
        else NotAvailable(no_camera),
        Mode.SENSOR_TOUCH: SensorTouch(config.gait)
        if has_foot_sensors
        else NotAvailable("this hardware has no foot force sensors"),
        Mode.OBSTACLE_STOP: ObstacleStop(
            config.obstacle_check.corridor,
            config.obstacle_check.clear_margin_m,
            config.obstacle_check.clear_hold_s,
        ),
        Mode.PLANNING: PlanningMode(navigator or Navigator(config.navigation))
        if has_depth_camera
        else NotAvailable(no_camera),
        Mode.BALANCING: Balancing(config.balance),
    }
