"""The message schema: every message on the bus, as frozen, versioned structs.

Each message carries ``schema`` (bumped on an incompatible change), ``stamp_s`` (sender time,
seconds) and ``seq`` (per-sender sequence number). :mod:`robot_core.codec` is the one codec.
Large arrays travel as :class:`ArrayBlob` (bytes + shape + dtype).

Units are SI and carried by the names; poses are in the world frame of
``docs/conventions.md`` (x forward at start, y left, z up, yaw counter-clockwise).
"""

from __future__ import annotations

import zlib
from enum import Enum, IntEnum
from typing import Final

import msgspec
import numpy as np
import numpy.typing as npt

SCHEMA_VERSION: Final = 1


class Mode(IntEnum):
    """The six modes of the thesis's remote (Table 3.3)."""

    WALK = 1
    OBSTACLE_CHECK = 2
    SENSOR_TOUCH = 3
    OBSTACLE_STOP = 4
    PLANNING = 5
    BALANCING = 6


#: Remote button of each mode, as labelled on the thesis's remote (Table 3.3).
MODE_BUTTONS: Final[dict[Mode, str]] = {
    Mode.WALK: "L6",
    Mode.OBSTACLE_CHECK: "L5",
    Mode.SENSOR_TOUCH: "L4",
    Mode.OBSTACLE_STOP: "R3",
    Mode.PLANNING: "R2",
    Mode.BALANCING: "R1",
}
BUTTON_MODES: Final[dict[str, Mode]] = {button: mode for mode, button in MODE_BUTTONS.items()}

#: Human names of the modes, as in Table 3.3.
MODE_TITLES: Final[dict[Mode, str]] = {
    Mode.WALK: "Normal walking",
    Mode.OBSTACLE_CHECK: "Check for obstacle",
    Mode.SENSOR_TOUCH: "Sensor touch",
    Mode.OBSTACLE_STOP: "Obstacle stop",
    Mode.PLANNING: "Planning",
    Mode.BALANCING: "Balancing",
}


class Message(msgspec.Struct, frozen=True, kw_only=True, tag=True):
    """Base of every bus message."""

    schema: int = SCHEMA_VERSION
    stamp_s: float = 0.0
    seq: int = 0


class ArrayBlob(msgspec.Struct, frozen=True):
    """A numpy array as raw bytes, shape and dtype string (e.g. ``"<f4"``), optionally
    zlib-compressed (``compression="zlib"``: maps are mostly one value and shrink 20–100×)."""

    data: bytes
    shape: tuple[int, ...]
    dtype: str
    compression: str = ""

    @classmethod
    def from_array(cls, array: npt.NDArray[np.generic], compress: bool = False) -> ArrayBlob:
        contiguous = np.ascontiguousarray(array)
        raw = contiguous.tobytes()
        if compress:
            return cls(zlib.compress(raw, 6), tuple(contiguous.shape), contiguous.dtype.str, "zlib")
        return cls(raw, tuple(contiguous.shape), contiguous.dtype.str)

    def to_array(self) -> npt.NDArray[np.generic]:
        if self.compression not in ("", "zlib"):
            raise ValueError(f"unknown array compression {self.compression!r}")
        raw = zlib.decompress(self.data) if self.compression == "zlib" else self.data
        return np.frombuffer(raw, dtype=np.dtype(self.dtype)).reshape(self.shape)


# --- commands (console → robot) -------------------------------------------------------------


class TeleopCommand(Message, frozen=True, kw_only=True):
    """A body velocity request. Stale after ``ttl_s``: robot-core then stops (dead-man)."""

    forward_m_s: float = 0.0
    sideways_m_s: float = 0.0
    yaw_rate_rad_s: float = 0.0
    ttl_s: float = 0.5
    source: str = "api"
    sender: str = ""


class ModeCommand(Message, frozen=True, kw_only=True):
    """Switch to a mode (pressing one of the six buttons)."""

    mode: int
    sender: str = ""
    """Who sent it (the console client holding the control lease; empty: anonymous)."""


class EStopCommand(Message, frozen=True, kw_only=True):
    """Engage (latched) or release the emergency stop."""

    engaged: bool
    source: str = "api"
    sender: str = ""


class GoalCommand(Message, frozen=True, kw_only=True):
    """Set the navigation goal (world frame), or cancel it. Refused (with the reason) when the
    goal lies outside the map or inside an obstacle; the current goal is then kept."""

    x_m: float = 0.0
    y_m: float = 0.0
    cancel: bool = False
    source: str = "api"
    sender: str = ""
    tolerance_m: float | None = None
    """Nearest free cell this near when the goal's cell proves lethal (None: the config's)."""
    waypoints_xy_m: tuple[tuple[float, float], ...] = ()
    """A mission: these goals one after the other (``x_m``/``y_m`` are then ignored)."""
    loop: bool = False
    """A mission that starts over after its last waypoint (a patrol)."""
    explore: bool = False
    """"Map the room": walk to the nearest reachable frontier (known free floor next to the
    unknown) until none is left (``x_m``/``y_m`` are then ignored)."""


class SimBoxCommand(Message, frozen=True, kw_only=True):
    """Add or remove a box obstacle in the simulated world ("drop a box here")."""

    action: str
    """``"add"`` or ``"remove"``."""
    name: str
    center_m: tuple[float, float, float] = (0.0, 0.0, 0.15)
    size_m: tuple[float, float, float] = (0.3, 0.3, 0.3)
    yaw_rad: float = 0.0
    sender: str = ""


class ResetCommand(Message, frozen=True, kw_only=True):
    """Respawn the robot at a safe pose (the start, standing, mode 1); simulated backends only:
    robot-core refuses it on real hardware with the reason. The map starts afresh unless
    ``keep_map`` (an automatic recovery under ``recovery.map_policy = "keep"``)."""

    reason: str = "operator"
    sender: str = ""
    keep_map: bool = False


#: robot-core's reason for refusing a command while the e-stop is latched (one text for all).
ESTOP_LATCHED_REASON: Final = "the e-stop is engaged: release it first"


class Refusal(Enum):
    """Why robot-core refused a command (the console maps it to an HTTP status)."""

    INVALID = "invalid"
    """Malformed, out of range or impossible here (HTTP 422)."""
    ESTOP_LATCHED = "estop_latched"
    """The e-stop is latched: only a release acts (HTTP 409)."""


class CommandReply(Message, frozen=True, kw_only=True):
    """robot-core's answer to a command sent as a query: accepted, or refused and why."""

    ok: bool
    reason: str = ""
    refusal: Refusal | None = None
    """Set when ``ok`` is false."""


Command = TeleopCommand | ModeCommand | EStopCommand | GoalCommand | SimBoxCommand | ResetCommand


# --- state (robot → console) ----------------------------------------------------------------


class Pose2D(msgspec.Struct, frozen=True):
    x_m: float
    y_m: float
    yaw_rad: float


class LocalisationState(msgspec.Struct, frozen=True):
    """How the pose is known (issue 14): ``pose_odom`` of the state is the map pose — dead
    reckoning carried by the newest scan match; ``odometry`` is the dead reckoning alone."""

    matched: bool
    """The newest depth frame was matched to the map (else the pose runs on odometry)."""
    confident: bool
    """The position is known within ``localisation.fusion.confident_sigma_xy_m``."""
    confidence: float
    """1 for a pose known to a centimetre, 0 when lost (from the filter's covariance)."""
    sigma_xy_m: float
    status: str
    """In words: "matched to the map", "too little structure in view: odometry only", …"""
    odometry: Pose2D


class Pose3D(msgspec.Struct, frozen=True):
    x_m: float
    y_m: float
    z_m: float
    roll_rad: float
    pitch_rad: float
    yaw_rad: float


class Twist2D(msgspec.Struct, frozen=True):
    forward_m_s: float = 0.0
    sideways_m_s: float = 0.0
    yaw_rate_rad_s: float = 0.0


class ImuState(msgspec.Struct, frozen=True):
    """Robot-core's attitude estimate (gyro + accelerometer filter, yaw from the gyro since
    the reset) and the raw IMU sample; the simulator's true attitude is ``pose_truth``."""

    roll_rad: float
    pitch_rad: float
    yaw_rad: float
    angular_velocity_rad_s: tuple[float, float, float]
    linear_acceleration_m_s2: tuple[float, float, float]


class ModeAvailability(msgspec.Struct, frozen=True):
    mode: int
    button: str
    title: str
    available: bool
    reason: str = ""


class RobotState(Message, frozen=True, kw_only=True):
    """Everything the console shows about one robot, published at ≥ 20 Hz."""

    robot_id: str
    mode: int
    mode_status: str
    """What the active mode is doing, in words ("walking", "not available yet: …")."""
    modes: tuple[ModeAvailability, ...]
    estop: bool
    deadman_tripped: bool
    pose_odom: Pose2D
    pose_truth: Pose3D | None
    joint_positions_rad: tuple[float, ...]
    joint_targets_rad: tuple[float, ...]
    foot_contacts: tuple[bool, ...]
    foot_force_n: tuple[float, ...]
    swinging_legs: tuple[int, ...]
    imu: ImuState
    command: Twist2D
    """The body velocity the gait is executing now (after limits and ramps)."""
    requested: Twist2D
    """The last valid request (teleop or a mode), before ramps."""
    fallen: bool
    collisions: tuple[str, ...]
    tick: int
    fsr_voltage_v: tuple[float, ...] = ()
    """Foot sensor voltage per leg (V; the contact threshold is 0.1 V); empty without FSRs."""
    moving_state: tuple[int, ...] = ()
    """Mode 3's moving state per leg (0–3, thesis Fig. 3.19) while it swings; −1 on the ground."""
    tilt_deg: float = 0.0
    """Body tilt of the attitude estimate (angle between body z and world z)."""
    faults: tuple[str, ...] = ()
    """Hardware faults present now, each naming the servo: "servo 14 (RM_coxa): overheating".
    While any is present the e-stop is engaged and cannot be released."""
    battery_v: float | None = None
    """Supply voltage measured by the servos (V); None where nothing measures it (sim)."""
    battery_low: bool = False
    """Below ``battery.low_v``: the robot sits down and refuses to walk (``mode_status`` says)."""
    localisation: LocalisationState | None = None
    """How ``pose_odom`` is known; None on a robot without a depth camera (odometry only)."""


class Event(Message, frozen=True, kw_only=True):
    """Something that happened: a mode switch, an e-stop, a dead-man trip, a refused command."""

    robot_id: str
    kind: str
    text: str


class Heartbeat(Message, frozen=True, kw_only=True):
    robot_id: str
    backend: str


# --- scene (robot → console, sim only) ------------------------------------------------------


class SceneBox(msgspec.Struct, frozen=True):
    """A box obstacle in the world frame: centre, full size (x, y, z) and yaw about z."""

    name: str
    center_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    yaw_rad: float = 0.0
    color_rgb: tuple[int, int, int] = (160, 160, 160)


class SceneInfo(Message, frozen=True, kw_only=True):
    """What the simulated world looks like, for drawing it: the floor and the obstacles."""

    robot_id: str
    scene: str
    floor_size_m: tuple[float, float] = (8.0, 8.0)
    boxes: tuple[SceneBox, ...] = ()
    start_pose_world: tuple[float, float, float] | None = None
    """In a world shared with other robots: this robot's start frame — the frame of its pose,
    map, paths and of these boxes — in the shared world, (x m, y m, yaw rad); ``None`` when
    the robot is alone in its world."""


# --- world model (robot → console) ----------------------------------------------------------


class MapUpdate(Message, frozen=True, kw_only=True):
    """The occupancy map (``CellState`` codes, ``[ix, iy]``) and the planning map
    (``PlanCell`` codes), sent when they changed, at most 5 Hz. Grids are centred on the start:
    cell (ix, iy) covers x ∈ [min_m + ix·res, min_m + (ix+1)·res), likewise y."""

    robot_id: str
    version: int
    occupancy: ArrayBlob
    occupancy_resolution_m: float
    planning: ArrayBlob
    planning_resolution_m: float
    floor_found: bool = True
    floor_normal: tuple[float, float, float] = (0.0, 0.0, 1.0)
    floor_offset_m: float = 0.0
    """The fitted floor in the world frame: n·p + offset = 0."""


class NavStatus(Message, frozen=True, kw_only=True):
    """Mode 5: goal, planned path (world frame), the walked trail and the status line."""

    robot_id: str
    status: str
    """``idle``, ``planning``, ``following``, ``no path``, ``goal reached``."""
    detail: str = ""
    goal_xy_m: tuple[float, float] | None = None
    path_xy_m: tuple[tuple[float, float], ...] = ()
    path_length_m: float = 0.0
    replans: int = 0
    route_changes: int = 0
    trail_xy_m: tuple[tuple[float, float], ...] = ()
    mission_waypoints_xy_m: tuple[tuple[float, float], ...] = ()
    """The mission's waypoints (empty without a mission)."""
    mission_index: int = -1
    """The waypoint being walked to; ``len(waypoints)`` once a mission is complete."""
    mission_loop: bool = False
    mission_laps: int = 0
    mission_visited: tuple[int, ...] = ()
    """Waypoint indices in the order they were reached (the last 100)."""
    exploring: bool = False
    """A "map the room" exploration is under way (the goal is its frontier)."""
    explore_detail: str = ""
    """The exploration's progress in words (also after it ended: "done: …"); empty if none."""
    explore_goals: int = 0
    """Frontier goals set by the exploration so far."""
    explore_frontiers: int = 0
    """Reachable frontiers left at the last look."""
    known_free_m2: float = 0.0
    """Known free floor connected to the robot, at the exploration's last look."""


class DepthPreview(Message, frozen=True, kw_only=True):
    """A small depth image for the console: uint8, 0 = no return, 1–255 over the valid range."""

    robot_id: str
    image: ArrayBlob
    min_range_m: float
    max_range_m: float


# --- replay (a recording played back as a robot; ``hexapod replay``) ------------------------


class ReplayAction(IntEnum):
    PLAY = 1
    PAUSE = 2
    SEEK = 3
    SPEED = 4


class ReplayCommand(Message, frozen=True, kw_only=True):
    """Control a replay: play, pause, seek to ``position_s`` (from the recording's start), or
    set ``speed`` (0.1–10×)."""

    action: ReplayAction
    position_s: float = 0.0
    speed: float = 1.0


class ReplayStatus(Message, frozen=True, kw_only=True):
    """Where a replay is. Its robot's commands are refused; the console shows a timeline."""

    robot_id: str
    file: str
    duration_s: float
    position_s: float
    playing: bool
    speed: float
    loop: bool
    recorded_robot_id: str = ""


ALL_MESSAGES: Final[tuple[type[Message], ...]] = (
    TeleopCommand,
    ModeCommand,
    EStopCommand,
    RobotState,
    Event,
    Heartbeat,
    SceneInfo,
    GoalCommand,
    SimBoxCommand,
    CommandReply,
    MapUpdate,
    NavStatus,
    DepthPreview,
    ReplayCommand,
    ReplayStatus,
)
