"""The world model's worker core: one depth frame in, one immutable map snapshot out.

:class:`MapperCore` wraps the pure :class:`~robot_core.mapping.DepthMapper` for a
:mod:`robot_core.runtime.workers` executor. Everything the tick and the publishers read of
the map — planning map, occupancy states, occupied-cell centres, the last frame's report and
depth image — is computed here, in the worker, once per frame, and handed back frozen
(read-only arrays), so the tick reads it without locks and without computing anything.

A job carries the world model's *epoch*; a job of a newer epoch (``WorldModel.reset``)
clears the map before it is integrated.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from robot_core.localisation import (
    LocalisationConfig,
    LocalisationReport,
    LocalisingMapper,
    off_report,
)
from robot_core.mapping import OCCUPANCY_GRID, DepthMapper, PerceptionConfig
from robot_core.mapping.pipeline import FrameReport
from robot_core.messages import ArrayBlob
from robot_core.perception import BodyPose

log = logging.getLogger(__name__)


def _frozen(array: npt.NDArray[np.generic]) -> npt.NDArray[np.generic]:
    array.flags.writeable = False
    return array


@dataclass(frozen=True)
class FrameJob:
    epoch: int
    depth_m: npt.NDArray[np.float32]
    pose: BodyPose
    stamp_s: float
    marks_xy_m: tuple[tuple[float, float], ...] = ()
    """Obstacle points to put in the map before the frame (a bump in the blind zone)."""


@dataclass(frozen=True, eq=False)
class MapSnapshot:
    """The maps after one frame (immutable: the arrays are read-only)."""

    epoch: int
    frames: int
    """Depth frames this epoch's worker was given (integrated or refused)."""
    bad_frames: int
    changed: bool
    """Whether this frame changed the map (False for a frame refused with ValueError)."""
    planning: npt.NDArray[np.uint8]
    occupancy: npt.NDArray[np.uint8]
    occupied_xy_m: npt.NDArray[np.float64]
    report: FrameReport | None
    depth_m: npt.NDArray[np.float32] | None
    stamp_s: float
    """Sensor stamp of the frame this snapshot integrated."""
    compute_s: float = 0.0
    """Wall time the worker spent on this frame (``time.perf_counter``)."""
    occupancy_blob: ArrayBlob | None = None
    planning_blob: ArrayBlob | None = None
    """The two maps zlib-compressed for the bus, when the worker was asked to (a worker
    beside the tick compresses them so that publishing a ``MapUpdate`` costs the loop nothing;
    inline, the publisher compresses on demand instead)."""
    localisation: LocalisationReport = field(default_factory=off_report)
    """How this frame was placed: the correction ``T_map_odom`` after it, its confidence."""

    def __setstate__(self, state: dict[str, object]) -> None:
        # Unpickled in the parent (process worker): the arrays come back writeable; freeze them.
        for name, value in state.items():
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
            object.__setattr__(self, name, value)


def empty_snapshot(mapper: DepthMapper, epoch: int) -> MapSnapshot:
    """The snapshot of a fresh map (before the first frame)."""
    occupied = np.argwhere(mapper.map.occupied())
    return MapSnapshot(
        epoch=epoch,
        frames=0,
        bad_frames=0,
        changed=True,
        planning=_frozen(mapper.planning_map()),  # type: ignore[arg-type]
        occupancy=_frozen(np.asarray(mapper.map.states(), dtype=np.uint8)),  # type: ignore[arg-type]
        occupied_xy_m=_frozen(OCCUPANCY_GRID.cell_to_world(occupied)),  # type: ignore[arg-type]
        report=None,
        depth_m=None,
        stamp_s=0.0,
    )


class MapperCore:
    """Holds the depth mapper; ``handle`` integrates one frame and snapshots the result."""

    def __init__(
        self,
        perception: PerceptionConfig | None = None,
        seed: int = 0,
        compress: bool = False,
        localisation: LocalisationConfig | None = None,
    ) -> None:
        self.mapper = DepthMapper(perception or PerceptionConfig(), seed=seed)
        self.localiser = LocalisingMapper(self.mapper, localisation or LocalisationConfig())
        self.compress = compress
        self.epoch = 0
        self.frames = 0
        self.bad_frames = 0
        self.last: MapSnapshot = empty_snapshot(self.mapper, 0)

    def reset(self, epoch: int) -> None:
        self.localiser.reset()
        self.epoch = epoch
        self.frames = 0
        self.bad_frames = 0
        self.last = empty_snapshot(self.mapper, epoch)

    def handle(self, job: FrameJob) -> MapSnapshot:
        started = time.perf_counter()
        if job.epoch != self.epoch:
            self.reset(job.epoch)
        self.frames += 1
        if job.marks_xy_m:
            self.localiser.mark_obstacles(job.marks_xy_m)
        try:
            report = self.localiser.process(job.depth_m, job.pose)
        except ValueError as exc:
            self.bad_frames += 1
            log.warning("depth frame skipped: %s", exc)
            last = self.last
            self.last = MapSnapshot(
                epoch=self.epoch,
                frames=self.frames,
                bad_frames=self.bad_frames,
                changed=False,
                planning=last.planning,
                occupancy=last.occupancy,
                occupied_xy_m=last.occupied_xy_m,
                report=last.report,
                depth_m=last.depth_m,
                stamp_s=last.stamp_s,
                compute_s=time.perf_counter() - started,
                occupancy_blob=last.occupancy_blob,
                planning_blob=last.planning_blob,
                localisation=last.localisation,
            )
            return self.last
        if report.skipped:
            self.bad_frames += 1
        occupied = np.argwhere(self.mapper.map.occupied())
        depth = np.array(job.depth_m, dtype=np.float32, copy=True)
        planning = self.mapper.planning_map()
        occupancy = np.asarray(self.mapper.map.states(), dtype=np.uint8)
        self.last = MapSnapshot(
            epoch=self.epoch,
            frames=self.frames,
            bad_frames=self.bad_frames,
            changed=True,
            planning=_frozen(planning),  # type: ignore[arg-type]
            occupancy=_frozen(occupancy),  # type: ignore[arg-type]
            occupied_xy_m=_frozen(OCCUPANCY_GRID.cell_to_world(occupied)),  # type: ignore[arg-type]
            report=report,
            depth_m=_frozen(depth),  # type: ignore[arg-type]
            stamp_s=job.stamp_s,
            compute_s=time.perf_counter() - started,
            occupancy_blob=ArrayBlob.from_array(occupancy, compress=True)
            if self.compress
            else None,
            planning_blob=ArrayBlob.from_array(planning, compress=True) if self.compress else None,
            localisation=self.localiser.last,
        )
        return self.last


@dataclass(frozen=True)
class MapperFactory:
    """Picklable recipe for a :class:`MapperCore` (for the process executor)."""

    perception: PerceptionConfig
    seed: int = 0
    compress: bool = False
    localisation: LocalisationConfig | None = None

    def __call__(self) -> MapperCore:
        return MapperCore(self.perception, self.seed, self.compress, self.localisation)


__all__ = ["FrameJob", "MapSnapshot", "MapperCore", "MapperFactory", "empty_snapshot"]
