"""Which servos to read this tick (pure): a round robin, failing servos first.

Protocol 1.0 has no sync read and the AX-12A has no bulk read, so each telemetry read is one
round trip; ``per_tick`` of them fit a tick's budget. A servo whose last read failed is read
again on the next tick (so a dead servo is a fault within ``max_failures`` ticks), without
starving the others: the rest of the batch continues the cycle.
"""

from __future__ import annotations

from collections.abc import Callable


class RoundRobin:
    def __init__(self, n: int, per_tick: int) -> None:
        if not 1 <= per_tick <= n:
            raise ValueError(f"per_tick must be in [1, {n}], not {per_tick}")
        self.n = n
        self.per_tick = per_tick
        self._next = 0

    def reset(self) -> None:
        self._next = 0

    def batch(self, failing: Callable[[int], bool]) -> list[int]:
        """The indices to read now: failing ones first, then the next in the cycle."""
        chosen = [i for i in range(self.n) if failing(i)][: self.per_tick]
        while len(chosen) < self.per_tick:
            i = self._next
            self._next = (self._next + 1) % self.n
            if i not in chosen:
                chosen.append(i)
        return chosen
