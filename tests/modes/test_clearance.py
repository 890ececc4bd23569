"""The hysteresis pieces of mode 4's way back to mode 2."""

from __future__ import annotations

from robot_core.config import CorridorConfig
from robot_core.modes.clearance import ClearFor, release_corridor


def test_clear_for_needs_an_unbroken_run() -> None:
    timer = ClearFor(hold_s=1.0)
    assert not timer.update(0.0, True)
    assert not timer.update(0.9, True)
    assert not timer.update(0.95, False)  # a break restarts it
    assert not timer.update(1.0, True)
    assert not timer.update(1.9, True)
    assert timer.update(2.0, True)


def test_zero_hold_is_immediate_and_reset_forgets() -> None:
    assert ClearFor(0.0).update(5.0, True)
    timer = ClearFor(1.0)
    timer.update(0.0, True)
    timer.reset()
    assert not timer.update(1.5, True)


def test_release_corridor_is_longer_by_the_margin_only() -> None:
    corridor = CorridorConfig(distance_m=1.1, half_width_m=0.3, start_m=0.2)
    longer = release_corridor(corridor, 0.2)
    assert longer.distance_m == 1.1 + 0.2
    assert (longer.half_width_m, longer.start_m) == (0.3, 0.2)
