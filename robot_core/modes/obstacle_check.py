"""Mode 2 (L5), check for obstacle (thesis 3.14): walk straight forward until the camera sees
an obstacle in the corridor ahead, then hand over to mode 4 (stop); mode 4 hands back when the
way is clear. Teleop is ignored in this mode."""

from __future__ import annotations

from robot_core.config import ObstacleCheckConfig
from robot_core.messages import Mode
from robot_core.modes.behaviours import ModeInputs, ModeOutput
from robot_core.twist import ZERO_TWIST, Twist


class ObstacleCheck:
    available = True
    reason = ""

    def __init__(self, config: ObstacleCheckConfig | None = None) -> None:
        config = config or ObstacleCheckConfig()
        self.speed_m_s = config.speed_m_s
        self.corridor = config.corridor

    def reset(self, handed_over_from: Mode | None = None) -> None:
        pass

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if inputs.world is None:
            return ModeOutput(ZERO_TWIST, "no world model: needs the depth camera", immediate=True)
        if inputs.world.obstacle_ahead(inputs.pose, self.corridor):
            text = f"obstacle within {self.corridor.distance_m:.2f} m ahead: stopping (mode 4)"
            return ModeOutput(
                ZERO_TWIST,
                text,
                immediate=True,
                switch_to=Mode.OBSTACLE_STOP,
                events=(("obstacle", text),),
            )
        return ModeOutput(Twist(self.speed_m_s, 0.0, 0.0), "walking forward, watching ahead")
