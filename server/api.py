"""The REST API and the state WebSocket (OpenAPI at ``/docs``).

Every route that names a robot answers 404 when that robot is not online; every body is
validated before anything is published (422 with a message that says what was wrong).
Commands are answered with 202: they were published, robot-core decides what happens (its
state and events say so). Mode presses go to robot-core as queries, so its verdict comes
back: 409 while the e-stop is latched (robot-core refuses; its reason verbatim), 422 for an
invalid mode, 504 without an answer. Teleop is published (10 Hz, no round trip); while the
latest state says the e-stop is latched it is answered 409 with robot-core's own reason
text, and robot-core refuses it too (it never trusts the server to have filtered).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import logging
import time
from typing import Annotated, Any

from fastapi import APIRouter, Depends, HTTPException, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import Response

from hexapod.server.access import WS_POLICY_VIOLATION, websocket_allowed
from hexapod.server.console import Console, NoAnswer, RobotNotFound
from hexapod.server.docs import message_schema
from hexapod.server.lease_api import ClientIdHeader, LeasesDep, SenderDep
from hexapod.server.responses import (
    CommandSent,
    EventsResponse,
    InfoResponse,
    RobotsResponse,
    ViewResponse,
    errors,
    refusal_status,
)
from hexapod.server.stream import ChangeHub
from hexapod.server.validation import (
    InvalidRequest,
    ModeRequest,
    TeleopRequest,
    estop_command,
    mode_command,
    teleop_command,
)
from robot_core import codec
from robot_core.bus.remote import RobotDirectory
from robot_core.messages import ESTOP_LATCHED_REASON, SceneInfo

log = logging.getLogger(__name__)

router = APIRouter(prefix="/api")

#: How often the WebSocket re-checks online status when nothing arrives (s).
WS_IDLE_CHECK_S = 0.25


async def get_console(request: Request) -> Console:
    # async: a sync dependency would send every request through the thread pool
    console: Console = request.app.state.console
    return console


ConsoleDep = Annotated[Console, Depends(get_console)]


def _online(console: Console, robot_id: str) -> str:
    try:
        return console.require_online(robot_id)
    except RobotNotFound as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None


def _invalid(exc: InvalidRequest) -> HTTPException:
    return HTTPException(status_code=422, detail=str(exc))


@router.get("/info", summary="Limits, modes and the 3D view's port", response_model=InfoResponse)
def info(console: ConsoleDep) -> dict[str, Any]:
    return console.info()


@router.get(
    "/robots", summary="Robots online (by their liveliness tokens)", response_model=RobotsResponse
)
def robots(console: ConsoleDep) -> dict[str, Any]:
    listed = []
    for robot_id in console.directory.online():
        sample = console.directory.latest(robot_id)
        listed.append(
            {
                "robot_id": robot_id,
                "online_since_s": console.directory.online_since(robot_id),
                "mode": sample.state.mode if sample else None,
                "estop": sample.state.estop if sample else None,
                "state_age_s": time.time() - sample.received_wall_s if sample else None,
            }
        )
    return {"robots": listed}


@router.get(
    "/robots/{robot_id}/state",
    summary="The robot's latest state",
    responses={**message_schema("RobotState"), **errors(404, 503)},
)
def state(robot_id: str, console: ConsoleDep) -> Response:
    _online(console, robot_id)
    sample = console.directory.latest(robot_id)
    if sample is None:
        raise HTTPException(status_code=503, detail=f"robot {robot_id!r} has sent no state yet")
    return Response(
        content=json.dumps(codec.to_builtins(sample.state)), media_type="application/json"
    )


@router.get(
    "/robots/{robot_id}/events",
    summary="The robot's last events, oldest first",
    response_model=EventsResponse,
    responses=errors(404),
)
def events(robot_id: str, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    return {"events": [codec.to_builtins(e) for e in console.directory.events(robot_id)]}


@router.get(
    "/robots/{robot_id}/view",
    summary="Where the 3D view draws the robot",
    response_model=ViewResponse,
    responses=errors(404, 503),
)
def view(robot_id: str, request: Request, console: ConsoleDep) -> dict[str, Any]:
    _online(console, robot_id)
    view3d = request.app.state.view
    position = view3d.robot_position(robot_id) if view3d is not None else None
    if position is None:
        raise HTTPException(status_code=503, detail=f"the 3D view does not draw {robot_id!r} yet")
    return {"robot_id": robot_id, "position_m": position, "viser_port": console.viser_port}


@router.post(
    "/robots/{robot_id}/mode",
    status_code=202,
    summary="Press a mode button (robot-core answers; refused while the e-stop is latched)",
    response_model=CommandSent,
    responses=errors(404, 409, 422, 504),
)
def mode(
    robot_id: str, body: ModeRequest, console: ConsoleDep, sender: SenderDep
) -> dict[str, object]:
    _online(console, robot_id)
    try:
        command = mode_command(body, console.directory.next_seq())
    except InvalidRequest as exc:
        raise _invalid(exc) from None
    try:
        reply = console.request(robot_id, command, sender=sender)
    except RobotNotFound as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None
    except NoAnswer as exc:
        raise HTTPException(status_code=504, detail=str(exc)) from None
    if not reply.ok:
        raise HTTPException(status_code=refusal_status(reply), detail=reply.reason)
    return console.described(robot_id, command)


# Teleop and e-stop run on the event loop (``async def``): they only validate and put one
# express Zenoh sample (never blocks), so the thread-pool hop of a sync endpoint (two thread
# hand-overs, each waiting for the GIL on a busy server) is pure latency.
@router.post(
    "/robots/{robot_id}/teleop",
    status_code=202,
    summary="Drive (until ttl_s runs out); 409 while latched or another client has control",
    response_model=CommandSent,
    responses=errors(404, 409, 422),
)
async def teleop(
    robot_id: str, body: TeleopRequest, console: ConsoleDep, sender: SenderDep
) -> dict[str, object]:
    _online(console, robot_id)
    try:
        command = teleop_command(body, console.limits, console.directory.next_seq())
    except InvalidRequest as exc:
        raise _invalid(exc) from None
    sample = console.directory.latest(robot_id)
    if sample is not None and sample.state.estop:
        raise HTTPException(status_code=409, detail=f"teleop refused: {ESTOP_LATCHED_REASON}")
    return console.send(robot_id, command, sender=sender)


@router.post(
    "/robots/{robot_id}/estop",
    status_code=202,
    summary="Engage the e-stop (latched); works from every client, a watcher's ends the lease",
    response_model=CommandSent,
    responses=errors(404),
)
async def estop(
    robot_id: str, console: ConsoleDep, leases: LeasesDep, client_id: ClientIdHeader = None
) -> dict[str, object]:
    _online(console, robot_id)
    caller = leases.clients.get(client_id or "")
    sent = console.send(
        robot_id,
        estop_command(True, console.directory.next_seq()),
        sender=caller.name if caller else "",
    )
    holder = leases.holder(robot_id)
    if holder is not None and (caller is None or caller.client_id != holder.client_id):
        leases.end(robot_id)
        who = caller.name if caller else "an anonymous client"
        log.warning("e-stop of %s by %s: the lease of %r ended", robot_id, who, holder.name)
    return sent


@router.post(
    "/robots/{robot_id}/estop/release",
    status_code=202,
    summary="Release the e-stop: the robot stands in mode 1, a goal stays paused until R2",
    response_model=CommandSent,
    responses=errors(404, 409),
)
async def estop_release(robot_id: str, console: ConsoleDep, sender: SenderDep) -> dict[str, object]:
    _online(console, robot_id)
    return console.send(robot_id, estop_command(False, console.directory.next_seq()), sender=sender)


@router.websocket("/robots/{robot_id}/ws")
async def state_stream(websocket: WebSocket, robot_id: str) -> None:
    """Streams ``{"type": "state", ...}`` for every new state, ``{"type": "online", ...}`` on
    changes, ``{"type": "event", ...}`` for events, ``map`` / ``nav`` / ``depth`` frames
    when robot-core published new ones and ``scene`` when the sim's boxes changed; answers
    ``{"type": "ping", "t": …}`` with a ``pong`` carrying the same ``t`` (the page measures
    its latency with it).

    Any robot id may be watched, online or not: the page stays connected while a robot
    restarts and shows it offline meanwhile."""
    console: Console = websocket.app.state.console
    hub = console.hub
    await websocket.accept()
    allowed, reason = websocket_allowed(websocket)
    if not allowed:
        await websocket.close(code=WS_POLICY_VIOLATION, reason=reason[:120])
        return
    if hub is None:
        await websocket.close(code=1011, reason="server is starting")
        return
    sender = _Sender(websocket)
    wake = hub.watch(robot_id)
    reader = asyncio.create_task(_answer_pings(sender))
    try:
        await _stream(console, hub, robot_id, sender, wake, reader)
    except (WebSocketDisconnect, RuntimeError):
        pass
    finally:
        hub.unwatch(robot_id, wake)
        reader.cancel()
        with contextlib.suppress(asyncio.CancelledError, WebSocketDisconnect, RuntimeError):
            await reader


#: States a client that acknowledges may have outstanding (≈ 0.5 s at 40 Hz).
STATE_WINDOW = 20


class _Sender:
    """Serialises sends from the streaming loop and the ping answerer.

    Flow control: a client that sends ``{"type": "ack", "n": <states received>}`` gets new
    states only while fewer than :data:`STATE_WINDOW` are unacknowledged, so a slow page
    skips states instead of falling seconds behind in its receive buffer. Clients that never
    ack get every state.
    """

    def __init__(self, websocket: WebSocket) -> None:
        self.websocket = websocket
        self._lock = asyncio.Lock()
        self.states_sent = 0
        self.states_acked: int | None = None

    def may_send_state(self) -> bool:
        acked = self.states_acked
        return acked is None or self.states_sent - acked < STATE_WINDOW

    async def send(self, text: str) -> None:
        async with self._lock:
            await self.websocket.send_text(text)


async def _stream(
    console: Console,
    hub: ChangeHub,
    robot_id: str,
    sender: _Sender,
    wake: asyncio.Event,
    reader: asyncio.Task[None],
) -> None:
    directory = console.directory
    online: bool | None = None
    last_seq: int | None = None
    last_received = 0.0
    event_mark, _ = directory.events_since(robot_id, 0)
    world = _WorldFrames(directory, hub)
    while not reader.done():
        wake.clear()
        now_online = directory.is_online(robot_id)
        if now_online != online:
            online = now_online
            await sender.send(
                json.dumps({"type": "online", "robot_id": robot_id, "online": online})
            )
        sample = directory.latest(robot_id)
        if (
            online
            and sample is not None
            and (sample.state.seq, sample.received_wall_s) != (last_seq, last_received)
            and sender.may_send_state()
        ):
            last_seq, last_received = sample.state.seq, sample.received_wall_s
            sender.states_sent += 1
            await sender.send(hub.state_json(sample).decode())
        event_mark, new_events = directory.events_since(robot_id, event_mark)
        for event in new_events:
            await sender.send(json.dumps({"type": "event", "event": codec.to_builtins(event)}))
        if online:
            for frame in world.frames(robot_id):
                await sender.send(frame.decode())
        with contextlib.suppress(TimeoutError):
            await asyncio.wait_for(wake.wait(), WS_IDLE_CHECK_S)


class _WorldFrames:
    """The map, nav, depth and scene frames one WebSocket has not sent yet."""

    def __init__(self, directory: RobotDirectory, hub: ChangeHub) -> None:
        self.directory = directory
        self.hub = hub
        self.sent: dict[str, object] = {}

    def _new(self, what: str, key: object) -> bool:
        if key is None or self.sent.get(what) == key:
            return False
        self.sent[what] = key
        return True

    def frames(self, robot_id: str) -> list[bytes]:
        out: list[bytes] = []
        nav = self.directory.nav(robot_id)
        if nav is not None and self._new("nav", (nav.seq, nav.stamp_s)):
            out.append(self.hub.nav_json(nav))
        update = self.directory.map(robot_id)
        if update is not None and self._new("map", (update.seq, update.stamp_s)):
            out.append(self.hub.map_json(update))
        depth = self.directory.depth(robot_id)
        if depth is not None and self._new("depth", (depth.seq, depth.stamp_s)):
            out.append(self.hub.depth_json(depth))
        scene = self.directory.scene(robot_id)
        if scene is not None and self._new("scene", (scene.scene, scene.boxes)):
            out.append(_scene_json(scene))
        return out


def _scene_json(scene: SceneInfo) -> bytes:
    body = {"type": "scene", "scene": codec.to_builtins(scene)}
    return json.dumps(body).encode()


async def _answer_pings(sender: _Sender) -> None:
    while True:
        text = await sender.websocket.receive_text()
        try:
            message = json.loads(text)
        except json.JSONDecodeError:
            continue
        if not isinstance(message, dict):
            continue
        if message.get("type") == "ping":
            await sender.send(json.dumps({"type": "pong", "t": message.get("t")}))
        elif message.get("type") == "ack" and isinstance(message.get("n"), int):
            sender.states_acked = message["n"]
