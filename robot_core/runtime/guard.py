"""The hardware-health stop rules (pure): servo faults stop the robot, a low battery sits it.

- A servo fault in the frame's :class:`~robot_core.hardware.HardwareHealth` stops the robot
  at once (robot-core latches its e-stop) and the state names the servo and the fault; the
  e-stop cannot be released while a fault is reported.
- A supply voltage below ``battery.low_v`` for ``battery.debounce_s`` makes the robot sit
  down and refuse to walk until the voltage is back at ``battery.resume_v`` or above.

The guard only reads typed health; it never knows which backend produced it.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot_core.config import BatteryConfig
from robot_core.hardware.health import HardwareHealth


@dataclass(frozen=True)
class GuardVerdict:
    faults: tuple[str, ...] = ()
    """Each present fault in words: "servo 14 (RM_coxa): overheating"."""
    battery_v: float | None = None
    battery_low: bool = False

    @property
    def reason(self) -> str:
        """Why the robot is stopped or sitting; empty when it is not."""
        if self.faults:
            return "stopped by a servo fault: " + "; ".join(self.faults)
        if self.battery_low:
            return f"battery low ({self.battery_v:.1f} V): sitting down, walking refused"
        return ""


class HealthGuard:
    def __init__(self, battery: BatteryConfig) -> None:
        self.battery = battery
        self._low_since_s: float | None = None
        self._low = False
        self.verdict = GuardVerdict()

    def reset(self) -> None:
        self._low_since_s = None
        self._low = False
        self.verdict = GuardVerdict()

    def update(self, health: HardwareHealth | None, now_s: float) -> GuardVerdict:
        if health is None:
            self.verdict = GuardVerdict()
            return self.verdict
        volts = health.battery_v
        if volts is not None:
            if volts < self.battery.low_v:
                if self._low_since_s is None:
                    self._low_since_s = now_s
                if now_s - self._low_since_s >= self.battery.debounce_s - 1e-9:
                    self._low = True
            else:
                self._low_since_s = None
                if volts >= self.battery.resume_v:
                    self._low = False
        self.verdict = GuardVerdict(
            faults=tuple(f.describe() for f in health.faults),
            battery_v=volts,
            battery_low=self._low,
        )
        return self.verdict
