"""Per-servo calibration: ID, zero offset, direction and joint limits, in a TOML file.

``rad = direction · (ticks − 512 − offset_ticks) · RAD_PER_TICK``: joint angle 0 (the
project's convention, docs/conventions.md) sits at tick ``512 + offset_ticks``. The file has
one ``[[servo]]`` table per joint, in any order::

    [[servo]]
    joint = "RF_coxa"
    id = 2
    offset_ticks = 0
    direction = 1
    min_rad = -1.309
    max_rad = 1.309

``hexapod servos calibrate`` writes it; without a file the stock IDs (robot_core.model) with
no offsets, direction +1 and the config's joint limits are used.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from hexapod.drivers.dynamixel.control_table import MAX_ID
from hexapod.drivers.dynamixel.units import CENTER_TICKS, MAX_TICKS, RAD_PER_TICK
from robot_core.config import LegGeometry
from robot_core.errors import ConfigError
from robot_core.model import JOINT_NAMES, N_JOINTS, SERVO_IDS, Leg

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class ServoCalibration:
    joint: str
    servo_id: int
    offset_ticks: int = 0
    direction: int = 1
    min_rad: float = -math.radians(150.0)
    max_rad: float = math.radians(150.0)

    def __post_init__(self) -> None:
        where = f"calibration of {self.joint}"
        if self.joint not in JOINT_NAMES:
            raise ConfigError(f"{where}: unknown joint; joints are {', '.join(JOINT_NAMES)}")
        if not 0 <= self.servo_id <= MAX_ID:
            raise ConfigError(f"{where}: id must be 0–{MAX_ID}, not {self.servo_id}")
        if self.direction not in (1, -1):
            raise ConfigError(f"{where}: direction must be 1 or -1, not {self.direction}")
        if not self.min_rad < self.max_rad:
            raise ConfigError(f"{where}: min_rad must be below max_rad")
        for limit in (self.min_rad, self.max_rad):
            ticks = CENTER_TICKS + self.offset_ticks + self.direction * limit / RAD_PER_TICK
            if not 0 <= ticks <= MAX_TICKS:
                raise ConfigError(
                    f"{where}: limit {limit:.3f} rad falls outside the servo's 300° "
                    f"(tick {ticks:.0f}); check offset_ticks and the limits"
                )


@dataclass(frozen=True)
class Calibration:
    """Calibration of the 18 servos, in the project's joint order."""

    servos: tuple[ServoCalibration, ...]

    def __post_init__(self) -> None:
        if tuple(s.joint for s in self.servos) != JOINT_NAMES:
            raise ConfigError("a calibration covers the 18 joints, each once")
        ids = [s.servo_id for s in self.servos]
        doubled = sorted({i for i in ids if ids.count(i) > 1})
        if doubled:
            raise ConfigError(f"calibration: servo id(s) {doubled} used by more than one joint")

    @property
    def ids(self) -> tuple[int, ...]:
        return tuple(s.servo_id for s in self.servos)

    def joint_of(self, servo_id: int) -> int:
        return self.ids.index(servo_id)

    def to_ticks(self, q_rad: FloatArray) -> IntArray:
        """Goal positions (ticks) of joint angles in joint order; the angles must be in range."""
        offsets = np.array([s.offset_ticks for s in self.servos])
        signs = np.array([s.direction for s in self.servos])
        ticks = np.rint(CENTER_TICKS + offsets + signs * q_rad / RAD_PER_TICK).astype(np.int64)
        return np.clip(ticks, 0, MAX_TICKS)

    def to_rad(self, ticks: Sequence[int] | IntArray) -> FloatArray:
        offsets = np.array([s.offset_ticks for s in self.servos])
        signs = np.array([s.direction for s in self.servos])
        return signs * (np.asarray(ticks, dtype=float) - CENTER_TICKS - offsets) * RAD_PER_TICK

    def check_limits(self, q_rad: FloatArray) -> None:
        """Raise ``ValueError`` naming the first joint outside its calibrated limits."""
        for value, servo in zip(q_rad, self.servos, strict=True):
            if not servo.min_rad - 1e-9 <= value <= servo.max_rad + 1e-9:
                raise ValueError(
                    f"{servo.joint} target {value:.3f} rad is outside its calibrated limits "
                    f"[{servo.min_rad:.3f}, {servo.max_rad:.3f}]"
                )

    def to_toml(self) -> str:
        lines = ["# Servo calibration (hexapod servos calibrate); see docs/hardware.md", ""]
        for s in self.servos:
            lines += [
                "[[servo]]",
                f'joint = "{s.joint}"',
                f"id = {s.servo_id}",
                f"offset_ticks = {s.offset_ticks}",
                f"direction = {s.direction}",
                f"min_rad = {s.min_rad:.4f}",
                f"max_rad = {s.max_rad:.4f}",
                "",
            ]
        return "\n".join(lines)


def stock_calibration(leg: LegGeometry) -> Calibration:
    """Stock PhantomX IDs, no offsets, direction +1, the config's joint limits."""
    servos = []
    for index, name in enumerate(JOINT_NAMES):
        lo, hi = leg.limits_rad[index % 3]
        servo_id = SERVO_IDS[Leg(index // 3)][index % 3]
        servos.append(ServoCalibration(name, servo_id, min_rad=lo, max_rad=hi))
    return Calibration(tuple(servos))


def parse_calibration(values: dict[str, object], where: str = "calibration") -> Calibration:
    entries = values.get("servo")
    unknown = set(values) - {"servo"}
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    if not isinstance(entries, list) or len(entries) != N_JOINTS:
        raise ConfigError(f"{where}: needs {N_JOINTS} [[servo]] tables")
    by_joint: dict[str, ServoCalibration] = {}
    allowed = {"joint", "id", "offset_ticks", "direction", "min_rad", "max_rad"}
    for entry in entries:
        if not isinstance(entry, dict) or not {"joint", "id"} <= set(entry):
            raise ConfigError(f"{where}: every [[servo]] needs joint and id")
        extra = set(entry) - allowed
        if extra:
            raise ConfigError(f"{where}: [[servo]] {entry['joint']}: unknown {sorted(extra)}")
        try:
            servo = ServoCalibration(
                joint=str(entry["joint"]),
                servo_id=int(entry["id"]),
                offset_ticks=int(entry.get("offset_ticks", 0)),
                direction=int(entry.get("direction", 1)),
                min_rad=float(entry.get("min_rad", -math.radians(150.0))),
                max_rad=float(entry.get("max_rad", math.radians(150.0))),
            )
        except (TypeError, ValueError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"{where}: [[servo]] {entry['joint']}: {exc}") from exc
        if servo.joint in by_joint:
            raise ConfigError(f"{where}: joint {servo.joint} appears twice")
        by_joint[servo.joint] = servo
    missing = [j for j in JOINT_NAMES if j not in by_joint]
    if missing:
        raise ConfigError(f"{where}: no [[servo]] for {', '.join(missing)}")
    return Calibration(tuple(by_joint[j] for j in JOINT_NAMES))


def load_calibration(path: str | Path | None, leg: LegGeometry) -> Calibration:
    """The calibration file at ``path``, or the stock calibration when ``path`` is empty."""
    if not path:
        return stock_calibration(leg)
    try:
        with open(path, "rb") as fh:
            values = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"cannot read calibration {path}: {exc}") from exc
    return parse_calibration(values, str(path))
