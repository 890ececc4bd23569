"""The frames of the state WebSocket ``/api/robots/{robot_id}/ws``, for the API docs.

OpenAPI has no WebSocket operations, so the frames are described in the API description
(:data:`WS_DESCRIPTION`) and as schemas named ``Ws…`` (:data:`SERVER_FRAMES`,
:data:`CLIENT_FRAMES`). Every frame is one JSON text message with a ``type``. The schemas
mirror what :mod:`server.api` and :mod:`server.stream` send; a test checks sent frames
against them.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field


class WsOnline(BaseModel):
    """Sent first and whenever the robot's liveliness changes."""

    type: Literal["online"]
    robot_id: str
    online: bool


class WsState(BaseModel):
    """Every new state (40 Hz; fewer for a client that lags, see flow control)."""

    type: Literal["state"]
    published_s: float | None = Field(description="robot-core's wall clock at publication")
    received_s: float = Field(description="the server's wall clock on receipt")
    state: dict[str, Any] = Field(description="a RobotState (see its schema)")


class WsEvent(BaseModel):
    type: Literal["event"]
    event: dict[str, Any] = Field(description="an Event (see its schema)")


class WsFloor(BaseModel):
    found: bool
    normal: tuple[float, float, float]
    offset_m: float


class WsMap(BaseModel):
    """A new map (≤ 5 Hz): the coloured, cropped map as a PNG data URL."""

    type: Literal["map"]
    version: int
    image: str
    bounds_m: tuple[float, float, float, float]
    resolution_m: float
    floor: WsFloor


class WsNav(BaseModel):
    """Mode 5's status, on change and at 2 Hz."""

    type: Literal["nav"]
    nav: dict[str, Any] = Field(description="a NavStatus (see its schema)")


class WsDepth(BaseModel):
    type: Literal["depth"]
    image: str
    min_range_m: float
    max_range_m: float
    shown_m: tuple[float, float]


class WsScene(BaseModel):
    type: Literal["scene"]
    scene: dict[str, Any] = Field(description="a SceneInfo (see its schema)")


class WsPong(BaseModel):
    type: Literal["pong"]
    t: Any = Field(description="the ping's t, unchanged")


class WsPing(BaseModel):
    """Client → server: answered with a pong carrying the same ``t``."""

    type: Literal["ping"]
    t: Any


class WsAck(BaseModel):
    """Client → server: states received so far (opts in to flow control)."""

    type: Literal["ack"]
    n: int


SERVER_FRAMES: tuple[type[BaseModel], ...] = (
    WsOnline, WsState, WsEvent, WsMap, WsNav, WsDepth, WsScene, WsPong,
)  # fmt: skip
CLIENT_FRAMES: tuple[type[BaseModel], ...] = (WsPing, WsAck)
FRAME_OF_TYPE: dict[str, type[BaseModel]] = {
    model.model_fields["type"].annotation.__args__[0]: model  # type: ignore[union-attr]
    for model in (*SERVER_FRAMES, *CLIENT_FRAMES)
}

WS_DESCRIPTION = """\
## WebSocket `GET /api/robots/{robot_id}/ws`

One JSON text message per frame, each with a `type`. Any robot id may be watched, online or
not: the socket stays open while a robot restarts and says so with an `online` frame.

**Server → client:** `online` (first, then on changes; schema `WsOnline`) · `state` (every
new `RobotState`, 40 Hz; `WsState`) · `event` (`WsEvent`) · `map` (≤ 5 Hz; `WsMap`) ·
`nav` (on change and at 2 Hz; `WsNav`) · `depth` (≤ 5 Hz; `WsDepth`) · `scene` (when the
sim's boxes changed; `WsScene`) · `pong` (`WsPong`).

**Client → server:** `{"type": "ping", "t": …}` (answered by a `pong` with the same `t`;
`WsPing`) · `{"type": "ack", "n": <states received>}` (`WsAck`). A client that acks has at
most 20 states in flight: while it lags the server skips states (always sending the newest).
"""
