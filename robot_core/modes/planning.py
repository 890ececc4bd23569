"""Mode 5 (R2), planning: walk autonomously to the goal the user set (thesis 3.10–3.13)."""

from __future__ import annotations

from robot_core.messages import Mode
from robot_core.modes.behaviours import ModeInputs, ModeOutput
from robot_core.navigation import Navigator, NavState
from robot_core.twist import ZERO_TWIST, Twist


class PlanningMode:
    available = True
    reason = ""

    def __init__(self, navigator: Navigator) -> None:
        self.navigator = navigator

    def reset(self, handed_over_from: Mode | None = None) -> None:
        # Pressing R2 is the operator's explicit resume of a goal paused by an e-stop.
        self.navigator.resume()

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if inputs.world is None:
            return ModeOutput(ZERO_TWIST, "no world model: needs the depth camera", immediate=True)
        out = self.navigator.step(
            inputs.now_s, inputs.pose, inputs.world.planning_map(), inputs.world.version
        )
        status = out.state.value + (f": {out.detail}" if out.detail else "")
        stop = out.state in (NavState.NO_PATH, NavState.IDLE)
        return ModeOutput(Twist(out.forward_m_s, 0.0, out.yaw_rate_rad_s), status, immediate=stop)
