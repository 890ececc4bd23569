"""The server's request checks and robot-core's command checks refuse exactly the same boxes."""

from __future__ import annotations

import dataclasses

import pytest

from hexapod.server.validation import BoxRequest, InvalidRequest, box_command
from robot_core.config import CommandLimits, RobotConfig
from robot_core.errors import InvalidCommand
from robot_core.messages import SimBoxCommand
from robot_core.runtime.core import validate_box

CONFIG = RobotConfig()

CASES = [
    ("ok", 0.3, 0.3),
    ("x" * 48, 0.3, 0.3),
    ("x" * 49, 0.3, 0.3),  # name too long
    ("bad name", 0.3, 0.3),  # a space
    ("small", 0.04, 0.3),  # side under 0.05 m
    ("big", 2.5, 0.3),  # side over 2 m
    ("flat", 0.3, 0.01),  # height under 0.02 m
    ("tall", 0.3, 1.5),  # height over 1 m
    ("edge", 2.0, 1.0),
]


def _server_accepts(
    name: str, side: float, height: float, limits: CommandLimits, x_m: float = 1.0
) -> bool:
    try:
        box_command(
            BoxRequest(name=name, x_m=x_m, y_m=0.0, size_m=side, height_m=height), 1, limits
        )
    except InvalidRequest:
        return False
    return True


def _core_accepts(
    name: str, side: float, height: float, config: RobotConfig, x_m: float = 1.0
) -> bool:
    command = SimBoxCommand(
        action="add", name=name, size_m=(side, side, height), center_m=(x_m, 0.0, height / 2)
    )
    try:
        validate_box(command, config)
    except InvalidCommand:
        return False
    return True


@pytest.mark.parametrize(("name", "side", "height"), CASES)
def test_server_and_robot_core_agree(name: str, side: float, height: float) -> None:
    assert _server_accepts(name, side, height, CONFIG.limits) == _core_accepts(
        name, side, height, CONFIG
    )


def test_the_limits_come_from_the_config() -> None:
    wide = dataclasses.replace(CONFIG, limits=CommandLimits(box_side_m=(0.05, 3.0)))
    assert not _core_accepts("big", 2.5, 0.3, CONFIG)
    assert _core_accepts("big", 2.5, 0.3, wide)
    assert _server_accepts("big", 2.5, 0.3, wide.limits)


@pytest.mark.parametrize("x_m", [9.9, 10.0, 10.1, -10.5])
def test_box_centre_must_be_on_the_map_on_both_sides(x_m: float) -> None:
    assert _server_accepts("b", 0.3, 0.3, CONFIG.limits, x_m) == _core_accepts(
        "b", 0.3, 0.3, CONFIG, x_m
    )
