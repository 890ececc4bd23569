"""Fleet scale: N fake-hardware robot-cores through one router to one console server.

For each N (default 1, 5, 10, 20) this starts ``python -m robot_core.bus.router``, N
robot-cores (``--hardware fake``, 40 Hz state, Zenoh clients of the router) and the server
(a client too, with its 3D view), all on loopback, then opens one state WebSocket per robot
(acknowledging every 5 states like the web page) and for a window of seconds records

* state → WebSocket latency: receive wall time − robot-core's publish wall time (the state
  sample's attachment; one machine, one clock), p50 / p95 / max over every robot's states;
* states per second per robot received by the WebSocket clients (40 = none dropped);
* CPU of the server and of the router, in % of one core (``/proc/<pid>/stat`` over the
  window), of all robot-cores together and of the benchmark's own WebSocket clients;
* the machine's 1-minute load average at the end (other work on a shared machine shows
  here: the latencies are only comparable between rows of similar load).

Everything runs on this machine, so at large N the robot-cores' own CPU competes with the
server and the router (on the 2-core CI machine that is what limits). Usage:
``python -m hexapod.benchmarks.fleet [--robots 1 5 10 20] [--window-s 8]`` or
``hexapod bench --only fleet`` (``--quick``: N = 1, 5 and a 4 s window).
"""

from __future__ import annotations

import argparse
import asyncio
import json
import logging
import os
import signal
import statistics
import sys
import tempfile
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hexapod.stack import StackProcess, free_port, spawn, wait_for

try:
    import websockets
except ModuleNotFoundError:  # a test-only peer when viser does not bring it
    websockets = None  # type: ignore[assignment]

log = logging.getLogger("fleet-bench")

TARGET = "goal: p95 ≤ 50 ms at N = 10"
CLK_TCK = os.sysconf("SC_CLK_TCK")
START_TIMEOUT_S = 180.0
ACK_EVERY = 5


def cpu_s(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far (s)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def _get_json(url: str) -> Any:
    try:
        with urllib.request.urlopen(url, timeout=1.0) as response:
            return json.loads(response.read())
    except (urllib.error.URLError, OSError, ValueError):
        return None


@dataclass
class Fleet:
    router: StackProcess
    cores: list[StackProcess]
    server: StackProcess
    http_port: int
    robot_ids: list[str]

    def all(self) -> list[StackProcess]:
        return [self.server, *self.cores, self.router]

    def stop(self) -> None:
        for process in self.all():
            process.stop(signal.SIGTERM, timeout_s=5.0)


def start_fleet(count: int, log_dir: Path) -> Fleet:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    client = ["--mode", "client", "--connect", endpoint]
    router = spawn("router", ["-m", "robot_core.bus.router", "--listen", endpoint], log_dir)
    ids = [f"fleet-{i}" for i in range(1, count + 1)]
    core_args = ["-m", "robot_core.bus.node", "--hardware", "fake", *client]
    cores = [spawn(robot_id, [*core_args, "--robot-id", robot_id], log_dir) for robot_id in ids]
    http = free_port()
    server_args = [
        "-m",
        "hexapod.server",
        *client,
        "--port",
        str(http),
        "--viser-port",
        str(free_port()),
    ]
    server = spawn("server", server_args, log_dir)
    fleet = Fleet(router, cores, server, http, ids)
    try:

        def all_online() -> bool:
            for process in fleet.all():
                if not process.alive():
                    raise RuntimeError(f"{process.name} died:\n{process.log()[-2000:]}")
            body = _get_json(f"http://127.0.0.1:{http}/api/robots")
            return body is not None and len(body["robots"]) == count

        wait_for(all_online, START_TIMEOUT_S, f"{count} robots online", poll_s=0.5)
    except BaseException:
        fleet.stop()
        raise
    return fleet


async def _watch(url: str, until: float, ages: list[float]) -> int:
    assert websockets is not None
    received = 0
    async with websockets.connect(url, max_queue=None) as ws:
        while time.time() < until:
            try:
                raw = await asyncio.wait_for(ws.recv(), timeout=max(0.01, until - time.time()))
            except TimeoutError:
                break
            now = time.time()
            frame = json.loads(raw)
            if frame.get("type") != "state":
                continue
            received += 1
            if frame.get("published_s"):
                ages.append(now - frame["published_s"])
            if received % ACK_EVERY == 0:
                await ws.send(json.dumps({"type": "ack", "n": received}))
    return received


async def _measure_ws(fleet: Fleet, window_s: float) -> tuple[list[float], list[int]]:
    ages: list[float] = []
    until = time.time() + window_s
    base = f"ws://127.0.0.1:{fleet.http_port}/api/robots"
    counts = await asyncio.gather(
        *(_watch(f"{base}/{robot_id}/ws", until, ages) for robot_id in fleet.robot_ids)
    )
    return ages, list(counts)


def _pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def measure(count: int, window_s: float, log_dir: Path) -> dict[str, float]:
    """One row of the table: N = ``count`` robots measured over ``window_s``."""
    fleet = start_fleet(count, log_dir)
    try:
        time.sleep(2.0)  # let start-up CPU settle
        before = {p.name: cpu_s(p.pid) for p in fleet.all()}
        started, client_started = time.monotonic(), time.process_time()
        ages, counts = asyncio.run(_measure_ws(fleet, window_s))
        elapsed = time.monotonic() - started
        client_s = time.process_time() - client_started
        used = {p.name: cpu_s(p.pid) - before[p.name] for p in fleet.all()}
    finally:
        fleet.stop()
    ms = [1e3 * a for a in ages]
    cores_s = sum(v for k, v in used.items() if k not in ("server", "router"))
    return {
        "robots": count,
        "states": len(ms),
        "p50_ms": round(statistics.median(ms), 1) if ms else float("nan"),
        "p95_ms": round(_pct(ms, 0.95), 1) if ms else float("nan"),
        "max_ms": round(max(ms), 1) if ms else float("nan"),
        "states_per_s_per_robot": round(sum(counts) / count / elapsed, 1),
        "server_cpu_pct": round(100 * used["server"] / elapsed, 1),
        "router_cpu_pct": round(100 * used["router"] / elapsed, 1),
        "cores_cpu_pct": round(100 * cores_s / elapsed, 1),
        "client_cpu_pct": round(100 * client_s / elapsed, 1),
        "load_1min": round(os.getloadavg()[0], 1),
    }


COLUMNS = (
    ("robots", "N"), ("p50_ms", "p50 ms"), ("p95_ms", "p95 ms"), ("max_ms", "max ms"),
    ("states_per_s_per_robot", "states/s/robot"), ("server_cpu_pct", "server CPU %"),
    ("router_cpu_pct", "router CPU %"), ("cores_cpu_pct", "all robot-cores CPU %"),
    ("client_cpu_pct", "WS client CPU %"), ("load_1min", "machine load (1 min)"),
)  # fmt: skip


def table(rows: list[dict[str, float]]) -> str:
    """The rows as a Markdown table."""
    lines = ["| " + " | ".join(title for _, title in COLUMNS) + " |"]
    lines.append("|" + "---|" * len(COLUMNS))
    for row in rows:
        lines.append("| " + " | ".join(f"{row[key]:g}" for key, _ in COLUMNS) + " |")
    return "\n".join(lines)


def run_table(counts: list[int], window_s: float) -> list[dict[str, float]]:
    if websockets is None:
        raise RuntimeError(
            "the fleet benchmark needs the websockets client (pip install websockets)"
        )
    rows = []
    with tempfile.TemporaryDirectory(prefix="fleet-bench-") as tmp:
        for count in counts:
            rows.append(measure(count, window_s, Path(tmp)))
            log.info("N=%d: %s", count, rows[-1])
    return rows


def run(quick: bool = False) -> dict[str, Any]:
    """``hexapod bench --only fleet``."""
    counts, window_s = ([1, 5], 4.0) if quick else ([1, 5, 10, 20], 8.0)
    rows = run_table(counts, window_s)
    result: dict[str, Any] = {"target": TARGET}
    for row in rows:
        result[f"N={int(row['robots'])}"] = (
            f"p50 {row['p50_ms']} ms, p95 {row['p95_ms']} ms, "
            f"{row['states_per_s_per_robot']} states/s/robot, server {row['server_cpu_pct']}% "
            f"router {row['router_cpu_pct']}% robot-cores {row['cores_cpu_pct']}% CPU"
        )
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hexapod.benchmarks.fleet", description=__doc__)
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 5, 10, 20], metavar="N")
    parser.add_argument("--window-s", type=float, default=8.0)
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    rows = run_table(args.robots, args.window_s)
    print(table(rows))
    print(TARGET)
    return 0


if __name__ == "__main__":
    sys.exit(main())
