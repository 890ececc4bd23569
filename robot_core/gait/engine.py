"""Leg operation (thesis 3.7): body velocity → stance-foot motion, leg queue, swing trajectories.

``gait_step(state, request, params)`` is a pure function. Per tick of ``dt = 1 / rate_hz``:

1. the executed body twist ramps toward the request within the acceleration limits (a stop
   request with ``immediate=True`` — e-stop, dead-man — zeroes it at once);
2. every stance foot moves in the body frame by the inverse of the body's motion, so it stays
   put on the ground while the body advances;
3. every swinging foot advances along its half ellipse toward its touchdown target, recomputed
   from the current twist (a foot lands half a stance stroke ahead of its neutral point);
4. the leg queue orders the stance legs by how far behind their touchdown targets they are and
   lifts the first ones the pattern allows (no two neighbours in the air together).

A stopped robot steps any foot that is off its neutral point back to it, so "stop" ends in
the standing pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from robot_core.config import GaitConfig
from robot_core.gait.params import GaitParams
from robot_core.gait.pattern import may_lift
from robot_core.gait.swing import SwingBook, advance_swing
from robot_core.model import N_LEGS, Leg
from robot_core.twist import ZERO_TWIST, Twist

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

LEGS = tuple(Leg)
"""The legs by index (``Leg(i)`` looked up once)."""


@dataclass(frozen=True)
class GaitRequest:
    twist: Twist = ZERO_TWIST
    immediate: bool = False
    """Zero the executed twist at once instead of ramping (e-stop, dead-man)."""
    contacts: tuple[bool, ...] | None = None
    """Sensed ground contact per foot. When given, swings feel for the ground (mode 3)."""


@dataclass(frozen=True)
class GaitState:
    feet: FloatArray
    """Commanded foot positions, body frame, (6, 3)."""
    swing_tick: npt.NDArray[np.int64]
    """Ticks into the current swing per leg; -1 for a foot on the ground."""
    lift_off: FloatArray
    """Where each swinging foot left the ground, body frame, (6, 3)."""
    twist: Twist
    """The twist executed in the last tick."""
    ticks_since_liftoff: int
    ticks_since_touchdown: int
    tick: int
    moving_state: npt.NDArray[np.int64] = field(
        default_factory=lambda: np.zeros(N_LEGS, dtype=np.int64)
    )
    """Per swinging leg, the thesis's moving state (3.15, Fig. 3.19): 0 normal swing,
    1 extended trajectory down, 2 back up, 3 back along the swing to the lift-off point."""
    probe_start: FloatArray = field(default_factory=lambda: np.zeros((N_LEGS, 3)))
    """Where each probing leg's swing ended (start of moving state 1)."""
    contact_ticks: npt.NDArray[np.int64] = field(
        default_factory=lambda: np.zeros(N_LEGS, dtype=np.int64)
    )
    """Per swinging leg, consecutive ticks its sensor has read contact (mode 3)."""
    no_ground: tuple[int, ...] = ()
    """Legs that found no ground and came back to their lift-off point in this tick."""

    @property
    def probing(self) -> bool:
        """Some leg is feeling for the ground below its swing (moving states 1–3)."""
        return _probing(self.swing_tick, self.moving_state)

    @property
    def swinging(self) -> BoolArray:
        return np.asarray(self.swing_tick >= 0)

    @property
    def stance(self) -> BoolArray:
        return np.asarray(self.swing_tick < 0)


def initial_state(params: GaitParams) -> GaitState:
    """Standing on the neutral feet, still."""
    return GaitState(
        feet=params.neutral_feet.copy(),
        swing_tick=np.full(N_LEGS, -1, dtype=np.int64),
        lift_off=params.neutral_feet.copy(),
        twist=ZERO_TWIST,
        ticks_since_liftoff=10**6,
        ticks_since_touchdown=10**6,
        tick=0,
    )


def clamp_twist(twist: Twist, params: GaitParams) -> Twist:
    """The twist limited to the gait's maximum speeds (each axis, then jointly), and slowed so
    that no stance foot travels farther than ``max_stroke_m`` while it is on the ground."""
    config = params.config
    fx = _clip(twist.forward_m_s, config.max_forward_m_s)
    fy = _clip(twist.sideways_m_s, config.max_sideways_m_s)
    wz = _clip(twist.yaw_rate_rad_s, config.max_yaw_rate_rad_s)
    # Joint limit: the normalised magnitude may not exceed one (feet share one stroke budget).
    norm = math.sqrt(
        (fx / config.max_forward_m_s) ** 2
        + (fy / config.max_sideways_m_s) ** 2
        + (wz / config.max_yaw_rate_rad_s) ** 2
    )
    if norm > 1.0:
        fx, fy, wz = fx / norm, fy / norm, wz / norm
    feet = params.neutral_feet
    foot_speed = np.hypot(fx - wz * feet[:, 1], fy + wz * feet[:, 0]).max()
    stroke = float(foot_speed) * params.stance_duration_s
    if stroke > config.max_stroke_m:
        scale = config.max_stroke_m / stroke
        fx, fy, wz = fx * scale, fy * scale, wz * scale
    return Twist(fx, fy, wz)


def ramp_twist(current: Twist, target: Twist, config: GaitConfig, dt: float) -> Twist:
    """Move ``current`` toward ``target`` within the acceleration limits."""
    dv = config.max_linear_accel_m_s2 * dt
    dw = config.max_yaw_accel_rad_s2 * dt
    return Twist(
        _approach(current.forward_m_s, target.forward_m_s, dv),
        _approach(current.sideways_m_s, target.sideways_m_s, dv),
        _approach(current.yaw_rate_rad_s, target.yaw_rate_rad_s, dw),
    )


def move_with_body(points: FloatArray, twist: Twist, dt: float) -> FloatArray:
    """Body-frame coordinates of world-fixed ``points`` (N, 3) after the body moved ``dt``."""
    dx, dy, dyaw = twist.forward_m_s * dt, twist.sideways_m_s * dt, twist.yaw_rate_rad_s * dt
    c, s = math.cos(-dyaw), math.sin(-dyaw)
    x = points[:, 0] - dx
    y = points[:, 1] - dy
    out = points.copy()
    out[:, 0] = c * x - s * y
    out[:, 1] = s * x + c * y
    return out


def touchdown_targets(params: GaitParams, twist: Twist) -> FloatArray:
    """Where each foot should land (body frame): half a stance stroke ahead of neutral."""
    half = 0.5 * params.stance_duration_s
    ahead = Twist(-twist.forward_m_s, -twist.sideways_m_s, -twist.yaw_rate_rad_s)
    return move_with_body(params.neutral_feet, ahead, half)


def gait_step(state: GaitState, request: GaitRequest, params: GaitParams) -> GaitState:
    """One tick of leg operation."""
    cfg = params.config
    dt = cfg.period_s
    target_twist = clamp_twist(request.twist, params)
    if request.immediate and target_twist.is_zero():
        twist = ZERO_TWIST
    else:
        twist = ramp_twist(state.twist, target_twist, cfg, dt)

    if state.probing:
        # A leg feeling for the ground below its swing holds the body still.
        twist = ZERO_TWIST

    feet = state.feet.copy()
    swing = SwingBook(
        state.swing_tick.copy(),
        state.moving_state.copy(),
        state.lift_off.copy(),
        state.probe_start.copy(),
        state.contact_ticks.copy(),
    )
    stance = swing.tick < 0

    # 2. Stance feet stay on the ground while the body moves.
    if not twist.is_zero():
        feet[stance] = move_with_body(feet[stance], twist, dt)

    # 3. Swinging feet follow their trajectories toward the current touchdown targets.
    targets = touchdown_targets(params, twist)
    ticks_since_touchdown = state.ticks_since_touchdown + 1
    no_ground: list[int] = []
    for leg in np.flatnonzero(~stance).tolist():
        landed = advance_swing(leg, feet, swing, targets, request.contacts, params)
        if landed:
            ticks_since_touchdown = 0
            if landed == "no ground":
                no_ground.append(leg)
    swing_tick, lift_off = swing.tick, swing.lift_off

    # 4. The leg queue: lift the legs farthest behind, as the pattern allows.
    ticks_since_liftoff = state.ticks_since_liftoff + 1
    lifted = _leg_queue(
        feet,
        swing_tick,
        targets,
        twist,
        target_twist,
        params,
        ticks_since_liftoff,
        ticks_since_touchdown,
        swing.moving_state,
    )
    for lifted_leg in lifted:
        swing_tick[lifted_leg] = 0
        swing.moving_state[lifted_leg] = 0
        swing.contact_ticks[lifted_leg] = 0
        lift_off[lifted_leg] = feet[lifted_leg]
    if lifted:
        ticks_since_liftoff = 0

    return GaitState(
        feet=feet,
        swing_tick=swing_tick,
        lift_off=lift_off,
        twist=twist,
        ticks_since_liftoff=ticks_since_liftoff,
        ticks_since_touchdown=ticks_since_touchdown,
        tick=state.tick + 1,
        moving_state=swing.moving_state,
        probe_start=swing.probe_start,
        contact_ticks=swing.contact_ticks,
        no_ground=tuple(no_ground),
    )


def _leg_queue(
    feet: FloatArray,
    swing_tick: npt.NDArray[np.int64],
    targets: FloatArray,
    twist: Twist,
    target_twist: Twist,
    params: GaitParams,
    ticks_since_liftoff: int,
    ticks_since_touchdown: int,
    moving_state: npt.NDArray[np.int64],
) -> list[Leg]:
    """The legs to lift this tick; ``target_twist`` is the request's, clamped."""
    moving = not twist.is_zero() or not target_twist.is_zero()
    # Python lists from here on: six legs, and numpy's per-call cost is the whole cost.
    d = feet[:, :2] - targets[:, :2]
    lag_m = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1])  # np.linalg.norm(d, axis=1)
    order = np.argsort(-lag_m, kind="stable").tolist()
    lag = lag_m.tolist()
    ticks = swing_tick.tolist()
    tolerance = params.config.settle_tolerance_m
    swinging = {LEGS[i] for i, t in enumerate(ticks) if t >= 0}
    queue = [LEGS[i] for i in order if ticks[i] < 0 and (moving or lag[i] > tolerance)]
    if not queue or _probing(swing_tick, moving_state):
        return []
    pattern = params.pattern
    if pattern.groups:
        if swinging or ticks_since_touchdown < params.double_support_ticks:
            return []
        first = queue[0]
        group = next(g for g in pattern.groups if first in g)
        return [leg for leg in Leg if leg in group and (moving or lag[leg] > tolerance)]
    lifted: list[Leg] = []
    for leg in queue:
        if may_lift(pattern, leg, swinging, ticks_since_liftoff, params.config.swing_ticks):
            lifted.append(leg)
            swinging.add(leg)
            ticks_since_liftoff = 0
    return lifted


def _probing(swing_tick: npt.NDArray[np.int64], moving_state: npt.NDArray[np.int64]) -> bool:
    """Some swinging leg is in a moving state other than the plain swing (1–3)."""
    pairs = zip(swing_tick.tolist(), moving_state.tolist(), strict=True)
    return any(t >= 0 and m > 0 for t, m in pairs)


def _clip(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def _approach(current: float, target: float, step: float) -> float:
    if abs(target - current) <= step:
        return target
    return current + math.copysign(step, target - current)
