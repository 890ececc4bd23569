"""One keep-alive HTTP connection to a console server, answers decoded or typed errors."""

from __future__ import annotations

from typing import Any

import httpx

from hexapod.client.errors import Unreachable, error_for

__all__ = ["DEFAULT_TIMEOUT_S", "Transport"]

DEFAULT_TIMEOUT_S = 5.0
"""Per request; robot-core's own answer time for goals and boxes is 2 s (then 504)."""


class Transport:
    """``request(method, path, body)`` → the JSON body of a 2xx answer, else a typed error.

    ``token`` is sent as ``Authorization: Bearer <token>`` when given; ``headers`` are extra
    headers on every request (the lease's, once held)."""

    def __init__(self, url: str, token: str | None = None, timeout_s: float = DEFAULT_TIMEOUT_S):
        if not url.startswith(("http://", "https://")):
            raise ValueError(f"console URL must start with http:// or https://, not {url!r}")
        self.url = url.rstrip("/")
        self.token = token
        self.headers: dict[str, str] = {}
        self._http = httpx.Client(base_url=self.url, timeout=timeout_s)

    def _headers(self) -> dict[str, str]:
        out = dict(self.headers)
        if self.token is not None:
            out["Authorization"] = f"Bearer {self.token}"
        return out

    def request(self, method: str, path: str, body: object = None) -> Any:
        try:
            response = self._http.request(method, path, json=body, headers=self._headers() or None)
        except httpx.HTTPError as exc:
            raise Unreachable(f"{method} {self.url}{path}: {exc}", None, method, path) from exc
        try:
            payload = response.json() if response.content else None
        except ValueError:
            payload = None
        if response.is_success:
            return payload
        raise error_for(response.status_code, _detail(payload, response.text), method, path)

    def get(self, path: str) -> Any:
        return self.request("GET", path)

    def post(self, path: str, body: object = None) -> Any:
        return self.request("POST", path, body)

    def delete(self, path: str) -> Any:
        return self.request("DELETE", path)

    def close(self) -> None:
        self._http.close()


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
