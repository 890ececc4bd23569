"""Latency on loopback: REST teleop → first joint-target change, and publish → WebSocket.

Starts robot-core (sim) and the server as real processes on free loopback ports, then:

1. From standstill, POSTs a teleop command and waits for the first RobotState whose joint
   targets differ from the standing ones; latency = that state's publish wall time − the
   time just before the POST (includes HTTP, validation, Zenoh, the wait for the next 25 ms
   tick, and the tick itself). Then stops and waits for the robot to settle. robot-core's
   command trace splits it (``breakdown``), and gives REST → the joint targets' hand-over
   to the hardware: the part that is the console's and robot-core's, without the hardware's
   own step after it (in the sim: physics, and on one tick in four the depth camera's
   rendering, ≈ 25 ms on this machine; issue 12 asks for the simulator's cost apart).
2. Reads the state WebSocket and measures receive time − robot-core's publish wall time.

Both sides run on one machine, so their wall clocks agree. The processes are managed by
:mod:`hexapod.stack` (shipped), so this runs from an installed wheel. The WebSocket half needs
the ``websockets`` client (a dependency of viser, so normally present); without it that half
says so and is skipped.
Usage: ``python -m hexapod.benchmarks.latency [--samples 30] [--hardware sim]
[--sim-camera process|thread] [--load]``.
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
from collections import deque
from contextlib import AbstractContextManager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hexapod.benchmarks.load import busy_core
from hexapod.stack import Stack, StackOptions, running_stack, wait_for
from robot_core.bus.remote import RobotDirectory, StateSample
from robot_core.bus.session import Endpoints, open_session
from robot_core.options import SIM_CAMERA_MODES
from robot_core.runtime.command_timing import CommandTiming, read_timings

try:
    import websockets
except ModuleNotFoundError:  # a test-only peer when viser does not bring it
    websockets = None  # type: ignore[assignment]

log = logging.getLogger("latency")


def _summary(name: str, values_s: list[float]) -> str:
    s = _stats(values_s)
    return (
        f"{name}: n={int(s['n'])} median {s['median_ms']:.1f} ms, "
        f"p95 {s['p95_ms']:.1f} ms, max {s['max_ms']:.1f} ms"
    )


@dataclass(frozen=True)
class TeleopSample:
    """One REST teleop → first changed joint target measurement (wall clock, seconds)."""

    sent_wall_s: float
    """Just before the POST."""
    command_seq: int
    """The command's seq (from the 202 answer), to find robot-core's timing of it."""
    changed_wall_s: float
    """robot-core's publish stamp of the first state with changed joint targets."""
    changed_state_seq: int

    @property
    def latency_s(self) -> float:
        return self.changed_wall_s - self.sent_wall_s


def rest_to_joint_targets(stack: Stack, samples: int) -> list[TeleopSample]:
    session = open_session(Endpoints(connect=(stack.endpoint,)))
    directory = RobotDirectory(session)
    results: list[TeleopSample] = []
    # Every state as it arrives (on the Zenoh thread): polling ``latest`` alone would see a
    # later state whenever this process is not scheduled for a while (a loaded machine) and
    # count that state's stamp instead of the first changed one's.
    seen: deque[StateSample] = deque(maxlen=400)

    def keep(robot_id: str, what: str) -> None:
        sample = directory.latest(robot_id) if what == "state" else None
        if sample is not None:
            seen.append(sample)

    directory.add_listener(keep)
    try:
        wait_for(lambda: directory.latest(stack.robot_id), 10.0, "state")

        def settled() -> tuple[float, ...] | None:
            """The joint targets, once 4 ticks in a row left them unchanged (a loaded machine
            may tick far below 40 Hz: wait for the ticks, not for a fixed time)."""
            first = directory.latest(stack.robot_id)
            if first is None:
                return None
            seq = first.state.seq
            second = wait_for(lambda: _later(directory, stack.robot_id, seq + 3), 5.0, "4 ticks")
            if first.state.joint_targets_rad == second.state.joint_targets_rad:
                return second.state.joint_targets_rad
            return None

        for _ in range(samples):
            _teleop(stack, {"forward_m_s": 0.0, "ttl_s": 0.2})
            baseline = wait_for(settled, 20.0, "the robot to stand still", poll_s=0.0)
            t0 = time.time()
            seq = _teleop(stack, {"forward_m_s": 0.12, "ttl_s": 0.3})

            def changed(
                t0: float = t0, baseline: tuple[float, ...] = baseline
            ) -> tuple[float, int] | None:
                for sample in list(seen):
                    stamp = sample.published_wall_s
                    if stamp and stamp > t0 and sample.state.joint_targets_rad != baseline:
                        return stamp, sample.state.seq
                return None

            stamp, state_seq = wait_for(changed, 5.0, "joint targets to change", poll_s=0.001)
            results.append(TeleopSample(t0, seq, stamp, state_seq))
    finally:
        directory.close()
        session.close()
    return results


def _later(directory: RobotDirectory, robot_id: str, after_seq: int) -> StateSample | None:
    sample = directory.latest(robot_id)
    return sample if sample is not None and sample.state.seq > after_seq else None


def _teleop(stack: Stack, body: dict[str, float]) -> int:
    """POST a teleop command; its seq."""
    status, payload = stack.request("POST", f"/api/robots/{stack.robot_id}/teleop", body)
    if status != 202:
        raise RuntimeError(f"teleop refused with {status}: {payload}")
    return int(payload["command"]["seq"])


def breakdown(samples: list[TeleopSample], timings: list[CommandTiming]) -> dict[str, Any]:
    """Where each sample's time went, from robot-core's command timings (joined by seq):
    HTTP + server + Zenoh up to robot-core's enqueue, the wait for the tick that applied it,
    that tick (mode, gait, IK, the hardware step) split at the targets' hand-over to the
    hardware, its end to the publish of the first changed state; REST → the hand-over (the
    command's effect leaving robot-core, the simulator's step not in it); and how many ticks
    after the applying one the targets changed."""
    by_seq = {t.seq: t for t in timings if t.command == "TeleopCommand"}
    parts: dict[str, list[float]] = {"rest_to_targets_sent": [], "to_robot_core": []}
    parts |= {"wait_for_tick": [], "tick": [], "tick_to_targets_sent": []}
    parts |= {"hardware_step": [], "tick_end_to_changed_state_published": []}
    later: list[int] = []
    for sample in samples:
        t = by_seq.get(sample.command_seq)
        if t is None:
            continue
        parts["rest_to_targets_sent"].append(t.targets_sent_wall_s - sample.sent_wall_s)
        parts["to_robot_core"].append(t.received_wall_s - sample.sent_wall_s)
        parts["wait_for_tick"].append(t.wait_s)
        parts["tick"].append(t.tick_s)
        parts["tick_to_targets_sent"].append(t.to_targets_s)
        parts["hardware_step"].append(t.hardware_step_s)
        parts["tick_end_to_changed_state_published"].append(
            sample.changed_wall_s - t.tick_done_wall_s
        )
        later.append(sample.changed_state_seq - t.state_seq)
    out: dict[str, Any] = {name: _stats(values) for name, values in parts.items()}
    out["joined"] = len(later)
    out["changed_in_the_applying_tick"] = sum(1 for n in later if n == 0)
    out["changed_ticks_later_max"] = max(later, default=0)
    return out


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
    busy process (``benchmarks.load``); targets: REST → joint target p95 ≤ 30 ms (at the
    hand-over to the hardware, ``rest_teleop_breakdown_*.rest_to_targets_sent``; the published
    state adds the sim's step), publish → WebSocket p95 ≤ 50 ms."""
    logging.getLogger("httpx").setLevel(logging.WARNING)
    results: dict[str, Any] = {}
    for loaded in (False, True):
        suffix = "_loaded" if loaded else "_idle"
        trace = _trace_path()
        with _stack("sim", trace) as stack, busy_core(loaded, max_s=600.0):
            rest = rest_to_joint_targets(stack, 15 if quick else 30)
            ws = _websocket(stack, 200 if quick else 400)
        results["rest_teleop_to_joint_target" + suffix] = _stats([r.latency_s for r in rest])
        results["rest_teleop_breakdown" + suffix] = _breakdown(rest, trace)
        results["publish_to_websocket" + suffix] = _stats(ws) if ws is not None else NO_WEBSOCKETS
    results["target_rest_p95_ms"] = 30.0
    results["target_websocket_p95_ms"] = 50.0
    return results


NO_WEBSOCKETS = "skipped: needs the websockets client (pip install websockets)"


def _trace_path() -> Path:
    return Path(tempfile.mkdtemp(prefix="latency-trace-")) / "commands.jsonl"


def _breakdown(samples: list[TeleopSample], trace: Path) -> dict[str, Any] | str:
    """The breakdown from robot-core's trace (written when the stack stopped)."""
    if not trace.is_file():
        return f"no command trace: robot-core did not write {trace}"
    return breakdown(samples, read_timings(trace))


def _stack(
    hardware: str, trace: Path | None = None, sim_camera: str | None = None
) -> AbstractContextManager[Stack]:
    log_dir = Path(tempfile.mkdtemp(prefix="latency-"))
    options = StackOptions(hardware=hardware, trace_commands=trace, sim_camera=sim_camera)
    return running_stack(log_dir, options)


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
    parser.add_argument(
        "--sim-camera",
        choices=SIM_CAMERA_MODES,
        default=None,
        help="where the sim renders its camera (default: robot-core's, process)",
    )
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    trace = _trace_path()
    stack_cm = _stack(args.hardware, trace, args.sim_camera)
    with stack_cm as stack, busy_core(args.load, max_s=600.0):
        rest = rest_to_joint_targets(stack, args.samples)
        ws = _websocket(stack, 400)
    log.info(_summary("REST teleop -> state with the changed joint targets published",
                      [r.latency_s for r in rest]))  # fmt: skip
    parts = _breakdown(rest, trace)
    if isinstance(parts, str):
        log.warning("%s", parts)
    else:
        for name, value in parts.items():
            if isinstance(value, dict):
                log.info(
                    "  %s: median %.1f ms, p95 %.1f ms, max %.1f ms",
                    name,
                    value["median_ms"],
                    value["p95_ms"],
                    value["max_ms"],
                )
            else:
                log.info("  %s: %s", name, value)
    if ws is not None:
        log.info(_summary("robot-core publish -> WebSocket receive", ws))
    return 0


if __name__ == "__main__":
    sys.exit(main())
