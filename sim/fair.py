"""The ``fair`` scene (issue 15): a booth stage with a patrol area, crates, a table edge and a
tilting platform, built from :mod:`robot_core.fair_layout` (the attract mode walks the same
layout)."""

from __future__ import annotations

import math

from hexapod.sim.scenes import WALL, Box, Platform, RockMotion, Scene, register_scene
from robot_core import fair_layout as L

STAGE_RGBA = (0.72, 0.70, 0.66, 1.0)
CRATE_RGBA = (0.80, 0.55, 0.20, 1.0)
PLATFORM_RGBA = (0.25, 0.45, 0.75, 1.0)
WALL_THICKNESS_M = 0.1


def _slab(name: str, x: tuple[float, float], y: tuple[float, float]) -> Box:
    h = L.STAGE_HEIGHT_M
    return Box(
        name,
        ((x[0] + x[1]) / 2, (y[0] + y[1]) / 2, h / 2),
        (x[1] - x[0], y[1] - y[0], h),
        color=STAGE_RGBA,
    )


def stage_boxes() -> tuple[Box, ...]:
    """The stage as four slabs around the platform's hole."""
    (x0, x1), (y0, y1) = L.STAGE_X_M, L.STAGE_Y_M
    half = L.PLATFORM_SIDE_M / 2 + L.PLATFORM_GAP_M
    cx, cy = L.PLATFORM_CENTER_XY_M
    hx0, hx1, hy0, hy1 = cx - half, cx + half, cy - half, cy + half
    return (
        _slab("stage_north", (x0, x1), (hy1, y1)),
        _slab("stage_south", (x0, x1), (y0, hy0)),
        _slab("stage_west", (x0, hx0), (hy0, hy1)),
        _slab("stage_east", (hx1, x1), (hy0, hy1)),
    )


def wall_boxes() -> tuple[Box, ...]:
    (x0, x1), (y0, y1) = L.STAGE_X_M, L.STAGE_Y_M
    t, h = WALL_THICKNESS_M, L.WALL_HEIGHT_M
    z = L.STAGE_HEIGHT_M + h / 2
    return (
        Box("wall_back", (x0 + t / 2, 0.0, z), (t, y1 - y0, h), color=WALL),
        Box("wall_left", ((x0 + x1) / 2, y1 - t / 2, z), (x1 - x0, t, h), color=WALL),
        Box("wall_right", ((x0 + x1) / 2, y0 + t / 2, z), (x1 - x0, t, h), color=WALL),
    )


def crate_boxes() -> tuple[Box, ...]:
    return tuple(
        Box(name, (x, y, L.STAGE_HEIGHT_M + size[2] / 2), size, color=CRATE_RGBA)
        for name, (x, y), size in L.CRATES
    )


def fair_scene(name: str = "fair") -> Scene:
    motion = RockMotion(
        roll_amplitude_rad=math.radians(L.PLATFORM_ROLL_DEG),
        pitch_amplitude_rad=math.radians(L.PLATFORM_PITCH_DEG),
        frequency_hz=L.PLATFORM_FREQUENCY_HZ,
        pitch_phase_rad=math.radians(90.0),
        start_s=1.0,
    )
    cx, cy = L.PLATFORM_CENTER_XY_M
    side = L.PLATFORM_SIDE_M
    platform = Platform(
        "platform", (cx, cy, L.STAGE_HEIGHT_M), (side, side, 0.02), motion, color=PLATFORM_RGBA
    )
    return Scene(
        name,
        boxes=(*stage_boxes(), *wall_boxes(), *crate_boxes()),
        start_height_m=L.STAGE_HEIGHT_M,
        platform=platform,
        description="A booth stage: patrol area with crates, an open table edge at "
        f"x = {L.TABLE_EDGE_X_M} m ({100 * L.STAGE_HEIGHT_M:.0f} cm drop), a rocking platform.",
    )


register_scene(fair_scene())
