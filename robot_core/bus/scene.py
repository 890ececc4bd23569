"""The scene description robot-core publishes for drawing: a backend's boxes as a SceneInfo.

robot-core never imports the simulator. A backend that knows its world exposes it as a
``scene`` attribute, or a ``world.scene`` attribute (``sim``'s ``SimHardware.world.scene``),
shaped like :class:`SceneLike`: a name and boxes with centre, size, yaw and an RGBA colour in
0..1. A backend without one (a real robot, the fake) publishes no scene. A robot in a world shared
with others also has ``start_pose_world`` (x, y, yaw of its start frame in that world).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import msgspec

from robot_core.messages import SceneBox, SceneInfo

MIN_FLOOR_M = 4.0
FLOOR_MARGIN_M = 1.0


class BoxLike(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def center_m(self) -> tuple[float, float, float]: ...
    @property
    def size_m(self) -> tuple[float, float, float]: ...
    @property
    def yaw_rad(self) -> float: ...
    @property
    def color(self) -> tuple[float, float, float, float]: ...


class SceneLike(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def boxes(self) -> Sequence[BoxLike]: ...


def _rgb(color: Sequence[float]) -> tuple[int, int, int]:
    r, g, b = (max(0, min(255, round(255 * c))) for c in color[:3])
    return (r, g, b)


def scene_message(scene: SceneLike, robot_id: str) -> SceneInfo:
    """``scene`` as a :class:`SceneInfo`, with a square floor that holds every box."""
    boxes = tuple(
        SceneBox(
            name=box.name,
            center_m=(float(box.center_m[0]), float(box.center_m[1]), float(box.center_m[2])),
            size_m=(float(box.size_m[0]), float(box.size_m[1]), float(box.size_m[2])),
            yaw_rad=float(box.yaw_rad),
            color_rgb=_rgb(box.color),
        )
        for box in scene.boxes
    )
    reach = max(
        (max(abs(b.center_m[0]), abs(b.center_m[1])) + max(b.size_m[:2]) / 2 for b in boxes),
        default=0.0,
    )
    side = max(MIN_FLOOR_M, 2.0 * (reach + FLOOR_MARGIN_M))
    return SceneInfo(robot_id=robot_id, scene=scene.name, floor_size_m=(side, side), boxes=boxes)


def scene_info(hardware: object, robot_id: str) -> SceneInfo | None:
    """The scene of ``hardware`` if the backend exposes one (see the module doc), else None."""
    scene = getattr(hardware, "scene", None)
    if scene is None:
        scene = getattr(getattr(hardware, "world", None), "scene", None)
    if scene is None or not hasattr(scene, "boxes") or not hasattr(scene, "name"):
        return None
    message = scene_message(scene, robot_id)
    start = getattr(hardware, "start_pose_world", None)
    if start is not None:  # a robot in a shared world (sim.shared)
        x_m, y_m, yaw_rad = (float(v) for v in start)
        message = msgspec.structs.replace(message, start_pose_world=(x_m, y_m, yaw_rad))
    return message
