"""One keep-alive HTTP connection to a console server, answers decoded or typed errors."""

from __future__ import annotations

from typing import Any, TypeVar

import httpx

from hexapod.client.errors import Unreachable
from hexapod.client.protocol import (
    KEEPALIVE_EXPIRY_S,
    Plan,
    auth_headers,
    check_url,
    decode_answer,
    run_plan,
)

__all__ = ["DEFAULT_TIMEOUT_S", "Transport"]

T = TypeVar("T")

DEFAULT_TIMEOUT_S = 5.0
"""Per request; robot-core's own answer time for goals and boxes is 2 s (then 504)."""


class Transport:
    """``request(method, path, body)`` → the JSON body of a 2xx answer, else a typed error.

    ``token`` is sent as ``Authorization: Bearer <token>`` when given; ``headers`` are extra
    headers on every request (the lease's, once held)."""

    def __init__(self, url: str, token: str | None = None, timeout_s: float = DEFAULT_TIMEOUT_S):
        self.url = check_url(url)
        self.token = token
        self.headers: dict[str, str] = {}
        self._http = httpx.Client(
            base_url=self.url,
            timeout=timeout_s,
            limits=httpx.Limits(keepalive_expiry=KEEPALIVE_EXPIRY_S),
        )

    def request(self, method: str, path: str, body: object = None) -> Any:
        headers = auth_headers(self.headers, self.token)
        try:
            response = self._http.request(method, path, json=body, headers=headers or None)
        except httpx.HTTPError as exc:
            raise Unreachable(f"{method} {self.url}{path}: {exc}", None, method, path) from exc
        return decode_answer(response, method, path)

    def run(self, plan: Plan[T]) -> T:
        """Run a plan of :mod:`hexapod.client.protocol` with blocking requests."""
        return run_plan(self, plan)

    def get(self, path: str) -> Any:
        return self.request("GET", path)

    def post(self, path: str, body: object = None) -> Any:
        return self.request("POST", path, body)

    def delete(self, path: str) -> Any:
        return self.request("DELETE", path)

    def close(self) -> None:
        self._http.close()
