"""The kiosk view's server side: the operator URL a phone can open, its QR code, the /view
page, and the slow orbit of the follow camera."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from hexapod.server import kiosk
from hexapod.server.follow_camera import follow, orbited
from hexapod.server.kiosk import install_kiosk, operator_url, qr_svg

WEB = Path(__file__).resolve().parents[2] / "web"


def test_the_operator_url_is_one_a_phone_can_reach(monkeypatch: pytest.MonkeyPatch) -> None:
    assert operator_url("192.168.1.20", 8000, "x") == ("http://192.168.1.20:8000/", True)
    # a loopback bind: only this machine; said so
    assert operator_url("127.0.0.1", 8000, "127.0.0.1") == ("http://127.0.0.1:8000/", False)
    # a wildcard bind: this machine's outward address, not 0.0.0.0
    monkeypatch.setattr(kiosk, "outward_address", lambda: "10.1.2.3")
    assert operator_url("0.0.0.0", 8001, "127.0.0.1") == ("http://10.1.2.3:8001/", True)
    monkeypatch.setattr(kiosk, "outward_address", lambda: None)
    url, reachable = operator_url("0.0.0.0", 8001, "127.0.0.1")
    assert url == "http://127.0.0.1:8001/" and not reachable


def test_the_qr_code_encodes_the_url() -> None:
    svg = qr_svg("http://10.1.2.3:8000/")
    assert "<svg" in svg and "path" in svg
    # a different URL is a different code (the control: the picture depends on the text)
    assert qr_svg("http://10.1.2.4:8000/") != svg


def test_view_page_and_kiosk_info_are_served() -> None:
    app = FastAPI()
    install_kiosk(app, WEB, "192.168.7.7", 8123)
    with TestClient(app) as client:
        page = client.get("/view")
        assert page.status_code == 200 and 'src="view.js"' in page.text
        info = client.get("/api/kiosk").json()
        assert info["operator_url"] == "http://192.168.7.7:8123/"
        assert info["reachable_from_lan"] is True
        assert info["qr_svg"] == qr_svg(info["operator_url"])


def test_orbit_turns_the_eye_about_the_robot_keeping_height_and_distance() -> None:
    look = (1.0, 2.0, 0.1)
    eye = (0.0, 2.0, 0.6)
    turned = orbited(eye, look, math.pi / 2)
    assert turned == pytest.approx((1.0, 1.0, 0.6))
    assert math.dist(turned, look) == pytest.approx(math.dist(eye, look))
    assert orbited(eye, look, 0.0) == pytest.approx(eye)
    # the follow camera keeps the turned direction (the orbit survives following)
    new_eye, _ = follow(turned, look, look)
    assert new_eye[1] < look[1] and abs(new_eye[0] - look[0]) < 1e-9
