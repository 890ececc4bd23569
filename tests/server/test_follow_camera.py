"""The follow camera's geometry."""

from __future__ import annotations

import math

import pytest

from hexapod.server.follow_camera import (
    FRAME_DISTANCE_M,
    MAX_DISTANCE_M,
    MIN_DISTANCE_M,
    MIN_ELEVATION,
    follow,
    framed,
)


def _dist(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    return math.dist(a, b)


def test_follow_keeps_the_direction_and_moves_with_the_robot() -> None:
    eye, look = (-0.6, 0.0, 0.5), (0.0, 0.0, 0.0)
    new_eye, new_look = follow(eye, look, (2.0, 1.0, 0.0))
    assert new_look == (2.0, 1.0, 0.0)
    assert _dist(new_eye, new_look) == pytest.approx(_dist(eye, look))
    direction = [(new_eye[i] - new_look[i]) / _dist(new_eye, new_look) for i in range(3)]
    assert direction == pytest.approx(
        [-0.6 / math.hypot(0.6, 0.5), 0.0, 0.5 / math.hypot(0.6, 0.5)]
    )


@pytest.mark.parametrize(
    ("d", "expected"), [(5.0, MAX_DISTANCE_M), (0.1, MIN_DISTANCE_M), (1.0, 1.0)]
)
def test_follow_holds_a_readable_distance(d: float, expected: float) -> None:
    eye = (0.0, -d * 0.8, d * 0.6)
    new_eye, new_look = follow(eye, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert _dist(new_eye, new_look) == pytest.approx(expected)


def test_follow_never_looks_from_below_the_floor() -> None:
    new_eye, new_look = follow((1.0, 0.0, -0.5), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    d = _dist(new_eye, new_look)
    assert new_eye[2] / d == pytest.approx(MIN_ELEVATION)


def test_framed_is_behind_the_heading() -> None:
    for yaw in (0.0, math.pi / 2, -2.0):
        eye, look = framed((1.0, 2.0, 0.1), yaw)
        assert _dist(eye, look) == pytest.approx(FRAME_DISTANCE_M)
        ahead = math.cos(yaw) * (eye[0] - 1.0) + math.sin(yaw) * (eye[1] - 2.0)
        assert ahead < 0 and eye[2] > look[2]
