"""Mission bookkeeping: order, looping, refusals."""

from __future__ import annotations

import pytest

from robot_core.errors import InvalidCommand
from robot_core.navigation.mission import Mission


def test_waypoints_in_order_then_done() -> None:
    m = Mission(((1.0, 0.0), (2.0, 0.0), (2.0, 1.0)))
    assert m.current == (1.0, 0.0)
    assert m.advance() == (2.0, 0.0) and m.advance() == (2.0, 1.0)
    assert m.advance() is None and m.done and m.laps == 1 and m.visited == [0, 1, 2]
    assert m.advance() is None  # stays done


def test_a_looping_mission_starts_over() -> None:
    m = Mission(((1.0, 0.0), (0.0, 0.0)), loop=True)
    seen = [m.advance() for _ in range(5)]
    assert seen == [(0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]
    assert m.laps == 2 and not m.done and m.visited == [0, 1, 0, 1, 0]


def test_refusals() -> None:
    with pytest.raises(InvalidCommand, match="1 to 100 waypoints"):
        Mission(())
    with pytest.raises(InvalidCommand, match="at least 2"):
        Mission(((1.0, 0.0),), loop=True)
