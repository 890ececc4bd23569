from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
import zenoh

from hexapod.client import Console, Robot
from robot_core.bus.remote import RobotDirectory
from robot_core.bus.session import Endpoints, open_session
from tests.processes import Stack, free_port, running_stack, wait_for


@dataclass
class Bus:
    """The test's own view of the bus.

    ``sniffer`` listens and the server connects to it, so it hears every command the server
    publishes (Zenoh peers do not forward for each other); ``directory`` follows robot-core.
    """

    sniffer: zenoh.Session
    directory: RobotDirectory


@pytest.fixture(scope="module")
def sniffer() -> Iterator[tuple[zenoh.Session, str]]:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    session = open_session(Endpoints(listen=(endpoint,)))
    try:
        yield session, endpoint
    finally:
        session.close()


@pytest.fixture(scope="module")
def stack(
    tmp_path_factory: pytest.TempPathFactory, sniffer: tuple[zenoh.Session, str]
) -> Iterator[Stack]:
    """robot-core (sim) and the server, shared by one test module."""
    with running_stack(tmp_path_factory.mktemp("logs"), also_connect=(sniffer[1],)) as started:
        yield started


@pytest.fixture(scope="module")
def bus(stack: Stack, sniffer: tuple[zenoh.Session, str]) -> Iterator[Bus]:
    session = open_session(Endpoints(connect=(stack.endpoint,)))
    directory = RobotDirectory(session)
    try:
        wait_for(lambda: directory.latest(stack.robot_id), 10.0, "state on the bus")
        yield Bus(sniffer[0], directory)
    finally:
        directory.close()
        session.close()


@pytest.fixture(scope="module")
def client(stack: Stack) -> Iterator[Robot]:
    """The module stack's robot through :mod:`hexapod.client`."""
    with Console(stack.url) as console:
        yield console.robot(stack.robot_id)


@pytest.fixture
def log_dir(tmp_path: Path) -> Path:
    """Where a test's child processes write their logs."""
    return tmp_path
