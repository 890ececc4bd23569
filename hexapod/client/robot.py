"""One robot of a console: state, modes, teleop, goals, e-stop, the sim, the event stream."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import msgspec

from hexapod.client.errors import NotSimulated, ServerError, Timeout
from hexapod.client.goals import WALL_FACTOR, GoalHandle, nav_status
from hexapod.client.lease import HEARTBEAT_PERIOD_S, Lease
from hexapod.client.stream import EventStream
from hexapod.client.transport import Transport
from robot_core.messages import Mode, NavStatus, RobotState, SceneInfo

__all__ = ["BUTTONS", "Robot", "SimControls", "TeleopRun"]

log = logging.getLogger(__name__)

#: The remote's buttons (thesis Table 3.3), as robot_core.messages.Mode numbers them.
BUTTONS = ("L6", "L5", "L4", "R3", "R2", "R1")

TELEOP_PERIOD_S = 0.1
"""How often :meth:`Robot.teleop` re-sends the command (10 Hz, well inside its ttl_s)."""
TELEOP_TTL_S = 0.5
SCENE_WAIT_S = 2.0
"""Robot-clock seconds the first sim call waits for robot-core's scene (published every 1 s)."""
SCENE_WAIT_WALL_S = 20.0


@dataclass(frozen=True)
class TeleopRun:
    """What :meth:`Robot.teleop` sent."""

    commands_sent: int
    start_robot_s: float
    """The robot clock when the first command was sent."""
    last_sent_robot_s: float
    """The newest robot clock seen just before the last (non-stop) command."""
    last_sent_wall_s: float
    """time.time() just before the last (non-stop) command."""
    stopped: bool
    """A zero command was sent at the end (else the dead-man stops the robot after ttl_s)."""


class Robot:
    """A robot by id on a console. Commands raise the typed errors of
    :mod:`hexapod.client.errors` with the server's sentence."""

    def __init__(self, transport: Transport, robot_id: str) -> None:
        self.transport = transport
        self.robot_id = robot_id
        self.sim = SimControls(self)

    def lease(self, period_s: float = HEARTBEAT_PERIOD_S) -> Lease:
        """The robot's control lease: ``with robot.lease(): ...`` holds it (heartbeat kept);
        another client's commands meanwhile raise LeaseHeld naming this one."""
        return Lease(self, period_s)

    def path(self, tail: str) -> str:
        return f"/api/robots/{self.robot_id}/{tail}"

    # -- reading ----------------------------------------------------------------------------

    def state(self) -> RobotState:
        """The latest state (NotOnline when the robot is not online or has sent none)."""
        return msgspec.convert(self.transport.get(self.path("state")), RobotState)

    def nav(self) -> NavStatus:
        return nav_status(self.transport.get(self.path("nav")))

    def recent_events(self) -> list[Any]:
        """The server's last 50 events (JSON dicts), oldest first."""
        return list(self.transport.get(self.path("events"))["events"])

    def wait_for(
        self,
        predicate: Callable[[RobotState], object],
        timeout_s: float,
        what: str = "the condition",
        poll_s: float = 0.05,
    ) -> RobotState:
        """The first state for which ``predicate`` is true; :class:`Timeout` after
        ``timeout_s`` (wall clock) naming ``what`` and the last state's mode and status."""
        deadline = time.monotonic() + timeout_s
        last: RobotState | None = None
        while True:
            last = self.state()
            if predicate(last):
                return last
            if time.monotonic() > deadline:
                raise Timeout(
                    f"timed out after {timeout_s} s waiting for {what} "
                    f"(robot {self.robot_id!r} in mode {last.mode}: {last.mode_status})"
                )
            time.sleep(poll_s)

    def events(self, timeout_s: float = 10.0) -> EventStream:
        """The robot's WebSocket (states, events, nav, scene, ...) as an iterator."""
        ws_url = "ws" + self.transport.url[len("http") :] + self.path("ws")
        headers = {**self.transport.headers}
        if self.transport.token is not None:
            headers["Authorization"] = f"Bearer {self.transport.token}"
        return EventStream(ws_url, headers, timeout_s)

    # -- commanding -------------------------------------------------------------------------

    def mode(self, mode: int | str | Mode, wait_s: float | None = 5.0) -> RobotState | None:
        """Press a mode button: 1–6 (or a Mode) or its button name ("L6" … "R1").

        Waits up to ``wait_s`` until the state shows that mode (None: does not wait) and
        returns that state; the server refuses an unknown mode (:class:`Refused`)."""
        body: dict[str, object] = {"button": mode} if isinstance(mode, str) else {"mode": int(mode)}
        self.transport.post(self.path("mode"), body)
        if wait_s is None:
            return None
        wanted = BUTTONS.index(mode) + 1 if isinstance(mode, str) else int(mode)
        return self.wait_for(lambda s: s.mode == wanted, wait_s, f"mode {wanted}")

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
        body = {
            "forward_m_s": forward_m_s,
            "sideways_m_s": sideways_m_s,
            "yaw_rate_rad_s": yaw_rate_rad_s,
            "ttl_s": ttl_s,
        }
        start_robot_s = robot_s = self.state().stamp_s
        sent, last_wall_s, last_robot_s = 0, time.time(), robot_s
        if for_s is None:
            self.transport.post(self.path("teleop"), body)
            return TeleopRun(1, start_robot_s, robot_s, last_wall_s, stopped=False)
        wall_deadline = time.monotonic() + wall_factor * for_s
        while robot_s - start_robot_s < for_s and time.monotonic() < wall_deadline:
            last_wall_s, last_robot_s = time.time(), robot_s
            self.transport.post(self.path("teleop"), body)
            sent += 1
            time.sleep(TELEOP_PERIOD_S)
            robot_s = self.state().stamp_s
        if stop:
            self.transport.post(self.path("teleop"), {"ttl_s": ttl_s})
        return TeleopRun(sent, start_robot_s, last_robot_s, last_wall_s, stopped=stop)

    def estop(self) -> None:
        """Engage the e-stop (latched until :meth:`release`)."""
        self.transport.post(self.path("estop"))

    def release(self) -> None:
        """Release the e-stop (robot-core refuses while a hardware fault stands)."""
        self.transport.post(self.path("estop/release"))

    def goal(
        self, x_m: float, y_m: float, tolerance_m: float = 0.2, *, mode5: bool = True
    ) -> GoalHandle:
        """Set the mode-5 goal (world frame, m) and return its handle; :class:`Refused` with
        robot-core's reason (outside the map, inside an obstacle, ...). ``mode5``: press R2
        first when the robot is in another mode."""
        if mode5 and self.state().mode != Mode.PLANNING:
            self.mode(Mode.PLANNING)
        accepted_s = self.state().stamp_s
        self.transport.post(self.path("goal"), {"x_m": x_m, "y_m": y_m})
        return GoalHandle(self, x_m, y_m, tolerance_m, accepted_s)

    def cancel_goal(self) -> None:
        self.transport.delete(self.path("goal"))


class SimControls:
    """The simulator's calls (``robot.sim``); :class:`NotSimulated` on a robot without one."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.dropped: list[str] = []
        """Names of the boxes this client dropped and has not removed (what reset() removes)."""
        self.simulated: bool | None = None
        """Whether the robot has a simulator (None: not asked yet)."""

    def scene(self) -> SceneInfo:
        """The simulated world (floor, boxes); NotSimulated when the robot has none.

        robot-core publishes its scene once a second of robot time, so a robot just started
        may not have one yet: the first call waits up to :data:`SCENE_WAIT_S` of robot time
        (a loaded machine's sim runs slower than the wall clock) for it."""
        waiting = self.simulated is None
        first_robot_s = self.robot.state().stamp_s if waiting else 0.0
        wall_deadline = time.monotonic() + SCENE_WAIT_WALL_S
        while True:
            try:
                payload = self.robot.transport.get(self.robot.path("scene"))
            except ServerError as exc:
                if exc.status != 503:
                    raise
                if (
                    waiting
                    and self.robot.state().stamp_s - first_robot_s < SCENE_WAIT_S
                    and time.monotonic() < wall_deadline
                ):
                    time.sleep(0.1)
                    continue
                self.simulated = False
                raise NotSimulated(
                    f"robot {self.robot.robot_id!r} has no simulator ({exc.detail})", 503
                ) from exc
            self.simulated = True
            return msgspec.convert(payload, SceneInfo)

    def drop_box(
        self,
        x_m: float,
        y_m: float,
        size_m: float = 0.3,
        height_m: float = 0.3,
        name: str | None = None,
    ) -> str:
        """Drop a square box standing on the floor at (x_m, y_m); its name."""
        self.scene()  # NotSimulated on a real robot, before anything is sent
        body: dict[str, object] = {"x_m": x_m, "y_m": y_m, "size_m": size_m, "height_m": height_m}
        if name is not None:
            body["name"] = name
        answer = self.robot.transport.post(self.robot.path("sim/boxes"), body)
        dropped = str(answer["name"])
        self.dropped.append(dropped)
        return dropped

    def remove_box(self, name: str) -> None:
        self.robot.transport.delete(self.robot.path(f"sim/boxes/{name}"))
        if name in self.dropped:
            self.dropped.remove(name)

    def reset(self) -> list[str]:
        """Remove every box this client dropped (the scene as it started); the names removed.

        The API has no way to put the robot back at its start: a test that needs that asks
        the plugin for a fresh stack (``@pytest.mark.hexapod(fresh=True)``)."""
        removed = list(self.dropped)
        for name in removed:
            self.remove_box(name)
        return removed
