"""The console side of the bus: which robots are online, their latest state, sending commands.

:class:`RobotDirectory` follows every robot on a Zenoh network through its liveliness token
and its state, events, scene and world-model (map, nav, depth) keys. Zenoh callbacks only
decode and store the newest value (one slow callback would stall every key of the session);
listeners added with :meth:`RobotDirectory.add_listener` are told *that* something changed
and must return at once (e.g. ``loop.call_soon_threadsafe``). Commands that robot-core
answers (goal, sim box) go out as queries with :meth:`RobotDirectory.request`.
"""

from __future__ import annotations

import itertools
import logging
import struct
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final, TypeVar

import zenoh

from robot_core import codec, keys
from robot_core.bus.session import undeclare_all
from robot_core.messages import (
    Command,
    CommandReply,
    DepthPreview,
    EStopCommand,
    Event,
    GoalCommand,
    MapUpdate,
    Message,
    ModeCommand,
    NavStatus,
    ResetCommand,
    RobotState,
    SceneInfo,
    SimBoxCommand,
    TeleopCommand,
)

log = logging.getLogger(__name__)

_WALL_STAMP = struct.Struct("<d")
EVENTS_KEPT: Final = 50

MessageT = TypeVar("MessageT", bound=Message)
Listener = Callable[[str, str], None]
"""Called as ``listener(robot_id, what)`` with ``what`` in {"online", "state", "event", "scene",
"map", "nav", "depth"}."""


def wall_stamp_attachment(wall_s: float) -> bytes:
    """The attachment robot-core puts on each state sample: its wall-clock publish time."""
    return _WALL_STAMP.pack(wall_s)


def wall_stamp_from_attachment(attachment: zenoh.ZBytes | None) -> float | None:
    """The publish wall time carried by a sample's attachment, if it has one."""
    if attachment is None:
        return None
    raw = attachment.to_bytes()
    if len(raw) != _WALL_STAMP.size:
        return None
    return float(_WALL_STAMP.unpack(raw)[0])


@dataclass(frozen=True)
class StateSample:
    """A robot's latest state with the wall times it was published and received."""

    state: RobotState
    published_wall_s: float | None
    received_wall_s: float


def command_key(robot_id: str, command: Command) -> str:
    """The key a command travels on."""
    if isinstance(command, TeleopCommand):
        return keys.cmd_teleop(robot_id)
    if isinstance(command, ModeCommand):
        return keys.cmd_mode(robot_id)
    if isinstance(command, EStopCommand):
        return keys.cmd_estop(robot_id)
    if isinstance(command, GoalCommand):
        return keys.cmd_goal(robot_id)
    if isinstance(command, SimBoxCommand):
        return keys.cmd_sim_box(robot_id)
    if isinstance(command, ResetCommand):
        return keys.cmd_reset(robot_id)
    raise TypeError(f"not a command: {type(command).__name__}")


class RobotDirectory:
    """Follows every robot on the network; sends commands to one of them."""

    def __init__(self, session: zenoh.Session) -> None:
        self._session = session
        self._lock = threading.Lock()
        self._online: dict[str, float] = {}
        self._states: dict[str, StateSample] = {}
        self._scenes: dict[str, SceneInfo] = {}
        self._world: dict[tuple[str, str], Message] = {}
        self._events: dict[str, deque[tuple[int, Event]]] = {}
        self._event_count = 0
        self._listeners: list[Listener] = []
        self._publishers: dict[str, zenoh.Publisher] = {}
        # Sequence numbers start at the wall clock in µs so a restarted console keeps counting up.
        self._seq = itertools.count(int(time.time() * 1e6))
        self._declared: list[zenoh.Subscriber] = [
            session.liveliness().declare_subscriber(
                keys.liveliness_all(), self._on_liveliness, history=True
            ),
            session.declare_subscriber(keys.state_all(), self._on_state),
            session.declare_subscriber(keys.events_all(), self._on_event),
            session.declare_subscriber(keys.sim_scene_all(), self._on_scene),
            session.declare_subscriber(keys.map_all(), self._world_callback("map", MapUpdate)),
            session.declare_subscriber(keys.nav_all(), self._world_callback("nav", NavStatus)),
            session.declare_subscriber(
                keys.depth_all(), self._world_callback("depth", DepthPreview)
            ),
        ]

    # --- queries --------------------------------------------------------------------------

    def online(self) -> list[str]:
        """Ids of the robots whose liveliness token is alive, sorted."""
        with self._lock:
            return sorted(self._online)

    def is_online(self, robot_id: str) -> bool:
        with self._lock:
            return robot_id in self._online

    def online_since(self, robot_id: str) -> float | None:
        with self._lock:
            return self._online.get(robot_id)

    def latest(self, robot_id: str) -> StateSample | None:
        """The newest state of ``robot_id`` (kept after it goes offline)."""
        with self._lock:
            return self._states.get(robot_id)

    def scene(self, robot_id: str) -> SceneInfo | None:
        with self._lock:
            return self._scenes.get(robot_id)

    def map(self, robot_id: str) -> MapUpdate | None:
        """The newest map of ``robot_id``."""
        return self._latest(robot_id, "map", MapUpdate)

    def nav(self, robot_id: str) -> NavStatus | None:
        """The newest navigation status of ``robot_id``."""
        return self._latest(robot_id, "nav", NavStatus)

    def depth(self, robot_id: str) -> DepthPreview | None:
        """The newest depth preview of ``robot_id``."""
        return self._latest(robot_id, "depth", DepthPreview)

    def _latest(self, robot_id: str, what: str, kind: type[MessageT]) -> MessageT | None:
        with self._lock:
            message = self._world.get((robot_id, what))
        return message if isinstance(message, kind) else None

    def events(self, robot_id: str) -> list[Event]:
        """The last events of ``robot_id``, oldest first."""
        with self._lock:
            return [event for _, event in self._events.get(robot_id, ())]

    def events_since(self, robot_id: str, after: int) -> tuple[int, list[Event]]:
        """Events of ``robot_id`` received after mark ``after``, and the new mark.

        Marks count events in arrival order on this console (robot-side sequence numbers
        start again when robot-core restarts); mark 0 is before the first event.
        """
        with self._lock:
            kept = self._events.get(robot_id, ())
            new = [event for mark, event in kept if mark > after]
            return (kept[-1][0] if kept else after), new

    def add_listener(self, listener: Listener) -> None:
        """Call ``listener(robot_id, what)`` on every change; it must return at once."""
        with self._lock:
            self._listeners.append(listener)

    def remove_listener(self, listener: Listener) -> None:
        with self._lock:
            if listener in self._listeners:
                self._listeners.remove(listener)

    # --- commands -------------------------------------------------------------------------

    def next_seq(self) -> int:
        """A fresh sequence number for a command this console sends."""
        return next(self._seq)

    def send(self, robot_id: str, command: Command) -> None:
        """Publish ``command`` to ``robot_id`` (it must already be stamped and numbered)."""
        key = command_key(robot_id, command)
        with self._lock:
            publisher = self._publishers.get(key)
            if publisher is None:
                publisher = self._session.declare_publisher(key, express=True)
                self._publishers[key] = publisher
        publisher.put(codec.encode(command))

    def request(self, robot_id: str, command: Command, timeout_s: float) -> CommandReply | None:
        """Send ``command`` as a query and wait for robot-core's :class:`CommandReply`; None
        when no answer came within ``timeout_s`` (blocks: call it from a worker thread)."""
        replies = self._session.get(
            command_key(robot_id, command), payload=codec.encode(command), timeout=timeout_s
        )
        for reply in replies:
            if reply.ok is None:
                log.warning("error reply from %s: %s", robot_id, reply.err)
                continue
            try:
                return codec.decode(reply.ok.payload.to_bytes(), CommandReply)
            except codec.DecodeError as exc:
                log.warning("undecodable reply from %s: %s", robot_id, exc)
        return None

    def close(self) -> None:
        """Undeclare everything this directory declared (the caller closes the session)."""
        with self._lock:
            declared, self._declared = self._declared, []
            publishers, self._publishers = list(self._publishers.values()), {}
            self._listeners.clear()
        undeclare_all([*declared, *publishers])

    # --- Zenoh callbacks (tiny: decode, store, notify) ------------------------------------

    def _notify(self, robot_id: str, what: str) -> None:
        with self._lock:
            listeners = list(self._listeners)
        for listener in listeners:
            try:
                listener(robot_id, what)
            except Exception:  # a listener must never kill the Zenoh thread
                log.exception("listener failed")

    def _on_liveliness(self, sample: zenoh.Sample) -> None:
        try:
            robot_id = keys.robot_id_from_key(str(sample.key_expr))
        except ValueError:
            return
        with self._lock:
            if sample.kind == zenoh.SampleKind.PUT:
                self._online.setdefault(robot_id, time.time())
            else:
                self._online.pop(robot_id, None)
        log.info(
            "robot %s %s", robot_id, "online" if sample.kind == zenoh.SampleKind.PUT else "offline"
        )
        self._notify(robot_id, "online")

    def _on_state(self, sample: zenoh.Sample) -> None:
        received = time.time()
        state = _decoded(sample, RobotState, "state")
        if state is None:
            return
        entry = StateSample(state, wall_stamp_from_attachment(sample.attachment), received)
        with self._lock:
            self._states[state.robot_id] = entry
        self._notify(state.robot_id, "state")

    def _on_event(self, sample: zenoh.Sample) -> None:
        event = _decoded(sample, Event, "event")
        if event is None:
            return
        with self._lock:
            self._event_count += 1
            kept = self._events.setdefault(event.robot_id, deque(maxlen=EVENTS_KEPT))
            kept.append((self._event_count, event))
        self._notify(event.robot_id, "event")

    def _world_callback(self, what: str, kind: type[Message]) -> Callable[[zenoh.Sample], None]:
        def on_sample(sample: zenoh.Sample) -> None:
            try:
                robot_id = keys.robot_id_from_key(str(sample.key_expr))
                message = codec.decode(sample.payload.to_bytes(), kind)
            except (ValueError, codec.DecodeError) as exc:
                log.warning("dropped %s on %s: %s", what, sample.key_expr, exc)
                return
            with self._lock:
                self._world[(robot_id, what)] = message
            self._notify(robot_id, what)

        return on_sample

    def _on_scene(self, sample: zenoh.Sample) -> None:
        scene = _decoded(sample, SceneInfo, "scene")
        if scene is None:
            return
        with self._lock:
            old = self._scenes.get(scene.robot_id)
            changed = old is None or (old.scene, old.floor_size_m, old.boxes) != (
                scene.scene,
                scene.floor_size_m,
                scene.boxes,
            )
            self._scenes[scene.robot_id] = scene
        if changed:
            self._notify(scene.robot_id, "scene")


def _decoded(sample: zenoh.Sample, kind: type[MessageT], what: str) -> MessageT | None:
    """The sample's message, or None (logged) when it is not a valid ``kind``."""
    try:
        return codec.decode(sample.payload.to_bytes(), kind)
    except codec.DecodeError as exc:
        log.warning("dropped %s on %s: %s", what, sample.key_expr, exc)
        return None
