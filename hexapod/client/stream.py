"""The robot's WebSocket as an iterator of typed frames.

``with robot.events() as frames: for frame in frames: ...`` yields :class:`StateFrame`,
:class:`EventFrame`, :class:`NavFrame`, :class:`SceneFrame`, :class:`OnlineFrame` and, for
the map / depth / pong frames, :class:`OtherFrame` with the decoded JSON. The client never
acknowledges states, so the server sends every one (see docs/api.md, flow control).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from dataclasses import dataclass
from types import TracebackType
from typing import Any

import msgspec
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from hexapod.client.errors import Timeout, Unreachable
from robot_core.messages import Event, NavStatus, RobotState, SceneInfo

__all__ = [
    "EventFrame",
    "EventStream",
    "Frame",
    "NavFrame",
    "OnlineFrame",
    "OtherFrame",
    "SceneFrame",
    "StateFrame",
    "decode_frame",
]


@dataclass(frozen=True)
class StateFrame:
    state: RobotState
    published_s: float | None
    """Wall time robot-core published it (its clock), None when unknown."""
    received_s: float


@dataclass(frozen=True)
class EventFrame:
    event: Event


@dataclass(frozen=True)
class NavFrame:
    nav: NavStatus


@dataclass(frozen=True)
class SceneFrame:
    scene: SceneInfo


@dataclass(frozen=True)
class OnlineFrame:
    robot_id: str
    online: bool


@dataclass(frozen=True)
class OtherFrame:
    kind: str
    data: dict[str, Any]


Frame = StateFrame | EventFrame | NavFrame | SceneFrame | OnlineFrame | OtherFrame


def decode_frame(text: str | bytes) -> Frame:
    """One WebSocket frame of ``/api/robots/{id}/ws`` as a typed frame."""
    data = json.loads(text)
    kind = data.get("type", "")
    if kind == "state":
        return StateFrame(
            msgspec.convert(data["state"], RobotState),
            data.get("published_s"),
            float(data.get("received_s") or 0.0),
        )
    if kind == "event":
        return EventFrame(msgspec.convert(data["event"], Event))
    if kind == "nav":
        return NavFrame(msgspec.convert(data["nav"], NavStatus))
    if kind == "scene":
        return SceneFrame(msgspec.convert(data["scene"], SceneInfo))
    if kind == "online":
        return OnlineFrame(str(data["robot_id"]), bool(data["online"]))
    return OtherFrame(str(kind), data)


class EventStream:
    """An open WebSocket; iterate for frames. ``timeout_s``: the longest wait for one frame
    (:class:`Timeout` after it). Close it (or use ``with``) when done."""

    def __init__(
        self, ws_url: str, headers: dict[str, str] | None = None, timeout_s: float = 10.0
    ) -> None:
        self.timeout_s = timeout_s
        try:
            self._ws: ClientConnection = connect(
                ws_url, additional_headers=headers or None, open_timeout=timeout_s
            )
        except (OSError, TimeoutError) as exc:
            raise Unreachable(f"WebSocket {ws_url}: {exc}") from exc
        self.url = ws_url

    def next(self, timeout_s: float | None = None) -> Frame:
        """The next frame; :class:`Timeout` when none arrives in ``timeout_s``."""
        wait_s = self.timeout_s if timeout_s is None else timeout_s
        try:
            text = self._ws.recv(timeout=wait_s)
        except TimeoutError:
            raise Timeout(f"no frame on {self.url} within {wait_s} s") from None
        except ConnectionClosed as exc:
            raise Unreachable(f"WebSocket {self.url} closed: {exc}") from exc
        return decode_frame(text)

    def states(self, for_s: float) -> list[StateFrame]:
        """Every state frame that arrives during the next ``for_s`` seconds (wall clock)."""
        out: list[StateFrame] = []
        deadline = time.monotonic() + for_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                frame = self.next(left)
            except Timeout:
                break
            if isinstance(frame, StateFrame):
                out.append(frame)
        return out

    def __iter__(self) -> Iterator[Frame]:
        while True:
            try:
                yield self.next()
            except Unreachable:
                return

    def close(self) -> None:
        self._ws.close()

    def __enter__(self) -> EventStream:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
