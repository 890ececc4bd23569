"""Turn servo replies into latched, typed faults (pure: no I/O).

An error bit in any status packet latches that fault for that servo. A servo that fails
``max_failures`` transactions in a row (no reply, or a reply with a bad checksum) latches
:attr:`FaultKind.NO_REPLY` or :attr:`FaultKind.CORRUPT_REPLY`; one good reply resets the count
(a single lost packet is not a fault). Faults stay until :meth:`FaultTracker.clear` (reset).
"""

from __future__ import annotations

from hexapod.drivers.dynamixel.bus import Comm, Reply
from hexapod.drivers.dynamixel.control_table import faults_of
from robot_core.hardware.health import FaultKind, ServoFault


class FaultTracker:
    def __init__(self, servo_ids: tuple[int, ...], max_failures: int) -> None:
        self.servo_ids = servo_ids
        self.max_failures = max_failures
        self._failures = [0] * len(servo_ids)
        self._latched: dict[tuple[int, FaultKind], ServoFault] = {}

    def record(self, joint: int, reply: Reply) -> bool:
        """Account for one reply of the servo of ``joint``; True if it carried usable data."""
        servo_id = self.servo_ids[joint]
        if reply.comm is Comm.OK:
            self._failures[joint] = 0
            for kind in faults_of(reply.error):
                self._latch(joint, servo_id, kind)
            return True
        self._failures[joint] += 1
        if self._failures[joint] >= self.max_failures:
            kind = FaultKind.CORRUPT_REPLY if reply.comm is Comm.CORRUPT else FaultKind.NO_REPLY
            self._latch(joint, servo_id, kind)
        return False

    def failing(self, joint: int) -> bool:
        """The last transaction with this servo failed (read it again soon)."""
        return self._failures[joint] > 0

    def _latch(self, joint: int, servo_id: int, kind: FaultKind) -> None:
        self._latched.setdefault((joint, kind), ServoFault(servo_id, joint, kind))

    @property
    def faults(self) -> tuple[ServoFault, ...]:
        return tuple(sorted(self._latched.values(), key=lambda f: (f.joint, f.kind.name)))

    def clear(self) -> None:
        self._failures = [0] * len(self.servo_ids)
        self._latched.clear()
