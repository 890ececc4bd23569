"""The 3D view behind the access token: with a token, Viser listens on loopback only and the
page embeds it through the server's relay, which needs the token like every /api/ read; a
WebSocket without it is closed with 1008. Real Viser server, real relay."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import viser
from fastapi.testclient import TestClient
from starlette.websockets import WebSocketDisconnect

from hexapod.server.app import ServerSettings, create_app
from hexapod.server.view3d_proxy import CLIENT_PATH
from hexapod.stack import free_port
from robot_core.bus.session import Endpoints
from tests.server import test_api as _api

endpoint = _api.endpoint
SUBPROTOCOL = f"viser-v{viser.__version__}"
RELAY_WS = CLIENT_PATH.rstrip("/")


def _app(endpoint: str, **options: object) -> Iterator[TestClient]:
    settings = ServerSettings(
        endpoints=Endpoints(connect=(endpoint,)), viser_port=free_port(), **options
    )
    with TestClient(create_app(settings)) as test_client:
        yield test_client


@pytest.fixture(scope="module")
def guarded(endpoint: str) -> Iterator[TestClient]:
    yield from _app(endpoint, host="0.0.0.0", token="s3cret")


def test_behind_a_token_the_3d_view_is_relayed_and_viser_listens_on_loopback_only(
    guarded: TestClient,
) -> None:
    info = guarded.get("/api/info?token=s3cret").json()
    assert info["viser_path"] == CLIENT_PATH
    view = guarded.app.state.view  # type: ignore[attr-defined]
    assert view.server.get_host() == "127.0.0.1"


def test_the_relayed_page_needs_the_token(guarded: TestClient) -> None:
    guarded.cookies.clear()
    refused = guarded.get(CLIENT_PATH)
    assert refused.status_code == 401 and "access token" in refused.json()["detail"]
    page = guarded.get(f"{CLIENT_PATH}?token=s3cret")
    assert page.status_code == 200 and "<html" in page.text.lower()


def test_the_relayed_websocket_without_the_token_is_closed_1008(guarded: TestClient) -> None:
    guarded.cookies.clear()
    with (
        guarded.websocket_connect(RELAY_WS, subprotocols=[SUBPROTOCOL]) as ws,
        pytest.raises(WebSocketDisconnect) as closed,
    ):
        ws.receive_bytes()
    assert closed.value.code == 1008


def test_the_relayed_websocket_with_the_token_speaks_viser(guarded: TestClient) -> None:
    with guarded.websocket_connect(f"{RELAY_WS}?token=s3cret", subprotocols=[SUBPROTOCOL]) as ws:
        assert ws.accepted_subprotocol == SUBPROTOCOL
        first = ws.receive_bytes()  # Viser's opening messages (msgpack), relayed as they are
        assert len(first) > 0


def test_without_a_token_the_page_embeds_viser_on_its_own_port(endpoint: str) -> None:
    """Control: on a loopback bind with no token nothing is relayed."""
    for client in _app(endpoint):
        info = client.get("/api/info").json()
        assert info["viser_path"] is None and info["viser_port"]
