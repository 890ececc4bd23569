"""The plans of a robot's calls (see :mod:`hexapod.client.protocol`): state, modes, teleop,
goals, e-stop and the simulator, each defined once for the sync and the async client.

``base`` is the robot's API prefix, ``/api/robots/{robot_id}``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import msgspec

from hexapod.client.errors import NotOnline, NotSimulated, ServerError, Timeout
from hexapod.client.protocol import Plan, Sleep, call
from robot_core.messages import Mode, NavStatus, RobotState, SceneInfo

__all__ = [
    "BUTTONS",
    "SCENE_WAIT_S",
    "SCENE_WAIT_WALL_S",
    "TELEOP_PERIOD_S",
    "TELEOP_TTL_S",
    "WALL_FACTOR",
    "SimBook",
    "TeleopRun",
    "base_path",
    "drop_box",
    "goal",
    "info",
    "mode",
    "nav",
    "recent_events",
    "remove_box",
    "reset_sim",
    "robot_id",
    "robots",
    "scene",
    "state",
    "teleop",
    "wait_for",
]

#: The remote's buttons (thesis Table 3.3), as robot_core.messages.Mode numbers them.
BUTTONS = ("L6", "L5", "L4", "R3", "R2", "R1")

TELEOP_PERIOD_S = 0.1
"""How often a timed teleop re-sends the command (10 Hz, well inside its ttl_s)."""
TELEOP_TTL_S = 0.5
SCENE_WAIT_S = 2.0
"""Robot-clock seconds the first sim call waits for robot-core's scene (published every 1 s)."""
SCENE_WAIT_WALL_S = 20.0
WALL_FACTOR = 5.0
"""Waits on the robot's clock give up after this many times as long on the wall clock (a
simulator on a loaded machine was measured at 0.2× real time)."""


def base_path(robot_id: str) -> str:
    return f"/api/robots/{robot_id}"


@dataclass(frozen=True)
class TeleopRun:
    """What a teleop call sent."""

    commands_sent: int
    start_robot_s: float
    """The robot clock when the first command was sent."""
    last_sent_robot_s: float
    """The newest robot clock seen just before the last (non-stop) command."""
    last_sent_wall_s: float
    """time.time() just before the last (non-stop) command."""
    stopped: bool
    """A zero command was sent at the end (else the dead-man stops the robot after ttl_s)."""


@dataclass
class SimBook:
    """What a client knows of a robot's simulator."""

    dropped: list[str] = field(default_factory=list)
    """Names of the boxes this client dropped and has not removed (what reset() removes)."""
    simulated: bool | None = None
    """Whether the robot has a simulator (None: not asked yet)."""


# -- the console ------------------------------------------------------------------------------


def info() -> Plan[dict[str, Any]]:
    """Limits, modes, the 3D view's port and the default robot id (``/api/info``)."""
    return dict((yield from call("GET", "/api/info")))


def robots() -> Plan[list[str]]:
    """The ids of the robots online."""
    return [r["robot_id"] for r in (yield from call("GET", "/api/robots"))["robots"]]


def robot_id(wanted: str | None, require_online: bool) -> Plan[str]:
    """The robot id ``wanted`` (None: the server's default); :class:`NotOnline` naming the
    robots there are when it is not online (unless ``require_online=False``)."""
    rid = wanted if wanted is not None else str((yield from info())["default_robot_id"])
    if require_online:
        online = yield from robots()
        if rid not in online:
            raise NotOnline(
                f"robot {rid!r} is not online (online: {', '.join(online) or 'none'})", 404
            )
    return rid


# -- reading ----------------------------------------------------------------------------------


def state(base: str) -> Plan[RobotState]:
    """The latest state (NotOnline when the robot is not online or has sent none)."""
    return msgspec.convert((yield from call("GET", f"{base}/state")), RobotState)


def nav(base: str) -> Plan[NavStatus]:
    return msgspec.convert((yield from call("GET", f"{base}/nav")), NavStatus)


def recent_events(base: str) -> Plan[list[Any]]:
    """The server's last 50 events (JSON dicts), oldest first."""
    return list((yield from call("GET", f"{base}/events"))["events"])


def last_event_text(base: str, kinds: tuple[str, ...]) -> Plan[str]:
    """The newest of the server's recent events of these kinds, in words ("" if none): what
    robot-core said about a goal, mission or exploration that ended early."""
    events = yield from recent_events(base)
    texts = [str(e.get("text", "")) for e in events if e.get("kind") in kinds]
    return texts[-1] if texts else ""


def wait_for(
    base: str,
    predicate: Callable[[RobotState], object],
    timeout_s: float,
    what: str,
    poll_s: float,
) -> Plan[RobotState]:
    """The first state for which ``predicate`` is true; :class:`Timeout` after ``timeout_s``
    (wall clock) naming ``what`` and the last state's mode and status."""
    deadline = time.monotonic() + timeout_s
    while True:
        last = yield from state(base)
        if predicate(last):
            return last
        if time.monotonic() > deadline:
            raise Timeout(
                f"timed out after {timeout_s} s waiting for {what} "
                f"(robot {last.robot_id!r} in mode {last.mode}: {last.mode_status})"
            )
        yield Sleep(poll_s)


# -- commanding -------------------------------------------------------------------------------


def mode(base: str, button: int | str | Mode, wait_s: float | None) -> Plan[RobotState | None]:
    """Press a mode button: 1–6 (or a Mode) or its name ("L6" … "R1"); waits up to ``wait_s``
    until the state shows it (None: does not wait). The server refuses an unknown mode."""
    if isinstance(button, str):
        body: dict[str, object] = {"button": button}
        wanted = BUTTONS.index(button) + 1 if button in BUTTONS else None
    else:
        body, wanted = {"mode": int(button)}, int(button)
    yield from call("POST", f"{base}/mode", body)  # an unknown one is refused here (422)
    if wait_s is None or wanted is None:
        return None
    return (yield from wait_for(base, lambda s: s.mode == wanted, wait_s, f"mode {wanted}", 0.05))


def teleop(
    base: str,
    forward_m_s: float,
    sideways_m_s: float,
    yaw_rate_rad_s: float,
    for_s: float | None,
    ttl_s: float,
    stop: bool,
    wall_factor: float,
) -> Plan[TeleopRun]:
    """Without ``for_s``: one command, valid for ``ttl_s``. With it: re-sent every 0.1 s (the
    dead-man stays fed) for ``for_s`` seconds of robot time (capped at ``wall_factor × for_s``
    wall seconds), then a zero command unless ``stop=False``."""
    body = {
        "forward_m_s": forward_m_s,
        "sideways_m_s": sideways_m_s,
        "yaw_rate_rad_s": yaw_rate_rad_s,
        "ttl_s": ttl_s,
    }
    start_robot_s = robot_s = (yield from state(base)).stamp_s
    sent, last_wall_s, last_robot_s = 0, time.time(), robot_s
    if for_s is None:
        yield from call("POST", f"{base}/teleop", body)
        return TeleopRun(1, start_robot_s, robot_s, last_wall_s, stopped=False)
    wall_deadline = time.monotonic() + wall_factor * for_s
    while robot_s - start_robot_s < for_s and time.monotonic() < wall_deadline:
        last_wall_s, last_robot_s = time.time(), robot_s
        yield from call("POST", f"{base}/teleop", body)
        sent += 1
        yield Sleep(TELEOP_PERIOD_S)
        robot_s = (yield from state(base)).stamp_s
    if stop:
        yield from call("POST", f"{base}/teleop", {"ttl_s": ttl_s})
    return TeleopRun(sent, start_robot_s, last_robot_s, last_wall_s, stopped=stop)


def goal(base: str, x_m: float, y_m: float, tolerance_m: float | None, mode5: bool) -> Plan[float]:
    """Set the mode-5 goal (pressing R2 first when ``mode5`` and the robot is in another
    mode); the robot clock when it was accepted. :class:`Refused` with robot-core's reason."""
    if mode5 and (yield from state(base)).mode != Mode.PLANNING:
        yield from mode(base, Mode.PLANNING, 5.0)
    accepted_s = (yield from state(base)).stamp_s
    body: dict[str, object] = {"x_m": x_m, "y_m": y_m}
    if tolerance_m is not None:
        body["tolerance_m"] = tolerance_m
    yield from call("POST", f"{base}/goal", body)
    return accepted_s


# -- the simulator ----------------------------------------------------------------------------


def scene(base: str, robot_id: str, book: SimBook) -> Plan[SceneInfo]:
    """The simulated world (floor, boxes); NotSimulated when the robot has none.

    robot-core publishes its scene once a second of robot time, so a robot just started may
    not have one yet: the first call waits up to :data:`SCENE_WAIT_S` of robot time (a loaded
    machine's sim runs slower than the wall clock) for it."""
    waiting = book.simulated is None
    first_robot_s = (yield from state(base)).stamp_s if waiting else 0.0
    wall_deadline = time.monotonic() + SCENE_WAIT_WALL_S
    while True:
        try:
            payload = yield from call("GET", f"{base}/scene")
        except ServerError as exc:
            if exc.status != 503:
                raise
            if (
                waiting
                and (yield from state(base)).stamp_s - first_robot_s < SCENE_WAIT_S
                and time.monotonic() < wall_deadline
            ):
                yield Sleep(0.1)
                continue
            book.simulated = False
            raise NotSimulated(f"robot {robot_id!r} has no simulator ({exc.detail})", 503) from exc
        book.simulated = True
        return msgspec.convert(payload, SceneInfo)


def drop_box(
    base: str,
    robot_id: str,
    book: SimBook,
    x_m: float,
    y_m: float,
    size_m: float,
    height_m: float,
    name: str | None,
) -> Plan[str]:
    """Drop a square box standing on the floor at (x_m, y_m); its name."""
    yield from scene(base, robot_id, book)  # NotSimulated on a real robot, before anything
    body: dict[str, object] = {"x_m": x_m, "y_m": y_m, "size_m": size_m, "height_m": height_m}
    if name is not None:
        body["name"] = name
    dropped = str((yield from call("POST", f"{base}/sim/boxes", body))["name"])
    book.dropped.append(dropped)
    return dropped


def remove_box(base: str, book: SimBook, name: str) -> Plan[None]:
    yield from call("DELETE", f"{base}/sim/boxes/{name}")
    if name in book.dropped:
        book.dropped.remove(name)


def respawn(base: str, robot_id: str, book: SimBook) -> Plan[None]:
    """Respawn the simulated robot at its start, standing in mode 1, the map afresh."""
    yield from scene(base, robot_id, book)  # NotSimulated on a real robot, before anything
    yield from call("POST", f"{base}/reset")


def reset_sim(base: str, book: SimBook) -> Plan[list[str]]:
    """Remove every box this client dropped; the names removed."""
    removed = list(book.dropped)
    for name in removed:
        yield from remove_box(base, book, name)
    return removed
