"""The recording's channels: every topic name and JSON schema, defined once.

Foxglove-typed channels (protobuf, the SDK's own schemas) show in Foxglove's panels as they
are; the JSON channels carry a JSON schema each. The ``/bus/...`` channels hold every bus
message exactly as robot-core published it (msgspec JSON, schema from the message class):
``hexapod replay`` reads those back, so a replay shows the console what it showed live.
"""

from __future__ import annotations

from typing import Any, Final

import msgspec

from robot_core.messages import (
    DepthPreview,
    Event,
    MapUpdate,
    Message,
    NavStatus,
    RobotState,
    SceneInfo,
)

# --- Foxglove-typed channels --------------------------------------------------------------
TF: Final = "/tf"
"""FrameTransforms: world → odom → body → every leg link, body → camera; every state."""
JOINTS: Final = "/joint_states"
"""JointStates: the 18 joints, named as in ``robot_core.model.JOINT_NAMES``."""
OCCUPANCY: Final = "/map/occupancy"
"""Grid (uint8 ``CellState`` codes), 400 × 400 at 0.05 m, world frame."""
PLANNING: Final = "/map/planning"
"""Grid (uint8 ``PlanCell`` codes), 200 × 200 at 0.1 m, world frame."""
DEPTH: Final = "/camera/depth"
"""RawImage 32FC1 (metres, 0 = no return) of the bus's depth preview."""
CALIBRATION: Final = "/camera/calibration"
"""CameraCalibration of :data:`DEPTH` (the camera's intrinsics scaled to the preview)."""
CLOUD: Final = "/camera/points"
"""PointCloud of the depth preview, in the camera's optical frame."""
NAV_SCENE: Final = "/nav/scene"
"""SceneUpdate: planned path, goal and walked trail (world frame)."""
WORLD_SCENE: Final = "/world/scene"
"""SceneUpdate: the simulated world's boxes (dropped ones included) and the fitted floor."""
EVENTS: Final = "/events"
"""Log: every robot-core event."""
TRUTH_POSE: Final = "/truth/pose"
"""PoseInFrame: the simulator's ground-truth body pose (world frame)."""

# --- JSON channels -------------------------------------------------------------------------
FEET: Final = "/robot/feet"
MODE: Final = "/robot/mode"
NAV_STATUS: Final = "/nav/status"
TRUTH: Final = "/truth/state"

# --- exact bus messages (the replay's source) ----------------------------------------------
BUS: Final[dict[type[Message], str]] = {
    RobotState: "/bus/state",
    Event: "/bus/events",
    MapUpdate: "/bus/map",
    NavStatus: "/bus/nav",
    DepthPreview: "/bus/depth",
    SceneInfo: "/bus/scene",
}
BUS_TYPES: Final[dict[str, type[Message]]] = {topic: kind for kind, topic in BUS.items()}

#: Frame ids (the leg links are named as in the URDF, ``sim.model.link_names``).
WORLD_FRAME: Final = "world"
ODOM_FRAME: Final = "odom"
CAMERA_FRAME: Final = "camera_optical"

URDF_ATTACHMENT: Final = "robot.urdf"
URDF_MEDIA_TYPE: Final = "application/xml"


def _array(items: dict[str, Any], title: str) -> dict[str, Any]:
    return {"type": "array", "items": items, "description": title}


NUMBER: Final = {"type": "number"}
INTEGER: Final = {"type": "integer"}
BOOLEAN: Final = {"type": "boolean"}
STRING: Final = {"type": "string"}

FEET_SCHEMA: Final[dict[str, Any]] = {
    "type": "object",
    "title": "hexapod.Feet",
    "description": "Per foot, in leg order RF RM RR LF LM LR.",
    "properties": {
        "fsr_voltage_v": _array(NUMBER, "FSR divider voltage (V); contact above 0.1 V"),
        "contact": _array(BOOLEAN, "sensed contact"),
        "moving_state": _array(INTEGER, "mode 3 moving state 0–3 while swinging, −1 down"),
        "force_n": _array(NUMBER, "foot normal force (N)"),
    },
}
MODE_SCHEMA: Final[dict[str, Any]] = {
    "type": "object",
    "title": "hexapod.Mode",
    "properties": {
        "mode": INTEGER,
        "button": STRING,
        "title": STRING,
        "status": STRING,
        "estop": BOOLEAN,
        "deadman_tripped": BOOLEAN,
        "tilt_deg": NUMBER,
    },
}
NAV_SCHEMA: Final[dict[str, Any]] = {
    "type": "object",
    "title": "hexapod.NavStatus",
    "properties": {
        "status": STRING,
        "detail": STRING,
        "goal_xy_m": {"type": ["array", "null"], "items": NUMBER},
        "path_length_m": NUMBER,
        "replans": INTEGER,
        "route_changes": INTEGER,
    },
}
TRUTH_SCHEMA: Final[dict[str, Any]] = {
    "type": "object",
    "title": "hexapod.Truth",
    "description": "The simulator's ground truth (never seen by robot-core's decisions).",
    "properties": {
        "x_m": NUMBER,
        "y_m": NUMBER,
        "z_m": NUMBER,
        "roll_rad": NUMBER,
        "pitch_rad": NUMBER,
        "yaw_rad": NUMBER,
        "collisions": _array(STRING, "non-foot contacts"),
        "fallen": BOOLEAN,
    },
}


def bus_schema(kind: type[Message]) -> dict[str, Any]:
    """JSON schema of a bus message class (msgspec's), titled ``hexapod.bus.<Name>``."""
    schema = dict(msgspec.json.schema(kind))
    schema.setdefault("type", "object")
    schema["title"] = f"hexapod.bus.{kind.__name__}"
    return schema


ROBOT_DESCRIPTION: Final = "/robot_description"
"""The URDF as text (``{"data": ...}``, as ROS's std_msgs/String), once per file, for the 3D
panel's URDF layer (source "topic")."""
DESCRIPTION_SCHEMA: Final[dict[str, Any]] = {
    "type": "object",
    "title": "std_msgs/String",
    "properties": {"data": STRING},
}
