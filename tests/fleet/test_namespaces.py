"""Across machines, simulated (issue 19, part 3): four network namespaces joined by veth links.

A router in one namespace, two fake-hardware robot-cores in two others and the console
server in a fourth, each a Zenoh client of the router (the deploy/zenoh/*-client.json5 files,
lease 1 s). The test itself reaches the server over a fifth link from the host. Shown: the
console drives each robot (and only that one), both robots' liveliness shows, a robot whose
link goes down is offline in ≤ 2 s and online again when the link comes back, and a router
killed and restarted reconnects everyone without restarting them. Skipped, with the reason,
where namespaces cannot be made (not Linux, not root, no ``ip netns``).
"""

from __future__ import annotations

import math
import signal
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import httpx
import pytest

from hexapod.stack import StackProcess, spawn
from tests.fleet.netns import IP, Link, NamespaceLab, lab_namespaces, why_no_namespaces
from tests.processes import REPO, wait_for

pytestmark = [pytest.mark.processes]

REASON = why_no_namespaces()
ROBOTS = {"a": "robot-a", "b": "robot-b"}
ZENOH_PORT = 7447
TOKEN = "namespace-test-token"
"""Bound off loopback, the server asks every client for a token (docs/api.md, "access")."""
AUTH = {"Authorization": f"Bearer {TOKEN}"}
HTTP_PORT = 8000
OFFLINE_WITHIN_S = 2.0
DEPLOY = REPO / "deploy" / "zenoh"


@dataclass
class Fleet:
    lab: NamespaceLab
    log_dir: Path
    robot_links: dict[str, Link]
    url: str
    processes: dict[str, StackProcess] = field(default_factory=dict)

    def start(self, name: str, ns: str, args: list[str]) -> StackProcess:
        argv = [*self.lab.exec_prefix(ns), sys.executable, *args]
        process = spawn(name, argv, self.log_dir, cwd=REPO, python=IP)
        self.processes[name] = process
        return process

    def start_router(self) -> StackProcess:
        args = ["-m", "robot_core.bus.router", "--zenoh-config", str(DEPLOY / "router.json5")]
        return self.start("router", "r", args)

    def online(self) -> set[str]:
        try:
            body = httpx.get(f"{self.url}/api/robots", timeout=1.0, headers=AUTH).json()
        except httpx.HTTPError:
            return set()
        assert "robots" in body, body
        return {r["robot_id"] for r in body["robots"]}

    def xy(self, robot_id: str) -> tuple[float, float]:
        response = httpx.get(f"{self.url}/api/robots/{robot_id}/state", timeout=1.0, headers=AUTH)
        assert response.status_code == 200, response.text
        pose = response.json()["pose_odom"]
        return (float(pose["x_m"]), float(pose["y_m"]))

    def drive(self, robot_id: str, seconds: float) -> None:
        base = f"{self.url}/api/robots/{robot_id}"
        assert (
            httpx.post(f"{base}/mode", json={"button": "L6"}, timeout=2, headers=AUTH).status_code
            == 202
        )
        time.sleep(0.3)
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            body = {"forward_m_s": 0.1, "sideways_m_s": 0.0, "yaw_rate_rad_s": 0.0, "ttl_s": 0.4}
            assert (
                httpx.post(f"{base}/teleop", json=body, timeout=2, headers=AUTH).status_code == 202
            )
            time.sleep(0.1)
        time.sleep(0.6)  # the robot stops when the commands' ttl ran out


def _has_state(fleet: Fleet, robot_id: str) -> bool:
    return (
        httpx.get(f"{fleet.url}/api/robots/{robot_id}/state", timeout=1.0, headers=AUTH).status_code
        == 200
    )


@pytest.fixture
def fleet(tmp_path: Path) -> Iterator[Fleet]:
    if REASON is not None:
        print(f"namespace test skipped: {REASON}")
        pytest.skip(REASON)
    lab = NamespaceLab()
    processes: dict[str, StackProcess] = {}
    try:
        for name in ("r", "a", "b", "s"):
            lab.add(name)
        links = {name: lab.link("r", name, subnet) for name, subnet in (("a", 1), ("b", 2))}
        to_server = lab.link("r", "s", 3)
        host = lab.link(None, "s", 9)
        fleet = Fleet(lab, tmp_path, links, f"http://{host.addr_b}:{HTTP_PORT}", processes)
        fleet.start_router()
        for name, robot_id in ROBOTS.items():
            router = f"tcp/{links[name].addr_a}:{ZENOH_PORT}"
            fleet.start(f"core-{name}", name, [
                "-m", "robot_core.bus.node", "--hardware", "fake", "--robot-id", robot_id,
                "--zenoh-config", str(DEPLOY / "robot-client.json5"), "--connect", router,
            ])  # fmt: skip
        fleet.start("server", "s", [
            "-m", "hexapod.server", "--host", host.addr_b, "--port", str(HTTP_PORT),
            "--token", TOKEN,
            "--zenoh-config", str(DEPLOY / "console-client.json5"),
            "--connect", f"tcp/{to_server.addr_a}:{ZENOH_PORT}",
        ])  # fmt: skip
        wait_for(lambda: fleet.online() == set(ROBOTS.values()), 60.0, "both robots online",
                 poll_s=0.2)  # fmt: skip
        for robot_id in ROBOTS.values():  # online, and its state reached the console
            wait_for(lambda r=robot_id: _has_state(fleet, r), 10.0, f"{robot_id}'s state")
        yield fleet
    finally:
        for process in processes.values():
            process.stop(signal.SIGTERM, timeout_s=5.0)
        lab.close()
    left = [ns for ns in lab_namespaces() if ns.startswith(lab.prefix)]
    assert not left, f"namespaces left behind: {left}"


def test_router_two_robots_and_the_server_in_four_namespaces(fleet: Fleet) -> None:
    # The console drives each robot; the other one stays where it is.
    for robot_id, other in (("robot-a", "robot-b"), ("robot-b", "robot-a")):
        start, other_start = fleet.xy(robot_id), fleet.xy(other)
        fleet.drive(robot_id, 1.5)
        assert math.dist(fleet.xy(robot_id), start) > 0.05, f"{robot_id} did not walk"
        assert math.dist(fleet.xy(other), other_start) < 0.01, f"{other} moved too"

    # A robot's link goes down: offline in ≤ 2 s (the other stays); back when restored.
    fleet.lab.set_link(fleet.robot_links["a"], up=False)
    down = time.monotonic()
    wait_for(lambda: fleet.online() == {"robot-b"}, OFFLINE_WITHIN_S + 1.0, "robot-a offline",
             poll_s=0.05)  # fmt: skip
    offline_s = time.monotonic() - down
    print(f"link down -> robot-a offline after {offline_s:.2f} s")
    assert offline_s <= OFFLINE_WITHIN_S
    fleet.lab.set_link(fleet.robot_links["a"], up=True)
    up = time.monotonic()
    wait_for(lambda: fleet.online() == set(ROBOTS.values()), 15.0, "robot-a back", poll_s=0.05)
    print(f"link up -> robot-a online after {time.monotonic() - up:.2f} s")

    # The router dies and is restarted: everyone reconnects, nobody else restarted.
    others = {n: p.pid for n, p in fleet.processes.items() if n != "router"}
    assert fleet.processes["router"].stop(signal.SIGTERM, timeout_s=3.0) == 0
    wait_for(lambda: not fleet.online(), 5.0, "both robots offline without the router", poll_s=0.05)
    fleet.start_router()
    restarted = time.monotonic()
    wait_for(lambda: fleet.online() == set(ROBOTS.values()), 30.0, "both robots back", poll_s=0.1)
    print(f"router restarted -> both robots online after {time.monotonic() - restarted:.2f} s")
    assert all(fleet.processes[n].alive() and fleet.processes[n].pid == pid
               for n, pid in others.items())  # fmt: skip
    start = fleet.xy("robot-b")
    fleet.drive("robot-b", 1.0)
    assert math.dist(fleet.xy("robot-b"), start) > 0.03, "robot-b not driven after the restart"
