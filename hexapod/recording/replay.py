"""``hexapod replay FILE.mcap``: a recording played back on the bus as a robot marked "replay".

:class:`ReplayNode` publishes the recording's bus messages (``/bus/...`` channels) on the
robot's keys at the recorded pace × speed, holds the robot's liveliness token, and publishes a
:class:`~robot_core.messages.ReplayStatus` at 4 Hz so the console shows a timeline. It answers
:class:`~robot_core.messages.ReplayCommand` queries (play, pause, seek, speed). Every robot
command is refused with the reason: goal and box queries get ``CommandReply(ok=False)``,
teleop / mode / e-stop an ``Event`` of kind ``refused``. A seek (and a loop) republishes the
newest state, map, navigation status, depth and scene at the new position at once.
"""

from __future__ import annotations

import bisect
import logging
import threading
import time
from collections.abc import Callable

import msgspec
import zenoh

from hexapod.recording.readback import Recording
from hexapod.recording.timeline import Step, Timeline
from robot_core import codec, keys
from robot_core.bus.remote import wall_stamp_attachment
from robot_core.bus.session import undeclare_all
from robot_core.messages import (
    CommandReply,
    DepthPreview,
    Event,
    MapUpdate,
    Message,
    NavStatus,
    ReplayAction,
    ReplayCommand,
    ReplayStatus,
    RobotState,
    SceneInfo,
)

log = logging.getLogger(__name__)

TICK_S = 0.01
STATUS_EVERY_S = 0.25
HOLD_STATE_EVERY_S = 0.25
"""While paused, the state at the position again (4 Hz): the console keeps seeing a live robot."""
REFUSAL_EVENT_EVERY_S = 1.0
"""At most one "refused" event a second (teleop arrives at 20 Hz)."""

_KEY_OF: dict[type[Message], Callable[[str], str]] = {
    RobotState: keys.state,
    Event: keys.events,
    MapUpdate: keys.map_,
    NavStatus: keys.nav,
    DepthPreview: keys.depth,
    SceneInfo: keys.sim_scene,
}
_LATEST_ON_SEEK = (RobotState, MapUpdate, NavStatus, DepthPreview, SceneInfo)


class ReplayNode:
    def __init__(
        self,
        session: zenoh.Session,
        recording: Recording,
        robot_id: str,
        speed: float = 1.0,
        loop: bool = False,
    ) -> None:
        self.recording = recording
        self.robot_id = robot_id
        self.timeline = Timeline(recording.duration_s, speed, loop)
        self.published = 0
        self._session = session
        self._lock = threading.Lock()
        self._refresh = True
        self._seq = 0
        self._refused_at = -1e9
        start = recording.start_ns
        self._times_s = [(t - start) / 1e9 for t in recording.times_ns]
        self._by_kind: dict[type[Message], tuple[list[float], list[int]]] = {}
        for i, message in enumerate(recording.messages):
            times, indices = self._by_kind.setdefault(type(message), ([], []))
            times.append(self._times_s[i])
            indices.append(i)
        self._pubs = {
            kind: session.declare_publisher(key(robot_id), express=kind is RobotState)
            for kind, key in _KEY_OF.items()
        }
        self._status_pub = session.declare_publisher(keys.replay_status(robot_id))
        self._declared: list[zenoh.Subscriber | zenoh.Queryable] = [
            session.declare_subscriber(keys.cmd_teleop(robot_id), self._refuse_put),
            session.declare_subscriber(keys.cmd_mode(robot_id), self._refuse_put),
            session.declare_subscriber(keys.cmd_estop(robot_id), self._refuse_put),
            session.declare_queryable(keys.cmd_goal(robot_id), self._refuse_query),
            session.declare_queryable(keys.cmd_sim_box(robot_id), self._refuse_query),
            session.declare_queryable(keys.cmd_replay(robot_id), self._on_replay_query),
        ]
        self._token = session.liveliness().declare_token(keys.liveliness(robot_id))
        log.info(
            "replaying %s (%.1f s, robot %s) as robot %s",
            recording.path, recording.duration_s, recording.robot_id, robot_id,
        )  # fmt: skip

    @property
    def refusal(self) -> str:
        return (
            f"robot {self.robot_id} is a replay of {self.recording.path.name}: it takes no commands"
        )

    # --- commands (Zenoh threads: tiny) ---------------------------------------------------

    def _refuse_put(self, _sample: zenoh.Sample) -> None:
        now = time.monotonic()
        if now - self._refused_at < REFUSAL_EVENT_EVERY_S:
            return
        self._refused_at = now
        event = Event(
            robot_id=self.robot_id, kind="refused", text=self.refusal, stamp_s=time.time()
        )
        self._session.put(keys.events(self.robot_id), codec.encode(event))

    def _refuse_query(self, query: zenoh.Query) -> None:
        _answer(query, CommandReply(ok=False, reason=self.refusal, stamp_s=time.time()))

    def _on_replay_query(self, query: zenoh.Query) -> None:
        try:
            if query.payload is None:
                raise codec.DecodeError("the query has no payload")
            command = codec.decode(query.payload.to_bytes(), ReplayCommand)
            self.apply(command)
        except (codec.DecodeError, ValueError) as exc:
            _answer(query, CommandReply(ok=False, reason=str(exc)))
            return
        _answer(query, CommandReply(ok=True))

    def apply(self, command: ReplayCommand) -> None:
        """Play, pause, seek or set the speed; ValueError (nothing changed) when invalid."""
        with self._lock:
            if command.action is ReplayAction.PLAY:
                self.timeline.play()
            elif command.action is ReplayAction.PAUSE:
                self.timeline.pause()
            elif command.action is ReplayAction.SEEK:
                self.timeline.seek(command.position_s)
                self._refresh = True
            elif command.action is ReplayAction.SPEED:
                self.timeline.set_speed(command.speed)
            else:
                raise ValueError(f"unknown replay action {command.action!r}")

    # --- playback (the run thread) --------------------------------------------------------

    def status(self) -> ReplayStatus:
        t = self.timeline
        return ReplayStatus(
            stamp_s=time.time(), robot_id=self.robot_id, file=self.recording.path.name,
            duration_s=round(t.duration_s, 3), position_s=round(t.position_s, 3),
            playing=t.playing, speed=t.speed, loop=t.loop,
            recorded_robot_id=self.recording.robot_id,
        )  # fmt: skip

    def _publish(self, message: Message) -> None:
        self._seq += 1
        out = msgspec.structs.replace(message, robot_id=self.robot_id, seq=self._seq)
        if isinstance(out, RobotState):
            self._pubs[RobotState].put(
                codec.encode(out), attachment=wall_stamp_attachment(time.time())
            )
        else:
            self._pubs[type(out)].put(codec.encode(out))
        self.published += 1

    def _publish_span(self, step: Step) -> None:
        lo = bisect.bisect_right(self._times_s, step.start_s)
        hi = bisect.bisect_right(self._times_s, step.end_s)
        for i in range(lo, hi):
            self._publish(self.recording.messages[i])

    def _publish_latest(self, position_s: float) -> None:
        """The newest message of each kind at ``position_s`` (after a seek or a loop)."""
        for kind in _LATEST_ON_SEEK:
            entry = self._by_kind.get(kind)
            if entry is None:
                continue
            times, indices = entry
            k = bisect.bisect_right(times, position_s) - 1
            if k >= 0:
                self._publish(self.recording.messages[indices[k]])

    def step(self, wall_dt_s: float) -> None:
        with self._lock:
            step = self.timeline.advance(wall_dt_s)
            refresh, self._refresh = self._refresh or step.wrapped, False
        if refresh:
            self._publish_latest(step.end_s)
        else:
            self._publish_span(step)

    def hold(self) -> None:
        """Publish the state at the current position again (while paused or at the end)."""
        entry = self._by_kind.get(RobotState)
        if entry is None:
            return
        times, indices = entry
        k = max(0, bisect.bisect_right(times, self.timeline.position_s) - 1)
        self._publish(self.recording.messages[indices[k]])

    def run(self, stop: threading.Event) -> None:
        """Play until ``stop`` is set (a finished replay keeps its robot online, paused)."""
        last = time.monotonic()
        status_at = held_at = -1e9
        while not stop.is_set():
            now = time.monotonic()
            self.step(now - last)
            last = now
            if self.timeline.playing:
                held_at = now
            elif now - held_at >= HOLD_STATE_EVERY_S:
                held_at = now
                self.hold()
            if now - status_at >= STATUS_EVERY_S:
                status_at = now
                self._status_pub.put(codec.encode(self.status()))
            stop.wait(TICK_S)

    def close(self) -> None:
        undeclare_all([*self._declared, self._token, self._status_pub, *self._pubs.values()])


def _answer(query: zenoh.Query, reply: CommandReply) -> None:
    try:
        query.reply(query.key_expr, codec.encode(reply))
        query.drop()
    except (zenoh.ZError, RuntimeError) as exc:
        log.debug("reply failed: %s", exc)
