"""Fusing odometry (feet + gyro) with scan matches: a Kalman filter on the map pose.

The filter keeps the *correction* ``T_map_odom`` — the planar transform that carries the
odometry pose onto the map pose (ROS's map → odom) — and the covariance ``P`` of the map pose
(x, y, yaw). Between frames odometry moves the robot; ``P`` grows with the distance walked and
the angle turned (the odometry's error per metre and per radian). A scan match is a
measurement of the map pose with its own covariance; it is fused by the Kalman update, after
a Mahalanobis gate that refuses a match far from what odometry and ``P`` allow (a wrong
local optimum). Several refusals in a row widen ``P`` so that a truly lost pose is found
again. Pure: no clock, no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np
import numpy.typing as npt

from robot_core.errors import ConfigError
from robot_core.localisation.matcher import MatchResult, NoMatch
from robot_core.odometry import Pose2

FloatArray = npt.NDArray[np.float64]


def compose(a: Pose2, b: Pose2) -> Pose2:
    """``a ∘ b``: pose ``b`` given in frame ``a``, expressed in ``a``'s parent frame."""
    c, s = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    yaw = a.yaw_rad + b.yaw_rad
    return Pose2(
        a.x_m + c * b.x_m - s * b.y_m,
        a.y_m + s * b.x_m + c * b.y_m,
        math.atan2(math.sin(yaw), math.cos(yaw)),
    )


def inverse(a: Pose2) -> Pose2:
    c, s = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    return Pose2(-(c * a.x_m + s * a.y_m), -(-s * a.x_m + c * a.y_m), -a.yaw_rad)


def _wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


@dataclass(frozen=True)
class FusionConfig:
    """The odometry's error model, the gate and what counts as a confident pose."""

    xy_var_per_m: float = 0.05**2
    """Variance (m²) the position gains per metre walked (5 cm standard deviation per m)."""
    yaw_var_per_rad: float = 0.005**2
    """Variance (rad²) the heading gains per radian turned: the gyro's scale-factor error,
    0.5 % for a calibrated MEMS part (the MPU-6050's datasheet allows ±3 % untrimmed; the
    simulated gyro has none). At 3 % the heading followed the matcher through every turn,
    and a turn in place in the box field took its lag (docs/localisation.md)."""
    yaw_var_per_m: float = math.radians(1.0) ** 2
    """Variance (rad²) the heading gains per metre walked (gyro drift while walking)."""
    gate_chi2: float = 16.3
    """Mahalanobis² above which a match is refused (χ², 3 dof, 99.9 %)."""
    refusals_to_widen: int = 3
    """Refused matches in a row after which ``P`` is widened (the pose may be lost)."""
    widen_factor: float = 4.0
    max_sigma_xy_m: float = 0.5
    """``P`` never grows beyond this standard deviation (the matcher's window cannot see
    further anyway)."""
    confident_sigma_xy_m: float = 0.08
    """Position standard deviation up to which the pose counts as confident."""

    def __post_init__(self) -> None:
        values = (self.xy_var_per_m, self.yaw_var_per_rad, self.yaw_var_per_m)
        if min(values) < 0 or self.gate_chi2 <= 0 or self.widen_factor < 1:
            raise ConfigError("localisation.fusion: variances >= 0, gate > 0, widen_factor >= 1")
        if self.refusals_to_widen < 1 or not 0 < self.confident_sigma_xy_m < self.max_sigma_xy_m:
            raise ConfigError(
                "localisation.fusion: need refusals_to_widen >= 1 and "
                "0 < confident_sigma_xy_m < max_sigma_xy_m"
            )


class Update(Enum):
    """What one frame did to the pose."""

    PREDICTED = "odometry only"
    MATCHED = "matched to the map"
    REFUSED = "match refused by the gate"


@dataclass
class PoseFilter:
    """The map pose's correction and covariance; :meth:`predict` then :meth:`update`."""

    cfg: FusionConfig = field(default_factory=FusionConfig)
    correction: Pose2 = field(default_factory=Pose2)
    """``T_map_odom``."""
    covariance: FloatArray = field(default_factory=lambda: np.diag([1e-6, 1e-6, 1e-8]))
    last_odom: Pose2 | None = None
    refusals: int = 0

    def reset(self) -> None:
        self.correction = Pose2()
        self.covariance = np.diag([1e-6, 1e-6, 1e-8])
        self.last_odom = None
        self.refusals = 0

    def map_pose(self, odom: Pose2) -> Pose2:
        return compose(self.correction, odom)

    def predict(self, odom: Pose2) -> Pose2:
        """Grow ``P`` by the odometry motion since the last call; the predicted map pose."""
        if self.last_odom is not None:
            moved = math.hypot(odom.x_m - self.last_odom.x_m, odom.y_m - self.last_odom.y_m)
            turned = abs(_wrap(odom.yaw_rad - self.last_odom.yaw_rad))
            cfg = self.cfg
            q_xy = cfg.xy_var_per_m * moved
            q_yaw = cfg.yaw_var_per_rad * turned + cfg.yaw_var_per_m * moved
            self.covariance = self.covariance + np.diag([q_xy, q_xy, q_yaw])
            self._cap()
        self.last_odom = odom
        return self.map_pose(odom)

    def update(self, odom: Pose2, match: MatchResult | NoMatch) -> Update:
        """Fuse a match of the frame taken at ``odom`` (after :meth:`predict` of it)."""
        if isinstance(match, NoMatch):
            return Update.PREDICTED
        pred = self.map_pose(odom)
        z = match.pose
        nu = np.array([z.x_m - pred.x_m, z.y_m - pred.y_m, _wrap(z.yaw_rad - pred.yaw_rad)])
        S = self.covariance + match.covariance
        d2 = float(nu @ np.linalg.solve(S, nu))
        if d2 > self.cfg.gate_chi2:
            self.refusals += 1
            if self.refusals >= self.cfg.refusals_to_widen:
                self.covariance = self.covariance * self.cfg.widen_factor
                self._cap()
                self.refusals = 0
            return Update.REFUSED
        self.refusals = 0
        K = self.covariance @ np.linalg.inv(S)
        dx = [float(v) for v in K @ nu]  # plain floats: the pose goes into messages
        fused = Pose2(pred.x_m + dx[0], pred.y_m + dx[1], _wrap(pred.yaw_rad + dx[2]))
        I_K = np.eye(3) - K
        # Joseph form: stays symmetric and positive definite.
        self.covariance = I_K @ self.covariance @ I_K.T + K @ match.covariance @ K.T
        self.correction = compose(fused, inverse(odom))
        return Update.MATCHED

    @property
    def sigma_xy_m(self) -> float:
        """The position's standard deviation along its worst direction."""
        return float(math.sqrt(max(np.linalg.eigvalsh(self.covariance[:2, :2]).max(), 0.0)))

    @property
    def sigma_yaw_rad(self) -> float:
        return float(math.sqrt(max(self.covariance[2, 2], 0.0)))

    @property
    def confidence(self) -> float:
        """1 for a pose known to a centimetre, falling to 0 at ``max_sigma_xy_m``."""
        return max(0.0, min(1.0, 1.0 - self.sigma_xy_m / self.cfg.max_sigma_xy_m))

    def _cap(self) -> None:
        top = self.cfg.max_sigma_xy_m**2
        worst = float(np.linalg.eigvalsh(self.covariance[:2, :2]).max())
        if worst > top:
            self.covariance[:2, :] *= math.sqrt(top / worst)
            self.covariance[:, :2] *= math.sqrt(top / worst)


__all__ = ["FusionConfig", "PoseFilter", "Update", "compose", "inverse"]
