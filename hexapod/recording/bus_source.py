"""Recording from the Zenoh bus: a demo, ``hexapod core`` or a real robot, seen from outside.

:class:`BusFeed` subscribes to one robot's state, events, map, navigation status, depth
preview and scene. Its Zenoh callbacks only decode and enqueue (a slow callback would stall
every key of the session); one writer thread stamps nothing itself — each message keeps the
wall time it arrived — and hands it to the :class:`~hexapod.recording.recorder.Recorder`.
If the writer fails, ``failed`` is set and the owner stops and closes the file.
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable

import zenoh

from hexapod.recording.recorder import Recorder
from robot_core import codec, keys
from robot_core.bus.session import undeclare_all
from robot_core.messages import (
    DepthPreview,
    Event,
    MapUpdate,
    Message,
    NavStatus,
    RobotState,
    SceneInfo,
)

log = logging.getLogger(__name__)


class BusFeed:
    def __init__(self, session: zenoh.Session, robot_id: str, recorder: Recorder) -> None:
        self.recorder = recorder
        self.failed = threading.Event()
        self.received = 0
        self._queue: queue.SimpleQueue[tuple[Message, int] | None] = queue.SimpleQueue()
        subscriptions: tuple[tuple[str, type[Message]], ...] = (
            (keys.state(robot_id), RobotState),
            (keys.events(robot_id), Event),
            (keys.map_(robot_id), MapUpdate),
            (keys.nav(robot_id), NavStatus),
            (keys.depth(robot_id), DepthPreview),
            (keys.sim_scene(robot_id), SceneInfo),
        )
        self._thread = threading.Thread(target=self._write, name="recorder", daemon=True)
        self._thread.start()
        self._subscribers = [
            session.declare_subscriber(key, self._callback(kind)) for key, kind in subscriptions
        ]

    def _callback(self, kind: type[Message]) -> Callable[[zenoh.Sample], None]:
        def on_sample(sample: zenoh.Sample) -> None:
            arrived = time.time_ns()
            try:
                message = codec.decode(sample.payload.to_bytes(), kind)
            except codec.DecodeError as exc:
                log.warning("not recorded: %s", exc)
                return
            self._queue.put((message, arrived))

        return on_sample

    def _write(self) -> None:
        while True:
            item = self._queue.get()
            if not isinstance(item, tuple):  # the stop marker
                return
            message, arrived = item
            try:
                self.recorder.record(message, arrived)
                self.received += 1
            except Exception:
                log.exception("recording failed: finishing the file")
                self.failed.set()
                return

    def close(self, timeout_s: float = 5.0) -> None:
        """Stop receiving, write what was queued, and return (the owner closes the recorder)."""
        undeclare_all(self._subscribers)
        self._subscribers = []
        self._queue.put(None)
        self._thread.join(timeout_s)
