"""Request bodies of the REST API and their checks: invalid input never becomes a message.

Limits come from the robot configuration the server was started with (the same TOML as
robot-core's ``--config``); robot-core checks every command again on arrival.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from robot_core.config import CommandLimits, RobotConfig
from robot_core.mapping.grid import PLANNING_GRID
from robot_core.messages import (
    BUTTON_MODES,
    MODE_BUTTONS,
    EStopCommand,
    GoalCommand,
    Mode,
    ModeCommand,
    SimBoxCommand,
    TeleopCommand,
)


class InvalidRequest(ValueError):
    """A request that is well-formed JSON but asks for something out of range (HTTP 422)."""


class ModeRequest(BaseModel):
    """Press one of the six buttons: give the mode number (1–6) or the button (L6 … R1)."""

    model_config = ConfigDict(extra="forbid")
    mode: int | None = Field(default=None, description="mode number 1–6", examples=[1])
    button: str | None = Field(
        default=None, description="L6, L5, L4, R3, R2 or R1", examples=["L6"]
    )


class TeleopRequest(BaseModel):
    """A body velocity request, good for ``ttl_s`` seconds (robot-core's dead-man)."""

    model_config = ConfigDict(extra="forbid")
    forward_m_s: float = Field(default=0.0, examples=[0.1])
    sideways_m_s: float = 0.0
    yaw_rate_rad_s: float = 0.0
    ttl_s: Annotated[float, Field(description="time-to-live (s)")] = 0.5
    source: str = Field(default="api", description="who drives: api, keyboard, joystick, gamepad")


@dataclass(frozen=True)
class Limits:
    """What the server accepts, from the robot configuration."""

    max_forward_m_s: float
    max_sideways_m_s: float
    max_yaw_rate_rad_s: float
    max_ttl_s: float
    commands: CommandLimits
    """Names, sources, box sizes, goal range: robot-core refuses by the same object."""

    @classmethod
    def from_config(cls, config: RobotConfig) -> Limits:
        return cls(
            max_forward_m_s=config.gait.max_forward_m_s,
            max_sideways_m_s=config.gait.max_sideways_m_s,
            max_yaw_rate_rad_s=config.gait.max_yaw_rate_rad_s,
            max_ttl_s=config.safety.max_teleop_ttl_s,
            commands=config.limits,
        )


def mode_command(request: ModeRequest, seq: int) -> ModeCommand:
    """The :class:`ModeCommand` of ``request``; :class:`InvalidRequest` says what is wrong."""
    buttons = ", ".join(MODE_BUTTONS.values())
    if (request.mode is None) == (request.button is None):
        raise InvalidRequest(f"give exactly one of 'mode' (1–6) or 'button' ({buttons})")
    if request.button is not None:
        mode = BUTTON_MODES.get(request.button.upper())
        if mode is None:
            raise InvalidRequest(f"unknown button {request.button!r}; buttons are {buttons}")
    else:
        number = request.mode if request.mode is not None else 0
        try:
            mode = Mode(number)
        except ValueError:
            raise InvalidRequest(f"unknown mode {number}; modes are 1–6") from None
    return ModeCommand(mode=int(mode), stamp_s=time.time(), seq=seq)


def teleop_command(request: TeleopRequest, limits: Limits, seq: int) -> TeleopCommand:
    """The :class:`TeleopCommand` of ``request``; :class:`InvalidRequest` names the bad value."""
    checks = (
        ("forward_m_s", request.forward_m_s, limits.max_forward_m_s, "m/s"),
        ("sideways_m_s", request.sideways_m_s, limits.max_sideways_m_s, "m/s"),
        ("yaw_rate_rad_s", request.yaw_rate_rad_s, limits.max_yaw_rate_rad_s, "rad/s"),
    )
    for name, value, limit, unit in checks:
        if not math.isfinite(value) or abs(value) > limit + 1e-9:
            raise InvalidRequest(f"{name} must be within ±{limit:g} {unit}, not {value:g}")
    if not math.isfinite(request.ttl_s) or not 0.0 < request.ttl_s <= limits.max_ttl_s:
        raise InvalidRequest(f"ttl_s must be in (0, {limits.max_ttl_s:g}] s, not {request.ttl_s:g}")
    if not limits.commands.source_ok(request.source):
        n = limits.commands.source_max_chars
        raise InvalidRequest(f"source must be 1–{n} letters, digits, '.', '_' or '-'")
    return TeleopCommand(
        forward_m_s=request.forward_m_s,
        sideways_m_s=request.sideways_m_s,
        yaw_rate_rad_s=request.yaw_rate_rad_s,
        ttl_s=request.ttl_s,
        source=request.source,
        stamp_s=time.time(),
        seq=seq,
    )


def estop_command(engaged: bool, seq: int, source: str = "api") -> EStopCommand:
    return EStopCommand(engaged=engaged, source=source, stamp_s=time.time(), seq=seq)


#: Half-size (m) of the map around the start: boxes must stand on it (robot-core refuses the
#: same, from the same grid).
MAP_HALF_SIZE_M = -PLANNING_GRID.min_m


class GoalRequest(BaseModel):
    """A navigation goal in the world frame (m); mode 5 plans and walks to it."""

    model_config = ConfigDict(extra="forbid")
    x_m: float = Field(examples=[1.2])
    y_m: float = Field(examples=[-0.4])
    tolerance_m: float | None = Field(
        default=None,
        description="if the goal's cell proves blocked (an obstacle's margin or unseen far "
        "side), stop at the nearest free cell this near (m); default 0.3",
        examples=[0.3],
    )


class BoxRequest(BaseModel):
    """A box dropped on the simulated floor: footprint centre, side and height (m)."""

    model_config = ConfigDict(extra="forbid")
    name: str | None = Field(default=None, description="unique name; generated when omitted")
    x_m: float = Field(examples=[1.0])
    y_m: float = Field(examples=[0.0])
    size_m: float = Field(default=0.3, description="side of the square footprint")
    height_m: float = Field(default=0.3, examples=[0.3])


def _finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise InvalidRequest(f"{name} must be a finite number, not {value}")


def goal_command(request: GoalRequest, seq: int, limits: CommandLimits) -> GoalCommand:
    bound = limits.goal_max_abs_m
    for name, value in (("x_m", request.x_m), ("y_m", request.y_m)):
        _finite(name, value)
        if abs(value) > bound:
            raise InvalidRequest(f"{name} must be within ±{bound:g} m, not {value:g}")
    tol = request.tolerance_m
    if tol is not None:
        _finite("tolerance_m", tol)
        if not 0 <= tol <= bound:
            raise InvalidRequest(f"tolerance_m must be within 0..{bound:g} m, not {tol:g}")
    return GoalCommand(
        x_m=request.x_m, y_m=request.y_m, tolerance_m=tol, stamp_s=time.time(), seq=seq
    )


def cancel_goal_command(seq: int) -> GoalCommand:
    return GoalCommand(cancel=True, stamp_s=time.time(), seq=seq)


def box_command(request: BoxRequest, seq: int, limits: CommandLimits) -> SimBoxCommand:
    name = request.name if request.name is not None else f"drop-{seq % 1_000_000:06d}"
    if not limits.name_ok(name):
        n = limits.name_max_chars
        raise InvalidRequest(f"name must be 1–{n} letters, digits, '.', '_' or '-'")
    for field_name, value in (("x_m", request.x_m), ("y_m", request.y_m)):
        _finite(field_name, value)
        if abs(value) > MAP_HALF_SIZE_M:
            limit = MAP_HALF_SIZE_M
            raise InvalidRequest(f"{field_name} must be within ±{limit:g} m, not {value:g}")
    for field_name, value, lo, hi in (
        ("size_m", request.size_m, *limits.box_side_m),
        ("height_m", request.height_m, *limits.box_height_m),
    ):
        _finite(field_name, value)
        if not lo <= value <= hi:
            raise InvalidRequest(f"{field_name} must be within {lo:g}–{hi:g} m, not {value:g}")
    return SimBoxCommand(
        action="add",
        name=name,
        center_m=(request.x_m, request.y_m, request.height_m / 2),
        size_m=(request.size_m, request.size_m, request.height_m),
        stamp_s=time.time(),
        seq=seq,
    )


def remove_box_command(name: str, seq: int, limits: CommandLimits) -> SimBoxCommand:
    if not limits.name_ok(name):
        n = limits.name_max_chars
        raise InvalidRequest(f"box name must be 1–{n} letters, digits, '.', '_' or '-'")
    return SimBoxCommand(action="remove", name=name, stamp_s=time.time(), seq=seq)
