"""Bus messages → Foxglove messages and JSON payloads: pure functions, no I/O, no clock.

Each function takes one bus message (``robot_core.messages``) and the log time (ns) it gets in
the file, and returns what goes on the channels of :mod:`hexapod.recording.topics`.
"""

from __future__ import annotations

import math
import re
from typing import Any

import msgspec
import numpy as np
import numpy.typing as npt
from foxglove.messages import (
    CameraCalibration,
    Color,
    CubePrimitive,
    FrameTransform,
    FrameTransforms,
    Grid,
    JointState,
    JointStates,
    LinePrimitive,
    LinePrimitiveLineType,
    Log,
    LogLevel,
    PackedElementField,
    PackedElementFieldNumericType,
    Point3,
    PointCloud,
    Pose,
    PoseInFrame,
    Quaternion,
    RawImage,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    Vector2,
    Vector3,
)

from hexapod.recording import frames
from hexapod.recording.topics import CAMERA_FRAME, WORLD_FRAME
from robot_core.config import RobotConfig
from robot_core.mapping import OCCUPANCY_GRID, PLANNING_GRID
from robot_core.mapping.grid import GridSpec
from robot_core.messages import (
    MODE_BUTTONS,
    MODE_TITLES,
    DepthPreview,
    Event,
    MapUpdate,
    Message,
    Mode,
    NavStatus,
    RobotState,
    SceneInfo,
)
from robot_core.model import JOINT_NAMES
from robot_core.perception.camera_model import CameraConfig, CameraIntrinsics
from robot_core.perception.cloud import depth_to_points

#: Every n-th row and column of the depth preview goes into the point cloud.
CLOUD_DECIMATION = 2
#: Event kinds logged as warnings (the rest are info).
WARNING_EVENTS = frozenset({"refused", "deadman", "estop", "ik", "fallen"})


#: Decimal places kept of the floats in the ``/bus`` JSON copies (µm, µrad, µN: far below what
#: the robot resolves; full doubles double the compressed size of the 40 Hz state).
BUS_DECIMALS = 6
_json = msgspec.json.Encoder()
_LONG_FRACTION = re.compile(rb"(\.\d{%d})\d+" % BUS_DECIMALS)


def bus_json(message: Message) -> bytes:
    """The bus message as JSON (msgspec's tagged form, decodable into its class), every
    fraction cut after :data:`BUS_DECIMALS` digits. A regex on the encoded bytes costs a tenth
    of rounding field by field; in JSON a dot followed by digits is a number (the messages'
    texts — statuses, events, names — carry no 7-digit fractions, base64 has no dot)."""
    return _LONG_FRACTION.sub(rb"\1", _json.encode(message))


def timestamp(log_time_ns: int) -> Timestamp:
    return Timestamp(log_time_ns // 1_000_000_000, log_time_ns % 1_000_000_000)


def float32_values(values: npt.ArrayLike) -> list[float]:
    """``values`` rounded to float32 precision (≈ 1e-7 relative), still as Python floats: the
    zeroed low mantissa bits let zstd shrink the 40 Hz transforms and joints ≈ 3×."""
    out: list[float] = np.asarray(values, dtype=np.float32).astype(np.float64).tolist()
    return out


def _fox(t: frames.Transform, values: list[float], ts: Timestamp) -> FrameTransform:
    px, py, pz, x, y, z, w = values
    return FrameTransform(
        timestamp=ts,
        parent_frame_id=t.parent,
        child_frame_id=t.child,
        translation=Vector3(x=px, y=py, z=pz),
        rotation=Quaternion(x=x, y=y, z=z, w=w),
    )


def state_transforms(state: RobotState, config: RobotConfig, log_time_ns: int) -> FrameTransforms:
    """world → odom → body → every leg link, and body → camera, at this state."""
    o = state.pose_odom
    body = frames.body_transform(
        o.x_m, o.y_m, o.yaw_rad, state.imu.roll_rad, state.imu.pitch_rad,
        config.stance.body_height_m,
    )  # fmt: skip
    chain = [
        frames.WORLD_ODOM,
        body,
        frames.camera_transform(config.perception.camera),
        *frames.leg_transforms(config, state.joint_positions_rad),
    ]
    values = float32_values([(*t.translation_m, *t.rotation_xyzw) for t in chain])
    ts = timestamp(log_time_ns)
    return FrameTransforms(
        transforms=[_fox(t, v, ts) for t, v in zip(chain, values, strict=True)]  # type: ignore[arg-type]
    )


def joint_states(state: RobotState, log_time_ns: int) -> JointStates:
    return JointStates(
        timestamp=timestamp(log_time_ns),
        joints=[
            JointState(name=name, position=q)
            for name, q in zip(JOINT_NAMES, float32_values(state.joint_positions_rad), strict=True)
        ],
    )


def feet_json(state: RobotState) -> dict[str, Any]:
    return {
        "fsr_voltage_v": list(state.fsr_voltage_v),
        "contact": list(state.foot_contacts),
        "moving_state": list(state.moving_state),
        "force_n": [round(f, 4) for f in state.foot_force_n],
    }


def mode_json(state: RobotState) -> dict[str, Any]:
    mode = Mode(state.mode)
    return {
        "mode": int(mode),
        "button": MODE_BUTTONS[mode],
        "title": MODE_TITLES[mode],
        "status": state.mode_status,
        "estop": state.estop,
        "deadman_tripped": state.deadman_tripped,
        "tilt_deg": state.tilt_deg,
    }


def truth_json(state: RobotState) -> dict[str, Any] | None:
    t = state.pose_truth
    if t is None:
        return None
    return {
        "x_m": t.x_m,
        "y_m": t.y_m,
        "z_m": t.z_m,
        "roll_rad": t.roll_rad,
        "pitch_rad": t.pitch_rad,
        "yaw_rad": t.yaw_rad,
        "collisions": list(state.collisions),
        "fallen": state.fallen,
    }


def truth_pose(state: RobotState, log_time_ns: int) -> PoseInFrame | None:
    t = state.pose_truth
    if t is None:
        return None
    q = frames.quat_from_rpy(t.roll_rad, t.pitch_rad, t.yaw_rad)
    px, py, pz, x, y, z, w = float32_values((t.x_m, t.y_m, t.z_m, *q))
    return PoseInFrame(
        timestamp=timestamp(log_time_ns),
        frame_id=WORLD_FRAME,
        pose=Pose(position=Vector3(x=px, y=py, z=pz), orientation=Quaternion(x=x, y=y, z=z, w=w)),
    )


def _grid(cells: npt.NDArray[np.generic], spec: GridSpec, field: str, ts: Timestamp) -> Grid:
    """A ``[ix, iy]`` uint8 grid as a Foxglove Grid: rows are y, columns x, origin its corner."""
    if cells.shape != (spec.size_cells, spec.size_cells):
        raise ValueError(
            f"{field} grid is {cells.shape}, expected {(spec.size_cells, spec.size_cells)}"
        )
    rows = np.ascontiguousarray(np.asarray(cells, dtype=np.uint8).T)
    return Grid(
        timestamp=ts,
        frame_id=WORLD_FRAME,
        pose=Pose(
            position=Vector3(x=spec.min_m, y=spec.min_m, z=0.0),
            orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0),
        ),
        column_count=spec.size_cells,
        cell_size=Vector2(x=spec.resolution_m, y=spec.resolution_m),
        row_stride=spec.size_cells,
        cell_stride=1,
        fields=[PackedElementField(name=field, offset=0, type=PackedElementFieldNumericType.Uint8)],
        data=rows.tobytes(),
    )


def map_grids(update: MapUpdate, log_time_ns: int) -> tuple[Grid, Grid]:
    """The occupancy grid (``CellState`` codes) and the planning grid (``PlanCell`` codes)."""
    ts = timestamp(log_time_ns)
    return (
        _grid(update.occupancy.to_array(), OCCUPANCY_GRID, "state", ts),
        _grid(update.planning.to_array(), PLANNING_GRID, "cost", ts),
    )


def preview_depth_m(preview: DepthPreview) -> npt.NDArray[np.float32]:
    """The preview's uint8 codes back in metres (0 = no return); steps of (max−min)/254."""
    codes = preview.image.to_array().astype(np.float32)
    span = preview.max_range_m - preview.min_range_m
    depth = preview.min_range_m + (codes - 1.0) * (span / 254.0)
    return np.where(codes > 0, depth, 0.0).astype(np.float32)


def preview_intrinsics(camera: CameraConfig, height_px: int, width_px: int) -> CameraIntrinsics:
    """The camera's intrinsics for an image subsampled to ``height_px × width_px``."""
    full = camera.intrinsics
    sx, sy = full.width_px / width_px, full.height_px / height_px
    return CameraIntrinsics(
        width_px, height_px, full.fx_px / sx, full.fy_px / sy, full.cx_px / sx, full.cy_px / sy
    )


def depth_image(
    preview: DepthPreview, camera: CameraConfig, log_time_ns: int
) -> tuple[RawImage, CameraCalibration, PointCloud]:
    """RawImage 32FC1, its CameraCalibration, and the decimated point cloud (optical frame)."""
    depth = preview_depth_m(preview)
    h, w = depth.shape
    k = preview_intrinsics(camera, h, w)
    ts = timestamp(log_time_ns)
    image = RawImage(
        timestamp=ts, frame_id=CAMERA_FRAME, width=w, height=h, encoding="32FC1",
        step=4 * w, data=np.ascontiguousarray(depth, dtype="<f4").tobytes(),
    )  # fmt: skip
    calibration = CameraCalibration(
        timestamp=ts,
        frame_id=CAMERA_FRAME,
        width=w,
        height=h,
        distortion_model="plumb_bob",
        D=[0.0] * 5,
        K=[k.fx_px, 0.0, k.cx_px, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 1.0],
        R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P=[k.fx_px, 0.0, k.cx_px, 0.0, 0.0, k.fy_px, k.cy_px, 0.0, 0.0, 0.0, 1.0, 0.0],
    )
    points = depth_to_points(depth, k, decimation=CLOUD_DECIMATION).astype("<f4")
    cloud = PointCloud(
        timestamp=ts,
        frame_id=CAMERA_FRAME,
        pose=Pose(position=Vector3(x=0, y=0, z=0), orientation=Quaternion(x=0, y=0, z=0, w=1)),
        point_stride=12,
        fields=[
            PackedElementField(name=axis, offset=4 * i, type=PackedElementFieldNumericType.Float32)
            for i, axis in enumerate("xyz")
        ],
        data=np.ascontiguousarray(points).tobytes(),
    )
    return image, calibration, cloud


def _color(r: float, g: float, b: float, a: float = 1.0) -> Color:
    return Color(r=r, g=g, b=b, a=a)


def _line(points: tuple[tuple[float, float], ...], z_m: float, color: Color) -> LinePrimitive:
    return LinePrimitive(
        type=LinePrimitiveLineType.LineStrip,
        thickness=0.02,
        points=[Point3(x=x, y=y, z=z_m) for x, y in points],
        color=color,
    )


_IDENTITY = Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)


def nav_scene(nav: NavStatus, log_time_ns: int) -> SceneUpdate:
    """Planned path (blue), goal (green sphere) and the walked trail (orange), world frame."""
    ts = timestamp(log_time_ns)

    def entity(name: str, **primitives: Any) -> SceneEntity:
        return SceneEntity(timestamp=ts, frame_id=WORLD_FRAME, id=name, **primitives)

    entities = [
        entity("path", lines=[_line(nav.path_xy_m, 0.02, _color(0.1, 0.4, 1.0))]),
        entity("trail", lines=[_line(nav.trail_xy_m, 0.01, _color(1.0, 0.55, 0.0))]),
    ]
    if nav.goal_xy_m is not None:
        gx, gy = nav.goal_xy_m
        goal = SpherePrimitive(
            pose=Pose(position=Vector3(x=gx, y=gy, z=0.05), orientation=_IDENTITY),
            size=Vector3(x=0.15, y=0.15, z=0.15),
            color=_color(0.1, 0.8, 0.2),
        )
        entities.append(entity("goal", spheres=[goal]))
    else:
        entities.append(entity("goal"))
    return SceneUpdate(entities=entities)


def world_scene(scene: SceneInfo | None, update: MapUpdate | None, log_time_ns: int) -> SceneUpdate:
    """The world's boxes (what the simulator holds, dropped boxes included) and the fitted
    floor (a thin square through the plane n·p + offset = 0 under the robot's start)."""
    ts = timestamp(log_time_ns)
    entities: list[SceneEntity] = []
    if scene is not None:
        cubes = []
        for box in scene.boxes:
            x, y, z, w = frames.quat_from_rpy(0.0, 0.0, box.yaw_rad)
            r, g, b = (c / 255.0 for c in box.color_rgb)
            cubes.append(
                CubePrimitive(
                    pose=Pose(
                        position=Vector3(x=box.center_m[0], y=box.center_m[1], z=box.center_m[2]),
                        orientation=Quaternion(x=x, y=y, z=z, w=w),
                    ),
                    size=Vector3(x=box.size_m[0], y=box.size_m[1], z=box.size_m[2]),
                    color=_color(r, g, b, 0.9),
                )
            )
        entities.append(SceneEntity(timestamp=ts, frame_id=WORLD_FRAME, id="boxes", cubes=cubes))
    if update is not None and update.floor_found:
        nx, ny, nz = update.floor_normal
        height = -update.floor_offset_m / nz if abs(nz) > 1e-6 else 0.0
        tilt = math.acos(max(-1.0, min(1.0, nz)))
        axis = (-ny, nx, 0.0)
        norm = math.hypot(axis[0], axis[1])
        if norm > 1e-9:
            s = math.sin(tilt / 2) / norm
            q = Quaternion(x=axis[0] * s, y=axis[1] * s, z=0.0, w=math.cos(tilt / 2))
        else:
            q = _IDENTITY
        floor = CubePrimitive(
            pose=Pose(position=Vector3(x=0.0, y=0.0, z=height), orientation=q),
            size=Vector3(x=4.0, y=4.0, z=0.002),
            color=_color(0.4, 0.7, 0.4, 0.25),
        )
        entities.append(SceneEntity(timestamp=ts, frame_id=WORLD_FRAME, id="floor", cubes=[floor]))
    return SceneUpdate(entities=entities)


def event_log(event: Event, log_time_ns: int) -> Log:
    level = LogLevel.Warning if event.kind in WARNING_EVENTS else LogLevel.Info
    return Log(
        timestamp=timestamp(log_time_ns),
        level=level,
        message=event.text,
        name=f"{event.robot_id}/{event.kind}",
    )


def nav_json(nav: NavStatus) -> dict[str, Any]:
    return {
        "status": nav.status,
        "detail": nav.detail,
        "goal_xy_m": list(nav.goal_xy_m) if nav.goal_xy_m is not None else None,
        "path_length_m": nav.path_length_m,
        "replans": nav.replans,
        "route_changes": nav.route_changes,
    }
