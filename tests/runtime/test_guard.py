"""The hardware-health stop rules (pure)."""

from __future__ import annotations

from robot_core.config import BatteryConfig
from robot_core.hardware import FaultKind, HardwareHealth, ServoFault
from robot_core.runtime.guard import HealthGuard

BATTERY = BatteryConfig(low_v=10.0, resume_v=10.5, debounce_s=1.0)


def test_no_health_no_verdict() -> None:
    guard = HealthGuard(BATTERY)
    assert guard.update(None, 0.0).reason == ""


def test_a_fault_is_named() -> None:
    guard = HealthGuard(BATTERY)
    verdict = guard.update(HardwareHealth((ServoFault(14, 3, FaultKind.OVERLOAD),), 11.0), 0.0)
    assert verdict.faults == ("servo 14 (RM_coxa): overload",)
    assert "servo fault: servo 14" in verdict.reason


def test_battery_low_needs_the_debounce_and_recovers_with_hysteresis() -> None:
    guard = HealthGuard(BATTERY)
    assert not guard.update(HardwareHealth(battery_v=9.5), 0.0).battery_low
    assert not guard.update(HardwareHealth(battery_v=9.5), 0.9).battery_low
    assert not guard.update(HardwareHealth(battery_v=10.2), 0.95).battery_low  # a sag ended
    assert not guard.update(HardwareHealth(battery_v=9.5), 1.0).battery_low
    low = guard.update(HardwareHealth(battery_v=9.5), 2.0)
    assert low.battery_low and "battery low (9.5 V)" in low.reason
    assert guard.update(HardwareHealth(battery_v=10.3), 3.0).battery_low  # below resume_v
    assert not guard.update(HardwareHealth(battery_v=10.6), 4.0).battery_low
