"""The one leg order and joint order of the project, and the leg adjacency the gait obeys.

Legs are numbered 0..5 in the order RF, RM, RR, LF, LM, LR; each leg has three joints in the
order coxa, femur, tibia. The flat joint index is ``3 * leg + joint``. Every array of 18 joint
values and every array of 6 per-foot values in the project uses this order.

| index | leg | side  | position | servo IDs (coxa/femur/tibia) |
|-------|-----|-------|----------|------------------------------|
| 0     | RF  | right | front    | 2 / 4 / 6                    |
| 1     | RM  | right | middle   | 14 / 16 / 18                 |
| 2     | RR  | right | rear     | 8 / 10 / 12                  |
| 3     | LF  | left  | front    | 1 / 3 / 5                    |
| 4     | LM  | left  | middle   | 13 / 15 / 17                 |
| 5     | LR  | left  | rear     | 7 / 9 / 11                   |
"""

from __future__ import annotations

from enum import IntEnum
from typing import Final


class Leg(IntEnum):
    """Leg index in the project's one leg order."""

    RF = 0
    RM = 1
    RR = 2
    LF = 3
    LM = 4
    LR = 5


class Joint(IntEnum):
    """Joint index within a leg."""

    COXA = 0
    FEMUR = 1
    TIBIA = 2


LEGS: Final[tuple[Leg, ...]] = tuple(Leg)
LEG_NAMES: Final[tuple[str, ...]] = tuple(leg.name for leg in Leg)
JOINT_NAMES: Final[tuple[str, ...]] = tuple(
    f"{leg.name}_{joint.name.lower()}" for leg in Leg for joint in Joint
)
N_LEGS: Final = 6
N_JOINTS: Final = 18

#: Stock Dynamixel IDs of the PhantomX AX Mark II, per leg (coxa, femur, tibia).
SERVO_IDS: Final[dict[Leg, tuple[int, int, int]]] = {
    Leg.RF: (2, 4, 6),
    Leg.RM: (14, 16, 18),
    Leg.RR: (8, 10, 12),
    Leg.LF: (1, 3, 5),
    Leg.LM: (13, 15, 17),
    Leg.LR: (7, 9, 11),
}

#: Legs whose feet are next to each other: same side and adjacent, or the front or rear pair.
NEIGHBOURS: Final[dict[Leg, frozenset[Leg]]] = {
    Leg.RF: frozenset({Leg.RM, Leg.LF}),
    Leg.RM: frozenset({Leg.RF, Leg.RR}),
    Leg.RR: frozenset({Leg.RM, Leg.LR}),
    Leg.LF: frozenset({Leg.LM, Leg.RF}),
    Leg.LM: frozenset({Leg.LF, Leg.LR}),
    Leg.LR: frozenset({Leg.LM, Leg.RR}),
}


def joint_index(leg: Leg, joint: Joint) -> int:
    """Flat index of ``joint`` of ``leg`` in an 18-vector."""
    return 3 * int(leg) + int(joint)
