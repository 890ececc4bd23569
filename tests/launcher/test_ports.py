"""hexapod.ports: free-port probes, the holder of a port from /proc, the demo's port choice."""

from __future__ import annotations

import os
import socket
from collections.abc import Iterator

import pytest

from hexapod.ports import (
    PortError,
    PortInUse,
    PortRequest,
    choose_ports,
    listening_inodes,
    port_free,
    port_holder,
)
from hexapod.stack import free_port

# Two sockets of a real /proc/net/tcp: one listening on 127.0.0.1:8000 (0x1F40, state 0A),
# one established connection from port 8000 (state 01).
PROC_NET_TCP = """\
  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode
   0: 0100007F:1F40 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 4242 1
   1: 0100007F:1F40 0100007F:D2A4 01 00000000:00000000 00:00000000 00000000     0        0 4343 1
"""


@pytest.fixture
def held() -> Iterator[int]:
    """A port this test process listens on."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        yield int(sock.getsockname()[1])


def test_listening_inodes_takes_only_listening_sockets_on_the_port() -> None:
    assert listening_inodes(PROC_NET_TCP, 8000) == {4242}
    assert listening_inodes(PROC_NET_TCP, 8001) == set()


def test_a_held_port_is_busy_and_its_holder_is_this_process(held: int) -> None:
    assert not port_free(held)
    holder = port_holder(held)
    assert holder is not None and holder.pid == os.getpid()
    assert "python" in holder.command


def test_a_free_port_is_free_and_has_no_holder() -> None:
    port = free_port()
    assert port_free(port)
    assert port_holder(port) is None


def test_a_busy_port_given_by_the_user_is_an_error_naming_port_holder_and_option(held: int) -> None:
    with pytest.raises(PortInUse) as caught:
        choose_ports([PortRequest("--viser-port", "3D view", held, explicit=True)])
    message = str(caught.value)
    assert f"port {held}" in message and "--viser-port" in message
    assert f"pid {os.getpid()}" in message


def test_a_busy_default_moves_to_the_next_free_port(held: int) -> None:
    (chosen,) = choose_ports([PortRequest("--port", "HTTP", held, explicit=False)])
    assert chosen > held and port_free(chosen)
    # Control: a free default is kept as it is.
    free = free_port()
    assert choose_ports([PortRequest("--port", "HTTP", free, explicit=False)]) == [free]


def test_two_requests_never_get_the_same_port() -> None:
    port = free_port()
    first, second = choose_ports(
        [PortRequest("--port", "HTTP", port, False), PortRequest("--viser-port", "3D", port, False)]
    )
    assert first == port and second != port
    with pytest.raises(PortInUse, match="--zenoh-port"):
        choose_ports(
            [
                PortRequest("--port", "HTTP", port, True),
                PortRequest("--zenoh-port", "Z", port, True),
            ]
        )


def test_an_address_that_is_not_ours_is_a_port_error_not_a_traceback() -> None:
    with pytest.raises(PortError, match=r"cannot listen on 192\.0\.2\.1:\d+ \(HTTP\)"):
        choose_ports([PortRequest("--port", "HTTP", free_port(), False, host="192.0.2.1")])
