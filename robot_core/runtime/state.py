"""Build the published :class:`~robot_core.messages.RobotState` from robot-core's internals."""

from __future__ import annotations

import math
import sys

import numpy as np
import numpy.typing as npt

from robot_core.contact import fsr_voltages
from robot_core.estimation import AttitudeEstimate
from robot_core.gait import GaitState, Twist
from robot_core.hardware import SensorFrame
from robot_core.messages import (
    ImuState,
    LocalisationState,
    Mode,
    ModeAvailability,
    Pose2D,
    Pose3D,
    RobotState,
    Twist2D,
)
from robot_core.modes import ModeOutput
from robot_core.odometry import Pose2
from robot_core.rotations import quaternion_to_rpy, tilt_rad
from robot_core.runtime.guard import GuardVerdict


def _twist(t: Twist) -> Twist2D:
    return Twist2D(t.forward_m_s, t.sideways_m_s, t.yaw_rate_rad_s)


def _floats(a: npt.NDArray[np.float64]) -> tuple[float, ...]:
    return tuple(np.asarray(a, dtype=np.float64).tolist())


def _finite(v: float) -> float:
    """``np.nan_to_num`` of one value: NaN → 0, ±inf → ± the largest float."""
    if v != v:
        return 0.0
    if math.isinf(v):
        return math.copysign(sys.float_info.max, v)
    return v


def build_state(
    *,
    robot_id: str,
    seq: int,
    frame: SensorFrame,
    attitude: AttitudeEstimate,
    gait: GaitState,
    pose: Pose2,
    mode: Mode,
    estop: bool,
    output: ModeOutput,
    requested: Twist,
    deadman_tripped: bool,
    joint_targets: npt.NDArray[np.float64],
    modes: tuple[ModeAvailability, ...],
    contacts: tuple[bool, ...],
    fallen_tilt_rad: float,
    guard: GuardVerdict | None = None,
    localisation: LocalisationState | None = None,
) -> RobotState:
    # The IMU block reports robot-core's estimate; only pose_truth is the simulator's truth.
    roll, pitch, yaw = attitude.rpy_rad
    volts = fsr_voltages(frame)
    fsr = () if volts is None else tuple(round(_finite(v), 4) for v in volts.tolist())
    truth = frame.ground_truth
    pose_truth = None
    collisions: tuple[str, ...] = ()
    if truth is not None:
        t_roll, t_pitch, t_yaw = quaternion_to_rpy(truth.quaternion_xyzw)
        pose_truth = Pose3D(*truth.position_m, t_roll, t_pitch, t_yaw)
        collisions = truth.non_foot_contacts
    tilt_of_body_rad = float(tilt_rad(roll, pitch))
    tilt = math.degrees(tilt_of_body_rad)
    return RobotState(
        stamp_s=frame.stamp_s,
        seq=seq,
        robot_id=robot_id,
        mode=int(mode),
        mode_status=output.status,
        modes=modes,
        estop=estop,
        deadman_tripped=deadman_tripped,
        pose_odom=Pose2D(pose.x_m, pose.y_m, pose.yaw_rad),
        pose_truth=pose_truth,
        joint_positions_rad=_floats(frame.joint_positions_rad),
        joint_targets_rad=_floats(joint_targets),
        foot_contacts=contacts,
        foot_force_n=_floats(frame.foot_force_n),
        swinging_legs=tuple(np.flatnonzero(gait.swinging).tolist()),
        imu=ImuState(
            roll,
            pitch,
            yaw,
            frame.imu.angular_velocity_rad_s,
            frame.imu.linear_acceleration_m_s2,
        ),
        command=_twist(gait.twist),
        requested=_twist(requested),
        fallen=tilt_of_body_rad > fallen_tilt_rad or any("body" in name for name in collisions),
        collisions=collisions,
        tick=gait.tick,
        fsr_voltage_v=fsr,
        moving_state=tuple(
            m if s >= 0 else -1
            for m, s in zip(gait.moving_state.tolist(), gait.swing_tick.tolist(), strict=True)
        ),
        tilt_deg=round(tilt, 3),
        faults=guard.faults if guard is not None else (),
        battery_v=guard.battery_v if guard is not None else None,
        battery_low=guard.battery_low if guard is not None else False,
        localisation=localisation,
    )
