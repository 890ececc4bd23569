"""The ``fair`` scene's layout (issue 15): one definition for the simulator, which builds it
(:mod:`sim.fair`), and the console's attract mode, which walks it (:mod:`server.attract`).

World frame, metres; the robot starts at the origin facing +x on a *stage* (the booth floor)
:data:`STAGE_HEIGHT_M` above the hall floor. The stage's +x side is open: that is the
**table edge** mode 3 walks up to. Walls close the other three sides. Three crates stand in
the patrol area, and a **tilting platform** (a plate rocking gently, flush with the stage) is
set into the stage for mode 6. Plain data only: it knows nothing of PyBullet or the server.
"""

from __future__ import annotations

Xy = tuple[float, float]

STAGE_HEIGHT_M = 0.2
"""Stage top above the hall floor: a 20 cm drop at the table edge; also the platform's pivot
height (a ±10° plate of 0.7 m needs ≥ 0.15 m to clear the floor)."""
STAGE_X_M: Xy = (-2.0, 1.8)
STAGE_Y_M: Xy = (-1.6, 1.6)
TABLE_EDGE_X_M = STAGE_X_M[1]
"""The open +x edge of the stage."""
WALL_HEIGHT_M = 0.3
"""Walls on the stage (back, left, right), above its top."""

PLATFORM_CENTER_XY_M: Xy = (-0.3, -1.0)
PLATFORM_SIDE_M = 0.7
PLATFORM_GAP_M = 0.01
"""Clearance between the plate and the stage around it (it tilts in a hole)."""
PLATFORM_PITCH_DEG = 6.0
PLATFORM_ROLL_DEG = 3.0
PLATFORM_FREQUENCY_HZ = 0.1

CRATES: tuple[tuple[str, Xy, tuple[float, float, float]], ...] = (
    ("crate_a", (0.9, 1.0), (0.3, 0.3, 0.3)),
    ("crate_b", (-1.3, 0.9), (0.35, 0.3, 0.3)),
    ("crate_c", (-1.4, -0.3), (0.3, 0.4, 0.25)),
)
"""Name, footprint centre and full size of the crates standing on the stage."""

PATROL_XY_M: tuple[Xy, ...] = ((1.0, 0.0), (0.0, 0.8), (-0.9, 0.2), (0.0, -0.25))
"""The attract patrol's loop of goals, clear of the crates, the platform and the edge."""
EDGE_APPROACH_XY_M: Xy = (1.0, 0.0)
"""Where mode 3's walk to the table edge starts (facing +x, 0.8 m from the edge)."""
