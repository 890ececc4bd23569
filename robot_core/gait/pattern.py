"""Gait patterns: which legs may be in the air together, and how the leg queue staggers them.

A pattern does not fix a rhythm: the leg queue (thesis 3.7) picks the leg that lags farthest
behind its touchdown target, and the pattern only says whether that leg may lift now.

- tripod: two fixed groups of three non-neighbouring legs alternate; three feet always down.
- ripple: at most two legs in the air, never neighbours, lift-offs staggered by half a swing.
- wave: one leg at a time.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot_core.model import NEIGHBOURS, Leg


@dataclass(frozen=True)
class GaitPattern:
    name: str
    max_swinging: int
    """Legs in the air at once."""
    groups: tuple[frozenset[Leg], ...] = ()
    """When set, legs lift as whole groups, and only when no leg is in the air."""
    stagger_fraction: float = 0.0
    """Minimum gap between two lift-offs, as a fraction of the swing duration."""

    @property
    def stance_to_swing_ratio(self) -> float:
        """How long a foot is down per swing, in swing durations (duty factor / (1 − duty))."""
        return 6.0 / self.max_swinging - 1.0


TRIPOD = GaitPattern(
    "tripod",
    max_swinging=3,
    groups=(frozenset({Leg.RF, Leg.RR, Leg.LM}), frozenset({Leg.LF, Leg.LR, Leg.RM})),
)
RIPPLE = GaitPattern("ripple", max_swinging=2, stagger_fraction=0.5)
WAVE = GaitPattern("wave", max_swinging=1)

PATTERNS: dict[str, GaitPattern] = {p.name: p for p in (TRIPOD, RIPPLE, WAVE)}


def may_lift(
    pattern: GaitPattern, leg: Leg, swinging: set[Leg], ticks_since_liftoff: int, swing_ticks: int
) -> bool:
    """Whether ``leg`` may lift now, given the legs already in the air (non-group patterns)."""
    if leg in swinging or len(swinging) >= pattern.max_swinging:
        return False
    if NEIGHBOURS[leg] & swinging:
        return False
    return not (swinging and ticks_since_liftoff < pattern.stagger_fraction * swing_ticks)
