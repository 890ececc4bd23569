"""Two Zenoh peers on a free loopback port: robot_session listens, console_session connects."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
import zenoh

from robot_core.bus.session import Endpoints, open_session
from tests.processes import free_port


@pytest.fixture
def endpoint() -> str:
    return f"tcp/127.0.0.1:{free_port()}"


@pytest.fixture
def robot_session(endpoint: str) -> Iterator[zenoh.Session]:
    session = open_session(Endpoints(listen=(endpoint,)))
    try:
        yield session
    finally:
        session.close()


@pytest.fixture
def console_session(endpoint: str, robot_session: zenoh.Session) -> Iterator[zenoh.Session]:
    session = open_session(Endpoints(connect=(endpoint,)))
    try:
        yield session
    finally:
        session.close()
