"""Access off-localhost: token for control (401/403), cookie after the URL, WebSocket 1008,
rate limits (429) and the body limit (413), against a stand-in robot on a real Zenoh link."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from hexapod.server.access import AccessPolicy, RateLimiter, Verdict
from hexapod.server.app import ServerSettings, create_app
from robot_core.bus.session import Endpoints
from tests.bus.fakes import make_state
from tests.processes import wait_for
from tests.server import test_api as _api

endpoint, robot = _api.endpoint, _api.robot
TELEOP = "/api/robots/hexapod/teleop"
DRIVE = {"forward_m_s": 0.05, "ttl_s": 0.4}
LEASE = "/api/robots/hexapod/lease"


def _client(endpoint: str, robot: _api.Robot, **options: object) -> Iterator[TestClient]:
    settings = ServerSettings(
        endpoints=Endpoints(connect=(endpoint,)), viser_port=None, host="0.0.0.0", **options
    )
    with TestClient(create_app(settings)) as test_client:

        def online() -> bool:
            robot.node.on_tick(make_state(seq=int(time.time() * 1000)), [])
            return test_client.app.state.console.directory.latest("hexapod") is not None  # type: ignore[attr-defined]

        wait_for(online, 5.0, "the stand-in robot at the server", poll_s=0.05)
        yield test_client


@pytest.fixture(scope="module")
def guarded(endpoint: str, robot: _api.Robot) -> Iterator[TestClient]:
    yield from _client(endpoint, robot, token="s3cret")


def test_policy_no_token_on_loopback_a_made_up_one_elsewhere() -> None:
    assert AccessPolicy.for_bind("127.0.0.1", None, False).token is None
    assert AccessPolicy.for_bind("::1", None, False).token is None
    made = AccessPolicy.for_bind("0.0.0.0", None, False).token
    assert made is not None and len(made) >= 16
    public = AccessPolicy(token="t", public_view=True)
    assert public.check(None, control=False) is Verdict.OK
    assert public.check(None, control=True) is Verdict.NO_TOKEN
    assert public.check("x", control=True) is Verdict.WRONG_TOKEN
    assert AccessPolicy(token="t").check(None, control=False) is Verdict.NO_TOKEN


def test_commands_need_the_token_then_the_cookie_keeps_it(guarded: TestClient) -> None:
    guarded.cookies.clear()
    refused = guarded.post(TELEOP, json=DRIVE)
    assert refused.status_code == 401 and "access token" in refused.json()["detail"]
    assert guarded.get("/api/robots").status_code == 401  # watching too (no --public-view)
    wrong = guarded.post(TELEOP, json=DRIVE, headers={"Authorization": "Bearer nope"})
    assert wrong.status_code == 403 and "wrong access token" in wrong.json()["detail"]
    assert guarded.get("/").status_code == 200  # the page itself, so that it can ask
    # the URL once: the cookie afterwards
    assert guarded.get("/api/robots?token=s3cret").status_code == 200
    assert guarded.post(TELEOP, json=DRIVE).status_code == 202
    guarded.cookies.clear()
    ok = guarded.post(TELEOP, json=DRIVE, headers={"Authorization": "Bearer s3cret"})
    assert ok.status_code == 202


def test_websocket_without_the_token_is_closed_1008(guarded: TestClient) -> None:
    guarded.cookies.clear()
    with (
        guarded.websocket_connect("/api/robots/hexapod/ws") as ws,
        pytest.raises(WebSocketDisconnect) as closed,
    ):
        ws.receive_text()
    assert closed.value.code == 1008
    with guarded.websocket_connect("/api/robots/hexapod/ws?token=s3cret") as ws:
        assert ws.receive_json()["type"] == "online"  # control: with it, it streams


def test_rate_limit_and_body_limit(guarded: TestClient) -> None:
    headers = {"Authorization": "Bearer s3cret", "X-Client-Id": "flooder"}
    # A command answered without robot-core (a release of a lease nobody holds → 409), fired
    # faster than 10/s: the bucket (10, one second's worth) runs out.
    started = time.monotonic()
    codes = [guarded.delete(LEASE, headers=headers).status_code for _ in range(40)]
    elapsed_s = time.monotonic() - started
    allowed = codes.count(409)
    assert codes.count(429) > 0 and allowed <= 10 + 10 * elapsed_s + 1, (codes, elapsed_s)
    refused = guarded.delete(LEASE, headers=headers)
    if refused.status_code == 429:
        assert "at most 10 per second per client" in refused.json()["detail"]
    other = {"Authorization": "Bearer s3cret", "X-Client-Id": "calm"}
    assert guarded.post(TELEOP, json=DRIVE, headers=other).status_code == 202  # per client
    big = guarded.post(
        "/api/clients",
        content=b"{" + b" " * 20_000 + b"}",
        headers={**other, "content-type": "application/json"},
    )
    assert big.status_code == 413 and "too large" in big.json()["detail"]


def test_rate_limiter_alone() -> None:
    limiter = RateLimiter()
    allowed = [limiter.allow("a", "command", 10.0, 0.0) for _ in range(15)]
    assert allowed.count(True) == 10
    teleop = [limiter.allow("a", "teleop", 50.0, i * 0.001) for i in range(100)]
    assert 50 <= teleop.count(True) <= 55  # 50 burst + 0.1 s x 50/s refill
    assert limiter.allow("a", "command", 10.0, 0.15)  # refilled 1.5
    assert limiter.allow("b", "command", 10.0, 0.0)  # another client has its own bucket
