"""The async twin of the client: the same calls as :class:`~hexapod.client.Console` and
:class:`~hexapod.client.Robot`, awaited, over ``httpx.AsyncClient`` and ``websockets``.

::

    from hexapod.client.aio import AsyncConsole

    async with AsyncConsole("http://127.0.0.1:8000") as console:
        robot = await console.robot("hexapod")
        await robot.mode("R2")
        result = await (await robot.goal(1.2, -0.4)).wait(timeout_s=60)

Every call runs the same plan (:mod:`hexapod.client.plans`, ``goals``, ``missions``,
``lease``) as the sync client and raises the same typed errors (:mod:`hexapod.client.errors`)
with the same results (``RobotState``, ``GoalResult``, ``MissionResult``, ``TeleopRun``, ...).
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Sequence
from types import TracebackType
from typing import Any, TypeVar

import httpx

from hexapod.client import plans
from hexapod.client.aio_stream import AsyncEventStream, AsyncLease
from hexapod.client.errors import ClientError, Unreachable
from hexapod.client.exploring import (
    ExploreProgress,
    ExploreResult,
    ExploreTracker,
    explore_progress,
    start_explore,
    stop_explore,
    wait_explore,
)
from hexapod.client.goals import GoalResult, GoalTracker, cancel_goal, wait_goal
from hexapod.client.lease import HEARTBEAT_PERIOD_S, register_plan
from hexapod.client.missions import (
    XY,
    MissionProgress,
    MissionResult,
    MissionTracker,
    cancel_mission,
    mission_progress,
    start_mission,
    wait_mission,
)
from hexapod.client.plans import TELEOP_TTL_S, WALL_FACTOR, SimBook, TeleopRun
from hexapod.client.protocol import (
    KEEPALIVE_EXPIRY_S,
    Plan,
    Sleep,
    auth_headers,
    check_url,
    decode_answer,
    ws_url,
)
from hexapod.client.robot import DEFAULT_GOAL_TOLERANCE_M
from hexapod.client.transport import DEFAULT_TIMEOUT_S
from robot_core.messages import Mode, NavStatus, RobotState, SceneInfo

__all__ = [
    "AsyncConsole",
    "AsyncEventStream",
    "AsyncExploreHandle",
    "AsyncGoalHandle",
    "AsyncLease",
    "AsyncMissionHandle",
    "AsyncRobot",
    "AsyncSimControls",
    "AsyncTransport",
    "run_plan_async",
]

T = TypeVar("T")


class AsyncTransport:
    """The async :class:`~hexapod.client.transport.Transport`: one keep-alive connection."""

    def __init__(self, url: str, token: str | None = None, timeout_s: float = DEFAULT_TIMEOUT_S):
        self.url = check_url(url)
        self.token = token
        self.headers: dict[str, str] = {}
        self._http = httpx.AsyncClient(
            base_url=self.url,
            timeout=timeout_s,
            limits=httpx.Limits(keepalive_expiry=KEEPALIVE_EXPIRY_S),
        )

    async def request(self, method: str, path: str, body: object = None) -> Any:
        headers = auth_headers(self.headers, self.token)
        try:
            response = await self._http.request(method, path, json=body, headers=headers or None)
        except httpx.HTTPError as exc:
            raise Unreachable(f"{method} {self.url}{path}: {exc}", None, method, path) from exc
        return decode_answer(response, method, path)

    async def run(self, plan: Plan[T]) -> T:
        return await run_plan_async(self, plan)

    async def get(self, path: str) -> Any:
        return await self.request("GET", path)

    async def post(self, path: str, body: object = None) -> Any:
        return await self.request("POST", path, body)

    async def delete(self, path: str) -> Any:
        return await self.request("DELETE", path)

    async def aclose(self) -> None:
        await self._http.aclose()


async def run_plan_async(transport: AsyncTransport, plan: Plan[T]) -> T:
    """Run a plan of :mod:`hexapod.client.protocol` with awaited requests and sleeps (the
    twin of :func:`hexapod.client.protocol.run_plan`)."""
    try:
        step = next(plan)
        while True:
            if isinstance(step, Sleep):
                await asyncio.sleep(step.seconds)
                step = plan.send(None)
                continue
            try:
                answer = await transport.request(step.method, step.path, step.body)
            except ClientError as exc:
                step = plan.throw(exc)
                continue
            step = plan.send(answer)
    except StopIteration as done:
        return done.value
    finally:
        plan.close()


class AsyncConsole:
    """``async with AsyncConsole(url, token=None, name=None) as console: ...``; ``name``
    registers this client on entering (as :class:`~hexapod.client.Console` does at once)."""

    def __init__(
        self,
        url: str,
        token: str | None = None,
        timeout_s: float = DEFAULT_TIMEOUT_S,
        name: str | None = None,
    ) -> None:
        self.transport = AsyncTransport(url, token, timeout_s)
        self.name = name

    @property
    def url(self) -> str:
        return self.transport.url

    async def register(self, name: str) -> str:
        """Register with the server as a named client; its id (sent with every request)."""
        return await self.transport.run(register_plan(self.transport.headers, name))

    async def info(self) -> dict[str, Any]:
        return await self.transport.run(plans.info())

    async def robots(self) -> list[str]:
        return await self.transport.run(plans.robots())

    async def robot(self, robot_id: str | None = None, require_online: bool = True) -> AsyncRobot:
        """As :meth:`Console.robot`: NotOnline naming who is online."""
        rid = await self.transport.run(plans.robot_id(robot_id, require_online))
        return AsyncRobot(self.transport, rid)

    async def aclose(self) -> None:
        await self.transport.aclose()

    async def __aenter__(self) -> AsyncConsole:
        if self.name is not None:
            await self.register(self.name)
        return self

    async def __aexit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        await self.aclose()


class AsyncRobot:
    """The async :class:`~hexapod.client.Robot`: every method awaited, same arguments."""

    def __init__(self, transport: AsyncTransport, robot_id: str) -> None:
        self.transport = transport
        self.robot_id = robot_id
        self.base = plans.base_path(robot_id)
        self.sim = AsyncSimControls(self)

    def path(self, tail: str) -> str:
        return f"{self.base}/{tail}"

    def lease(self, period_s: float = HEARTBEAT_PERIOD_S) -> AsyncLease:
        return AsyncLease(self, period_s)

    def events(self, timeout_s: float = 10.0) -> AsyncEventStream:
        """``async with robot.events() as frames: async for frame in frames: ...``"""
        headers = auth_headers(self.transport.headers, self.transport.token)
        return AsyncEventStream(ws_url(self.transport.url, self.path("ws")), headers, timeout_s)

    async def state(self) -> RobotState:
        return await self.transport.run(plans.state(self.base))

    async def nav(self) -> NavStatus:
        return await self.transport.run(plans.nav(self.base))

    async def recent_events(self) -> list[Any]:
        return await self.transport.run(plans.recent_events(self.base))

    async def wait_for(
        self,
        predicate: Callable[[RobotState], object],
        timeout_s: float,
        what: str = "the condition",
        poll_s: float = 0.05,
    ) -> RobotState:
        return await self.transport.run(
            plans.wait_for(self.base, predicate, timeout_s, what, poll_s)
        )

    async def mode(self, mode: int | str | Mode, wait_s: float | None = 5.0) -> RobotState | None:
        return await self.transport.run(plans.mode(self.base, mode, wait_s))

    async def teleop(
        self,
        forward_m_s: float = 0.0,
        sideways_m_s: float = 0.0,
        yaw_rate_rad_s: float = 0.0,
        *,
        for_s: float | None = None,
        ttl_s: float = TELEOP_TTL_S,
        stop: bool = True,
        wall_factor: float = WALL_FACTOR,
    ) -> TeleopRun:
        plan = plans.teleop(
            self.base, forward_m_s, sideways_m_s, yaw_rate_rad_s, for_s, ttl_s, stop, wall_factor
        )
        return await self.transport.run(plan)

    async def estop(self) -> None:
        await self.transport.post(self.path("estop"))

    async def release(self) -> None:
        await self.transport.post(self.path("estop/release"))

    async def goal(
        self,
        x_m: float,
        y_m: float,
        tolerance_m: float = DEFAULT_GOAL_TOLERANCE_M,
        *,
        mode5: bool = True,
    ) -> AsyncGoalHandle:
        accepted_s = await self.transport.run(plans.goal(self.base, x_m, y_m, tolerance_m, mode5))
        return AsyncGoalHandle(self, GoalTracker((x_m, y_m), tolerance_m, accepted_s))

    async def cancel_goal(self) -> None:
        await self.transport.run(cancel_goal(self.base))

    async def mission(
        self,
        waypoints_xy_m: Sequence[tuple[float, float]],
        loop: bool = False,
        tolerance_m: float | None = None,
        *,
        mode5: bool = True,
    ) -> AsyncMissionHandle:
        waypoints = tuple((float(x), float(y)) for x, y in waypoints_xy_m)
        plan = start_mission(self.base, waypoints, loop, tolerance_m, mode5)
        accepted_s = await self.transport.run(plan)
        return AsyncMissionHandle(self, MissionTracker(waypoints, loop, accepted_s))

    async def cancel_mission(self) -> None:
        await self.transport.run(cancel_mission(self.base))

    async def explore(self, *, mode5: bool = True) -> AsyncExploreHandle:
        accepted_s = await self.transport.run(start_explore(self.base, mode5))
        return AsyncExploreHandle(self, ExploreTracker(accepted_s))

    async def stop_explore(self) -> None:
        await self.transport.run(stop_explore(self.base))


class AsyncGoalHandle:
    def __init__(self, robot: AsyncRobot, tracker: GoalTracker) -> None:
        self.robot = robot
        self.tracker = tracker

    @property
    def xy_m(self) -> XY:
        return self.tracker.xy_m

    async def cancel(self) -> None:
        await self.robot.cancel_goal()

    async def wait(
        self, timeout_s: float, poll_s: float = 0.25, wall_factor: float = WALL_FACTOR
    ) -> GoalResult:
        plan = wait_goal(self.robot.base, self.tracker, timeout_s, poll_s, wall_factor)
        return await self.robot.transport.run(plan)


class AsyncMissionHandle:
    def __init__(self, robot: AsyncRobot, tracker: MissionTracker) -> None:
        self.robot = robot
        self.tracker = tracker

    @property
    def waypoints_xy_m(self) -> tuple[XY, ...]:
        return self.tracker.waypoints_xy_m

    async def progress(self) -> MissionProgress:
        return await self.robot.transport.run(mission_progress(self.robot.base))

    async def cancel(self) -> None:
        await self.robot.transport.run(cancel_mission(self.robot.base))

    async def wait(
        self,
        timeout_s: float,
        laps: int = 1,
        poll_s: float = 0.25,
        wall_factor: float = WALL_FACTOR,
        on_progress: Callable[[MissionProgress], object] | None = None,
    ) -> MissionResult:
        r = self.robot
        plan = wait_mission(r.base, self.tracker, timeout_s, laps, poll_s, wall_factor, on_progress)
        return await r.transport.run(plan)


class AsyncExploreHandle:
    def __init__(self, robot: AsyncRobot, tracker: ExploreTracker) -> None:
        self.robot = robot
        self.tracker = tracker

    async def progress(self) -> ExploreProgress:
        read = await self.robot.transport.run(explore_progress(self.robot.base))
        return self.tracker.observe(read)

    async def stop(self) -> None:
        await self.robot.transport.run(stop_explore(self.robot.base))

    async def wait(
        self,
        timeout_s: float,
        poll_s: float = 0.5,
        wall_factor: float = WALL_FACTOR,
        on_progress: Callable[[ExploreProgress], object] | None = None,
    ) -> ExploreResult:
        r = self.robot
        plan = wait_explore(r.base, self.tracker, timeout_s, poll_s, wall_factor, on_progress)
        return await r.transport.run(plan)


class AsyncSimControls:
    """``robot.sim`` of the async twin; NotSimulated on a robot without a simulator."""

    def __init__(self, robot: AsyncRobot) -> None:
        self.robot = robot
        self.book = SimBook()

    @property
    def dropped(self) -> list[str]:
        return self.book.dropped

    async def scene(self) -> SceneInfo:
        r = self.robot
        return await r.transport.run(plans.scene(r.base, r.robot_id, self.book))

    async def drop_box(
        self,
        x_m: float,
        y_m: float,
        size_m: float = 0.3,
        height_m: float = 0.3,
        name: str | None = None,
    ) -> str:
        r = self.robot
        plan = plans.drop_box(r.base, r.robot_id, self.book, x_m, y_m, size_m, height_m, name)
        return await r.transport.run(plan)

    async def remove_box(self, name: str) -> None:
        await self.robot.transport.run(plans.remove_box(self.robot.base, self.book, name))

    async def reset(self) -> list[str]:
        return await self.robot.transport.run(plans.reset_sim(self.robot.base, self.book))

    async def respawn(self) -> None:
        r = self.robot
        await r.transport.run(plans.respawn(r.base, r.robot_id, self.book))
