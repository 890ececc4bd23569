"""Terrain scenes (issue 6, thesis 4.4 and mode 6): builders of pure-data scenes, registered.

Every builder returns a :class:`~sim.scenes.Scene` around the robot's start (origin, facing +x);
the defaults are registered under the names below, and calling a builder with other arguments
gives a variant to pass to ``create_hardware(config, scene=...)`` directly.

- ``stone``: a 4 × 4 × 2 cm static stone under the right front foot's 2nd touchdown
  (mode 3: the leg stops early, thesis 4.4);
- ``step-down``: the robot starts on a 1 cm slab whose edge is 10 cm ahead of the front feet
  (mode 3 finds the ground 1 cm low);
- ``table``: a 0.7 m high, 1.2 × 1.2 m table; the robot starts at its centre (mode 3 must
  not walk off);
- ``obstacle-box``: a 0.3 m cube on the floor 1.5 m ahead, box ``"obstacle"`` (modes 2, 4);
- ``tilt-platform``: a 0.7 × 0.7 m plate that tilts to 10° pitch over 3 s after 1 s (mode 6);
- ``rock-platform``: the same plate rocking ±8° in pitch at 0.2 Hz (mode 6).

Numbers measured with the default gait on the flat floor: the right front foot stands at
(0.226, −0.166) m and, walking forward at 0.12 m/s from rest, touches down at x ≈ 0.303, 0.375
and 0.448 m on its first three steps (≈ 7.2 cm apart).
"""

from __future__ import annotations

import math

from hexapod.sim.scenes import Box, Platform, RockMotion, Scene, TiltMotion, register_scene

GREY_STONE = (0.45, 0.45, 0.48, 1.0)
SLAB = (0.70, 0.70, 0.66, 1.0)
TABLE_TOP = (0.55, 0.38, 0.22, 1.0)
CRATE = (0.80, 0.55, 0.20, 1.0)

RF_TOUCHDOWN_2_XY_M = (0.375, -0.166)
"""Where the right front foot lands on its 2nd step walking forward at 0.12 m/s (measured)."""
FRONT_FEET_X_M = 0.226
"""Body-frame x (m) of the standing front feet with the default stance."""
PLATFORM_SIZE_M = (0.7, 0.7, 0.02)
PLATFORM_PIVOT_HEIGHT_M = 0.2
"""The plate's top (m above the floor): high enough that a 10° corner never touches the floor."""


def stone_scene(
    name: str = "stone",
    center_xy_m: tuple[float, float] = (RF_TOUCHDOWN_2_XY_M[0] - 0.005, RF_TOUCHDOWN_2_XY_M[1]),
    size_m: tuple[float, float, float] = (0.04, 0.04, 0.02),
) -> Scene:
    """A small static stone on the floor; by default the right front foot lands on its top on
    the 2nd step (centred 5 mm behind the touchdown, so the foot clears its back edge)."""
    x, y = center_xy_m
    stone = Box("stone", (x, y, size_m[2] / 2.0), size_m, color=GREY_STONE)
    sx, sy, sz = (round(100 * v, 1) for v in size_m)
    return Scene(
        name,
        boxes=(stone,),
        description=f"A {sx:g}×{sy:g}×{sz:g} cm stone centred at ({x:.3f}, {y:.3f}) m.",
    )


def step_down_scene(
    name: str = "step-down", height_m: float = 0.01, edge_ahead_m: float = 0.10
) -> Scene:
    """The robot starts on a slab ``height_m`` high whose front edge is ``edge_ahead_m`` ahead
    of the standing front feet; the floor beyond is ``height_m`` lower."""
    edge_x = FRONT_FEET_X_M + edge_ahead_m
    back_x, half_y = -1.5, 1.5
    slab = Box(
        "slab",
        ((edge_x + back_x) / 2.0, 0.0, height_m / 2.0),
        (edge_x - back_x, 2 * half_y, height_m),
        color=SLAB,
    )
    return Scene(
        name,
        boxes=(slab,),
        start_height_m=height_m,
        description=f"A {height_m * 100:.0f} cm step down {edge_x:.2f} m ahead of the body.",
    )


def table_scene(
    name: str = "table",
    height_m: float = 0.7,
    size_xy_m: tuple[float, float] = (1.2, 1.2),
    top_thickness_m: float = 0.03,
    leg_side_m: float = 0.05,
) -> Scene:
    """A table whose top surface is ``height_m`` above the floor, centred on the robot's start,
    which stands on it. Four legs at the corners, 5 cm in from the edges."""
    sx, sy = size_xy_m
    top = Box(
        "table_top",
        (0.0, 0.0, height_m - top_thickness_m / 2.0),
        (sx, sy, top_thickness_m),
        color=TABLE_TOP,
    )
    leg_h = height_m - top_thickness_m
    legs = tuple(
        Box(
            f"table_leg_{i}",
            (
                cx * (sx / 2 - 0.05 - leg_side_m / 2),
                cy * (sy / 2 - 0.05 - leg_side_m / 2),
                leg_h / 2,
            ),
            (leg_side_m, leg_side_m, leg_h),
            color=TABLE_TOP,
        )
        for i, (cx, cy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1)))
    )
    return Scene(
        name,
        boxes=(top, *legs),
        start_height_m=height_m,
        description=f"A {sx:.1f} × {sy:.1f} m table, top {height_m:.2f} m high; start centred.",
    )


def obstacle_box_scene(
    name: str = "obstacle-box", distance_m: float = 1.5, side_m: float = 0.3
) -> Scene:
    """A static cube of side ``side_m`` on the floor, its centre ``distance_m`` straight ahead.

    The box is named ``"obstacle"``: ``world.remove_box("obstacle")`` takes it away (mode 4
    resumes walking)."""
    box = Box("obstacle", (distance_m, 0.0, side_m / 2.0), (side_m,) * 3, color=CRATE)
    return Scene(
        name,
        boxes=(box,),
        description=f"A {side_m:.1f} m box {distance_m:.1f} m ahead (box 'obstacle').",
    )


def _platform_scene(name: str, motion: TiltMotion | RockMotion, description: str) -> Scene:
    pivot = (0.0, 0.0, PLATFORM_PIVOT_HEIGHT_M)
    return Scene(
        name,
        platform=Platform("platform", pivot, PLATFORM_SIZE_M, motion),
        start_height_m=PLATFORM_PIVOT_HEIGHT_M,
        description=description,
    )


def tilt_platform_scene(
    name: str = "tilt-platform",
    roll_deg: float = 0.0,
    pitch_deg: float = 10.0,
    start_s: float = 1.0,
    ramp_s: float = 3.0,
) -> Scene:
    """The robot on a plate that, after ``start_s``, tilts smoothly to (roll, pitch) (±10° at
    most each) over ``ramp_s`` and stays there. Pitch > 0 tips the front edge down."""
    motion = TiltMotion(math.radians(roll_deg), math.radians(pitch_deg), start_s, ramp_s)
    return _platform_scene(
        name, motion, f"A platform tilting to roll {roll_deg:g}°, pitch {pitch_deg:g}°."
    )


def rock_platform_scene(
    name: str = "rock-platform",
    roll_amplitude_deg: float = 0.0,
    pitch_amplitude_deg: float = 8.0,
    frequency_hz: float = 0.2,
    pitch_phase_deg: float = 0.0,
    start_s: float = 1.0,
) -> Scene:
    """The robot on a plate rocking sinusoidally (amplitudes ±10° at most) from ``start_s``."""
    motion = RockMotion(
        math.radians(roll_amplitude_deg),
        math.radians(pitch_amplitude_deg),
        frequency_hz,
        math.radians(pitch_phase_deg),
        start_s,
    )
    return _platform_scene(
        name,
        motion,
        f"A platform rocking ±{pitch_amplitude_deg:g}° pitch, ±{roll_amplitude_deg:g}° roll "
        f"at {frequency_hz:g} Hz.",
    )


PEN_HALF_SIZE_M = 1.2
"""Half-size of the planning pen around the start: its walls lie beyond the camera's 0.8 m."""
WOOD = (0.62, 0.45, 0.28, 1.0)


def planning_box(name: str, x: float, y: float, sx: float, sy: float, h: float = 0.3) -> Box:
    """A static box of footprint ``sx`` × ``sy`` and height ``h`` standing at (x, y)."""
    return Box(name, (x, y, h / 2), (sx, sy, h), color=WOOD)


def planning_scenes() -> tuple[Scene, ...]:
    """The scenes of the complete planning tests (thesis 4.3)."""
    pen = PEN_HALF_SIZE_M
    return (
        Scene("planning-open", description="Open floor: nothing between start and goal."),
        Scene(
            "planning-static",
            boxes=(planning_box("blocker", 1.4, 0.0, 0.4, 0.8),),
            description="A box between the start and the goal (2.8, 0).",
        ),
        Scene(
            "planning-pen",
            boxes=(
                planning_box("gate", pen, 0.0, 0.1, 2 * pen + 0.1, 0.4),
                planning_box("pen_back", -pen, 0.0, 0.1, 2 * pen + 0.1, 0.4),
                planning_box("pen_left", 0.0, pen, 2 * pen + 0.1, 0.1, 0.4),
                planning_box("pen_right", 0.0, -pen, 2 * pen + 0.1, 0.1, 0.4),
            ),
            description="The robot in a walled 2.4 m pen; the +x wall ('gate') can be removed.",
        ),
    )


TERRAIN_SCENES: tuple[Scene, ...] = (
    *planning_scenes(),
    stone_scene(),
    step_down_scene(),
    table_scene(),
    obstacle_box_scene(),
    tilt_platform_scene(),
    rock_platform_scene(),
)

for _scene in TERRAIN_SCENES:
    register_scene(_scene)
