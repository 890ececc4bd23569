"""The client's typed errors: each carries the server's sentence (its ``detail``) verbatim.

Every HTTP answer that is not a success becomes one of these (:func:`error_for`), so a test
can catch exactly the refusal it expects and print what the server said.
"""

from __future__ import annotations

import re

from robot_core.errors import HexapodError

__all__ = [
    "ClientError",
    "EStopLatched",
    "LeaseHeld",
    "NotOnline",
    "NotSimulated",
    "Refused",
    "ServerError",
    "Timeout",
    "Unauthorized",
    "Unreachable",
    "error_for",
]


class ClientError(HexapodError):
    """Base of the client's errors. ``status`` is the HTTP status (None: no answer)."""

    def __init__(self, message: str, status: int | None = None, method: str = "", path: str = ""):
        super().__init__(message)
        self.status = status
        self.method = method
        self.path = path

    @property
    def detail(self) -> str:
        """The server's sentence (or the client's, for errors the client found itself)."""
        return str(self.args[0]) if self.args else ""


class Refused(ClientError, ValueError):
    """The server or robot-core refused the command (422, or 409 while the e-stop is latched):
    an out-of-range value, a goal outside the map, a taken box name, ..."""


class EStopLatched(Refused):
    """Refused because the e-stop is latched (409 with robot-core's reason): release first."""


class NotOnline(ClientError, LookupError):
    """The robot is not online (404), or has sent no state yet (503)."""


class LeaseHeld(ClientError, PermissionError):
    """Another client holds the robot's control lease (409 naming the holder)."""


class Unauthorized(ClientError, PermissionError):
    """The server wants a token and this client sent none or a wrong one (401/403)."""


class NotSimulated(ClientError, RuntimeError):
    """A sim-only call (drop a box, ...) on a robot without a simulator."""


class Timeout(ClientError, TimeoutError):
    """A condition waited for did not come true in time (or robot-core did not answer: 504)."""


class Unreachable(ClientError, ConnectionError):
    """The server could not be reached at all."""


class ServerError(ClientError, RuntimeError):
    """Any other unexpected answer (5xx, a body that is not the API's)."""


_LEASE = re.compile(r"\b(lease|leased)\b|has control of|take control", re.IGNORECASE)


def _is_lease(detail: str) -> bool:
    """Whether a 409's sentence is about the control lease ("release" is not)."""
    return _LEASE.search(detail) is not None


def error_for(status: int, detail: str, method: str = "", path: str = "") -> ClientError:
    """The typed error for a non-success HTTP answer ``status`` with the body's ``detail``."""
    kind: type[ClientError]
    if status == 404 or (status == 503 and "no state" in detail):
        kind = NotOnline
    elif status in (401, 403):
        kind = Unauthorized
    elif status in (409, 423) and _is_lease(detail):
        kind = LeaseHeld
    elif status == 409:
        kind = EStopLatched
    elif status == 422:
        kind = Refused
    elif status == 504:
        kind = Timeout
    else:
        return ServerError(f"{method} {path} answered {status}: {detail}", status, method, path)
    return kind(detail, status, method, path)
