"""Typed, frozen, validated configuration: the one place for the robot's and the thesis's numbers.

Every component receives its part of :class:`RobotConfig` explicitly; nothing reads globals.
Units are SI and carried by the field names (``_m``, ``_rad``, ``_s``, ``_hz``). Frames follow
``docs/conventions.md``: body x forward, y left, z up; a leg frame has its origin on the coxa
axis, x pointing radially out along the mount yaw, z up.

``load_config(path)`` reads a TOML file whose tables mirror these dataclasses and overrides the
defaults; unknown keys and invalid values are refused with a :class:`ConfigError` that names
them.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any, TypeVar

from robot_core.control.follower import FollowerConfig
from robot_core.errors import ConfigError
from robot_core.estimation.attitude import AttitudeConfig
from robot_core.localisation.localiser import LocalisationConfig
from robot_core.mapping.pipeline import PerceptionConfig
from robot_core.model import LEG_NAMES, N_LEGS
from robot_core.planning.grid import PlannerConfig


def _require(condition: bool, message: str) -> None:
    if not condition:
        raise ConfigError(message)


@dataclass(frozen=True)
class LegGeometry:
    """Segment lengths and joint limits of one PhantomX AX Mark II leg (all legs are equal)."""

    coxa_m: float = 0.052
    femur_m: float = 0.066
    tibia_m: float = 0.133
    coxa_limits_rad: tuple[float, float] = (math.radians(-75.0), math.radians(75.0))
    femur_limits_rad: tuple[float, float] = (math.radians(-100.0), math.radians(100.0))
    tibia_limits_rad: tuple[float, float] = (math.radians(-102.0), math.radians(67.0))

    def __post_init__(self) -> None:
        for name in ("coxa_m", "femur_m", "tibia_m"):
            _require(getattr(self, name) > 0.0, f"leg.{name} must be > 0")
        for name in ("coxa_limits_rad", "femur_limits_rad", "tibia_limits_rad"):
            lo, hi = getattr(self, name)
            _require(lo < hi, f"leg.{name} must be (low, high) with low < high")

    @property
    def limits_rad(self) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]:
        """Joint limits in joint order (coxa, femur, tibia)."""
        return (self.coxa_limits_rad, self.femur_limits_rad, self.tibia_limits_rad)


@dataclass(frozen=True)
class BodyGeometry:
    """Body plate and the six coxa mounts, in the body frame, in leg order RF RM RR LF LM LR."""

    length_m: float = 0.25
    width_m: float = 0.125
    thickness_m: float = 0.03
    mount_xy_m: tuple[tuple[float, float], ...] = (
        (0.12, -0.06),
        (0.0, -0.10),
        (-0.12, -0.06),
        (0.12, 0.06),
        (0.0, 0.10),
        (-0.12, 0.06),
    )
    mount_yaw_rad: tuple[float, ...] = (
        math.radians(-45.0),
        math.radians(-90.0),
        math.radians(-135.0),
        math.radians(45.0),
        math.radians(90.0),
        math.radians(135.0),
    )

    def __post_init__(self) -> None:
        _require(len(self.mount_xy_m) == N_LEGS, "body.mount_xy_m needs six (x, y) pairs")
        _require(len(self.mount_yaw_rad) == N_LEGS, "body.mount_yaw_rad needs six angles")
        _require(
            self.length_m > 0 and self.width_m > 0 and self.thickness_m > 0,
            "body dimensions must be > 0",
        )


@dataclass(frozen=True)
class MassProperties:
    """Masses used by the simulator (the real robot is ≈ 1.5–2 kg in total)."""

    body_kg: float = 0.75
    coxa_kg: float = 0.06
    femur_kg: float = 0.07
    tibia_kg: float = 0.045

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _require(getattr(self, f.name) > 0.0, f"mass.{f.name} must be > 0")

    @property
    def total_kg(self) -> float:
        return self.body_kg + N_LEGS * (self.coxa_kg + self.femur_kg + self.tibia_kg)


@dataclass(frozen=True)
class ServoConfig:
    """AX-12A actuator limits."""

    stall_torque_nm: float = 1.5
    no_load_speed_rad_s: float = 59.0 * 2.0 * math.pi / 60.0
    resolution_rad: float = math.radians(300.0) / 1024.0

    def __post_init__(self) -> None:
        _require(self.stall_torque_nm > 0, "servo.stall_torque_nm must be > 0")
        _require(self.no_load_speed_rad_s > 0, "servo.no_load_speed_rad_s must be > 0")


@dataclass(frozen=True)
class StanceConfig:
    """The standing pose: where each foot rests relative to its coxa, and how high the body is."""

    foot_radius_m: float = 0.15
    """Horizontal distance from the coxa axis to the foot, along the mount yaw."""
    body_height_m: float = 0.09
    """Height of the coxa joints above the feet while standing."""
    posture_step_rad: float = math.radians(1.0)
    """Largest change of the body's roll or pitch in one tick: servos never get a jump."""
    posture_step_m: float = 0.002
    """Largest change of the body's height offset in one tick."""

    def __post_init__(self) -> None:
        _require(self.foot_radius_m > 0, "stance.foot_radius_m must be > 0")
        _require(self.body_height_m > 0, "stance.body_height_m must be > 0")
        _require(
            self.posture_step_rad > 0 and self.posture_step_m > 0,
            "stance.posture_step_rad and posture_step_m must be > 0",
        )


@dataclass(frozen=True)
class GaitConfig:
    """Leg operation (thesis 3.7): 40 Hz, leg queue, half-ellipse swing."""

    rate_hz: float = 40.0
    pattern: str = "tripod"
    swing_duration_s: float = 0.25
    step_height_m: float = 0.03
    max_forward_m_s: float = 0.12
    max_sideways_m_s: float = 0.08
    max_yaw_rate_rad_s: float = 0.6
    max_linear_accel_m_s2: float = 0.6
    max_yaw_accel_rad_s2: float = 3.0
    probe_depth_m: float = 0.03
    """Mode 3: how far below the swing's end a foot feels for the ground (thesis 3.15: 3 cm)."""
    probe_duration_s: float = 0.25
    """Mode 3: duration of the extended trajectory down (moving state 1)."""
    contact_wait_s: float = 0.075
    """Mode 3: how long a foot at the end of its swing waits for its sensor to read contact
    before it feels lower (moving state 1): the servos lag the command, so a foot commanded onto
    flat ground loads one or two readings later (measured in the sim, seeds 0-2: 1 reading in
    84 % of swings, 2 in the rest; never more); three readings at 40 Hz."""
    contact_confirm_s: float = 0.05
    """Mode 3: a swing ends on contact only when the sensor reads it on this many consecutive
    ticks (two at 40 Hz); the foot holds where it first touched meanwhile. A foot that brushes
    a table's edge (a reading, then none) goes on feeling for the ground."""
    double_support_s: float = 0.05
    """Tripod: all six feet stay down this long between two swings (load transfer)."""
    max_stroke_m: float = 0.06
    """Longest distance a foot travels on the ground in one stance (slower patterns walk slower)."""
    settle_tolerance_m: float = 0.004
    """A stopped robot steps a foot back to its neutral point when it is farther than this."""

    def __post_init__(self) -> None:
        _require(self.rate_hz > 0, "gait.rate_hz must be > 0")
        _require(
            self.pattern in ("tripod", "ripple", "wave"),
            f"gait.pattern must be tripod, ripple or wave, not {self.pattern!r}",
        )
        _require(self.swing_duration_s * self.rate_hz >= 2, "gait.swing_duration_s too short")
        _require(0 < self.step_height_m < 0.1, "gait.step_height_m must be in (0, 0.1)")
        _require(self.double_support_s >= 0, "gait.double_support_s must be ≥ 0")
        _require(0 < self.probe_depth_m <= 0.06, "gait.probe_depth_m must be in (0, 0.06]")
        _require(self.probe_duration_s * self.rate_hz >= 2, "gait.probe_duration_s too short")
        _require(self.contact_wait_s >= 0, "gait.contact_wait_s must be ≥ 0")
        _require(self.contact_confirm_s >= 0, "gait.contact_confirm_s must be ≥ 0")
        for name in (
            "max_forward_m_s",
            "max_sideways_m_s",
            "max_yaw_rate_rad_s",
            "max_linear_accel_m_s2",
            "max_yaw_accel_rad_s2",
            "settle_tolerance_m",
            "max_stroke_m",
        ):
            _require(getattr(self, name) > 0, f"gait.{name} must be > 0")

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def swing_ticks(self) -> int:
        return max(2, round(self.swing_duration_s * self.rate_hz))

    @property
    def probe_ticks(self) -> int:
        return max(2, round(self.probe_duration_s * self.rate_hz))

    @property
    def contact_wait_ticks(self) -> int:
        """Readings a foot at its swing's end waits for contact (at least one)."""
        return max(1, round(self.contact_wait_s * self.rate_hz))

    @property
    def contact_confirm_ticks(self) -> int:
        """Consecutive contact readings that end a swing (at least one)."""
        return max(1, round(self.contact_confirm_s * self.rate_hz))


@dataclass(frozen=True)
class SafetyConfig:
    """Dead-man and command limits."""

    teleop_deadman_s: float = 0.5
    max_teleop_ttl_s: float = 2.0
    fallen_tilt_rad: float = math.radians(45.0)
    """The state reports ``fallen`` beyond this body tilt (or when the body touches anything)."""
    torque_off_on_estop: bool = False
    """Policy: a latched e-stop also turns the servos' torque off (the robot drops)."""
    teleop_send_period_s: float = 0.1
    """How often a console re-sends a held teleop command (the page reads it from /api/info)."""
    teleop_ttl_s: float = 0.5
    """The time-to-live a console gives each teleop command: several send periods, so one or
    two late sends on a slow link do not trip the dead-man."""

    def __post_init__(self) -> None:
        _require(self.teleop_deadman_s > 0, "safety.teleop_deadman_s must be > 0")
        _require(self.max_teleop_ttl_s >= self.teleop_deadman_s, "safety.max_teleop_ttl_s too low")
        _require(0 < self.fallen_tilt_rad < math.pi, "safety.fallen_tilt_rad must be in (0, π) rad")
        _require(
            self.teleop_send_period_s > 0 and 3 * self.teleop_send_period_s <= self.teleop_ttl_s,
            "safety.teleop_ttl_s must cover at least 3 send periods (teleop_send_period_s > 0)",
        )
        _require(
            self.teleop_ttl_s <= self.max_teleop_ttl_s,
            "safety.teleop_ttl_s must be ≤ safety.max_teleop_ttl_s",
        )


_NAME_CHARS = re.compile(r"^[A-Za-z0-9_.-]+$")


@dataclass(frozen=True)
class CommandLimits:
    """What a command may ask for, beyond the gait's speeds and the dead-man: the one set of
    limits the server checks requests against and robot-core refuses commands by."""

    name_max_chars: int = 48
    """Box names: 1 … this many letters, digits, '.', '_' or '-'."""
    source_max_chars: int = 32
    """Command sources (api, keyboard, …): the same characters."""
    box_side_m: tuple[float, float] = (0.05, 2.0)
    """Smallest and largest box footprint side."""
    box_height_m: tuple[float, float] = (0.02, 1.0)
    goal_max_abs_m: float = 1000.0
    """Goal coordinates beyond this are refused outright (robot-core then checks the map)."""

    def __post_init__(self) -> None:
        _require(self.name_max_chars >= 1, "limits.name_max_chars must be ≥ 1")
        _require(self.source_max_chars >= 1, "limits.source_max_chars must be ≥ 1")
        for name in ("box_side_m", "box_height_m"):
            lo, hi = getattr(self, name)
            _require(0 < lo <= hi, f"limits.{name} must be (min, max) with 0 < min ≤ max")
        _require(self.goal_max_abs_m > 0, "limits.goal_max_abs_m must be > 0")

    def name_ok(self, name: str) -> bool:
        return 1 <= len(name) <= self.name_max_chars and bool(_NAME_CHARS.match(name))

    def source_ok(self, source: str) -> bool:
        return 1 <= len(source) <= self.source_max_chars and bool(_NAME_CHARS.match(source))


DEG = math.pi / 180.0
MILLI_G_M_S2 = 9.81e-3


@dataclass(frozen=True)
class SensorNoiseConfig:
    """How imperfect the simulated sensors are (docs/sim.md "Sensors"); all drawn from the
    run's seed. ``SimConfig.ideal_sensors`` switches every one of them off.

    IMU: an MPU-6050-class part (InvenSense PS-MPU-6000A rev 3.4: gyro rate noise spectral
    density 0.005 °/s/√Hz, accelerometer 400 µg/√Hz; zero-rate output and zero-g offset are
    trimmed to a few tenths of °/s and tens of mg in practice). Depth: an Xtion-class
    structured-light camera, σ ≈ 1.5 mm at 1 m growing ∝ z². Servos: AX-12A, 1024 position
    ticks over 300°.
    """

    gyro_noise_density_rad_s_rthz: float = 0.005 * DEG
    """Gyro white noise (rad/s/√Hz); a reading averaged over one period T has
    σ = density · √(1 / (2T)) (0.022 °/s at 40 Hz)."""
    gyro_bias_rad_s: float = 0.3 * DEG
    """σ of the gyro's turn-on bias per axis (rad/s), drawn per reset."""
    gyro_bias_walk_rad_s_rts: float = 0.002 * DEG
    """Gyro bias random walk (rad/s/√s): after t seconds the bias has moved by σ·√t."""
    accel_noise_density_m_s2_rthz: float = 400e-6 * 9.81
    """Accelerometer white noise (m/s²/√Hz): 400 µg/√Hz, 0.018 m/s² per 40 Hz reading."""
    accel_bias_m_s2: float = 20.0 * MILLI_G_M_S2
    """σ of the accelerometer's turn-on offset per axis (m/s²), drawn per reset (20 mg)."""
    accel_bias_walk_m_s2_rts: float = 0.1 * MILLI_G_M_S2
    """Accelerometer offset random walk (m/s²/√s)."""
    depth_noise_coeff_per_m: float = 0.0015
    """Depth noise σ = coeff · z² (m): 1.5 mm at 1 m, 6 mm at 2 m."""
    depth_grazing_dropout_deg: tuple[float, float] = (78.0, 88.0)
    """Incidence angles (from the surface normal) where depth returns start to vanish and are
    all gone, linearly in between."""
    fsr_gain_spread: float = 0.06
    """σ of each FSR's force sensitivity around 1 (part-to-part, Interlink: ±6 %)."""
    servo_tick_rad: float = (300.0 / 1024.0) * DEG
    """AX-12A position resolution (rad): readback and goal quantised to it."""
    servo_deadband_ticks: int = 1
    """Goal changes of at most this many ticks from the servo's held goal are ignored: the
    AX-12A compliance margin (factory default 1 tick each side, a 3-tick-wide deadband)."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            values = value if isinstance(value, tuple) else (value,)
            _require(
                all(math.isfinite(v) and v >= 0 for v in values),
                f"sim.noise.{f.name} must be finite and >= 0, not {value}",
            )
        lo, hi = self.depth_grazing_dropout_deg
        _require(
            lo <= hi <= 90.0, "sim.noise.depth_grazing_dropout_deg must be (start, full) ≤ 90°"
        )
        _require(self.servo_tick_rad > 0, "sim.noise.servo_tick_rad must be > 0")


@dataclass(frozen=True)
class SimConfig:
    """PyBullet stand-in: fixed physics step, control step a whole multiple of it."""

    physics_rate_hz: float = 240.0
    position_gain: float = 0.1
    velocity_gain: float = 0.3
    foot_friction: float = 1.0
    floor_friction: float = 1.0
    foot_contact_stiffness: float = 4000.0
    foot_contact_damping: float = 80.0
    foot_radius_m: float = 0.01
    """Radius of the simulated foot sphere, centred on the FK foot point."""
    settle_s: float = 0.25
    """Physics time a reset lets the robot settle on its feet before the first reading."""
    solver_iterations: int = 50
    """Constraint-solver iterations per physics step (PyBullet's default is 50)."""
    ideal_sensors: bool = False
    """Exact sensors (no noise, bias, quantisation, dropouts): only for comparisons."""
    noise: SensorNoiseConfig = field(default_factory=SensorNoiseConfig)
    """The sensor imperfections simulated unless ``ideal_sensors``."""

    def __post_init__(self) -> None:
        _require(self.physics_rate_hz > 0, "sim.physics_rate_hz must be > 0")
        _require(0 < self.position_gain <= 1.0, "sim.position_gain must be in (0, 1]")
        _require(0 < self.foot_radius_m < 0.05, "sim.foot_radius_m must be in (0, 0.05)")
        _require(self.settle_s >= 0, "sim.settle_s must be >= 0")
        _require(self.solver_iterations >= 1, "sim.solver_iterations must be >= 1")

    def substeps(self, control_rate_hz: float) -> int:
        """Physics steps per control step; refuses a control step that is not a whole multiple."""
        ratio = self.physics_rate_hz / control_rate_hz
        n = round(ratio)
        if n < 1 or abs(ratio - n) > 1e-9:
            raise ConfigError(
                f"control rate {control_rate_hz} Hz is not a whole fraction of the "
                f"physics rate {self.physics_rate_hz} Hz"
            )
        return n


@dataclass(frozen=True)
class FsrConfig:
    """Force-sensing resistors under the feet and the ADC that reads them (thesis 2.2, 3.15).

    Sensor: Interlink FSR 400 series (5 mm active area, the thesis's part). Its resistance
    falls with force as the power law ``R = curve_r_at_1n_ohm · (F / 1 N)^(−curve_exponent)``
    above the actuation force, and is open (``open_ohm``) below it. The defaults fit the
    typical "resistance vs force" curve of the Interlink FSR 400 Series Data Sheet
    (PDS-10004-C) through ≈ 100 kΩ at 0.2 N and ≈ 3 kΩ at 10 N; the data sheet gives the
    actuation force (~0.2 N) and the non-actuated resistance (> 10 MΩ).

    Circuit (thesis Figure 2.2): FSR from ``supply_v`` to the analog input, ``divider_ohm``
    (R_M = 10 kΩ) from the input to ground, so ``V = supply_v · R_M / (R_M + R_fsr)``. The
    BeagleBone Black's analog inputs take at most 1.8 V, so the divider is fed from its
    1.8 V ADC reference (VDD_ADC); the 12-bit ADC spans 0…``adc_reference_v``.
    """

    legs: tuple[str, ...] = LEG_NAMES
    """Feet that carry a sensor (the thesis fitted RF and LF; we fit all six)."""
    supply_v: float = 1.8
    divider_ohm: float = 10_000.0
    curve_r_at_1n_ohm: float = 23_650.0
    """FSR resistance (Ω) at 1 N on the fitted power law."""
    curve_exponent: float = 0.896
    """Power-law exponent n of ``R ∝ F^−n`` (dimensionless)."""
    actuation_force_n: float = 0.2
    """Below this force the sensor is open (``open_ohm``)."""
    open_ohm: float = 10e6
    adc_bits: int = 12
    adc_reference_v: float = 1.8
    noise_v: float = 0.002
    """Standard deviation (V) of the Gaussian noise on the analog input (≈ 4.5 LSB)."""
    contact_threshold_v: float = 0.1
    """Thesis 3.15: the foot is on the ground when its input reads above this voltage."""
    force_threshold_n: float = 0.5
    """For a backend without FSRs: the foot is on the ground above this normal force."""

    def __post_init__(self) -> None:
        unknown = [leg for leg in self.legs if leg not in LEG_NAMES]
        _require(not unknown, f"fsr.legs: unknown leg(s) {unknown}; legs are {LEG_NAMES}")
        _require(len(set(self.legs)) == len(self.legs), "fsr.legs must not repeat a leg")
        for name in (
            "supply_v",
            "divider_ohm",
            "curve_r_at_1n_ohm",
            "curve_exponent",
            "actuation_force_n",
            "open_ohm",
            "adc_reference_v",
        ):
            _require(getattr(self, name) > 0, f"fsr.{name} must be > 0")
        _require(1 <= self.adc_bits <= 24, "fsr.adc_bits must be in [1, 24]")
        _require(self.noise_v >= 0, "fsr.noise_v must be >= 0")
        _require(self.force_threshold_n > 0, "fsr.force_threshold_n must be > 0")
        _require(
            0 < self.contact_threshold_v < min(self.supply_v, self.adc_reference_v),
            "fsr.contact_threshold_v must be between 0 and the supply/reference voltage",
        )

    @property
    def adc_max_counts(self) -> int:
        """Full-scale ADC reading (4095 for 12 bits)."""
        return int(2**self.adc_bits - 1)


@dataclass(frozen=True)
class BalanceConfig:
    gain_per_tick: float = 0.2
    """Fraction of the measured tilt corrected each tick (integral action; 0.2 keeps the body
    within 1.3° on a platform rocking ±8° at 0.2 Hz, 0.1 lags to 2.4°)."""
    rate_gain_s: float = 0.0
    """Seconds of the measured tilt rate added to the correction (anticipates rocking)."""
    max_posture_rad: float = math.radians(14.0)
    max_step_rad: float = math.radians(1.0)
    """Largest posture change in one tick."""

    def __post_init__(self) -> None:
        _require(0.0 < self.gain_per_tick <= 1.0, "balance.gain_per_tick must be in (0, 1]")
        _require(
            self.rate_gain_s >= 0 and self.max_posture_rad > 0 and self.max_step_rad > 0,
            "balance gains and limits must be positive",
        )


@dataclass(frozen=True)
class CorridorConfig:
    """Mode 2's look-ahead: obstacles in a corridor as wide as the robot, straight ahead."""

    distance_m: float = 1.1
    """How far ahead of the body centre an obstacle stops the robot. Beyond the camera's 0.8 m
    near limit (camera 0.13 m ahead of the centre), so it still sees the floor where the
    obstacle stands and notices when it goes."""
    half_width_m: float = 0.3
    start_m: float = 0.2
    """Where the corridor starts ahead of the body centre (the body's own front)."""

    def __post_init__(self) -> None:
        _require(
            0 <= self.start_m < self.distance_m and self.half_width_m > 0,
            "corridor needs 0 ≤ start_m < distance_m and half_width_m > 0",
        )


@dataclass(frozen=True)
class ObstacleCheckConfig:
    """Mode 2 (L5): walk straight ahead at ``speed_m_s`` until the corridor holds an obstacle."""

    speed_m_s: float = 0.08
    corridor: CorridorConfig = field(default_factory=CorridorConfig)
    clear_margin_m: float = 0.2
    """Hysteresis: mode 4 hands back to mode 2 only when the corridor stretched this much
    beyond ``corridor.distance_m`` is clear ..."""
    clear_hold_s: float = 1.0
    """... and has stayed clear this long."""

    def __post_init__(self) -> None:
        _require(self.speed_m_s > 0, "obstacle_check.speed_m_s must be > 0")
        _require(
            self.clear_margin_m >= 0 and self.clear_hold_s >= 0,
            "obstacle_check.clear_margin_m and clear_hold_s must be ≥ 0",
        )


@dataclass(frozen=True)
class NavRecoveryConfig:
    """Mode 5's recovery before "no path" (robot_core.navigation.recovery); not the runtime's
    fall/stuck :class:`RespawnConfig`."""

    turn_angle_rad: float = 2.0 * math.pi
    turn_rate_rad_s: float = 0.5
    back_off_m: float = 0.15
    back_off_speed_m_s: float = 0.05
    max_attempts: int = 1
    """Recoveries (turn in place to look, back off, replan) per goal before "no path" stands."""

    def __post_init__(self) -> None:
        if not (self.turn_angle_rad >= 0 and self.turn_rate_rad_s > 0):
            raise ConfigError("recovery: need turn_angle_rad >= 0 and turn_rate_rad_s > 0")
        if not (self.back_off_m >= 0 and self.back_off_speed_m_s > 0 and self.max_attempts >= 0):
            raise ConfigError("recovery: need back_off_m >= 0, speed > 0, max_attempts >= 0")


@dataclass(frozen=True)
class ExploreConfig:
    """Mode 5's "map the room" (robot_core.navigation.explore)."""

    rescan_s: float = 1.0
    """How often the frontiers are looked for again while walking to one."""
    min_frontier_cells: int = 4
    """Smaller frontiers (a few 5 cm cells: noise at a wall's foot) are not walked to."""
    min_goal_distance_m: float = 0.9
    """Frontier cells nearer than this to the robot are not goals: the camera sees the floor
    from 0.8 m ahead on, so the unknown beside and under the robot (its blind zone) cannot be
    seen from where it stands; it is seen once the robot has walked away and looks back."""
    max_goal_cost: int = 120
    """A frontier's goal is a planning cell of at most this inflation cost: ≈ 0.45 m from any
    seen obstacle (planning-random's goal clearance), so that the feet keep off the box whose
    unseen side made the frontier."""
    look_around_first: bool = True
    """Start with a turn in place (the navigator's recovery turn)."""
    give_up_radius_m: float = 0.4
    """A frontier given up on (no path, or reached and still there) takes its surroundings
    with it: frontiers whose goal is this near are not walked to again."""
    max_goals: int = 80
    """A bound on frontiers walked to: the exploration ends, saying so, at this many."""

    def __post_init__(self) -> None:
        _require(
            self.rescan_s > 0 and self.min_frontier_cells >= 1 and self.give_up_radius_m >= 0,
            "navigation.explore: need rescan_s > 0, min_frontier_cells >= 1, give_up_radius_m >= 0",
        )
        _require(self.max_goals >= 1, "navigation.explore.max_goals must be >= 1")
        _require(
            self.min_goal_distance_m >= 0 and 0 <= self.max_goal_cost < 253,
            "navigation.explore: need min_goal_distance_m >= 0 and max_goal_cost in 0..252",
        )


@dataclass(frozen=True)
class NavigationConfig:
    replan_rate_hz: float = 5.0
    """Planning runs on every map update, at most this often (the thesis: 1 Hz)."""
    follower: FollowerConfig = field(default_factory=FollowerConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    start_search_cells: int = 4
    """A start inside a margin cell (odometry drift) plans from the nearest free cell this near."""
    trail_spacing_m: float = 0.05
    trail_max_points: int = 4000
    route_change_m: float = 0.3
    """A new path counts as a changed route when it leaves the old one by more than this."""
    keep_route_within: float = 0.15
    """Route commitment: a new path that changes the route is taken only when the route being
    walked is blocked on the newest map, or is longer (from the robot on) than the new one by
    more than this fraction. Without it two near-equal detours (a box square across the
    route) can swap at every replan as the map fills in, and the robot turns back and forth
    in front of the box. 0 takes every new route."""
    recovery: NavRecoveryConfig = field(default_factory=NavRecoveryConfig)
    explore: ExploreConfig = field(default_factory=ExploreConfig)
    goal_tolerance_m: float = 0.3
    """A goal whose cell proves lethal is replaced by the nearest free cell this near (Nav2's
    goal tolerance); a goal request's ``tolerance_m`` overrides it."""

    def __post_init__(self) -> None:
        _require(
            self.replan_rate_hz > 0 and self.start_search_cells >= 0,
            "navigation.replan_rate_hz must be > 0, start_search_cells ≥ 0",
        )
        _require(self.goal_tolerance_m >= 0, "navigation.goal_tolerance_m must be ≥ 0")
        _require(self.keep_route_within >= 0, "navigation.keep_route_within must be ≥ 0")


@dataclass(frozen=True)
class OdometryConfig:
    """Internal positioning (thesis 3.9): translation from the feet, heading from feet or gyro."""

    heading_source: str = "gyro"
    feet_source: str = "measured"
    """Feet the motion is fitted to: ``measured`` (FK of the servos' position readback, so a
    servo that lags its goal inside its deadband does not count as motion) or ``commanded``
    (the gait's feet: the thesis's assumption of exact actuation). ``measured`` falls back to
    the commanded feet on a backend that does not read every joint every tick
    (``HardwareInfo.joints_read_every_tick``)."""

    def __post_init__(self) -> None:
        _require(
            self.heading_source in ("gyro", "feet"),
            f"odometry.heading_source must be gyro or feet, not {self.heading_source!r}",
        )
        _require(
            self.feet_source in ("measured", "commanded"),
            f"odometry.feet_source must be measured or commanded, not {self.feet_source!r}",
        )


#: Where a world-model or planning worker runs (``robot_core.runtime.workers.WorkerMode``).
WORKER_MODES = ("inline", "thread", "process")


@dataclass(frozen=True)
class WorkersConfig:
    """Where perception/mapping and mode 5's planning run (docs/architecture.md, "Workers").

    ``inline`` runs them inside the 40 Hz tick (deterministic: the scenarios' mode);
    ``thread`` / ``process`` run them beside it on the newest input, the tick reading their
    newest immutable snapshot. ``hexapod core`` defaults to the measured best pair.
    """

    mapping: str = "inline"
    planning: str = "inline"

    def __post_init__(self) -> None:
        for name in ("mapping", "planning"):
            value = getattr(self, name)
            _require(
                value in WORKER_MODES,
                f"workers.{name} must be one of {', '.join(WORKER_MODES)}, not {value!r}",
            )


#: The workers ``hexapod core`` runs with unless told otherwise (chosen by
#: ``hexapod bench --only realtime``: a thread's mapping contends for the GIL with the tick).
REALTIME_WORKERS = WorkersConfig(mapping="process", planning="process")


@dataclass(frozen=True)
class BatteryConfig:
    """Low-battery rule (issue 17): below ``low_v`` for ``debounce_s`` the robot sits down and
    refuses to walk until the supply is back above ``resume_v``. The defaults suit the
    PhantomX's 3S LiPo (11.1 V nominal, ≈ 3.3 V per cell at ``low_v``)."""

    low_v: float = 10.0
    resume_v: float = 10.5
    debounce_s: float = 1.0
    """The voltage sags under load: it must stay low this long before the robot sits."""
    sit_dz_m: float = -0.045
    """Body height change (m) of the sitting pose, relative to the stance height."""

    def __post_init__(self) -> None:
        _require(self.low_v > 0, "battery.low_v must be > 0")
        _require(self.resume_v >= self.low_v, "battery.resume_v must be >= battery.low_v")
        _require(self.debounce_s >= 0, "battery.debounce_s must be >= 0")
        _require(-0.08 <= self.sit_dz_m <= 0, "battery.sit_dz_m must be in [-0.08, 0]")


@dataclass(frozen=True)
class DynamixelConfig:
    """The real servo bus (``--hardware dynamixel``; see docs/hardware.md)."""

    port: str = "/dev/ttyUSB0"
    baud_bps: int = 1_000_000
    """1 Mbps on a direct bus (USB2AX, U2D2); 115200 to an ArbotiX-M bridge."""
    calibration_path: str = ""
    """Calibration TOML (``hexapod servos calibrate``); empty: stock IDs, no offsets."""
    reads_per_tick: int = 3
    """Servos whose position, load, voltage and temperature are read each tick (round robin)."""
    packet_timeout_ms: float = 5.0
    """How long a read waits for a reply; a missing servo costs this much."""
    return_delay_us: int = 20
    """Written to every servo at start (register 5, 2 µs units; factory 500 µs)."""
    min_speed_rad_s: float = 1.0
    """Slowest moving speed sent with a goal (AX speed 0 means full speed, so never 0)."""
    start_speed_rad_s: float = 0.6
    """Moving speed of the slow move to the first pose at reset."""
    start_timeout_s: float = 6.0
    start_tolerance_rad: float = 0.03
    max_comm_failures: int = 3
    """Consecutive failed reads of one servo before it is a fault."""
    fsr_adc_channels: tuple[int, ...] = ()
    """BeagleBone ADC channel (AIN0–6) of each foot's FSR in leg order, −1 for none; empty:
    no foot sensors."""
    iio_device: str = "/sys/bus/iio/devices/iio:device0"
    imu_i2c_bus: int = -1
    """I²C bus number of an MPU-6050 (``/dev/i2c-N``); −1: no IMU."""
    imu_address: int = 0x68
    depth_camera: bool = False
    """An OpenNI2 depth camera (Xtion Pro Live) is fitted."""

    def __post_init__(self) -> None:
        _require(bool(self.port), "dynamixel.port must not be empty")
        _require(9600 <= self.baud_bps <= 4_500_000, "dynamixel.baud_bps must be 9600–4500000")
        _require(1 <= self.reads_per_tick <= 18, "dynamixel.reads_per_tick must be in [1, 18]")
        _require(0 < self.packet_timeout_ms <= 100, "dynamixel.packet_timeout_ms must be (0, 100]")
        _require(0 <= self.return_delay_us <= 508, "dynamixel.return_delay_us must be 0–508")
        for name in ("min_speed_rad_s", "start_speed_rad_s", "start_timeout_s"):
            _require(getattr(self, name) > 0, f"dynamixel.{name} must be > 0")
        _require(self.start_tolerance_rad > 0, "dynamixel.start_tolerance_rad must be > 0")
        _require(self.max_comm_failures >= 1, "dynamixel.max_comm_failures must be >= 1")
        _require(
            not self.fsr_adc_channels
            or (
                len(self.fsr_adc_channels) == N_LEGS
                and all(-1 <= c <= 6 for c in self.fsr_adc_channels)
            ),
            "dynamixel.fsr_adc_channels must be empty or 6 channels (0–6, −1 for none)",
        )


class TakePolicy(StrEnum):
    """What "Take control" does while another client holds the lease."""

    IMMEDIATE = "immediate"
    """The taker gets the lease at once; the holder becomes a watcher."""
    ASK = "ask"
    """The holder is asked; the taker waits until it answers or ``ask_timeout_s`` passes."""


@dataclass(frozen=True)
class LeaseConfig:
    """The console's control lease (issue 15): one client drives, the others watch."""

    take_policy: str = "immediate"
    """``immediate`` or ``ask`` (:class:`TakePolicy`)."""
    timeout_s: float = 2.0
    """The lease is lost this long after the holder's last heartbeat; the robot then stops."""
    ask_timeout_s: float = 10.0
    """Under ``ask``: an unanswered request is granted after this long."""
    heartbeat_period_s: float = 0.5
    """How often the page sends its heartbeat."""

    def __post_init__(self) -> None:
        policies = ", ".join(p.value for p in TakePolicy)
        _require(
            self.take_policy in {p.value for p in TakePolicy},
            f"lease.take_policy must be one of {policies}, not {self.take_policy!r}",
        )
        _require(self.timeout_s > 0, "lease.timeout_s must be > 0")
        _require(self.ask_timeout_s > 0, "lease.ask_timeout_s must be > 0")
        _require(
            0 < self.heartbeat_period_s < self.timeout_s,
            "lease.heartbeat_period_s must be > 0 and < lease.timeout_s",
        )

    @property
    def policy(self) -> TakePolicy:
        return TakePolicy(self.take_policy)


class MapPolicy(StrEnum):
    """What an automatic recovery does with the map: keep it (the robot is respawned at the
    start the map is centred on) or start afresh."""

    KEEP = "keep"
    CLEAR = "clear"


@dataclass(frozen=True)
class RespawnConfig:
    """Recovery by itself (issue 15, sim only): a fallen or stuck robot is respawned.

    It reads the simulator's ground truth, like a booth attendant who sees the robot; a real
    robot gives none (and refuses a reset), so it never acts there."""

    enabled: bool = True
    stuck_s: float = 30.0
    """Stuck: walking (a non-zero gait command) this long without progress."""
    progress_m: float = 0.10
    """Progress: the true position moved this far (or the heading turned ``progress_rad``)."""
    progress_rad: float = 0.5
    fallen_hold_s: float = 1.0
    """Fallen: the true tilt beyond ``safety.fallen_tilt_rad`` for this long."""
    cooldown_s: float = 10.0
    """No second recovery this soon after one (the respawned robot settles)."""
    map_policy: str = "keep"
    """``keep`` or ``clear`` (:class:`MapPolicy`)."""

    def __post_init__(self) -> None:
        _require(self.stuck_s > 0, "recovery.stuck_s must be > 0")
        _require(self.progress_m > 0, "recovery.progress_m must be > 0")
        _require(self.progress_rad > 0, "recovery.progress_rad must be > 0")
        _require(self.fallen_hold_s >= 0, "recovery.fallen_hold_s must be >= 0")
        _require(self.cooldown_s >= 0, "recovery.cooldown_s must be >= 0")
        policies = ", ".join(p.value for p in MapPolicy)
        _require(
            self.map_policy in {p.value for p in MapPolicy},
            f"recovery.map_policy must be one of {policies}, not {self.map_policy!r}",
        )

    @property
    def policy(self) -> MapPolicy:
        return MapPolicy(self.map_policy)


@dataclass(frozen=True)
class AttractConfig:
    """Attract mode (issue 15, server side): with no operator for ``idle_s`` the robot
    performs on its own; an operator taking control ends it at once."""

    enabled: bool = True
    idle_s: float = 60.0
    """Seconds with nobody holding the lease and no command before it starts."""

    def __post_init__(self) -> None:
        _require(self.idle_s > 0, "attract.idle_s must be > 0")


@dataclass(frozen=True)
class RobotConfig:
    """Everything robot-core and the simulator need to know about the robot."""

    robot_id: str = "hexapod"
    leg: LegGeometry = field(default_factory=LegGeometry)
    body: BodyGeometry = field(default_factory=BodyGeometry)
    mass: MassProperties = field(default_factory=MassProperties)
    servo: ServoConfig = field(default_factory=ServoConfig)
    stance: StanceConfig = field(default_factory=StanceConfig)
    gait: GaitConfig = field(default_factory=GaitConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    limits: CommandLimits = field(default_factory=CommandLimits)
    sim: SimConfig = field(default_factory=SimConfig)
    fsr: FsrConfig = field(default_factory=FsrConfig)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)
    attitude: AttitudeConfig = field(default_factory=AttitudeConfig)
    """Robot-core's attitude filter (gyro + accelerometer; robot_core/estimation/attitude.py)."""
    perception: PerceptionConfig = field(default_factory=PerceptionConfig)
    localisation: LocalisationConfig = field(default_factory=LocalisationConfig)
    """Scan matching against the map fused with odometry (robot_core/localisation, issue 14)."""
    navigation: NavigationConfig = field(default_factory=NavigationConfig)
    obstacle_check: ObstacleCheckConfig = field(default_factory=ObstacleCheckConfig)
    balance: BalanceConfig = field(default_factory=BalanceConfig)
    workers: WorkersConfig = field(default_factory=WorkersConfig)
    battery: BatteryConfig = field(default_factory=BatteryConfig)
    dynamixel: DynamixelConfig = field(default_factory=DynamixelConfig)
    lease: LeaseConfig = field(default_factory=LeaseConfig)
    """The console's control lease (server side)."""
    recovery: RespawnConfig = field(default_factory=RespawnConfig)
    """Respawning a fallen or stuck simulated robot by itself."""
    attract: AttractConfig = field(default_factory=AttractConfig)
    """The console's attract mode (server side)."""
    map_pose_source: str = "odometry"
    """Pose the map is built with: ``odometry`` (as on the real robot) or ``ground_truth`` (sim)."""

    def __post_init__(self) -> None:
        _require(
            bool(self.robot_id) and all(c.isalnum() or c in "-_" for c in self.robot_id),
            f"robot_id must be non-empty letters, digits, '-' or '_', not {self.robot_id!r}",
        )
        _require(
            self.map_pose_source in ("odometry", "ground_truth"),
            f"map_pose_source must be odometry or ground_truth, not {self.map_pose_source!r}",
        )


T = TypeVar("T")


def _build(cls: type[T], values: dict[str, Any], where: str) -> T:
    known = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = set(values) - set(known)
    if unknown:
        raise ConfigError(f"unknown key(s) in [{where}]: {', '.join(sorted(unknown))}")
    kwargs: dict[str, Any] = {}
    defaults = cls()
    for name, value in values.items():
        current = getattr(defaults, name)
        if dataclasses.is_dataclass(current):
            if not isinstance(value, dict):
                raise ConfigError(f"[{where}.{name}] must be a table")
            kwargs[name] = _build(type(current), value, f"{where}.{name}" if where else name)
        elif isinstance(current, tuple):
            kwargs[name] = _tuplify(value)
        elif isinstance(current, float) and isinstance(value, int):
            kwargs[name] = float(value)
        elif not isinstance(value, type(current)):
            raise ConfigError(
                f"{where}.{name} must be {type(current).__name__}, not {type(value).__name__}"
            )
        else:
            kwargs[name] = value
    try:
        return cls(**kwargs)
    except TypeError as exc:  # pragma: no cover - guarded by the unknown-key check
        raise ConfigError(f"[{where}]: {exc}") from exc


def _tuplify(value: Any) -> Any:
    if isinstance(value, list):
        return tuple(_tuplify(v) for v in value)
    return value


def with_ideal_sensors(config: RobotConfig, ideal: bool = True) -> RobotConfig:
    """``config`` with the simulator's sensors exact (``ideal=True``) or imperfect."""
    return dataclasses.replace(config, sim=dataclasses.replace(config.sim, ideal_sensors=ideal))


def config_from_dict(values: dict[str, Any]) -> RobotConfig:
    """Defaults overridden by ``values`` (nested dicts mirroring the dataclasses), validated."""
    return _build(RobotConfig, values, "")


def load_config(path: Path | str | None = None) -> RobotConfig:
    """The default configuration, overridden by the TOML file at ``path`` if one is given."""
    if path is None:
        return RobotConfig()
    try:
        with open(path, "rb") as fh:
            values = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"cannot read config {path}: {exc}") from exc
    return config_from_dict(values)
