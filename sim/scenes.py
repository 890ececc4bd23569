"""Scenes as pure data: the floor and the boxes of a world, and the registry that names them.

All coordinates are in the world frame (x forward at start, y left, z up; the robot starts at
the origin facing +x). A :class:`Box` is a cuboid given by its centre, full size and yaw; a box
of zero mass is static, any other mass makes it a dynamic body that can be pushed or dropped.
Walls, platforms and table tops are all boxes. :mod:`sim.world` turns a scene into PyBullet
bodies.

Add a scene by building a :class:`Scene` and calling :func:`register_scene` (or adding it to
``_BUILTIN`` below); names are unique.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robot_core.errors import ConfigError

Rgba = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]

GREY: Rgba = (0.6, 0.6, 0.6, 1.0)
WALL: Rgba = (0.85, 0.83, 0.78, 1.0)
WOOD: Rgba = (0.62, 0.45, 0.28, 1.0)


@dataclass(frozen=True)
class Box:
    """A cuboid obstacle: centre (m, world), full size (m, along its own axes), yaw about +z."""

    name: str
    center_m: Vec3
    size_m: Vec3
    yaw_rad: float = 0.0
    mass_kg: float = 0.0
    """0 for a static box; otherwise the box is dynamic."""
    color: Rgba = GREY

    def __post_init__(self) -> None:
        if not self.name:
            raise ConfigError("a box needs a name")
        if len(self.center_m) != 3 or len(self.size_m) != 3:
            raise ConfigError(f"box {self.name!r}: center_m and size_m need three values")
        if min(self.size_m) <= 0.0:
            raise ConfigError(f"box {self.name!r}: every size must be > 0")
        if self.mass_kg < 0.0:
            raise ConfigError(f"box {self.name!r}: mass_kg must be >= 0")
        if not all(math.isfinite(v) for v in (*self.center_m, *self.size_m, self.yaw_rad)):
            raise ConfigError(f"box {self.name!r}: values must be finite")

    @property
    def is_static(self) -> bool:
        return self.mass_kg == 0.0

    def distance_xy_m(self, x: float, y: float) -> float:
        """Horizontal distance (m) from the point (x, y) to the box's footprint (0 inside)."""
        dx, dy = x - self.center_m[0], y - self.center_m[1]
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ox = max(abs(lx) - self.size_m[0] / 2.0, 0.0)
        oy = max(abs(ly) - self.size_m[1] / 2.0, 0.0)
        return math.hypot(ox, oy)


@dataclass(frozen=True)
class Scene:
    """A floor (its friction; ``None`` means ``config.sim.floor_friction``) and boxes on it."""

    name: str
    boxes: tuple[Box, ...] = ()
    floor_friction: float | None = None
    description: str = ""

    def __post_init__(self) -> None:
        names = [box.name for box in self.boxes]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise ConfigError(f"scene {self.name!r}: duplicate box names {duplicates}")
        if self.floor_friction is not None and self.floor_friction < 0.0:
            raise ConfigError(f"scene {self.name!r}: floor_friction must be >= 0")


def walls(
    name: str,
    size_x_m: float,
    size_y_m: float,
    height_m: float = 0.5,
    thickness_m: float = 0.1,
) -> tuple[Box, ...]:
    """Four walls whose inner faces enclose a ``size_x_m`` × ``size_y_m`` room at the origin."""
    hx, hy, t = size_x_m / 2.0, size_y_m / 2.0, thickness_m
    z = height_m / 2.0
    return (
        Box(f"{name}_front", (hx + t / 2, 0.0, z), (t, size_y_m + 2 * t, height_m), color=WALL),
        Box(f"{name}_back", (-hx - t / 2, 0.0, z), (t, size_y_m + 2 * t, height_m), color=WALL),
        Box(f"{name}_left", (0.0, hy + t / 2, z), (size_x_m, t, height_m), color=WALL),
        Box(f"{name}_right", (0.0, -hy - t / 2, z), (size_x_m, t, height_m), color=WALL),
    )


def block(name: str, x_m: float, y_m: float, size_m: Vec3, yaw_rad: float = 0.0) -> Box:
    """A static box standing on the floor with its footprint centred at (x, y)."""
    return Box(name, (x_m, y_m, size_m[2] / 2.0), size_m, yaw_rad, color=WOOD)


_BUILTIN: tuple[Scene, ...] = (
    Scene("empty", description="A flat, endless floor."),
    Scene(
        "room",
        boxes=(
            *walls("wall", 4.0, 4.0),
            block("box_a", 1.4, 0.5, (0.3, 0.3, 0.25)),
            block("box_b", -0.6, 1.3, (0.4, 0.25, 0.3), math.radians(20.0)),
            block("box_c", 0.3, -1.4, (0.5, 0.3, 0.2)),
            block("box_d", -1.3, -1.0, (0.3, 0.3, 0.4), math.radians(-30.0)),
        ),
        description="A 4 m × 4 m walled room with four boxes, none within 1 m of the start.",
    ),
)

_REGISTRY: dict[str, Scene] = {scene.name: scene for scene in _BUILTIN}


def register_scene(scene: Scene) -> None:
    """Make ``scene`` available by name; a name can be registered once."""
    if scene.name in _REGISTRY:
        raise ConfigError(f"scene {scene.name!r} is already registered")
    _REGISTRY[scene.name] = scene


def scene_names() -> list[str]:
    """Names of every registered scene, sorted."""
    return sorted(_REGISTRY)


def get_scene(name: str) -> Scene:
    """The registered scene called ``name``."""
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ConfigError(
            f"unknown scene {name!r}; known scenes: {', '.join(scene_names())}"
        ) from None
