"""Typed bodies of the REST API: what each route answers, and its error answers.

Routes declare ``response_model`` from here and ``responses=errors(...)`` so that OpenAPI
(``/docs``) lists every status a route can give, with the body it carries. Every error body
is :class:`ErrorBody`: one sentence saying what was wrong.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field

from robot_core.messages import CommandReply, Refusal


class ErrorBody(BaseModel):
    detail: str = Field(description="One sentence saying what was wrong.")


_ERROR_TEXT = {
    404: "The robot id is malformed or that robot is not online.",
    409: "Refused: another client has control (the holder named), or by robot-core: the e-stop "
    "is latched (its reason verbatim); release it first.",
    422: "Invalid request (what was wrong), or refused by robot-core (its reason verbatim).",
    503: "Not available yet: no state/map/nav/depth/scene received, or no 3D view.",
    504: "robot-core did not answer the command in time.",
}


def errors(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The ``responses=`` of a route that may answer ``statuses`` (each with :class:`ErrorBody`)."""
    return {s: {"model": ErrorBody, "description": _ERROR_TEXT[s]} for s in statuses}


def refusal_status(reply: CommandReply) -> int:
    """The HTTP status of a refusal by robot-core: 409 while latched, 422 otherwise."""
    return 409 if reply.refusal is Refusal.ESTOP_LATCHED else 422


class TeleopLimits(BaseModel):
    max_forward_m_s: float
    max_sideways_m_s: float
    max_yaw_rate_rad_s: float
    max_ttl_s: float


class TeleopTiming(BaseModel):
    """How a console should send teleop: re-send every ``send_period_s`` with ``ttl_s``."""

    send_period_s: float
    ttl_s: float
    deadman_s: float


class ModeInfo(BaseModel):
    mode: int
    button: str
    title: str


class InfoResponse(BaseModel):
    viser_port: int | None
    viser_path: str | None = Field(
        None,
        description="Where the page embeds the 3D view when it is relayed through this server "
        "behind the access token (bound off-localhost or --token); else null and the view is "
        "on viser_port.",
    )
    limits: TeleopLimits
    teleop: TeleopTiming
    modes: list[ModeInfo]
    default_robot_id: str
    server_instance: str = Field(
        description="Changes whenever the server restarts (the page reconnects its 3D view)."
    )


class RobotListed(BaseModel):
    robot_id: str
    online_since_s: float | None
    mode: int | None
    estop: bool | None
    state_age_s: float | None


class RobotsResponse(BaseModel):
    robots: list[RobotListed]


class CommandSent(BaseModel):
    """A command the server published (or robot-core accepted) for the robot."""

    robot_id: str
    key: str = Field(description="The Zenoh key it travelled on.")
    command: dict[str, Any] = Field(description="The command message as JSON.")


class EventsResponse(BaseModel):
    events: list[dict[str, Any]] = Field(description="Event messages, oldest first.")


class ViewResponse(BaseModel):
    robot_id: str
    position_m: tuple[float, float, float]
    viser_port: int | None


class GoalAccepted(BaseModel):
    robot_id: str
    accepted: bool
    goal_xy_m: tuple[float, float]


class GoalCancelled(BaseModel):
    robot_id: str
    cancelled: bool


class BoxAdded(BaseModel):
    robot_id: str
    name: str
    center_m: tuple[float, float, float]
    size_m: tuple[float, float, float]


class BoxRemoved(BaseModel):
    robot_id: str
    removed: str


class Blob(BaseModel):
    data_b64: str
    shape: list[int]
    dtype: str
    compression: str
    resolution_m: float


class FloorFit(BaseModel):
    found: bool
    normal: tuple[float, float, float]
    offset_m: float


class MapPicture(BaseModel):
    png: str = Field(description="data:image/png;base64 URL")
    bounds_m: tuple[float, float, float, float] = Field(description="x_min, y_min, x_max, y_max")


class MapResponse(BaseModel):
    robot_id: str
    version: int
    stamp_s: float
    grid_min_m: float
    occupancy: Blob
    planning: Blob
    floor: FloorFit
    picture: MapPicture


class DepthResponse(BaseModel):
    robot_id: str
    png: str
    min_range_m: float
    max_range_m: float
    shown_m: tuple[float, float]


class ViewOptionsResponse(BaseModel):
    click_tool: str
    show_floor_fit: bool
    follow: bool
    orbit_rad_s: float = 0.0


class ResetDone(BaseModel):
    robot_id: str
    reset: bool = Field(description="robot-core respawned the robot at the start")
