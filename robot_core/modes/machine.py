"""The mode machine: which of the six modes is active, and the e-stop that always wins.

Pressing a button selects its mode whatever the current one (as on the thesis's remote) and
restarts it; a mode that is not available can still be selected and then holds the robot
still while its state says why. A mode may hand over to another (mode 2 → mode 4 on an
obstacle, and back when the way is clear). The e-stop is latched (ISO 13850): while engaged
it overrides every mode with an immediate stop, a button press is refused
(:class:`~robot_core.errors.EStopLatched`) so nothing queued changes what the robot does on
release, and only an explicit release clears it. Releasing never restarts motion: the robot
stands in :data:`SAFE_MODE` (mode 1 without teleop), whatever mode was active before.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from robot_core.errors import EStopLatched, InvalidCommand
from robot_core.messages import ESTOP_LATCHED_REASON, Mode
from robot_core.modes.behaviours import ModeBehaviour, ModeInputs, ModeOutput
from robot_core.twist import ZERO_TWIST

#: The mode a released e-stop leaves the robot in: mode 1 stands still until teleop arrives.
SAFE_MODE = Mode.WALK


@dataclass(frozen=True)
class ModeTransition:
    previous: Mode
    current: Mode
    estop: bool
    text: str


class ModeMachine:
    def __init__(self, behaviours: Mapping[Mode, ModeBehaviour], initial: Mode = Mode.WALK) -> None:
        missing = set(Mode) - set(behaviours)
        if missing:
            raise ValueError(f"no behaviour for modes {sorted(int(m) for m in missing)}")
        self.behaviours = dict(behaviours)
        self.mode = initial
        self.estop = False

    def press(self, mode: int) -> ModeTransition:
        """Select ``mode`` (1–6). Raises :class:`InvalidCommand` for anything else and
        :class:`EStopLatched` while the e-stop is engaged."""
        try:
            selected = Mode(mode)
        except ValueError:
            raise InvalidCommand(f"mode must be 1–6, not {mode!r}") from None
        if self.estop:
            raise EStopLatched(f"mode {int(selected)} refused: {ESTOP_LATCHED_REASON}")
        previous, self.mode = self.mode, selected
        behaviour = self.behaviours[selected]
        behaviour.reset()
        note = "" if behaviour.available else f" (not available yet: {behaviour.reason})"
        return ModeTransition(previous, selected, self.estop, f"mode {int(selected)}{note}")

    def set_estop(self, engaged: bool) -> ModeTransition:
        """Latch or release the e-stop. A release selects :data:`SAFE_MODE` afresh."""
        previous = self.mode
        self.estop = engaged
        if engaged:
            return ModeTransition(previous, previous, True, "e-stop engaged")
        self.mode = SAFE_MODE
        self.behaviours[SAFE_MODE].reset()
        text = f"e-stop released: standing in mode {int(SAFE_MODE)}"
        if previous is not SAFE_MODE:
            text += f" (was mode {int(previous)}; press its button to resume)"
        return ModeTransition(previous, SAFE_MODE, False, text)

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if self.estop:
            return ModeOutput(ZERO_TWIST, "e-stop engaged", immediate=True)
        output = self.behaviours[self.mode].step(inputs)
        if output.switch_to is not None and output.switch_to is not self.mode:
            previous, self.mode = self.mode, output.switch_to
            self.behaviours[self.mode].reset(handed_over_from=previous)
        return output
