"""From Zenoh threads to asyncio: wake WebSocket handlers when a robot's state changes.

:class:`ChangeHub` registers one tiny listener with the :class:`RobotDirectory`; it hands
each change to the event loop with ``call_soon_threadsafe`` and sets the ``asyncio.Event`` of
every watcher of that robot. Watchers always read the *latest* state, so a slow client skips
states instead of queueing them.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
from collections import defaultdict

import msgspec

from robot_core.bus.remote import RobotDirectory, StateSample

log = logging.getLogger(__name__)

_json = msgspec.json.Encoder()


class ChangeHub:
    """Per-robot wake-ups for asyncio consumers of a :class:`RobotDirectory`."""

    def __init__(self, directory: RobotDirectory, loop: asyncio.AbstractEventLoop) -> None:
        self._directory = directory
        self._loop = loop
        self._watchers: dict[str, set[asyncio.Event]] = defaultdict(set)
        self._encoded: dict[str, tuple[int, bytes]] = {}
        directory.add_listener(self._on_change)

    def _on_change(self, robot_id: str, _what: str) -> None:
        # Zenoh thread: hand over and return.
        with contextlib.suppress(RuntimeError):  # the loop is closed: shutting down
            self._loop.call_soon_threadsafe(self._wake, robot_id)

    def _wake(self, robot_id: str) -> None:
        for event in self._watchers.get(robot_id, ()):
            event.set()

    def watch(self, robot_id: str) -> asyncio.Event:
        """An event set whenever anything about ``robot_id`` changes; :meth:`unwatch` it after."""
        event = asyncio.Event()
        self._watchers[robot_id].add(event)
        return event

    def unwatch(self, robot_id: str, event: asyncio.Event) -> None:
        self._watchers[robot_id].discard(event)

    def state_json(self, sample: StateSample) -> bytes:
        """The WebSocket frame of a state sample, encoded once however many clients watch."""
        robot_id = sample.state.robot_id
        cached = self._encoded.get(robot_id)
        if cached is not None and cached[0] == sample.state.seq:
            return cached[1]
        frame = _json.encode(
            {
                "type": "state",
                "published_s": sample.published_wall_s,
                "received_s": sample.received_wall_s,
                "state": sample.state,
            }
        )
        self._encoded[robot_id] = (sample.state.seq, frame)
        return frame

    def close(self) -> None:
        self._directory.remove_listener(self._on_change)
