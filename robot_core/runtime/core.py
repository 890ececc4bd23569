"""RobotCore: one robot's control step — commands in, gait and IK, hardware step, state out.

``RobotCore`` owns the robot's state between ticks and its clock (the hardware's stamps);
it never sleeps and never touches the bus, so the same object runs paced in real time by
:class:`~robot_core.runtime.loop.ControlLoop` or as fast as possible in scenarios.

Every command is validated before it changes anything: an invalid one raises
:class:`~robot_core.errors.InvalidCommand` and leaves the robot as it was. Every joint target
is checked against the joint limits before it reaches the hardware.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from collections.abc import Callable, Mapping

import numpy as np
import numpy.typing as npt

from robot_core.config import CorridorConfig, RobotConfig
from robot_core.contact import foot_contacts
from robot_core.errors import EStopLatched, InvalidCommand, JointLimitViolation, UnreachableTarget
from robot_core.estimation import AttitudeEstimate, AttitudeFilter
from robot_core.gait import (
    ZERO_TWIST,
    GaitParams,
    GaitRequest,
    GaitState,
    Twist,
    gait_step,
    initial_state,
)
from robot_core.hardware import Hardware, JointCommand, SceneEditor, SensorFrame
from robot_core.hardware.commands import checked_positions
from robot_core.hardware.health import TorqueControl
from robot_core.kinematics import NEUTRAL_POSTURE, BodyKinematics, BodyPosture
from robot_core.localisation import LocalisationStatus, StuckDetector, obstacle_ahead_xy
from robot_core.mapping import PLANNING_GRID
from robot_core.messages import (
    MODE_BUTTONS,
    MODE_TITLES,
    Command,
    EStopCommand,
    Event,
    GoalCommand,
    LocalisationState,
    Mode,
    ModeAvailability,
    ModeCommand,
    Pose2D,
    ResetCommand,
    RobotState,
    SimBoxCommand,
    TeleopCommand,
)
from robot_core.modes import (
    ESTOP_LATCHED_REASON,
    ModeBehaviour,
    ModeInputs,
    ModeMachine,
    ModeOutput,
    TeleopInput,
    default_behaviours,
)
from robot_core.modes.teleop import accept
from robot_core.navigation import Navigator, NavState
from robot_core.navigation.mission import Mission
from robot_core.navigation.path_planner import PlannerFactory, PlanPort
from robot_core.odometry import Pose2, body_motion_from_feet, integrate
from robot_core.runtime.exploring import ExploreRunner
from robot_core.runtime.guard import HealthGuard
from robot_core.runtime.state import build_state
from robot_core.runtime.workers import WorkerMode, make_executor, stop_process_support
from robot_core.runtime.world_model import WorldModel

HOLD_OUTSIDE_PLANNING = "press R2 (mode 5) to walk there"

BLIND_ZONE_CORRIDOR = CorridorConfig(distance_m=1.0, half_width_m=0.25, start_m=0.0)
"""Where a mapped obstacle explains a blocked view: the camera's blind zone ahead."""
"""The status of a goal set in a mode that does not plan (modes 1–4, 6)."""

log = logging.getLogger(__name__)

FloatArray = npt.NDArray[np.float64]


class RobotCore:
    def __init__(
        self,
        config: RobotConfig,
        hardware: Hardware,
        behaviours: Mapping[Mode, ModeBehaviour] | None = None,
        world: WorldModel | None = None,
    ) -> None:
        period = hardware.info.control_period_s
        if not math.isclose(period, config.gait.period_s, rel_tol=1e-9):
            raise ValueError(
                f"hardware control period {period} s differs from the gait's "
                f"{config.gait.period_s} s"
            )
        self.config = config
        self.hardware = hardware
        self.kinematics = BodyKinematics(config)
        self.gait_params = GaitParams.from_config(config.gait, self.kinematics.neutral_feet)
        info = hardware.info
        self.world = world
        if self.world is None and info.has_depth_camera:
            self.world = WorldModel(
                config.perception,
                body_height_m=config.stance.body_height_m,
                use_ground_truth=config.map_pose_source == "ground_truth",
                workers=WorkerMode(config.workers.mapping),
                localisation=config.localisation,
            )
        self.navigator = Navigator(config.navigation, _plan_port(config))
        self.stuck = StuckDetector(config.localisation.stuck)
        """Bump detection: the feet walk, the scan-odometry track does not follow (issue 14)."""
        self.mission: Mission | None = None
        """The waypoints mode 5 walks one after the other (a goal command with waypoints)."""
        self.explore = ExploreRunner(config.navigation.explore, WorkerMode(config.workers.planning))
        """Mode 5's "map the room" (a goal command with ``explore``)."""
        self.modes = ModeMachine(
            behaviours
            or default_behaviours(
                config, info.has_foot_sensors, self.world is not None, self.navigator
            )
        )
        self.gait: GaitState = initial_state(self.gait_params)
        self.pose = Pose2()
        """The map pose: odometry carried by the newest scan match (``world.map_pose``)."""
        self.odom = Pose2()
        """Dead reckoning alone (feet + gyro, thesis 3.9)."""
        self.teleop: TeleopInput | None = None
        self.deadman_tripped = False
        self.guard = HealthGuard(config.battery)
        self.posture: BodyPosture = NEUTRAL_POSTURE
        self.joint_targets: FloatArray = self.kinematics.ik(self.gait.feet)
        self.holding = True
        """The last tick sent the same joint targets as the one before (the servos hold): a
        tick sooner than the 25 ms grid then moves nothing faster (the loop runs one at once
        for a command that arrives meanwhile, docs/bus.md "Loop pacing")."""
        self.targets_sent_wall_s = 0.0
        """Wall clock (``time.time()``) when the last tick handed its joint targets to the
        hardware: the moment a command's effect leaves robot-core (the command trace's
        ``targets_sent_wall_s``; the hardware's own step, physics and rendering in the sim,
        comes after it)."""
        self.frame: SensorFrame | None = None
        self._measured_feet: FloatArray | None = None
        """Body-frame feet of the last frame's joint readback (for measured-feet odometry)."""
        self.attitude_filter = AttitudeFilter(config.attitude)
        """Robot-core's own attitude from the IMU's gyro and accelerometer (never the sim's)."""
        self._contacts_of: SensorFrame | None = None
        self._contacts_cache: tuple[bool, ...] = (True,) * 6
        self._availability_key: tuple[tuple[Mode, bool, str], ...] = ()
        self._availability: tuple[ModeAvailability, ...] = ()
        self.output = ModeOutput(Twist(), "starting")
        self._events: list[Event] = []
        self._seq = 0
        self._state: RobotState | None = None
        self.tick_listeners: list[Callable[[RobotCore], None]] = []
        """Called at the end of every tick (an in-process recorder); must not change the core."""

    # --- lifecycle ------------------------------------------------------------------------

    def reset(self, seed: int | None = None, keep_map: bool = False) -> RobotState:
        """Stand the robot up at the origin, in mode 1, e-stop released (the map afresh
        unless ``keep_map``: the map is centred on the start the robot is back at)."""
        self.gait = initial_state(self.gait_params)
        self.joint_targets = self.kinematics.ik(self.gait.feet)
        self.holding = True
        self.frame = self.hardware.reset(self.joint_targets.copy(), seed=seed)
        self.guard.reset()
        self.attitude_filter.reset()
        self._update_attitude(still=True)
        self._measured_feet = self.kinematics.fk(self.frame.joint_positions_rad, self.posture)
        self.pose = Pose2()
        self.odom = Pose2()
        self.stuck.reset()
        self.teleop = None
        self.deadman_tripped = False
        self.modes = ModeMachine(self.modes.behaviours)
        for behaviour in self.modes.behaviours.values():
            behaviour.reset()
        self.mission = None
        self.explore.stop()
        self.navigator.cancel()
        if self.world is not None and not keep_map:
            self.world.reset()
        self.posture = NEUTRAL_POSTURE
        self._check_health()
        self.output = self._guarded(self.modes.step(self._mode_inputs(None)))
        self._state = self._publish_state()
        return self._state

    def close(self) -> None:
        if self.world is not None:
            self.world.close()
        self.explore.close()
        close_port = getattr(self.navigator.port, "close", None)
        if close_port is not None:
            close_port()
        stop_process_support()  # every worker process is gone: no helper may outlive us
        self.hardware.close()

    @property
    def now_s(self) -> float:
        return self.frame.stamp_s if self.frame is not None else 0.0

    @property
    def attitude(self) -> AttitudeEstimate:
        """The current attitude estimate (roll, pitch from gravity; yaw from the gyro)."""
        return self.attitude_filter.estimate

    @property
    def state(self) -> RobotState:
        if self._state is None:
            raise RuntimeError("RobotCore.reset() has not been called")
        return self._state

    @property
    def pending_events(self) -> tuple[Event, ...]:
        """The events recorded since the last :meth:`drain_events`, oldest first."""
        return tuple(self._events)

    def drain_events(self) -> list[Event]:
        events, self._events = self._events, []
        return events

    # --- commands -------------------------------------------------------------------------

    def submit(self, command: Command) -> None:
        """Apply a command now. Raises :class:`InvalidCommand` (and changes nothing) if invalid."""
        if isinstance(command, TeleopCommand):
            self._teleop(command)
        elif isinstance(command, ModeCommand):
            transition = self.modes.press(command.mode)
            self.record_event("mode", transition.text)
        elif isinstance(command, GoalCommand):
            self._goal(command)
        elif isinstance(command, SimBoxCommand):
            self._sim_box(command)
        elif isinstance(command, EStopCommand):
            self._estop(command.engaged)
        elif isinstance(command, ResetCommand):
            self._respawn(command)
        else:
            raise InvalidCommand(f"not a command: {type(command).__name__}")

    def _estop(self, engaged: bool) -> None:
        """Latch or release. A release stands the robot in the safe mode with teleop dropped
        and a goal paused: motion restarts only on a new, explicit operator command."""
        if not engaged and self.guard.verdict.faults:
            raise InvalidCommand(f"cannot release the e-stop: {self.guard.verdict.reason}")
        self.teleop = None
        if engaged == self.modes.estop:
            return
        transition = self.modes.set_estop(engaged)
        self.record_event("estop", transition.text)
        self._torque_policy()
        if not engaged and self.navigator.goal_xy is not None:
            self.navigator.hold("after the e-stop: press R2 (mode 5) to resume")
            self.record_event("goal", "goal paused by the e-stop: press R2 (mode 5) to resume")

    def _respawn(self, command: ResetCommand) -> None:
        """Respawn at the start, standing in mode 1, the map afresh; refused on a real robot."""
        info = self.hardware.info
        if info.is_real:
            raise InvalidCommand(
                f"reset refused: the {info.name} backend is a real robot: "
                "nobody can respawn it; stand it up by hand and restart robot-core"
            )
        self.reset(keep_map=command.keep_map)
        kept = "; map kept" if command.keep_map else ""
        self.record_event("reset", f"robot respawned at the start ({command.reason}{kept})")

    def _goal(self, command: GoalCommand) -> None:
        if command.cancel:
            # Cancelling only ever makes the robot do less: allowed while latched.
            self.mission = None
            self.explore.stop()
            self.navigator.cancel()
            self.record_event("goal", "goal cancelled")
            return
        if self.modes.estop:
            raise EStopLatched(f"goal refused: {ESTOP_LATCHED_REASON}")
        if self.world is None:
            raise InvalidCommand("this robot has no depth camera, so no map to navigate in")
        plan = self.world.planning_map()
        if command.explore:
            self.mission = None
            self.navigator.cancel()
            self.explore.start()
            self.record_event(
                "explore", "map the room: to the nearest reachable frontier until none is left"
            )
            if self.modes.mode is not Mode.PLANNING:
                self.record_event("explore", "waiting for mode 5: press R2 to start walking")
            return
        if command.waypoints_xy_m:
            mission = Mission(tuple(command.waypoints_xy_m), command.loop, command.tolerance_m)
            for k, (x, y) in enumerate(mission.waypoints):
                try:
                    self.navigator.check_goal(x, y, plan)
                except InvalidCommand as exc:
                    raise InvalidCommand(f"waypoint {k + 1}: {exc}") from None
            x0, y0 = mission.waypoints[0]
            self.navigator.set_goal(x0, y0, plan, command.tolerance_m)
            self.explore.stop()
            self.mission = mission
            kind = "looping mission" if mission.loop else "mission"
            self.record_event("mission", f"{kind} of {len(mission.waypoints)} waypoints started")
            self._hold_unless_planning()
            return
        self.navigator.set_goal(command.x_m, command.y_m, plan, command.tolerance_m)
        self.mission = None  # a plain goal replaces a mission
        self.explore.stop()  # and an exploration
        self.record_event("goal", f"goal set to ({command.x_m:.2f}, {command.y_m:.2f}) m")
        self._hold_unless_planning()

    def _hold_unless_planning(self) -> None:
        """A goal set in a mode that does not plan is kept, and its status says how to go."""
        if self.modes.mode is not Mode.PLANNING:
            self.navigator.hold(HOLD_OUTSIDE_PLANNING)

    def _advance_mission(self) -> None:
        """The navigator reached the mission's waypoint: on to the next, or done."""
        mission = self.mission
        if mission is None or mission.done or self.world is None:
            return
        if self.navigator.state is not NavState.GOAL_REACHED:
            return
        k = mission.index
        nxt = mission.advance()
        if nxt is None:
            self.record_event("mission", f"waypoint {k + 1} reached: mission complete")
            return
        try:
            self.navigator.set_goal(nxt[0], nxt[1], self.world.planning_map(), mission.tolerance_m)
        except InvalidCommand as exc:
            self.record_event("mission", f"mission stopped at waypoint {mission.index + 1}: {exc}")
            self.mission = None
            return
        self.record_event("mission", f"waypoint {k + 1} reached; on to {mission.index + 1}")

    def _sim_box(self, command: SimBoxCommand) -> None:
        if not isinstance(self.hardware, SceneEditor):
            raise InvalidCommand(f"the {self.hardware.info.name} backend has no editable scene")
        if command.action not in ("add", "remove"):
            raise InvalidCommand(f"box action must be 'add' or 'remove', not {command.action!r}")
        try:
            if command.action == "add":
                validate_box(command, self.config)
                self.hardware.add_box(
                    command.name, command.center_m, command.size_m, command.yaw_rad
                )
            else:
                self.hardware.remove_box(command.name)
        except ValueError as exc:
            raise InvalidCommand(str(exc)) from exc
        self.record_event("scene", f"box {command.name!r}: {command.action}")

    def _teleop(self, command: TeleopCommand) -> None:
        twist = validate_teleop(command, self.config)
        if self.modes.estop:
            raise EStopLatched(f"teleop refused: {ESTOP_LATCHED_REASON}")
        if self.guard.verdict.battery_low:
            raise InvalidCommand(self.guard.verdict.reason)
        accepted = accept(
            self.teleop,
            twist,
            command.seq,
            command.ttl_s,
            self.config.safety.teleop_deadman_s,
            self.now_s,
            command.source,
        )
        if accepted is not None:
            self.teleop = accepted
            if self.deadman_tripped:
                self.deadman_tripped = False

    # --- the control step -----------------------------------------------------------------

    def tick(self) -> RobotState:
        """One control period: mode → gait → IK → hardware → odometry → state."""
        if self.frame is None:
            raise RuntimeError("RobotCore.reset() has not been called")
        now = self.now_s
        if self.world is not None:
            self.world.refresh()  # the workers' newest map snapshot (a reference read)
        teleop = self._fresh_teleop(now)
        self.output = self._guarded(self.modes.step(self._mode_inputs(teleop)))
        self._advance_mission()
        if self.world is not None:
            for text in self.explore.step(
                now, self.modes.mode is Mode.PLANNING, self.navigator, self.world,
                (self.pose.x_m, self.pose.y_m),
            ):  # fmt: skip
                self.record_event("explore", text)
        while self.navigator.events:  # recovery steps, for the console's event log
            self.record_event("nav", self.navigator.events.popleft())
        for kind, text in self.output.events:
            self.record_event(kind, text)
        # A tripped dead-man stops at once, like the e-stop, rather than ramping down.
        immediate = self.output.immediate or self.deadman_tripped
        contacts = self._contacts() if self.output.sense_ground else None
        request = GaitRequest(self.output.twist, immediate=immediate, contacts=contacts)
        dx = dy = dyaw = 0.0
        stance_before: npt.NDArray[np.bool_] | None = None
        # The feet the motion is fitted to: the servos' readback (FK after the step) when this
        # backend reads every joint every tick, else the gait's own (fitted here, before it).
        measured_feet = (
            self.config.odometry.feet_source == "measured"
            and self.hardware.info.joints_read_every_tick
            and self._measured_feet is not None
        )
        if self.modes.estop:
            # Frozen: the gait does not advance, the joints hold their targets.
            self.gait = dataclasses.replace(self.gait, twist=ZERO_TWIST)
            targets = self.joint_targets
        else:
            previous = self.gait
            self.gait = gait_step(previous, request, self.gait_params)
            targets = self._solve_ik(previous)
            if not measured_feet:
                dx, dy, dyaw = body_motion_from_feet(previous.feet, self.gait.feet, previous.stance)
            stance_before = previous.stance
        self.holding = bool(np.array_equal(targets, self.joint_targets))
        self.joint_targets = targets
        self.targets_sent_wall_s = time.time()
        self.frame = self.hardware.step(JointCommand(now, targets.copy()))
        self._check_health()
        self.output = self._guarded(self.output)  # this tick's state already says why
        measured = self.kinematics.fk(self.frame.joint_positions_rad, self.posture)
        if measured_feet and stance_before is not None and self._measured_feet is not None:
            stance = stance_before & self.gait.stance
            dx, dy, dyaw = body_motion_from_feet(self._measured_feet, measured, stance)
        self._measured_feet = measured
        still = self.modes.estop or (
            self.gait.twist.is_zero() and not bool(np.any(self.gait.swinging))
        )
        # Walking without turning, the stance feet's yaw is a bias-free reference for the
        # gyro's z bias (turning, the feet slip, so it is not used then).
        straight = not still and not self.modes.estop and self.gait.twist.yaw_rate_rad_s == 0.0
        leg_yaw_rate = dyaw / self.config.gait.period_s if straight else None
        attitude = self._update_attitude(still, leg_yaw_rate)
        if self.config.odometry.heading_source == "gyro":
            rate = attitude.world_yaw_rate_rad_s
            # Standing still, a rate below the still gate is what the bias learning takes for
            # bias, so it is not a turn (zero-velocity update); a push above it still counts.
            if still and abs(rate) < self.config.attitude.still_rate_rad_s:
                rate = 0.0
            dyaw = rate * self.config.gait.period_s
        self.odom = integrate(self.odom, dx, dy, dyaw)
        if self.world is not None:
            self.world.integrate(self.frame, self.odom, attitude)
            self.pose = self.world.map_pose(self.odom)
            self._check_bump()
        else:
            self.pose = self.odom
        self._state = self._publish_state()
        for listener in self.tick_listeners:
            listener(self)
        return self._state

    def _check_bump(self) -> None:
        """Stuck/bump detection on the map pose (issue 14): mark the obstacle ahead, tell the
        console, and in mode 5 back off and replan. Also tells the navigator how sure the
        pose is (a goal reached on an unsure pose says so)."""
        assert self.world is not None
        report = self.world.localisation_report
        if report.status in (LocalisationStatus.OFF, LocalisationStatus.UNMATCHED):
            self.navigator.pose_note = ""  # odometry, as before issue 14
        elif not report.confident:
            self.navigator.pose_note = f"low pose confidence (σ {report.sigma_xy_m:.2f} m)"
        else:
            self.navigator.pose_note = ""
        twist = self.gait.twist
        walking = not self.modes.estop and math.hypot(twist.forward_m_s, twist.sideways_m_s) > 1e-3
        # The stuck cue compares odometry with the scan-odometry track of the same frames
        # (each frame matched to an earlier one: the walls a held robot sees stand still);
        # every sample in the track's frame, matched or carried on by odometry.
        if report.track_pose is not None and report.frame_odom is not None:
            cue_odom, cue_pose = report.frame_odom, report.track_pose
            matched = report.track_matched
        else:
            cue_odom, cue_pose, matched = self.odom, self.odom, False
        # A blanked view ahead is news only if the map has nothing there to explain it (a
        # mapped box or wall the robot walks up to blanks it too).
        blocked = (
            twist.forward_m_s > 1e-3
            and report.view_blocked_share >= self.config.localisation.stuck.blocked_share
            and not self.world.obstacle_ahead(self.pose, BLIND_ZONE_CORRIDOR)
        )
        bump = self.stuck.update(
            self.now_s, walking, cue_odom, cue_pose, matched, blocked_ahead=blocked
        )
        if bump is None:
            return
        text = bump.describe()
        sx, sy = bump.slip_xy_m
        if sx or sy:
            # Odometry never keeps motion that did not happen: the walls stood still.
            self.odom = Pose2(self.odom.x_m - sx, self.odom.y_m - sy, self.odom.yaw_rad)
            self.pose = self.world.map_pose(self.odom)
            text += f"; odometry set back {math.hypot(sx, sy):.2f} m"
        log.warning("%s", text)
        heading = bump.heading_rad + (self.pose.yaw_rad - self.odom.yaw_rad)  # into the map
        self.world.mark_obstacle(
            obstacle_ahead_xy(self.pose, heading, self.config.localisation.stuck)
        )
        self.record_event("bump", text)
        if self.modes.mode is Mode.PLANNING:
            self.navigator.bumped(text)

    def _check_health(self) -> None:
        """Apply the stop rules to the newest frame's health (robot_core.runtime.guard)."""
        assert self.frame is not None
        before = self.guard.verdict
        verdict = self.guard.update(self.frame.health, self.now_s)
        for fault in verdict.faults:
            if fault not in before.faults:
                log.error("hardware fault: %s", fault)
                self.record_event("fault", fault)
        if verdict.faults and not self.modes.estop:
            self.record_event("estop", self.modes.set_estop(True).text)
            self.teleop = None
            self._torque_policy()
        if verdict.battery_low != before.battery_low:
            text = verdict.reason if verdict.battery_low else "battery recovered: walking allowed"
            log.warning("%s", text)
            self.record_event("battery", text)
            self.teleop = None

    def _guarded(self, output: ModeOutput) -> ModeOutput:
        """The mode's output, overruled by a fault (status) or a low battery (sit, no walk)."""
        verdict = self.guard.verdict
        if verdict.faults:
            return dataclasses.replace(output, status=verdict.reason)
        if verdict.battery_low:
            sit = BodyPosture(dz_m=self.config.battery.sit_dz_m)
            return dataclasses.replace(
                output, twist=ZERO_TWIST, posture=sit, status=verdict.reason, switch_to=None
            )
        return output

    def _torque_policy(self) -> None:
        """``safety.torque_off_on_estop``: a latched e-stop also switches the torque off."""
        if self.config.safety.torque_off_on_estop and isinstance(self.hardware, TorqueControl):
            self.hardware.set_torque(not self.modes.estop)

    def _update_attitude(
        self, still: bool, leg_yaw_rate_rad_s: float | None = None
    ) -> AttitudeEstimate:
        """Fold the current frame's IMU sample into the attitude estimate."""
        assert self.frame is not None
        imu = self.frame.imu
        return self.attitude_filter.update(
            imu.angular_velocity_rad_s,
            imu.linear_acceleration_m_s2,
            self.config.gait.period_s,
            still=still,
            leg_yaw_rate_rad_s=leg_yaw_rate_rad_s,
        )

    def _contacts(self) -> tuple[bool, ...]:
        """Sensed contact per foot in the current frame (computed once per frame)."""
        assert self.frame is not None
        if self._contacts_of is not self.frame:
            self._contacts_cache = foot_contacts(self.frame, self.config.fsr)
            self._contacts_of = self.frame
        return self._contacts_cache

    def _mode_inputs(self, teleop: Twist | None) -> ModeInputs:
        assert self.frame is not None
        roll, pitch, _ = self.attitude.rpy_rad
        gyro = self.attitude.rate_rad_s
        return ModeInputs(
            now_s=self.now_s,
            teleop=teleop,
            contacts=self._contacts(),
            no_ground=self.gait.no_ground,
            executed=self.gait.twist,
            roll_rad=roll,
            pitch_rad=pitch,
            roll_rate_rad_s=gyro[0],
            pitch_rate_rad_s=gyro[1],
            pose=self.pose,
            world=self.world,
        )

    def _fresh_teleop(self, now: float) -> Twist | None:
        if self.teleop is None:
            return None
        if self.teleop.fresh(now):
            return self.teleop.twist
        if not self.teleop.twist.is_zero() and not self.deadman_tripped:
            self.deadman_tripped = True
            # The measured gap makes a slow link visible (the console shows it as a warning).
            gap_s = now - self.teleop.received_s
            ttl_s = self.teleop.expires_s - self.teleop.received_s
            self.record_event(
                "deadman",
                f"teleop went stale: no command for {gap_s:.2f} s (time-to-live {ttl_s:.2f} s), "
                f"stopping at t={now:.3f} s",
            )
        self.teleop = None
        return None

    def _solve_ik(self, previous: GaitState) -> FloatArray:
        stance = self.config.stance
        self.posture = approach_posture(
            self.posture, self.output.posture, stance.posture_step_rad, stance.posture_step_m
        )
        try:
            targets = checked_positions(
                self.config.leg, self.kinematics.ik(self.gait.feet, self.posture)
            )
        except (UnreachableTarget, JointLimitViolation, InvalidCommand) as exc:
            # Keep the last reachable pose rather than send a bad target.
            log.warning("gait asked for an unreachable pose, holding: %s", exc)
            self.record_event("ik", f"unreachable foot target held back: {exc}")
            self.gait = previous
            return self.joint_targets
        return targets

    # --- output ---------------------------------------------------------------------------

    def record_event(self, kind: str, text: str) -> None:
        self._seq += 1
        self._events.append(
            Event(
                robot_id=self.config.robot_id,
                kind=kind,
                text=text,
                stamp_s=self.now_s,
                seq=self._seq,
            )
        )

    def mode_availability(self) -> tuple[ModeAvailability, ...]:
        """What each mode button shows; rebuilt only when a behaviour's availability changed
        (every state message carries it, 40 times a second)."""
        key = tuple(
            (mode, behaviour.available, behaviour.reason)
            for mode, behaviour in sorted(self.modes.behaviours.items())
        )
        if key != self._availability_key:
            self._availability_key = key
            self._availability = tuple(
                ModeAvailability(
                    mode=int(mode),
                    button=MODE_BUTTONS[mode],
                    title=MODE_TITLES[mode],
                    available=available,
                    reason=reason,
                )
                for mode, available, reason in key
            )
        return self._availability

    def _publish_state(self) -> RobotState:
        assert self.frame is not None
        self._seq += 1
        return build_state(
            robot_id=self.config.robot_id,
            seq=self._seq,
            frame=self.frame,
            attitude=self.attitude,
            gait=self.gait,
            pose=self.pose,
            mode=self.modes.mode,
            estop=self.modes.estop,
            output=self.output,
            requested=self.teleop.twist if self.teleop is not None else self.output.twist,
            deadman_tripped=self.deadman_tripped,
            joint_targets=self.joint_targets,
            modes=self.mode_availability(),
            contacts=self._contacts(),
            fallen_tilt_rad=self.config.safety.fallen_tilt_rad,
            guard=self.guard.verdict,
            localisation=self._localisation_state(),
        )

    def _localisation_state(self) -> LocalisationState | None:
        if self.world is None:
            return None
        report = self.world.localisation_report
        return LocalisationState(
            matched=report.status is LocalisationStatus.MATCHED,
            confident=report.confident,
            confidence=round(report.confidence, 3),
            sigma_xy_m=round(report.sigma_xy_m, 4),
            status=report.status.value,
            odometry=Pose2D(self.odom.x_m, self.odom.y_m, self.odom.yaw_rad),
        )


def _plan_port(config: RobotConfig) -> PlanPort | None:
    """Mode 5's planning worker, or None for the navigator's own inline planning."""
    mode = WorkerMode(config.workers.planning)
    if mode is WorkerMode.INLINE:
        return None
    return make_executor(mode, PlannerFactory(config.navigation.planner), "planner")


def validate_teleop(command: TeleopCommand, config: RobotConfig) -> Twist:
    """The command's twist, or :class:`InvalidCommand` saying which value is out of range."""
    gait = config.gait
    checks = (
        ("forward_m_s", command.forward_m_s, gait.max_forward_m_s),
        ("sideways_m_s", command.sideways_m_s, gait.max_sideways_m_s),
        ("yaw_rate_rad_s", command.yaw_rate_rad_s, gait.max_yaw_rate_rad_s),
    )
    for name, value, limit in checks:
        if not math.isfinite(value) or abs(value) > limit + 1e-9:
            raise InvalidCommand(f"teleop {name} must be within ±{limit}, not {value}")
    ttl_max = config.safety.max_teleop_ttl_s
    if not math.isfinite(command.ttl_s) or not 0.0 < command.ttl_s <= ttl_max:
        raise InvalidCommand(f"teleop ttl_s must be in (0, {ttl_max}], not {command.ttl_s}")
    if command.seq < 0:
        raise InvalidCommand(f"teleop seq must be ≥ 0, not {command.seq}")
    if not config.limits.source_ok(command.source):
        n = config.limits.source_max_chars
        raise InvalidCommand(f"teleop source must be 1–{n} letters, digits, '.', '_' or '-'")
    return Twist(command.forward_m_s, command.sideways_m_s, command.yaw_rate_rad_s)


def approach_posture(
    current: BodyPosture, target: BodyPosture, step_rad: float, step_m: float
) -> BodyPosture:
    """``current`` moved toward ``target`` by at most ``step_rad`` per angle, ``step_m`` in z."""

    def toward(a: float, b: float, step: float) -> float:
        return b if abs(b - a) <= step else a + math.copysign(step, b - a)

    return BodyPosture(
        toward(current.roll_rad, target.roll_rad, step_rad),
        toward(current.pitch_rad, target.pitch_rad, step_rad),
        toward(current.dz_m, target.dz_m, step_m),
    )


def validate_box(command: SimBoxCommand, config: RobotConfig) -> None:
    """Raise :class:`InvalidCommand` for a box with a bad name, centre or size (the limits the
    server checks requests against: ``config.limits``)."""
    limits = config.limits
    if not limits.name_ok(command.name):
        raise InvalidCommand(
            f"box name must be 1–{limits.name_max_chars} letters, digits, '.', '_' or '-'"
        )
    values = (*command.center_m, *command.size_m, command.yaw_rad)
    if not all(math.isfinite(v) for v in values):
        raise InvalidCommand("box centre, size and yaw must be finite numbers")
    half = -PLANNING_GRID.min_m
    if not all(abs(v) <= half for v in command.center_m[:2]):
        raise InvalidCommand(f"box centre must be within ±{half:g} m of the start (the map)")
    (side_lo, side_hi), (h_lo, h_hi) = limits.box_side_m, limits.box_height_m
    sx, sy, sz = command.size_m
    if not (side_lo <= sx <= side_hi and side_lo <= sy <= side_hi):
        raise InvalidCommand(
            f"box footprint sides must be within {side_lo:g}–{side_hi:g} m, not {command.size_m}"
        )
    if not h_lo <= sz <= h_hi:
        raise InvalidCommand(f"box height must be within {h_lo:g}–{h_hi:g} m, not {sz}")
