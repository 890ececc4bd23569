"""A console server: the robots it sees, and a :class:`Robot` handle for each."""

from __future__ import annotations

from types import TracebackType
from typing import Any

from hexapod.client import plans
from hexapod.client.lease import register
from hexapod.client.robot import Robot
from hexapod.client.transport import DEFAULT_TIMEOUT_S, Transport

__all__ = ["Console"]


class Console:
    """``Console("http://127.0.0.1:8000", token=None, name=None)``; close it (or ``with``).

    ``name``: register with the server as a named client now (its id then goes with every
    request, and the lease's 409 names it); otherwise that happens at the first lease."""

    def __init__(
        self,
        url: str,
        token: str | None = None,
        timeout_s: float = DEFAULT_TIMEOUT_S,
        name: str | None = None,
    ) -> None:
        self.transport = Transport(url, token, timeout_s)
        if name is not None:
            register(self.transport, name)

    @property
    def url(self) -> str:
        return self.transport.url

    def info(self) -> dict[str, Any]:
        """Limits, modes, the 3D view's port and the default robot id (``/api/info``)."""
        return self.transport.run(plans.info())

    def robots(self) -> list[str]:
        """The ids of the robots online."""
        return self.transport.run(plans.robots())

    def robot(self, robot_id: str | None = None, require_online: bool = True) -> Robot:
        """The robot ``robot_id`` (None: the server's default); :class:`NotOnline` naming the
        robots there are when it is not online (unless ``require_online=False``)."""
        return Robot(self.transport, self.transport.run(plans.robot_id(robot_id, require_online)))

    def close(self) -> None:
        self.transport.close()

    def __enter__(self) -> Console:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
