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

from hexapod.server.mapview import data_url, depth_rgb, png, render_map
from robot_core.bus.remote import RobotDirectory, StateSample
from robot_core.messages import DepthPreview, MapUpdate, NavStatus

log = logging.getLogger(__name__)

_json = msgspec.json.Encoder()


class ChangeHub:
    """Per-robot wake-ups for asyncio consumers of a :class:`RobotDirectory`."""

    def __init__(self, directory: RobotDirectory, loop: asyncio.AbstractEventLoop) -> None:
        self._directory = directory
        self._loop = loop
        self._watchers: dict[str, set[asyncio.Event]] = defaultdict(set)
        self._encoded: dict[str, tuple[int, bytes]] = {}
        self._world_frames: dict[tuple[str, str], tuple[object, bytes]] = {}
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

    def _cached(self, robot_id: str, what: str, key: object) -> bytes | None:
        cached = self._world_frames.get((robot_id, what))
        return cached[1] if cached is not None and cached[0] == key else None

    def map_json(self, update: MapUpdate) -> bytes:
        """The ``map`` frame: the coloured, cropped map as a PNG data URL and its bounds."""
        key = (update.seq, update.stamp_s, update.version)
        frame = self._cached(update.robot_id, "map", key)
        if frame is None:
            picture = render_map(update)
            frame = _json.encode(
                {
                    "type": "map",
                    "version": update.version,
                    "image": data_url(png(picture.image)),
                    "bounds_m": picture.bounds_m,
                    "resolution_m": picture.resolution_m,
                    "floor": {
                        "found": update.floor_found,
                        "normal": update.floor_normal,
                        "offset_m": update.floor_offset_m,
                    },
                }
            )
            self._world_frames[(update.robot_id, "map")] = (key, frame)
        return frame

    def nav_json(self, nav: NavStatus) -> bytes:
        key = (nav.seq, nav.stamp_s)
        frame = self._cached(nav.robot_id, "nav", key)
        if frame is None:
            frame = _json.encode({"type": "nav", "nav": nav})
            self._world_frames[(nav.robot_id, "nav")] = (key, frame)
        return frame

    def depth_json(self, depth: DepthPreview) -> bytes:
        key = (depth.seq, depth.stamp_s)
        frame = self._cached(depth.robot_id, "depth", key)
        if frame is None:
            rgb, (near, far) = depth_rgb(depth)
            frame = _json.encode(
                {
                    "type": "depth",
                    "image": data_url(png(rgb)),
                    "min_range_m": depth.min_range_m,
                    "max_range_m": depth.max_range_m,
                    "shown_m": (near, far),
                }
            )
            self._world_frames[(depth.robot_id, "depth")] = (key, frame)
        return frame

    def close(self) -> None:
        self._directory.remove_listener(self._on_change)
