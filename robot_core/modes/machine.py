"""The mode machine: which of the six modes is active, and the e-stop that always wins.

Pressing a button selects its mode whatever the current one (as on the thesis's remote) and
restarts it; a mode that is not available can still be selected and then holds the robot
still while its state says why. A mode may hand over to another (mode 2 → mode 4 on an
obstacle, and back when the way is clear). The e-stop is latched: while engaged it overrides
every mode with an immediate stop, and only an explicit release clears it. Releasing does
not restart motion: the mode runs again from fresh inputs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from robot_core.errors import InvalidCommand
from robot_core.messages import Mode
from robot_core.modes.behaviours import ModeBehaviour, ModeInputs, ModeOutput
from robot_core.twist import ZERO_TWIST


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
        """Select ``mode`` (1–6). Raises :class:`InvalidCommand` for anything else."""
        try:
            selected = Mode(mode)
        except ValueError:
            raise InvalidCommand(f"mode must be 1–6, not {mode!r}") from None
        previous, self.mode = self.mode, selected
        behaviour = self.behaviours[selected]
        behaviour.reset()
        note = "" if behaviour.available else f" (not available yet: {behaviour.reason})"
        return ModeTransition(previous, selected, self.estop, f"mode {int(selected)}{note}")

    def set_estop(self, engaged: bool) -> ModeTransition:
        self.estop = engaged
        text = "e-stop engaged" if engaged else "e-stop released"
        return ModeTransition(self.mode, self.mode, engaged, text)

    def step(self, inputs: ModeInputs) -> ModeOutput:
        if self.estop:
            return ModeOutput(ZERO_TWIST, "e-stop engaged", immediate=True)
        output = self.behaviours[self.mode].step(inputs)
        if output.switch_to is not None and output.switch_to is not self.mode:
            previous, self.mode = self.mode, output.switch_to
            self.behaviours[self.mode].reset(handed_over_from=previous)
        return output
