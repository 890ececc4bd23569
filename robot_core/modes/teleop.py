"""Teleop input with a dead-man: a request is only good until its time-to-live runs out.

The expiry is measured on robot-core's own clock from the moment a command arrives, as
``min(ttl_s, deadman_s)``, so clocks of other machines never matter. A newer command replaces
the older one; a command whose sequence number is not newer than the last one is dropped
(a reordered or duplicated message never revives an old request) unless the current one has
gone stale — a restarted sender counts from zero again.
"""

from __future__ import annotations

from dataclasses import dataclass

from robot_core.twist import Twist


@dataclass(frozen=True)
class TeleopInput:
    twist: Twist
    received_s: float
    expires_s: float
    seq: int
    source: str

    def fresh(self, now_s: float) -> bool:
        return now_s < self.expires_s


def accept(
    current: TeleopInput | None,
    twist: Twist,
    seq: int,
    ttl_s: float,
    deadman_s: float,
    now_s: float,
    source: str,
) -> TeleopInput | None:
    """The teleop input after a command arrives, or None when it is older than the current one."""
    stale_or_other = current is None or current.source != source or not current.fresh(now_s)
    if not stale_or_other and current is not None and seq <= current.seq:
        return None
    return TeleopInput(twist, now_s, now_s + min(ttl_s, deadman_s), seq, source)
