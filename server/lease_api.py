"""REST routes of the control lease, the dependency every command route uses, and the task
that stops a robot whose lease holder went silent.

The server owns client identity: ``POST /api/clients`` registers a name and answers a random
``client_id``, which the client sends as the ``X-Client-Id`` header on every request. Command
routes depend on :data:`SenderDep`: while another client holds the lease they answer **409**
naming the holder; otherwise the command goes on the bus carrying the caller's name
(``sender``).
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Header, HTTPException, Request
from pydantic import BaseModel, ConfigDict, Field

from hexapod.server.console import Console, NoAnswer, RobotNotFound
from hexapod.server.lease import (
    LeaseBook,
    LeaseError,
    LeaseView,
    NotHolder,
    TakeOutcome,
    UnknownClient,
)
from hexapod.server.responses import errors
from hexapod.server.validation import TeleopRequest, cancel_goal_command, teleop_command
from robot_core.config import TakePolicy

log = logging.getLogger(__name__)

router = APIRouter(prefix="/api")

#: The request header that carries the client id the server gave out.
CLIENT_HEADER = "X-Client-Id"

#: How often the expiry task looks at the leases (s).
EXPIRY_PERIOD_S = 0.25

ClientIdHeader = Annotated[
    str | None,
    Header(alias=CLIENT_HEADER, description="the id POST /api/clients gave this client"),
]


def _online(request: Request, robot_id: str) -> None:
    console: Console = request.app.state.console
    try:
        console.require_online(robot_id)
    except RobotNotFound as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None


async def get_leases(request: Request) -> LeaseBook:
    # async: a sync dependency sends every request that uses it through the thread pool
    leases: LeaseBook = request.app.state.leases
    return leases


LeasesDep = Annotated[LeaseBook, Depends(get_leases)]


async def lease_sender(robot_id: str, leases: LeasesDep, client_id: ClientIdHeader = None) -> str:
    """The name a command is sent under; 409 naming the holder when the caller lacks the
    lease another client holds."""
    try:
        return leases.require(robot_id, client_id)
    except NotHolder as exc:
        raise HTTPException(status_code=409, detail=str(exc)) from None


SenderDep = Annotated[str, Depends(lease_sender)]


class ClientRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: str = Field(description="shown to everyone as who has control", examples=["booth laptop"])


class ClientResponse(BaseModel):
    client_id: str
    name: str


class LeaseResponse(BaseModel):
    robot_id: str
    holder_name: str | None = Field(description="who has control; null: nobody")
    held_since_s: float | None
    you_hold: bool
    requested_by: str | None = Field(description="who asks for control (policy ask)")
    you_requested: bool
    policy: TakePolicy
    timeout_s: float = Field(description="the lease is lost this long after the last heartbeat")
    outcome: str | None = Field(default=None, description="of a take: granted or asked")


class AnswerRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")
    grant: bool


def _view(view: LeaseView, outcome: TakeOutcome | None = None) -> dict[str, Any]:
    return {
        "robot_id": view.robot_id,
        "holder_name": view.holder_name,
        "held_since_s": view.held_since_s,
        "you_hold": view.you_hold,
        "requested_by": view.requested_by,
        "you_requested": view.you_requested,
        "policy": view.policy,
        "timeout_s": view.timeout_s,
        "outcome": outcome.value if outcome else None,
    }


def _refused(exc: LeaseError) -> HTTPException:
    return HTTPException(
        status_code=404 if isinstance(exc, UnknownClient) else 409, detail=str(exc)
    )


@router.post(
    "/clients",
    summary="Register a console client: the server gives it an id (send it as X-Client-Id)",
    response_model=ClientResponse,
    responses=errors(422),
)
async def register_client(body: ClientRequest, leases: LeasesDep) -> dict[str, Any]:
    try:
        client = leases.register(body.name, time.monotonic())
    except LeaseError as exc:
        raise HTTPException(status_code=422, detail=str(exc)) from None
    log.info("client %r registered", client.name)
    return {"client_id": client.client_id, "name": client.name}


@router.put(
    "/clients/me",
    summary="Rename this client",
    response_model=ClientResponse,
    responses=errors(404, 422),
)
async def rename_client(
    body: ClientRequest, leases: LeasesDep, client_id: ClientIdHeader = None
) -> dict[str, Any]:
    try:
        client = leases.rename(client_id or "", body.name, time.monotonic())
    except UnknownClient as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None
    except LeaseError as exc:
        raise HTTPException(status_code=422, detail=str(exc)) from None
    return {"client_id": client.client_id, "name": client.name}


@router.post(
    "/clients/me/heartbeat",
    summary="Keep this client (and any lease it holds) alive; send every heartbeat_period_s",
    response_model=ClientResponse,
    responses=errors(404),
)
async def heartbeat(leases: LeasesDep, client_id: ClientIdHeader = None) -> dict[str, Any]:
    try:
        client = leases.heartbeat(client_id or "", time.monotonic())
    except UnknownClient as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None
    return {"client_id": client.client_id, "name": client.name}


@router.get(
    "/robots/{robot_id}/lease",
    summary="Who has control of the robot",
    response_model=LeaseResponse,
    responses=errors(404),
)
async def get_lease(
    robot_id: str, request: Request, leases: LeasesDep, client_id: ClientIdHeader = None
) -> dict[str, Any]:
    _online(request, robot_id)
    return _view(leases.view(robot_id, client_id))


@router.post(
    "/robots/{robot_id}/lease",
    summary="Take control (policy immediate: at once; ask: the holder is asked)",
    response_model=LeaseResponse,
    responses=errors(404),
)
async def take_lease(
    robot_id: str, request: Request, leases: LeasesDep, client_id: ClientIdHeader = None
) -> dict[str, Any]:
    console: Console = request.app.state.console
    try:
        console.require_online(robot_id)
        outcome = leases.take(robot_id, client_id or "", time.monotonic())
    except RobotNotFound as exc:
        raise HTTPException(status_code=404, detail=str(exc)) from None
    except LeaseError as exc:
        raise _refused(exc) from None
    view = leases.view(robot_id, client_id)
    log.info("lease of %s: %s (%s)", robot_id, outcome.value, view.holder_name)
    return _view(view, outcome)


@router.post(
    "/robots/{robot_id}/lease/answer",
    summary="The holder answers a take-control request (policy ask)",
    response_model=LeaseResponse,
    responses=errors(404, 409),
)
async def answer_lease(
    robot_id: str,
    body: AnswerRequest,
    request: Request,
    leases: LeasesDep,
    client_id: ClientIdHeader = None,
) -> dict[str, Any]:
    _online(request, robot_id)
    try:
        leases.answer(robot_id, client_id or "", body.grant, time.monotonic())
    except LeaseError as exc:
        raise _refused(exc) from None
    return _view(leases.view(robot_id, client_id))


@router.delete(
    "/robots/{robot_id}/lease",
    summary="Give control up (only the holder)",
    response_model=LeaseResponse,
    responses=errors(404, 409),
)
async def release_lease(
    robot_id: str, request: Request, leases: LeasesDep, client_id: ClientIdHeader = None
) -> dict[str, Any]:
    _online(request, robot_id)
    try:
        leases.release(robot_id, client_id or "")
    except LeaseError as exc:
        raise _refused(exc) from None
    return _view(leases.view(robot_id, client_id))


async def stop_robot(console: Console, robot_id: str, why: str) -> None:
    """Stop a robot whose lease ended: zero velocity now, and the goal cancelled (a query:
    robot-core takes goals only so; waited for off the event loop)."""
    if not console.directory.is_online(robot_id):
        return
    seq = console.directory.next_seq
    stand = teleop_command(TeleopRequest(ttl_s=0.5, source="lease"), console.limits, seq())
    console.send(robot_id, stand, sender="lease")
    log.warning("robot %s stopped: %s", robot_id, why)
    try:
        await asyncio.to_thread(
            console.request, robot_id, cancel_goal_command(seq()), sender="lease"
        )
    except NoAnswer as exc:
        log.warning("cancelling the goal of %s after the lease ended: %s", robot_id, exc)


async def expire_leases(console: Console, leases: LeaseBook) -> None:
    """Runs for the server's lifetime: ends silent leases and stops their robots."""
    last_s = time.monotonic()
    while True:
        await asyncio.sleep(EXPIRY_PERIOD_S)
        now_s = time.monotonic()
        late_s = now_s - last_s - EXPIRY_PERIOD_S
        last_s = now_s
        if late_s > EXPIRY_PERIOD_S:
            # This loop (and with it the heartbeats' handling) was held up: not their silence.
            log.warning("server event loop stalled %.2f s: lease timers extended", late_s)
            leases.excuse(late_s)
        for lost in leases.expire(now_s):
            why = f"lease of {lost.holder_name!r} lost: no heartbeat for {lost.silent_s:.1f} s"
            try:
                await stop_robot(console, lost.robot_id, why)
            except RobotNotFound:
                log.info("lease of %s ended (robot offline)", lost.robot_id)
