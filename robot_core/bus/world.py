"""Publishing robot-core's world model: the map, the navigation status and a depth preview.

:class:`WorldPublisher` runs on the loop thread from the node's ``on_tick``. It builds each
message with :mod:`robot_core.runtime.snapshots` only when it is due:

- ``MapUpdate`` on ``keys.map_`` when the map's version changed, at most :data:`MAP_HZ`;
- ``NavStatus`` on ``keys.nav`` when the navigator's state, goal or path changed, and at
  :data:`NAV_HZ` (the walked trail grows);
- ``DepthPreview`` on ``keys.depth`` when a new depth image came, at most :data:`DEPTH_HZ`.

The two heavy ones (map, depth) are never built in the same tick, so no tick pays for both.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import zenoh

from robot_core import codec, keys
from robot_core.runtime import snapshots
from robot_core.runtime.core import RobotCore

log = logging.getLogger(__name__)

MAP_HZ = 5.0
NAV_HZ = 2.0
DEPTH_HZ = 10.0
"""The camera's rate: every depth frame is published (a recording keeps them all)."""


@dataclass
class PublishTimes:
    """Wall time (s) spent building and publishing each kind of message, for measurements."""

    map_s: list[float] = field(default_factory=list)
    nav_s: list[float] = field(default_factory=list)
    depth_s: list[float] = field(default_factory=list)


class WorldPublisher:
    def __init__(self, session: zenoh.Session, robot_id: str, core: RobotCore) -> None:
        self._core = core
        self._map_pub = session.declare_publisher(keys.map_(robot_id))
        self._nav_pub = session.declare_publisher(keys.nav(robot_id))
        self._depth_pub = session.declare_publisher(keys.depth(robot_id))
        self._seq = 0
        self._map_version: int | None = None
        self._map_at = -1e9
        self._nav_key: object = None
        self._nav_at = -1e9
        self._depth_id: int | None = None
        self._depth_at = -1e9
        self.times = PublishTimes()

    def publishers(self) -> list[zenoh.Publisher]:
        return [self._map_pub, self._nav_pub, self._depth_pub]

    def _next_seq(self) -> int:
        self._seq += 1
        return self._seq

    def publish_due(self, now_s: float | None = None) -> None:
        """Publish whatever is due at wall time ``now_s`` (default: now)."""
        now = time.monotonic() if now_s is None else now_s
        heavy = self._publish_map(now)
        if not heavy:
            self._publish_depth(now)
        self._publish_nav(now)

    def force_nav(self) -> None:
        """Publish the navigation status on the next call (e.g. after a goal command)."""
        self._nav_key = None

    def _publish_map(self, now: float) -> bool:
        world = self._core.world
        if world is None or world.version == self._map_version or now - self._map_at < 1 / MAP_HZ:
            return False
        started = time.perf_counter()
        message = snapshots.map_update(self._core, self._next_seq())
        if message is None:
            return False
        self._map_pub.put(codec.encode(message))
        self._map_version, self._map_at = world.version, now
        _keep(self.times.map_s, time.perf_counter() - started)
        return True

    def _publish_depth(self, now: float) -> None:
        world = self._core.world
        # 0.9: a frame that comes a little early on the wall clock is not held back a tick.
        if world is None or world.last_depth is None or now - self._depth_at < 0.9 / DEPTH_HZ:
            return
        if world.frames == self._depth_id:
            return
        started = time.perf_counter()
        message = snapshots.depth_preview(self._core, self._next_seq())
        if message is None:
            return
        self._depth_pub.put(codec.encode(message))
        self._depth_id, self._depth_at = world.frames, now
        _keep(self.times.depth_s, time.perf_counter() - started)

    def _publish_nav(self, now: float) -> None:
        nav = self._core.navigator
        key = (nav.version, nav.goal_xy, nav.state, nav.detail, nav.replans)
        if key == self._nav_key and now - self._nav_at < 1 / NAV_HZ:
            return
        started = time.perf_counter()
        message = snapshots.nav_status(self._core, self._next_seq())
        self._nav_pub.put(codec.encode(message))
        self._nav_key, self._nav_at = key, now
        _keep(self.times.nav_s, time.perf_counter() - started)


def _keep(values: list[float], value: float, limit: int = 2000) -> None:
    values.append(value)
    if len(values) > limit:
        del values[: limit // 2]
