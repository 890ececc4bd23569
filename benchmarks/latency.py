"""Latency on loopback: REST teleop → first joint-target change, and publish → WebSocket.

Starts robot-core (sim) and the server as real processes on free loopback ports, then:

1. From standstill, POSTs a teleop command and waits for the first RobotState whose joint
   targets differ from the standing ones; latency = that state's publish wall time − the
   time just before the POST (includes HTTP, validation, Zenoh, the wait for the next 25 ms
   tick, and the tick itself). Then stops and waits for the robot to settle.
2. Reads the state WebSocket and measures receive time − robot-core's publish wall time.

Both sides run on one machine, so their wall clocks agree. The processes are managed by
:mod:`hexapod.stack` (shipped), so this runs from an installed wheel. The WebSocket half needs
the ``websockets`` client (a dependency of viser, so normally present); without it that half
says so and is skipped. Usage: ``python -m benchmarks.latency [--samples 30] [--hardware sim]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import logging
import statistics
import sys
import tempfile
import time
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any

from benchmarks.load import busy_core
from hexapod.stack import Stack, StackOptions, running_stack, wait_for
from robot_core.bus.remote import RobotDirectory
from robot_core.bus.session import Endpoints, open_session

try:
    import websockets
except ModuleNotFoundError:  # a test-only peer when viser does not bring it
    websockets = None

log = logging.getLogger("latency")


def _summary(name: str, values_s: list[float]) -> str:
    s = _stats(values_s)
    return (
        f"{name}: n={int(s['n'])} median {s['median_ms']:.1f} ms, "
        f"p95 {s['p95_ms']:.1f} ms, max {s['max_ms']:.1f} ms"
    )


def rest_to_joint_targets(stack: Stack, samples: int) -> list[float]:
    session = open_session(Endpoints(connect=(stack.endpoint,)))
    directory = RobotDirectory(session)
    results: list[float] = []
    try:
        wait_for(lambda: directory.latest(stack.robot_id), 10.0, "state")

        def settled() -> tuple[float, ...] | None:
            first = directory.latest(stack.robot_id)
            time.sleep(0.15)
            second = directory.latest(stack.robot_id)
            if (
                first
                and second
                and second.state.seq > first.state.seq + 3
                and first.state.joint_targets_rad == second.state.joint_targets_rad
            ):
                return second.state.joint_targets_rad
            return None

        for _ in range(samples):
            _teleop(stack, {"forward_m_s": 0.0, "ttl_s": 0.2})
            baseline = wait_for(settled, 20.0, "the robot to stand still", poll_s=0.0)
            t0 = time.time()
            _teleop(stack, {"forward_m_s": 0.12, "ttl_s": 0.3})

            def changed(t0: float = t0, baseline: tuple[float, ...] = baseline) -> float | None:
                sample = directory.latest(stack.robot_id)
                stamp = sample.published_wall_s if sample else None
                if sample and stamp and stamp > t0 and sample.state.joint_targets_rad != baseline:
                    return stamp
                return None

            results.append(wait_for(changed, 5.0, "joint targets to change", poll_s=0.001) - t0)
    finally:
        directory.close()
        session.close()
    return results


def _teleop(stack: Stack, body: dict[str, float]) -> None:
    status, payload = stack.request("POST", f"/api/robots/{stack.robot_id}/teleop", body)
    if status != 202:
        raise RuntimeError(f"teleop refused with {status}: {payload}")


async def publish_to_websocket(stack: Stack, count: int) -> list[float]:
    assert websockets is not None
    results: list[float] = []
    async with websockets.connect(
        f"ws://127.0.0.1:{stack.ports.http}/api/robots/{stack.robot_id}/ws"
    ) as ws:
        while len(results) < count:
            frame = json.loads(await ws.recv())
            if frame["type"] == "state" and frame["published_s"]:
                results.append(time.time() - frame["published_s"])
    return results


def _stats(values_s: list[float]) -> dict[str, float]:
    ms = sorted(v * 1e3 for v in values_s)
    p95 = ms[min(len(ms) - 1, round(0.95 * (len(ms) - 1)))] if ms else float("nan")
    return {
        "n": float(len(ms)),
        "median_ms": round(statistics.median(ms), 2) if ms else float("nan"),
        "p95_ms": round(p95, 2),
        "max_ms": round(ms[-1], 2) if ms else float("nan"),
    }


def run(quick: bool = False) -> dict[str, Any]:
    """Both latencies (median, p95) for ``hexapod bench``, idle and with one core loaded by a
    busy process (``benchmarks.load``); targets: REST → joint target p95 ≤ 30 ms, publish →
    WebSocket p95 ≤ 50 ms."""
    logging.getLogger("httpx").setLevel(logging.WARNING)
    results: dict[str, Any] = {}
    for loaded in (False, True):
        suffix = "_loaded" if loaded else "_idle"
        with _stack("sim") as stack, busy_core(loaded, max_s=600.0):
            rest = rest_to_joint_targets(stack, 15 if quick else 30)
            ws = _websocket(stack, 200 if quick else 400)
        results["rest_teleop_to_joint_target" + suffix] = _stats(rest)
        results["publish_to_websocket" + suffix] = _stats(ws) if ws is not None else NO_WEBSOCKETS
    results["target_rest_p95_ms"] = 30.0
    results["target_websocket_p95_ms"] = 50.0
    return results


NO_WEBSOCKETS = "skipped: needs the websockets client (pip install websockets)"


def _stack(hardware: str) -> AbstractContextManager[Stack]:
    log_dir = Path(tempfile.mkdtemp(prefix="latency-"))
    return running_stack(log_dir, StackOptions(hardware=hardware))


def _websocket(stack: Stack, count: int) -> list[float] | None:
    if websockets is None:
        log.warning("publish -> WebSocket %s", NO_WEBSOCKETS)
        return None
    return asyncio.run(publish_to_websocket(stack, count))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--samples", type=int, default=30)
    parser.add_argument("--hardware", default="sim")
    parser.add_argument("--load", action="store_true", help="load one core with a busy process")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    with _stack(args.hardware) as stack, busy_core(args.load, max_s=600.0):
        rest = rest_to_joint_targets(stack, args.samples)
        ws = _websocket(stack, 400)
    log.info(_summary("REST teleop -> first joint-target change", rest))
    if ws is not None:
        log.info(_summary("robot-core publish -> WebSocket receive", ws))
    return 0


if __name__ == "__main__":
    sys.exit(main())
