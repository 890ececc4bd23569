"""Access off-localhost (issue 15): a token for control, per-client rate limits, a body limit.

Bound to a loopback address the server needs no token. Bound to any other address, every
command (any non-GET under ``/api``) needs the token, from every client, loopback ones
included; watching (GETs, the WebSocket) needs it too unless ``--public-view``. The token is
given once in the URL (``?token=…``) and kept in a cookie; programs may send
``Authorization: Bearer …``. Refusals are 401 (no token) / 403 (wrong token) with a sentence.
The pure parts (:class:`AccessPolicy`, :class:`RateLimiter`) take their inputs as arguments;
:func:`install_access` wires them into the app as one HTTP middleware.
"""

from __future__ import annotations

import hmac
import ipaddress
import logging
import secrets
import time
from collections.abc import Awaitable, Callable
from dataclasses import dataclass, field
from enum import Enum

from fastapi import FastAPI, Request, WebSocket
from fastapi.responses import JSONResponse, Response

log = logging.getLogger(__name__)

#: The cookie that keeps the token after the URL gave it once.
TOKEN_COOKIE = "hexapod_token"
#: The query parameter that gives it.
TOKEN_QUERY = "token"
#: Largest request body accepted (bytes): the biggest real body is a few hundred bytes.
MAX_BODY_BYTES = 16 * 1024
#: Commands per second per client: teleop, and every other command.
TELEOP_RATE_HZ = 50.0
COMMAND_RATE_HZ = 10.0
#: WebSocket close code of a refused connection (policy violation).
WS_POLICY_VIOLATION = 1008


def is_loopback(host: str) -> bool:
    """True for 127.0.0.0/8, ::1 and ``localhost``."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def new_token() -> str:
    return secrets.token_urlsafe(16)


class Verdict(Enum):
    OK = 200
    NO_TOKEN = 401
    WRONG_TOKEN = 403


@dataclass(frozen=True)
class AccessPolicy:
    token: str | None
    """None: no token needed (loopback bind)."""
    public_view: bool = False

    @classmethod
    def for_bind(cls, host: str, token: str | None, public_view: bool) -> AccessPolicy:
        """No token on a loopback bind (unless one is given); a token (made up if none is
        given) on any other."""
        if token is not None and not token.strip():
            raise ValueError("--token must not be empty")
        if token is None and not is_loopback(host):
            token = new_token()
        return cls(token=token, public_view=public_view)

    def check(self, given: str | None, *, control: bool) -> Verdict:
        if self.token is None or (not control and self.public_view):
            return Verdict.OK
        if not given:
            return Verdict.NO_TOKEN
        ok = hmac.compare_digest(given.encode(), self.token.encode())
        return Verdict.OK if ok else Verdict.WRONG_TOKEN

    @staticmethod
    def refusal(verdict: Verdict, control: bool) -> str:
        what = "commands need" if control else "this server needs"
        if verdict is Verdict.NO_TOKEN:
            return (
                f"{what} the access token: open the URL printed at the server's start "
                f"(…/?{TOKEN_QUERY}=…) or send 'Authorization: Bearer <token>'"
            )
        return "wrong access token: use the one printed at the server's start"


@dataclass
class RateLimiter:
    """A token bucket per (client, class of command): ``rate_hz`` sustained, a burst of
    one second's worth."""

    buckets: dict[tuple[str, str], tuple[float, float]] = field(default_factory=dict)

    def allow(self, client: str, kind: str, rate_hz: float, now_s: float) -> bool:
        tokens, last_s = self.buckets.get((client, kind), (rate_hz, now_s))
        tokens = min(rate_hz, tokens + (now_s - last_s) * rate_hz)
        if tokens < 1.0:
            self.buckets[(client, kind)] = (tokens, now_s)
            return False
        self.buckets[(client, kind)] = (tokens - 1.0, now_s)
        if len(self.buckets) > 10_000:  # many clients: forget the idle ones
            self.buckets = {k: v for k, v in self.buckets.items() if now_s - v[1] < 10.0}
        return True


def given_token(request: Request | WebSocket) -> str | None:
    header = request.headers.get("authorization", "")
    if header.lower().startswith("bearer "):
        return header[7:].strip()
    return request.query_params.get(TOKEN_QUERY) or request.cookies.get(TOKEN_COOKIE)


def websocket_allowed(websocket: WebSocket) -> tuple[bool, str]:
    """Whether a WebSocket may watch, and the refusal's reason."""
    policy: AccessPolicy = websocket.app.state.access
    verdict = policy.check(given_token(websocket), control=False)
    return verdict is Verdict.OK, policy.refusal(verdict, control=False)


def _unlimited(path: str) -> bool:
    """The e-stop (it works at all times) and the lease heartbeat are never rate-limited."""
    return path.endswith(("/estop", "/estop/release", "/clients/me/heartbeat"))


def _error(status: int, detail: str) -> JSONResponse:
    return JSONResponse(status_code=status, content={"detail": detail})


def install_access(app: FastAPI, policy: AccessPolicy) -> None:
    app.state.access = policy
    limiter = RateLimiter()

    @app.middleware("http")
    async def access(
        request: Request, call_next: Callable[[Request], Awaitable[Response]]
    ) -> Response:
        path = request.url.path
        control = request.method not in ("GET", "HEAD", "OPTIONS")
        is_api = path.startswith("/api/")
        size = request.headers.get("content-length")
        if size is not None and (not size.isdigit() or int(size) > MAX_BODY_BYTES):
            return _error(413, f"request body too large: at most {MAX_BODY_BYTES} bytes")
        given = given_token(request)
        if is_api:
            verdict = policy.check(given, control=control)
            if verdict is not Verdict.OK:
                return _error(verdict.value, policy.refusal(verdict, control))
        if is_api and control and not _unlimited(path):
            who = request.headers.get("x-client-id") or (
                request.client.host if request.client else "?"
            )
            teleop = path.endswith("/teleop")
            rate = TELEOP_RATE_HZ if teleop else COMMAND_RATE_HZ
            if not limiter.allow(who, "teleop" if teleop else "command", rate, time.monotonic()):
                what = "teleop" if teleop else "commands"
                return _error(429, f"too many {what}: at most {rate:g} per second per client")
        response = await call_next(request)
        query_token = request.query_params.get(TOKEN_QUERY)
        if (
            policy.token is not None
            and query_token
            and policy.check(query_token, control=True) is Verdict.OK
        ):
            response.set_cookie(TOKEN_COOKIE, query_token, httponly=True, samesite="strict")
        return response
