"""One swinging leg, one tick: the half ellipse, and mode 3's moving states (thesis 3.15).

Without sensing a swing is the plain half ellipse to the touchdown target. With sensing it is
the thesis's flow (Fig. 3.19): moving state 0 is the half ellipse, which a contact in its
descending half ends where the foot is (a stone); no contact at its end extends the trajectory
straight down (state 1, Fig. 3.17); none there runs it back up (state 2) and back along the
ellipse to the lift-off point (state 3), faster, and reports "no ground".

Two things the thesis's flow leaves to the hardware are explicit here. A foot at the end of its
swing waits ``contact_wait_ticks`` readings for contact before state 1 (the servos lag the
command: on flat ground the foot loads a reading or two after it was commanded there). And a
contact ends a swing only once read on ``contact_confirm_ticks`` consecutive ticks; the foot
holds where it first touched meanwhile, so a foot brushing a table's edge goes on feeling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from robot_core.gait.params import GaitParams
from robot_core.gait.trajectory import half_ellipse

FloatArray = npt.NDArray[np.float64]


@dataclass
class SwingBook:
    """The mutable per-leg swing bookkeeping of one :func:`gait_step`."""

    tick: npt.NDArray[np.int64]
    moving_state: npt.NDArray[np.int64]
    lift_off: FloatArray
    probe_start: FloatArray
    contact_ticks: npt.NDArray[np.int64]
    """Consecutive ticks each swinging foot's sensor has read contact."""


#: Fraction of the swing after which a sensed contact ends it (the descending half).
_CONTACT_FROM_PHASE = 0.5


def advance_swing(
    leg: int,
    feet: FloatArray,
    swing: SwingBook,
    targets: FloatArray,
    contacts: tuple[bool, ...] | None,
    params: GaitParams,
) -> str:
    """Advance one swinging leg by a tick; returns "" (still swinging), "landed" or "no ground".

    Without sensing (``contacts`` None) a swing is the plain half ellipse. With sensing it is
    the thesis's flow (Fig. 3.19): a confirmed contact in the descending half of moving state 0,
    while waiting on target, or anywhere in moving state 1 ends the swing where the foot is; no
    contact by the end of the wait extends the trajectory straight down (state 1); none by the
    end of that runs it back up (state 2) and back along the ellipse to the lift-off point
    (state 3), faster. States 2 and 3 no longer read the sensor (the thesis).
    """
    cfg = params.config
    n_swing = cfg.swing_ticks
    n_probe = cfg.probe_ticks
    state = int(swing.moving_state[leg])
    touching = contacts is not None and contacts[leg]
    swing.contact_ticks[leg] = swing.contact_ticks[leg] + 1 if touching else 0
    confirmed = touching and swing.contact_ticks[leg] >= cfg.contact_confirm_ticks
    # A first contact not yet confirmed: the foot holds where it is for this tick.
    pending = touching and not confirmed
    swing.tick[leg] += 1
    t = int(swing.tick[leg])

    def finish(result: str) -> str:
        swing.tick[leg] = -1
        swing.moving_state[leg] = 0
        swing.contact_ticks[leg] = 0
        return result

    def enter(next_state: int) -> None:
        swing.moving_state[leg] = next_state
        swing.tick[leg] = 0

    def hold() -> str:
        swing.tick[leg] -= 1  # the trajectory does not advance: the foot stays where it is
        return ""

    if state == 0:
        u = min(1.0, t / n_swing)
        if u > _CONTACT_FROM_PHASE:
            if confirmed:
                return finish("landed")  # contact: the foot stays where it is (a stone)
            if pending:
                return hold()
        target = targets[leg]
        if contacts is not None:
            # Feeling for the ground: aim at the height the foot left, so after a step down
            # (or up) the next steps land where the ground is instead of probing every time.
            target = np.array([target[0], target[1], swing.lift_off[leg, 2]])
        feet[leg] = half_ellipse(swing.lift_off[leg], target, cfg.step_height_m, u)
        if t < n_swing:
            return ""
        if contacts is None:
            return finish("landed")
        if t < n_swing + cfg.contact_wait_ticks:
            return ""  # on target: wait for the readings taken there (the servos lag)
        swing.probe_start[leg] = feet[leg]
        enter(1)
        return ""
    if state == 1:
        if confirmed:
            return finish("landed")
        if pending:
            return hold()
        feet[leg] = swing.probe_start[leg] - [0.0, 0.0, cfg.probe_depth_m * min(1.0, t / n_probe)]
        if t >= n_probe:
            enter(2)
        return ""
    fast = max(1, n_probe // 2) if state == 2 else max(1, n_swing // 2)
    u = min(1.0, t / fast)
    if state == 2:
        depth = cfg.probe_depth_m * (1.0 - u)
        feet[leg] = swing.probe_start[leg] - [0.0, 0.0, depth]
        if u >= 1.0:
            enter(3)
        return ""
    feet[leg] = half_ellipse(swing.probe_start[leg], swing.lift_off[leg], cfg.step_height_m, u)
    if u >= 1.0:
        feet[leg] = swing.lift_off[leg]
        return finish("no ground")
    return ""
