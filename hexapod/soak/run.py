"""``hexapod soak --minutes N``: a crowd drives a demo while its processes are measured.

Without ``--url`` it starts ``hexapod demo`` itself on free loopback ports, its output in
``OUT/demo-*.log``; with ``--url`` (and ``--log`` for the demo's output) it soaks a demo
that runs. Once a minute it records each process's RSS, open fds and threads, robot-core's
tick p99 (its ``loop stats`` log line), the WebSocket state lag and every error, and writes
``soak.csv``, ``soak.json`` and ``soak.png`` into ``--out``. Exit status 1 on a crash (a part
restarted or gone), an error answer or failure met by the crowd, or an ERROR/traceback in the
log; 2 when it could not start.
"""

from __future__ import annotations

import argparse
import asyncio
import importlib.util
import logging
import shutil
import sys
import time
import urllib.parse
from dataclasses import dataclass, field, replace
from pathlib import Path

import httpx

from hexapod.client.protocol import KEEPALIVE_EXPIRY_S
from hexapod.soak.crowd import Crowd, CrowdOptions, Tally
from hexapod.soak.procstats import (
    ProcessNotFound,
    children,
    find_demo_processes,
    sample,
    sample_all,
)
from hexapod.soak.record import (
    LogReader,
    MinuteRecord,
    ProcessFigures,
    Verdict,
    judge,
    percentile,
    write,
)
from hexapod.stack import StackProcess, free_port, spawn

__all__ = ["run_soak"]

log = logging.getLogger(__name__)

READY_TIMEOUT_S = 120.0
DEMO_STOP_TIMEOUT_S = 15.0
CROWD_STOP_TIMEOUT_S = 30.0
WORKERS = "robot-core workers"
"""robot-core's child processes together (mapping and planning workers, the camera renderer)."""


@dataclass
class _Parts:
    """The demo's processes by name and the pids last seen."""

    http_port: int
    pids: dict[str, int] = field(default_factory=dict)
    launcher: StackProcess | None = None

    def figures(self) -> tuple[dict[str, ProcessFigures], int, list[str]]:
        """Each part's figures now, how many restarted or vanished, and what happened."""
        restarts, messages = 0, []
        try:
            found = find_demo_processes(self.http_port)
        except ProcessNotFound as exc:
            found = {}
            messages.append(str(exc))
        if self.launcher is not None:
            found["launcher"] = self.launcher.pid
        for name, pid in self.pids.items():
            if name != WORKERS and found.get(name) != pid:
                restarts += 1
                now = found.get(name)
                messages.append(f"{name} (pid {pid}) " + (f"is now pid {now}" if now else "gone"))
        figures: dict[str, ProcessFigures] = {}
        for name, pid in found.items():
            try:
                s = sample(pid)
            except ProcessNotFound:
                continue
            figures[name] = ProcessFigures(pid, s.rss_bytes / 1e6, s.open_fds, s.threads)
        core = figures.get("robot-core")
        workers = sample_all(children(core.pid)) if core is not None else None
        if core is not None and workers is not None:
            # Its worker processes together (they may be restarted: not a crash of the demo).
            figures[WORKERS] = ProcessFigures(
                core.pid, workers.rss_bytes / 1e6, workers.open_fds, workers.threads
            )
        self.pids = {name: f.pid for name, f in figures.items()}
        return figures, restarts, messages


def _start_demo(args: argparse.Namespace, out_dir: Path) -> tuple[StackProcess, str]:
    http, viser, zenoh = free_port(), free_port(), free_port()
    demo = spawn(
        "demo",
        ["-m", "hexapod", "demo", "--port", str(http), "--viser-port", str(viser),
         "--zenoh-port", str(zenoh), "--scene", args.scene,
         *(["--robot-id", args.robot_id] if args.robot_id else [])],
        out_dir,
    )  # fmt: skip
    return demo, f"http://127.0.0.1:{http}"


async def _wait_ready(
    url: str, token: str | None, robot_id: str | None, demo: StackProcess | None
) -> str:
    """The robot id once the console answers and shows its state; RuntimeError on timeout."""
    headers = {"Authorization": f"Bearer {token}"} if token else {}
    deadline = time.monotonic() + READY_TIMEOUT_S
    async with httpx.AsyncClient(
        base_url=url,
        headers=headers,
        timeout=2.0,
        limits=httpx.Limits(keepalive_expiry=KEEPALIVE_EXPIRY_S),
    ) as http:
        while time.monotonic() < deadline:
            if demo is not None and not demo.alive():
                raise RuntimeError(f"the demo exited with {demo.popen.returncode}:\n{demo.log()}")
            try:
                info = (await http.get("/api/info")).json()
                rid = robot_id or str(info["default_robot_id"])
                if (await http.get(f"/api/robots/{rid}/state")).status_code == 200:
                    return rid
            except (httpx.HTTPError, ValueError, KeyError):
                pass
            await asyncio.sleep(0.5)
    raise RuntimeError(f"{url}: no robot state within {READY_TIMEOUT_S:.0f} s")


def _record(
    minute: int, started: float, parts: _Parts, tally: Tally, reader: LogReader | None
) -> MinuteRecord:
    taken = tally.take()
    figures, restarts, messages = parts.figures()
    scan = reader.scan() if reader is not None else None
    stats = scan.loop_stats if scan is not None else []
    log_errors = scan.error_lines if scan is not None else []
    lags = taken.ws_lags_s

    def ms(value: float | None) -> float | None:
        return None if value is None else round(1e3 * value, 2)

    return MinuteRecord(
        minute=minute,
        elapsed_s=round(time.monotonic() - started, 1),
        processes=figures,
        tick_p99_ms=ms(max(s.p99_s for s in stats)) if stats else None,
        tick_max_ms=ms(max(s.max_s for s in stats)) if stats else None,
        overruns=sum(s.overruns for s in stats),
        ws_lag_p50_ms=ms(percentile(lags, 0.5)),
        ws_lag_p99_ms=ms(percentile(lags, 0.99)),
        ws_lag_max_ms=ms(max(lags) if lags else None),
        ws_states=taken.ws_states,
        ws_connects=taken.ws_connects,
        requests=taken.requests,
        refused=taken.refused,
        errors=taken.errors,
        reloads=taken.reloads,
        log_errors=len(log_errors),
        restarts=restarts,
        messages=messages + taken.error_messages + log_errors[:20],
    )


async def _soak(args: argparse.Namespace, out_dir: Path) -> int:
    demo: StackProcess | None = None
    url = args.url.rstrip("/") if args.url else None
    log_path = Path(args.log) if args.log else None
    if url is None:
        demo, url = _start_demo(args, out_dir)
        log_path = demo.log_path
        log.info("soak: started hexapod demo at %s (log %s)", url, log_path)
    try:
        try:
            robot_id = await _wait_ready(url, args.token, args.robot_id, demo)
        except RuntimeError as exc:
            log.error("soak: %s", exc)
            return 2
        port = urllib.parse.urlsplit(url).port or 80
        parts = _Parts(port, launcher=demo)
        parts.figures()  # the pids to watch from now on
        if not parts.pids:
            log.error("soak: found none of the demo's processes on this machine")
            return 2
        reader = LogReader(log_path) if log_path is not None else None
        if reader is None:
            log.warning("soak: no --log: no tick p99 and no log errors are recorded")
        tally = Tally()
        crowd = Crowd(
            CrowdOptions(
                base_url=url,
                robot_id=robot_id,
                token=args.token,
                watchers=args.watchers,
                browser=not args.no_browser,
                browser_3d=args.browser_3d,
                chromium=args.chromium,
                seed=args.seed,
                pace=args.pace,
            ),
            tally,
        )
        meta: dict[str, object] = {
            "url": url,
            "robot_id": robot_id,
            "minutes": args.minutes,
            "watchers": args.watchers,
            "browser": not args.no_browser,
            "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "command": " ".join(sys.argv),
        }
        started = time.monotonic()
        crowd_task = asyncio.create_task(crowd.run())
        records: list[MinuteRecord] = []
        total = max(1, round(args.minutes * 60.0 / args.sample_s))
        for minute in range(1, total + 1):
            await asyncio.sleep(max(0.0, started + minute * args.sample_s - time.monotonic()))
            if crowd_task.done():
                log.error("soak: the crowd stopped early: %r", crowd_task.exception())
                break
            record = _record(minute, started, parts, tally, reader)
            records.append(record)
            write(records, judge(records), out_dir, meta)
            _log_minute(record)
            if demo is not None and not demo.alive():
                log.error("soak: the demo exited with %s", demo.popen.returncode)
                break
        crowd.stop()
        try:
            await asyncio.wait_for(crowd_task, CROWD_STOP_TIMEOUT_S)
        except TimeoutError:
            log.error("soak: the crowd did not stop in %.0f s", CROWD_STOP_TIMEOUT_S)
        if demo is not None:
            code = demo.stop(timeout_s=DEMO_STOP_TIMEOUT_S)
            meta["demo_exit_code"] = code
            demo = None
        if tally.errors and records:  # what the crowd met while stopping
            last = records[-1]
            records[-1] = replace(
                last,
                errors=last.errors + tally.errors,
                messages=last.messages + tally.error_messages,
            )
        if reader is not None and records:
            late = reader.scan().error_lines
            if late:
                last = records[-1]
                records[-1] = replace(
                    last, log_errors=last.log_errors + len(late), messages=last.messages + late[:20]
                )
        verdict = judge(records)
        write(records, verdict, out_dir, meta)
        from hexapod.soak.plot import plot

        span_min = records[-1].elapsed_s / 60.0 if records else 0.0
        plot(records, out_dir / "soak.png", f"hexapod soak: {span_min:.0f} min, {url}")
        _print_summary(records, verdict, out_dir)
        return 0 if verdict.passed and records else 1
    finally:
        if demo is not None:
            demo.stop(timeout_s=DEMO_STOP_TIMEOUT_S)


def _log_minute(r: MinuteRecord) -> None:
    rss = ", ".join(f"{n} {f.rss_mb:.0f} MB/{f.open_fds} fds/{f.threads} thr"
                    for n, f in r.processes.items())  # fmt: skip
    log.info(
        "soak minute %d: %s; tick p99 %s ms; ws lag p99 %s ms (%d states); %d requests, "
        "%d refused, %d errors, %d log errors, %d restarts",
        r.minute, rss, r.tick_p99_ms, r.ws_lag_p99_ms, r.ws_states, r.requests, r.refused,
        r.errors, r.log_errors, r.restarts,
    )  # fmt: skip
    for message in r.messages:
        log.warning("soak minute %d: %s", r.minute, message)


def _print_summary(records: list[MinuteRecord], verdict: Verdict, out_dir: Path) -> None:
    print(f"soak: {len(records)} records; results in {out_dir}/soak.{{csv,json,png}}")
    print(f"  crashes/restarts: {verdict.crashes}")
    print(f"  errors met by the crowd: {verdict.errors}")
    print(f"  errors in the logs: {verdict.log_errors}")
    for name, growth in verdict.rss_growth.items():
        print(f"  RSS growth of {name} after minute 10: "
              + ("n/a" if growth is None else f"{100 * growth:+.1f} %"))  # fmt: skip
    print(f"  tick p99 first/last minute: {verdict.tick_p99_first_ms} / "
          f"{verdict.tick_p99_last_ms} ms")  # fmt: skip
    print(f"  {'PASSED' if verdict.passed else 'FAILED'}")


def run_soak(args: argparse.Namespace) -> int:
    if args.minutes <= 0 or args.sample_s <= 0:
        print("--minutes and --sample-s must be positive", file=sys.stderr)
        return 2
    if args.log and not args.url:
        print("--log goes with --url (a demo the soak starts logs to --out)", file=sys.stderr)
        return 2
    if not args.no_browser:
        if importlib.util.find_spec("playwright") is None:
            print("the page reloads need playwright (pip install 'hexapod-console[soak]'), "
                  "or pass --no-browser", file=sys.stderr)  # fmt: skip
            return 2
        if shutil.which(args.chromium) is None:
            print(f"no Chromium at {args.chromium} (--chromium PATH, or --no-browser)",
                  file=sys.stderr)  # fmt: skip
            return 2
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    logging.getLogger("httpx").setLevel(logging.WARNING)  # not a line per crowd request
    return asyncio.run(_soak(args, out_dir))
