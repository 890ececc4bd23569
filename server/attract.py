"""Attract mode (issue 15): with no operator for ``attract.idle_s`` the robot performs by
itself; an operator taking control (or anybody's command) ends it at once.

Idle means: nobody holds the robot's lease and no command came (any non-GET under ``/api``
except client registration and heartbeats) for ``idle_s`` (default 60 s). It runs only on a
robot in the ``fair`` scene (its acts walk that layout, :mod:`server.attract_script`), not
while the e-stop is latched or the robot maps the room or walks a mission somebody started
(its nav status says so), and never with ``--no-attract``. The acts loop until
interrupted; the kiosk view shows their captions (``GET /api/robots/{id}/attract``). On an
interruption the robot is stopped (zero teleop, goal cancelled, a box it dropped removed,
mode 1) and the idle clock starts again.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from fastapi import APIRouter, FastAPI, HTTPException, Request, Response
from pydantic import BaseModel, Field

from hexapod.server.attract_script import ACTS
from hexapod.server.console import Console, NoAnswer, RobotNotFound
from hexapod.server.lease import LeaseBook
from hexapod.server.lease_api import stop_robot
from hexapod.server.responses import errors
from robot_core import fair_layout
from robot_core.config import AttractConfig
from robot_core.messages import (
    GoalCommand,
    Mode,
    ModeCommand,
    NavStatus,
    RobotState,
    SimBoxCommand,
    TeleopCommand,
)

__all__ = ["Attract", "Readiness", "install_attract", "readiness", "router"]

log = logging.getLogger(__name__)

router = APIRouter(prefix="/api", tags=["attract"])

SENDER = "attract mode"
FAIR_SCENE = "fair"
CHECK_PERIOD_S = 0.25
NOT_ACTIVITY = ("/api/clients", "/api/view3d")
"""Requests that are not an operator's activity: registering, renaming, heartbeats, the 3D
view's camera options."""


class Readiness(Enum):
    """Whether attract mode may start now, or why not."""

    READY = "ready"
    DISABLED = "attract mode is off (--no-attract or attract.enabled = false)"
    OFFLINE = "the robot is not online"
    NOT_FAIR = "attract mode needs the fair scene (hexapod demo --scene fair)"
    HELD = "an operator has control"
    ESTOP = "the e-stop is engaged"
    BUSY = "the robot is doing what it was asked (mapping the room, or a mission)"
    RECENT = "somebody used the robot recently"


def readiness(
    *,
    enabled: bool,
    online: bool,
    scene: str | None,
    holder: str | None,
    estop: bool,
    idle_for_s: float,
    idle_s: float,
    busy: bool = False,
) -> Readiness:
    """Pure: may attract mode start, given what the console knows now?"""
    if not enabled:
        return Readiness.DISABLED
    if not online:
        return Readiness.OFFLINE
    if scene != FAIR_SCENE:
        return Readiness.NOT_FAIR
    if holder is not None:
        return Readiness.HELD
    if estop:
        return Readiness.ESTOP
    if busy:
        return Readiness.BUSY
    if idle_for_s < idle_s:
        return Readiness.RECENT
    return Readiness.READY


class AttractStatus(BaseModel):
    robot_id: str
    enabled: bool
    active: bool
    act: str | None = Field(description="the act being shown (patrol, replanning, ...)")
    caption: str | None = Field(description="what the kiosk view shows")
    idle_s: float = Field(description="idle time before it starts (s)")
    idle_for_s: float = Field(description="how long nobody has used the robot (s)")
    waiting_because: str | None = Field(description="why it is not running, when it is not")
    last_stop: str | None = Field(description="why it last ended")
    acts_started: int


@dataclass
class _Show:
    task: asyncio.Task[None] | None = None
    act: str | None = None
    caption: str | None = None
    boxes: list[str] = field(default_factory=list)


class _ConsoleDriver:
    """The :class:`~server.attract_script.Driver` of one robot, over the console."""

    def __init__(self, console: Console, robot_id: str, show: _Show) -> None:
        self.console = console
        self.robot_id = robot_id
        self.show = show

    def _seq(self) -> int:
        return self.console.directory.next_seq()

    async def _ask(self, command: Any) -> bool:
        try:
            reply = await asyncio.to_thread(
                self.console.request, self.robot_id, command, sender=SENDER
            )
        except (NoAnswer, RobotNotFound) as exc:
            log.info("attract: %s", exc)
            return False
        if not reply.ok:
            log.info("attract: %s refused: %s", type(command).__name__, reply.reason)
        return reply.ok

    def caption(self, text: str) -> None:
        self.show.caption = text

    async def mode(self, mode: Mode) -> None:
        await self._ask(ModeCommand(mode=int(mode), stamp_s=time.time(), seq=self._seq()))

    async def goal(self, x_m: float, y_m: float) -> bool:
        return await self._ask(GoalCommand(x_m=x_m, y_m=y_m, stamp_s=time.time(), seq=self._seq()))

    async def cancel_goal(self) -> None:
        await self._ask(GoalCommand(cancel=True, stamp_s=time.time(), seq=self._seq()))

    def teleop(self, forward_m_s: float = 0.0, yaw_rate_rad_s: float = 0.0) -> None:
        command = TeleopCommand(
            forward_m_s=forward_m_s, yaw_rate_rad_s=yaw_rate_rad_s, ttl_s=0.5, source="attract",
            stamp_s=time.time(), seq=self._seq(),
        )  # fmt: skip
        with contextlib.suppress(RobotNotFound):
            self.console.send(self.robot_id, command, sender=SENDER)

    async def add_box(self, x_m: float, y_m: float, side_m: float) -> str | None:
        name = f"attract-{self._seq() % 1_000_000:06d}"
        z = fair_layout.STAGE_HEIGHT_M + side_m / 2  # standing on the stage
        command = SimBoxCommand(
            action="add", name=name, center_m=(x_m, y_m, z), size_m=(side_m, side_m, side_m),
            stamp_s=time.time(), seq=self._seq(),
        )  # fmt: skip
        if not await self._ask(command):
            return None
        self.show.boxes.append(name)
        return name

    async def remove_box(self, name: str) -> None:
        command = SimBoxCommand(action="remove", name=name, stamp_s=time.time(), seq=self._seq())
        await self._ask(command)
        with contextlib.suppress(ValueError):
            self.show.boxes.remove(name)

    def state(self) -> RobotState | None:
        sample = self.console.directory.latest(self.robot_id)
        return None if sample is None else sample.state

    def nav(self) -> NavStatus | None:
        return self.console.directory.nav(self.robot_id)

    def event_kinds_since(self, mark: int) -> tuple[int, list[str]]:
        new_mark, events = self.console.directory.events_since(self.robot_id, mark)
        return new_mark, [e.kind for e in events]

    async def sleep(self, seconds: float) -> None:
        await asyncio.sleep(seconds)


class Attract:
    """The idle watcher and the running show of one robot (the console's default robot)."""

    def __init__(
        self, console: Console, leases: LeaseBook, config: AttractConfig, enabled: bool = True
    ) -> None:
        self.console = console
        self.leases = leases
        self.config = config
        self.enabled = enabled and config.enabled
        self.robot_id = console.config.robot_id
        self.last_activity_s = time.monotonic()
        self.show: _Show | None = None
        self.last_stop: str | None = None
        self.acts_started = 0
        self._cleanups: set[asyncio.Task[None]] = set()

    # -- what the console knows ------------------------------------------------------------

    def _readiness(self, now_s: float) -> Readiness:
        directory = self.console.directory
        online = directory.is_online(self.robot_id)
        scene = directory.scene(self.robot_id)
        sample = directory.latest(self.robot_id)
        holder = self.leases.holder(self.robot_id)
        nav = directory.nav(self.robot_id)
        mission = (
            nav is not None
            and bool(nav.mission_waypoints_xy_m)
            and (nav.mission_loop or nav.mission_index < len(nav.mission_waypoints_xy_m))
        )
        return readiness(
            enabled=self.enabled,
            online=online,
            scene=scene.scene if scene is not None else None,
            holder=holder.name if holder is not None else None,
            estop=bool(sample is not None and sample.state.estop),
            idle_for_s=now_s - self.last_activity_s,
            idle_s=self.config.idle_s,
            busy=nav is not None and (nav.exploring or mission),
        )

    def status(self) -> dict[str, Any]:
        now = time.monotonic()
        why = None if self.show is not None else self._readiness(now)
        return {
            "robot_id": self.robot_id,
            "enabled": self.enabled,
            "active": self.show is not None,
            "act": self.show.act if self.show else None,
            "caption": self.show.caption if self.show else None,
            "idle_s": self.config.idle_s,
            "idle_for_s": round(now - self.last_activity_s, 2),
            "waiting_because": None if why in (None, Readiness.READY) else why.value,
            "last_stop": self.last_stop,
            "acts_started": self.acts_started,
        }

    # -- activity and interruption ---------------------------------------------------------

    def activity(self, what: str) -> None:
        """Somebody used the robot: the idle clock restarts and a running show ends now."""
        self.last_activity_s = time.monotonic()
        if self.show is not None:
            self.stop(f"{what}: attract mode ended")

    def stop(self, why: str) -> None:
        show, self.show = self.show, None
        if show is None:
            return
        if show.task is not None:
            show.task.cancel()
        self.last_stop = why
        log.info("attract mode stopped: %s", why)
        cleanup = asyncio.get_running_loop().create_task(self._stand(show, why))
        self._cleanups.add(cleanup)
        cleanup.add_done_callback(self._cleanups.discard)

    async def _stand(self, show: _Show, why: str) -> None:
        """Stop the robot the show drove: zero teleop and no goal, its boxes gone, mode 1."""
        if show.task is not None:
            with contextlib.suppress(asyncio.CancelledError):
                await show.task
        try:
            await stop_robot(self.console, self.robot_id, why)
            driver = _ConsoleDriver(self.console, self.robot_id, show)
            for name in list(show.boxes):
                await driver.remove_box(name)
            held = self.leases.holder(self.robot_id) is not None
            if not held:  # an operator who took control presses their own modes
                await driver.mode(Mode.WALK)
        except RobotNotFound:
            pass

    # -- running ---------------------------------------------------------------------------

    async def run(self) -> None:
        """For the server's lifetime: start the show when idle, end it when control is taken."""
        while True:
            await asyncio.sleep(CHECK_PERIOD_S)
            now = time.monotonic()
            if self.leases.holder(self.robot_id) is not None:
                self.last_activity_s = now  # an operator in control is activity: idle counts
                # from when the lease ends
            if self.show is not None:
                if self.show.task is None or self.show.task.done():
                    self.show = None
                    continue
                why = self._readiness(now)
                if why in (Readiness.HELD, Readiness.ESTOP, Readiness.OFFLINE):
                    self.stop(why.value)
                continue
            if self._readiness(now) is Readiness.READY:
                self._start()

    def _start(self) -> None:
        show = _Show()
        show.task = asyncio.get_running_loop().create_task(self._perform(show))
        self.show = show
        log.info("attract mode started on %s: nobody used it for %.0f s", self.robot_id,
                 self.config.idle_s)  # fmt: skip

    async def _perform(self, show: _Show) -> None:
        driver = _ConsoleDriver(self.console, self.robot_id, show)
        try:
            while True:
                for act in ACTS:
                    show.act, show.caption = act.name, act.caption
                    self.acts_started += 1
                    log.info("attract: %s", act.name)
                    await act.run(driver)
        except asyncio.CancelledError:
            raise
        except Exception:  # a bug in an act must not take the server down
            log.exception("attract mode failed")
            self.show = None
            self.last_stop = "attract mode failed (see the server log)"


@router.get(
    "/robots/{robot_id}/attract",
    summary="Attract mode: running or not, the act and its caption",
    response_model=AttractStatus,
    responses=errors(404),
)
def attract_status(robot_id: str, request: Request) -> dict[str, Any]:
    attract: Attract = request.app.state.attract
    if robot_id != attract.robot_id:
        raise HTTPException(
            status_code=404,
            detail=f"attract mode runs for {attract.robot_id!r} only, not {robot_id!r}",
        )
    return attract.status()


def install_attract(app: FastAPI) -> None:
    """The status route and the middleware that counts commands as activity. The lifespan
    sets ``app.state.attract`` and runs :meth:`Attract.run`."""

    @app.middleware("http")
    async def note_activity(
        request: Request, call_next: Callable[[Request], Awaitable[Response]]
    ) -> Response:
        path = request.url.path
        if (
            request.method not in ("GET", "HEAD", "OPTIONS")
            and path.startswith("/api/")
            and not path.startswith(NOT_ACTIVITY)
        ):
            attract: Attract | None = getattr(request.app.state, "attract", None)
            if attract is not None:
                attract.activity(f"{request.method} {path}")
        return await call_next(request)

    app.include_router(router)
