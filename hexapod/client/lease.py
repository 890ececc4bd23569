"""The control lease (docs/api.md, "The control lease"): take it, keep it with a heartbeat,
give it up.

While another client holds a robot's lease, its commands answer 409 naming the holder
(:class:`~hexapod.client.errors.LeaseHeld`); a lease nobody holds lets anyone command, so a
test needs one only where a console page or another script may drive too.
"""

from __future__ import annotations

import logging
import threading
from types import TracebackType
from typing import TYPE_CHECKING, Any

from hexapod.client.errors import ClientError
from hexapod.client.protocol import Plan, call
from hexapod.client.transport import Transport

if TYPE_CHECKING:
    from hexapod.client.robot import Robot

__all__ = ["CLIENT_HEADER", "HEARTBEAT_PERIOD_S", "Lease", "register", "register_plan"]

log = logging.getLogger(__name__)

CLIENT_HEADER = "X-Client-Id"
"""The header carrying the id the server gave this client (server.lease_api's)."""
HEARTBEAT_PATH = "/api/clients/me/heartbeat"
HEARTBEAT_PERIOD_S = 0.5
"""The page's period; the server ends a lease 2 s after the holder's last heartbeat."""


def register_plan(headers: dict[str, str], name: str = "hexapod.client") -> Plan[str]:
    """This client's id on the server: registered once, then kept in ``headers`` (sent as
    X-Client-Id on every request)."""
    existing = headers.get(CLIENT_HEADER)
    if existing is not None:
        return existing
    answer = yield from call("POST", "/api/clients", {"name": name})
    headers[CLIENT_HEADER] = str(answer["client_id"])
    return headers[CLIENT_HEADER]


def take_plan(headers: dict[str, str], base: str) -> Plan[dict[str, Any]]:
    """Register if need be, then take the lease of the robot at ``base``: the server's view."""
    yield from register_plan(headers)
    return dict((yield from call("POST", f"{base}/lease")))


def heartbeat_plan() -> Plan[None]:
    yield from call("POST", HEARTBEAT_PATH)


def release_plan(base: str) -> Plan[None]:
    yield from call("DELETE", f"{base}/lease")


def register(transport: Transport, name: str = "hexapod.client") -> str:
    """This client's id on the server (registered once, then sent as X-Client-Id)."""
    return transport.run(register_plan(transport.headers, name))


class Lease:
    """Control of one robot while held: ``with robot.lease(): ...`` (or :meth:`take` /
    :meth:`release`). A thread sends the heartbeat; ``lost`` is set if one fails."""

    def __init__(self, robot: Robot, period_s: float = HEARTBEAT_PERIOD_S) -> None:
        self.robot = robot
        self.period_s = period_s
        self.lost = threading.Event()
        self.error: ClientError | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def take(self) -> dict[str, Any]:
        """Take control (the server's lease view, with ``outcome``); starts the heartbeat."""
        transport = self.robot.transport
        view = transport.run(take_plan(transport.headers, self.robot.base))
        self._stop.clear()
        self._thread = threading.Thread(target=self._beat, name="lease-heartbeat", daemon=True)
        self._thread.start()
        return view

    def view(self) -> dict[str, Any]:
        return dict(self.robot.transport.get(self.robot.path("lease")))

    def _beat(self) -> None:
        while not self._stop.wait(self.period_s):
            try:
                self.robot.transport.run(heartbeat_plan())
            except ClientError as exc:
                log.warning("lease heartbeat for %s failed: %s", self.robot.robot_id, exc)
                self.error = exc
                self.lost.set()
                return

    def release(self) -> None:
        """Stop the heartbeat and give control up (nothing to give when it was lost)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(2 * self.period_s + 5.0)
            self._thread = None
        if not self.lost.is_set():
            self.robot.transport.run(release_plan(self.robot.base))

    def __enter__(self) -> Lease:
        self.take()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()
