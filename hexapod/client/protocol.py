"""The client's one definition of every call, free of I/O (sans-IO), shared by the sync client
and its async twin (:mod:`hexapod.client.aio`).

A multi-step operation (teleop that keeps the dead-man fed, waiting for a goal, ...) is a
*plan*: a generator that yields :class:`Call` (an HTTP request) and :class:`Sleep` steps and
receives each call's decoded JSON answer (or has the call's typed error thrown into it). The
sync transport runs a plan with blocking requests and ``time.sleep``
(:func:`run_plan`), the async one with ``await`` (:func:`hexapod.client.aio.run_plan_async`),
so the logic of each operation exists once. Answers are decoded by :func:`decode_answer`, the
one place an HTTP answer becomes a value or a typed error.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

import httpx

from hexapod.client.errors import ClientError, error_for

__all__ = [
    "KEEPALIVE_EXPIRY_S",
    "Call",
    "Plan",
    "Sleep",
    "Step",
    "auth_headers",
    "call",
    "check_url",
    "decode_answer",
    "run_plan",
    "ws_url",
]

#: Idle HTTP connections are dropped after this (s): below uvicorn's keep-alive timeout (5 s),
#: so a request never goes out on a connection the server is closing at that moment (httpx's
#: default is the same 5 s: a race that answers "server disconnected" or a read error).
KEEPALIVE_EXPIRY_S = 2.0


T = TypeVar("T")


@dataclass(frozen=True)
class Call:
    """One HTTP request of a plan; the plan receives its decoded JSON answer."""

    method: str
    path: str
    body: object = None


@dataclass(frozen=True)
class Sleep:
    """Wait this many wall seconds before the plan's next step."""

    seconds: float


Step = Call | Sleep
Plan = Generator[Step, Any, T]
"""A plan returning T: yields steps, receives answers (None after a Sleep)."""


def call(method: str, path: str, body: object = None) -> Plan[Any]:
    """The plan of one request (``value = yield from call(...)`` inside a plan)."""
    return (yield Call(method, path, body))


def check_url(url: str) -> str:
    """``url`` without a trailing slash; ValueError naming it when it is not http(s)."""
    if not url.startswith(("http://", "https://")):
        raise ValueError(f"console URL must start with http:// or https://, not {url!r}")
    return url.rstrip("/")


def auth_headers(headers: dict[str, str], token: str | None) -> dict[str, str]:
    """The headers of a request: ``headers`` plus the bearer token when there is one."""
    out = dict(headers)
    if token is not None:
        out["Authorization"] = f"Bearer {token}"
    return out


def ws_url(url: str, path: str) -> str:
    """The WebSocket URL of ``path`` on the console at ``url`` (http → ws, https → wss)."""
    return "ws" + url[len("http") :] + path


def decode_answer(response: httpx.Response, method: str, path: str) -> Any:
    """The JSON body of a 2xx answer, else the typed error carrying the server's sentence."""
    try:
        payload = response.json() if response.content else None
    except ValueError:
        payload = None
    if response.is_success:
        return payload
    raise error_for(response.status_code, _detail(payload, response.text), method, path)


def _detail(payload: Any, text: str) -> str:
    """The API's one-sentence ``detail`` (FastAPI's validation list joined when it is one)."""
    if isinstance(payload, dict) and "detail" in payload:
        detail = payload["detail"]
        if isinstance(detail, str):
            return detail
        if isinstance(detail, list):
            parts = (str(d.get("msg", d)) if isinstance(d, dict) else str(d) for d in detail)
            return "; ".join(parts)
        return str(detail)
    return text.strip() or "(empty answer)"


class _Requests(Protocol):
    def request(self, method: str, path: str, body: object = None) -> Any: ...


def run_plan(transport: _Requests, plan: Plan[T], sleep: Callable[[float], None] = time.sleep) -> T:
    """Run ``plan`` with blocking requests on ``transport``: its result, or the typed error
    it did not catch."""
    try:
        step = next(plan)
        while True:
            if isinstance(step, Sleep):
                sleep(step.seconds)
                step = plan.send(None)
                continue
            try:
                answer = transport.request(step.method, step.path, step.body)
            except ClientError as exc:
                step = plan.throw(exc)
                continue
            step = plan.send(answer)
    except StopIteration as done:
        return done.value
    finally:
        plan.close()
