"""Which floor plane a frame uses: the fit, else the last good plane, else the prior.

The prior is the floor implied by the camera's known mount and the IMU: in the level frame
(world axes, origin on the floor under the robot; see ``docs/perception.md``) it is ``z = 0``.
A fit that strays from the prior by more than ``max_tilt_deg`` or ``max_offset_m`` is refused
as :class:`NoFloor` (a table top, a wall), and the tracker keeps the last good plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from robot_core.errors import ConfigError
from robot_core.perception.plane import FloatArray, NoFloor, Plane, PlaneFit
from robot_core.perception.ransac import RansacConfig, fit_floor_ransac
from robot_core.perception.ransop import RansopConfig, fit_floor_ransop


@dataclass(frozen=True)
class FloorConfig:
    """Floor fit selection and the plausibility gate against the prior."""

    method: Literal["ransac", "ransop", "prior"] = "ransop"
    """``prior`` skips fitting and always uses the mount/IMU plane."""
    ransac: RansacConfig = field(default_factory=RansacConfig)
    ransop: RansopConfig = field(default_factory=lambda: RansopConfig(sample_sets=1000))
    """The thesis's production advice (4.1): the 1000 sample sets of its cluttered Test 3."""
    max_tilt_deg: float = 3.0
    """A fit further than this from the prior is not the floor. The prior's attitude is
    robot-core's estimate (≤ 0.3° off with MPU-6050-class noise, docs/sim.md "Sensors"); 10°
    let fits on box faces and tops through that tilted the floor by 4–6° and erased a 0.2 m
    box from the room map under depth noise."""
    max_offset_m: float = 0.04
    """Largest floor height difference (m) to the prior: the stance height is known within
    ≈ 2 cm (foot tips, the gait's bob)."""

    def __post_init__(self) -> None:
        if self.method not in ("ransac", "ransop", "prior"):
            raise ConfigError(f"floor.method must be ransac, ransop or prior, not {self.method!r}")
        if not 0 < self.max_tilt_deg < 90 or self.max_offset_m <= 0:
            raise ConfigError("floor.max_tilt_deg must be in (0, 90), max_offset_m > 0")


def fit_floor(
    points_level: FloatArray, prior: Plane, cfg: FloorConfig, rng: np.random.Generator
) -> PlaneFit | NoFloor:
    """The configured fit, gated against ``prior`` (all in the level frame)."""
    if cfg.method == "prior":
        return NoFloor("floor fitting disabled", int(points_level.shape[0]))
    if cfg.method == "ransop":
        result = fit_floor_ransop(points_level, prior, cfg.ransop, rng)
    else:
        up = (float(prior.normal[0]), float(prior.normal[1]), float(prior.normal[2]))
        result = fit_floor_ransac(points_level, cfg.ransac, rng, up=up)
    if isinstance(result, NoFloor):
        return result
    tilt = result.plane.angle_to(prior)
    offset = abs(result.plane.offset_m - prior.offset_m)
    if tilt > math.radians(cfg.max_tilt_deg) or offset > cfg.max_offset_m:
        return NoFloor(
            f"fit rejected: {math.degrees(tilt):.1f}° and {offset:.3f} m from the prior",
            result.points_used,
        )
    return result


class FloorTracker:
    """Holds the last good floor (level frame) so frames without one keep mapping."""

    def __init__(self, prior: Plane | None = None) -> None:
        self.prior: Plane = prior if prior is not None else Plane.horizontal(0.0)
        self.last_good: Plane | None = None

    def update(self, result: PlaneFit | NoFloor) -> Plane:
        """The plane to use for this frame."""
        if isinstance(result, PlaneFit):
            self.last_good = result.plane
            return result.plane
        return self.last_good if self.last_good is not None else self.prior

    def reset(self) -> None:
        self.last_good = None
