"""One robot of a console: state, modes, teleop, goals, missions, e-stop, the sim, the event
stream. Each call runs the one plan of :mod:`hexapod.client.plans` that the async twin
(:mod:`hexapod.client.aio`) runs too."""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any

from hexapod.client import plans
from hexapod.client.exploring import ExploreHandle, start_explore, stop_explore
from hexapod.client.goals import GoalHandle, cancel_goal
from hexapod.client.lease import HEARTBEAT_PERIOD_S, Lease
from hexapod.client.missions import MissionHandle, cancel_mission, start_mission
from hexapod.client.plans import (
    BUTTONS,
    TELEOP_TTL_S,
    WALL_FACTOR,
    SimBook,
    TeleopRun,
)
from hexapod.client.protocol import auth_headers, ws_url
from hexapod.client.stream import EventStream
from hexapod.client.transport import Transport
from robot_core.messages import Mode, NavStatus, RobotState, SceneInfo

__all__ = ["BUTTONS", "Robot", "SimControls", "TeleopRun"]

log = logging.getLogger(__name__)

DEFAULT_GOAL_TOLERANCE_M = 0.2
"""The client's default ``tolerance_m`` for goals (sent to robot-core, and checked)."""


class Robot:
    """A robot by id on a console. Commands raise the typed errors of
    :mod:`hexapod.client.errors` with the server's sentence."""

    def __init__(self, transport: Transport, robot_id: str) -> None:
        self.transport = transport
        self.robot_id = robot_id
        self.base = plans.base_path(robot_id)
        self.sim = SimControls(self)

    def lease(self, period_s: float = HEARTBEAT_PERIOD_S) -> Lease:
        """The robot's control lease: ``with robot.lease(): ...`` holds it (heartbeat kept);
        another client's commands meanwhile raise LeaseHeld naming this one."""
        return Lease(self, period_s)

    def path(self, tail: str) -> str:
        return f"{self.base}/{tail}"

    # -- reading ----------------------------------------------------------------------------

    def state(self) -> RobotState:
        """The latest state (NotOnline when the robot is not online or has sent none)."""
        return self.transport.run(plans.state(self.base))

    def nav(self) -> NavStatus:
        return self.transport.run(plans.nav(self.base))

    def recent_events(self) -> list[Any]:
        """The server's last 50 events (JSON dicts), oldest first."""
        return self.transport.run(plans.recent_events(self.base))

    def wait_for(
        self,
        predicate: Callable[[RobotState], object],
        timeout_s: float,
        what: str = "the condition",
        poll_s: float = 0.05,
    ) -> RobotState:
        """The first state for which ``predicate`` is true; :class:`Timeout` after
        ``timeout_s`` (wall clock) naming ``what`` and the last state's mode and status."""
        return self.transport.run(plans.wait_for(self.base, predicate, timeout_s, what, poll_s))

    def events(self, timeout_s: float = 10.0) -> EventStream:
        """The robot's WebSocket (states, events, nav, scene, ...) as an iterator."""
        headers = auth_headers(self.transport.headers, self.transport.token)
        return EventStream(ws_url(self.transport.url, self.path("ws")), headers, timeout_s)

    # -- commanding -------------------------------------------------------------------------

    def mode(self, mode: int | str | Mode, wait_s: float | None = 5.0) -> RobotState | None:
        """Press a mode button: 1–6 (or a Mode) or its button name ("L6" … "R1").

        Waits up to ``wait_s`` until the state shows that mode (None: does not wait) and
        returns that state; the server refuses an unknown mode (:class:`Refused`)."""
        return self.transport.run(plans.mode(self.base, mode, wait_s))

    def teleop(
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
        """Drive. Without ``for_s``: one command, valid for ``ttl_s``. With it: re-send every
        0.1 s (the dead-man stays fed) for ``for_s`` seconds of robot time (capped at
        ``wall_factor × for_s`` wall seconds), then send a zero command unless ``stop=False``
        (then the dead-man stops the robot ``ttl_s`` after the last one)."""
        plan = plans.teleop(
            self.base, forward_m_s, sideways_m_s, yaw_rate_rad_s, for_s, ttl_s, stop, wall_factor
        )
        return self.transport.run(plan)

    def estop(self) -> None:
        """Engage the e-stop (latched until :meth:`release`)."""
        self.transport.post(self.path("estop"))

    def release(self) -> None:
        """Release the e-stop (robot-core refuses while a hardware fault stands)."""
        self.transport.post(self.path("estop/release"))

    def goal(
        self,
        x_m: float,
        y_m: float,
        tolerance_m: float = DEFAULT_GOAL_TOLERANCE_M,
        *,
        mode5: bool = True,
    ) -> GoalHandle:
        """Set the mode-5 goal (world frame, m) and return its handle; :class:`Refused` with
        robot-core's reason (outside the map, inside an obstacle, ...). ``tolerance_m`` goes to
        robot-core (the nearest free cell this near when the goal's cell proves blocked) and is
        what the handle checks. ``mode5``: press R2 first when the robot is in another mode."""
        accepted_s = self.transport.run(plans.goal(self.base, x_m, y_m, tolerance_m, mode5))
        return GoalHandle(self, x_m, y_m, tolerance_m, accepted_s)

    def cancel_goal(self) -> None:
        self.transport.run(cancel_goal(self.base))

    def mission(
        self,
        waypoints_xy_m: Sequence[tuple[float, float]],
        loop: bool = False,
        tolerance_m: float | None = None,
        *,
        mode5: bool = True,
    ) -> MissionHandle:
        """Walk ``waypoints_xy_m`` (world frame, m) in order in mode 5, starting over after the
        last when ``loop``; the handle has ``progress()``, ``cancel()`` and ``wait()``.
        :class:`Refused` naming the first refused waypoint (nothing is started then)."""
        waypoints = tuple((float(x), float(y)) for x, y in waypoints_xy_m)
        plan = start_mission(self.base, waypoints, loop, tolerance_m, mode5)
        accepted_s = self.transport.run(plan)
        return MissionHandle(self, waypoints, loop, accepted_s)

    def cancel_mission(self) -> None:
        """Cancel the mission and its current goal."""
        self.transport.run(cancel_mission(self.base))

    def explore(self, *, mode5: bool = True) -> ExploreHandle:
        """Map the room in mode 5: frontier after frontier until none is left; the handle has
        ``progress()``, ``stop()`` and ``wait()``. ``mode5``: press R2 first when needed."""
        return ExploreHandle(self, self.transport.run(start_explore(self.base, mode5)))

    def stop_explore(self) -> None:
        """Stop mapping the room (and its current frontier goal)."""
        self.transport.run(stop_explore(self.base))


class SimControls:
    """The simulator's calls (``robot.sim``); :class:`NotSimulated` on a robot without one."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.book = SimBook()

    @property
    def dropped(self) -> list[str]:
        """Names of the boxes this client dropped and has not removed (what reset() removes)."""
        return self.book.dropped

    @property
    def simulated(self) -> bool | None:
        """Whether the robot has a simulator (None: not asked yet)."""
        return self.book.simulated

    def scene(self) -> SceneInfo:
        """The simulated world (floor, boxes); NotSimulated when the robot has none (the first
        call waits a little for a just-started robot's first scene)."""
        r = self.robot
        return r.transport.run(plans.scene(r.base, r.robot_id, self.book))

    def drop_box(
        self,
        x_m: float,
        y_m: float,
        size_m: float = 0.3,
        height_m: float = 0.3,
        name: str | None = None,
    ) -> str:
        """Drop a square box standing on the floor at (x_m, y_m); its name."""
        r = self.robot
        plan = plans.drop_box(r.base, r.robot_id, self.book, x_m, y_m, size_m, height_m, name)
        return r.transport.run(plan)

    def remove_box(self, name: str) -> None:
        self.robot.transport.run(plans.remove_box(self.robot.base, self.book, name))

    def reset(self) -> list[str]:
        """Remove every box this client dropped (the scene as it started); the names removed.
        The robot stays where it is: :meth:`respawn` puts it back at its start."""
        return self.robot.transport.run(plans.reset_sim(self.robot.base, self.book))

    def respawn(self) -> None:
        """Respawn the robot at its start (facing +x), standing in mode 1, the map afresh."""
        r = self.robot
        r.transport.run(plans.respawn(r.base, r.robot_id, self.book))
