"""Recording a RobotCore that ticks in this process (scenarios, benchmarks).

:class:`CoreFeed` builds the messages the bus node would publish — the state every tick, the
events, the map, navigation status and depth preview with the same builders
(:mod:`robot_core.runtime.snapshots`) at the same rates (:mod:`robot_core.bus.world`), and the
scene about once a second — and hands them to a :class:`~hexapod.recording.recorder.Recorder`,
stamped in simulation time. Several cores (a scenario's control run, then its real run) follow
each other in one file, one second apart.
"""

from __future__ import annotations

import time
from typing import Protocol

from robot_core.bus.node import SCENE_EVERY_TICKS
from robot_core.bus.scene import scene_info
from robot_core.bus.world import DEPTH_HZ, MAP_HZ, NAV_HZ
from robot_core.config import RobotConfig
from robot_core.messages import Message
from robot_core.runtime import snapshots
from robot_core.runtime.core import RobotCore

RUN_GAP_NS = 1_000_000_000
"""Log-time gap before each further RobotCore a feed records (a scenario's control runs):
consecutive states are one control period apart, so a gap this long separates runs."""


class MessageSink(Protocol):
    """What the feed hands messages to: a :class:`~hexapod.recording.recorder.Recorder`."""

    def record(self, message: Message, log_time_ns: int) -> None: ...

    def set_config(self, config: RobotConfig) -> None: ...


class CoreFeed:
    def __init__(self, recorder: MessageSink) -> None:
        self.recorder = recorder
        self._base_ns: int | None = None
        self._last_ns = 0
        self.cores = 0

    def attach(self, core: RobotCore) -> None:
        """Record ``core`` from now on (its current state first)."""
        self.recorder.set_config(core.config)
        start_ns = time.time_ns() if self.cores == 0 else self._last_ns + RUN_GAP_NS
        self._base_ns = start_ns - round(core.now_s * 1e9)
        self.cores += 1
        tracker = _Tracker(self, core)
        core.tick_listeners.append(tracker.on_tick)
        tracker.on_tick(core)

    def log_time_ns(self, sim_s: float) -> int:
        assert self._base_ns is not None
        t = self._base_ns + round(sim_s * 1e9)
        self._last_ns = max(self._last_ns, t)
        return t


class _Tracker:
    """Per core: which events were recorded, and when each world message was last built."""

    def __init__(self, feed: CoreFeed, core: RobotCore) -> None:
        self.feed = feed
        self.robot_id = core.config.robot_id
        self.event_seq = -1
        self.ticks = 0
        self.seq = 0
        self.map_version: int | None = None
        self.map_at = -1e9
        self.depth_frame: int | None = None
        self.depth_at = -1e9
        self.nav_key: object = None
        self.nav_at = -1e9

    def _next(self) -> int:
        self.seq += 1
        return self.seq

    def on_tick(self, core: RobotCore) -> None:
        rec, now = self.feed.recorder, core.now_s
        t = self.feed.log_time_ns(now)
        rec.record(core.state, t)
        scene_changed = False
        for event in core.pending_events:
            if event.seq > self.event_seq:
                self.event_seq = event.seq
                rec.record(event, t)
                scene_changed = scene_changed or event.kind == "scene"
        if scene_changed or self.ticks % SCENE_EVERY_TICKS == 0:
            scene = scene_info(core.hardware, self.robot_id)
            if scene is not None:
                rec.record(scene, t)
        self.ticks += 1
        world = core.world
        heavy = False
        if (
            world is not None
            and world.version != self.map_version
            and now - self.map_at >= 1 / MAP_HZ
        ):
            update = snapshots.map_update(core, self._next())
            if update is not None:
                rec.record(update, t)
                self.map_version, self.map_at, heavy = world.version, now, True
        if (
            not heavy
            and world is not None
            and world.last_depth is not None
            and world.frames != self.depth_frame
            and now - self.depth_at >= 0.9 / DEPTH_HZ
        ):
            preview = snapshots.depth_preview(core, self._next())
            if preview is not None:
                rec.record(preview, t)
                self.depth_frame, self.depth_at = world.frames, now
        nav = core.navigator
        key = (nav.version, nav.goal_xy, nav.state, nav.detail, nav.replans)
        if key != self.nav_key or now - self.nav_at >= 1 / NAV_HZ:
            rec.record(snapshots.nav_status(core, self._next()), t)
            self.nav_key, self.nav_at = key, now
