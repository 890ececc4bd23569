"""Scenes as pure data: the floor, the boxes and a moving platform, and the registry naming them.

All coordinates are in the world frame (x forward at start, y left, z up; the robot starts at
the origin facing +x, standing on the scene's start surface at ``Scene.start_height_m``). A
:class:`Box` is a cuboid given by its centre, full size and yaw; a box of zero mass is static,
any other mass makes it a dynamic body that can be pushed or dropped. Walls, slabs, stones and
table tops are all boxes. A :class:`Platform` is a plate that tilts about a pivot on its top
surface following a :class:`TiltMotion` or :class:`RockMotion` (functions of sim time).
:mod:`sim.world` turns a scene into PyBullet bodies; :mod:`sim.terrain` has the terrain scenes.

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
    shiny: bool = False
    """A mirror-like surface: the depth camera gets no return from it (thesis 2.3)."""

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


MAX_PLATFORM_TILT_RAD = math.radians(10.0)
"""Largest roll or pitch (rad) a platform motion may reach."""


def _smoothstep(u: float) -> tuple[float, float]:
    """Cosine ramp 0 → 1 over u ∈ [0, 1] and its derivative d/du (zero at both ends)."""
    if u <= 0.0:
        return 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0
    return 0.5 - 0.5 * math.cos(math.pi * u), 0.5 * math.pi * math.sin(math.pi * u)


@dataclass(frozen=True)
class TiltMotion:
    """Level until ``start_s``, then a cosine ramp to (roll, pitch) over ``ramp_s``, then held.

    Angles (rad) are those of the platform in the world: ``R = R_y(pitch) · R_x(roll)``, i.e.
    roll, pitch of the ZYX convention with zero yaw (pitch > 0 tips the +x edge down).
    """

    roll_rad: float = 0.0
    pitch_rad: float = 0.0
    start_s: float = 1.0
    ramp_s: float = 3.0

    def __post_init__(self) -> None:
        _check_tilt(self.roll_rad, self.pitch_rad)
        if self.start_s < 0.0 or self.ramp_s <= 0.0:
            raise ConfigError("tilt motion: start_s must be >= 0 and ramp_s > 0")

    def state(self, t_s: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """((roll, pitch) in rad, their rates in rad/s) at sim time ``t_s``."""
        e, de = _smoothstep((t_s - self.start_s) / self.ramp_s)
        rate = de / self.ramp_s
        return (
            (self.roll_rad * e, self.pitch_rad * e),
            (self.roll_rad * rate, self.pitch_rad * rate),
        )


@dataclass(frozen=True)
class RockMotion:
    """Sinusoidal rocking: ``A · env(t) · sin(2π f (t − start_s) + phase)`` for roll and pitch.

    The envelope ``env`` ramps from 0 to 1 over ``ramp_s`` after ``start_s`` (no jerk at the
    start); pitch runs ``pitch_phase_rad`` ahead of roll.
    """

    roll_amplitude_rad: float = 0.0
    pitch_amplitude_rad: float = math.radians(8.0)
    frequency_hz: float = 0.2
    pitch_phase_rad: float = 0.0
    start_s: float = 1.0
    ramp_s: float = 2.0

    def __post_init__(self) -> None:
        _check_tilt(self.roll_amplitude_rad, self.pitch_amplitude_rad)
        if self.frequency_hz <= 0.0 or self.start_s < 0.0 or self.ramp_s <= 0.0:
            raise ConfigError("rock motion: frequency_hz, ramp_s must be > 0, start_s >= 0")

    def state(self, t_s: float) -> tuple[tuple[float, float], tuple[float, float]]:
        """((roll, pitch) in rad, their rates in rad/s) at sim time ``t_s``."""
        tau = t_s - self.start_s
        if tau <= 0.0:
            return (0.0, 0.0), (0.0, 0.0)
        e, de = _smoothstep(tau / self.ramp_s)
        de /= self.ramp_s
        w = 2.0 * math.pi * self.frequency_hz
        out: list[tuple[float, float]] = []
        for amplitude, phase in (
            (self.roll_amplitude_rad, 0.0),
            (self.pitch_amplitude_rad, self.pitch_phase_rad),
        ):
            s, c = math.sin(w * tau + phase), math.cos(w * tau + phase)
            out.append((amplitude * e * s, amplitude * (de * s + e * w * c)))
        return (out[0][0], out[1][0]), (out[0][1], out[1][1])


def _check_tilt(roll_rad: float, pitch_rad: float) -> None:
    limit = MAX_PLATFORM_TILT_RAD + 1e-12
    if not (abs(roll_rad) <= limit and abs(pitch_rad) <= limit):
        raise ConfigError("platform tilt must stay within ±10° about each axis")


@dataclass(frozen=True)
class Platform:
    """A plate that tilts about ``pivot_m``, the centre of its top surface (m, world).

    ``size_m`` is its full (x, y, thickness); the pivot must be high enough that the tilted
    plate clears the floor. The robot starting on it stands at ``pivot_m``'s height.
    """

    name: str
    pivot_m: Vec3
    size_m: Vec3
    motion: TiltMotion | RockMotion
    color: Rgba = WOOD

    def __post_init__(self) -> None:
        if min(self.size_m) <= 0.0:
            raise ConfigError(f"platform {self.name!r}: every size must be > 0")
        # Lowest point of the plate at the largest roll and pitch: a corner's drop plus the
        # thickness (for R_y(p) R_x(r): |Δz| <= (a + b) sin(10°) + t).
        half_x, half_y, thickness = self.size_m[0] / 2, self.size_m[1] / 2, self.size_m[2]
        drop = (half_x + half_y) * math.sin(MAX_PLATFORM_TILT_RAD) + thickness
        if self.pivot_m[2] < drop + 0.01:
            raise ConfigError(
                f"platform {self.name!r}: pivot too low, a tilted edge hits the floor"
            )


@dataclass(frozen=True)
class Scene:
    """A floor (its friction; ``None`` means ``config.sim.floor_friction``), boxes, a platform.

    The robot starts at the origin facing +x with its feet on a surface ``start_height_m``
    above the floor (a slab, a table top, the platform's top). ``shiny_floor`` makes the
    floor return no depth.
    """

    name: str
    boxes: tuple[Box, ...] = ()
    floor_friction: float | None = None
    description: str = ""
    start_height_m: float = 0.0
    platform: Platform | None = None
    shiny_floor: bool = False

    def __post_init__(self) -> None:
        if self.start_height_m < 0.0 or not math.isfinite(self.start_height_m):
            raise ConfigError(f"scene {self.name!r}: start_height_m must be finite and >= 0")
        if self.platform is not None and self.platform.name in {b.name for b in self.boxes}:
            raise ConfigError(f"scene {self.name!r}: the platform's name is also a box's")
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
