"""The soak's per-minute records, the log reader, the verdict and the CSV/JSON files.

Pure of time and I/O except :class:`LogReader` (reads a growing file) and :func:`write`.
"""

from __future__ import annotations

import csv
import json
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path

from robot_core.runtime.loop_stats import LoopStats, parse_line

__all__ = [
    "LogReader",
    "LogScan",
    "MinuteRecord",
    "ProcessFigures",
    "Verdict",
    "judge",
    "percentile",
    "write",
]

ERROR_LINE = re.compile(r"\b(ERROR|CRITICAL)\b|Traceback \(most recent call last\)")
"""A log line that is an unhandled error: a logged ERROR/CRITICAL or a traceback."""
ERRORS_KEPT = 20
RSS_GROWTH_GOAL = 0.05
"""Issue 15's goal: resident memory grows at most 5 % after the first minutes."""
SETTLE_MINUTES = 10
"""Minutes the processes may take to reach their working size (caches, JIT of numpy paths)."""


def percentile(values: list[float], q: float) -> float | None:
    if not values:
        return None
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


@dataclass(frozen=True)
class LogScan:
    """What new lines of the demo's log held."""

    error_lines: list[str]
    loop_stats: list[LoopStats]


@dataclass
class LogReader:
    """Reads what was appended to a log file since the last :meth:`scan`."""

    path: Path
    offset: int = 0
    _partial: str = ""

    def scan(self) -> LogScan:
        try:
            with open(self.path, "rb") as f:
                f.seek(self.offset)
                chunk = f.read()
        except FileNotFoundError:
            return LogScan([], [])
        self.offset += len(chunk)
        text = self._partial + chunk.decode(errors="replace")
        lines = text.split("\n")
        self._partial = lines.pop()  # an unfinished last line waits for the next scan
        errors = [line for line in lines if ERROR_LINE.search(line)]
        stats = [s for s in map(parse_line, lines) if s is not None]
        return LogScan(errors, stats)


@dataclass(frozen=True)
class ProcessFigures:
    pid: int
    rss_mb: float
    open_fds: int
    threads: int


@dataclass(frozen=True)
class MinuteRecord:
    """One minute of the soak."""

    minute: int
    elapsed_s: float
    processes: dict[str, ProcessFigures]
    tick_p99_ms: float | None
    """robot-core's tick (+ publishing) p99 over its last logged window; None: none logged."""
    tick_max_ms: float | None
    overruns: int
    ws_lag_p50_ms: float | None
    ws_lag_p99_ms: float | None
    ws_lag_max_ms: float | None
    ws_states: int
    ws_connects: int
    requests: int
    refused: int
    errors: int
    reloads: int
    log_errors: int
    restarts: int
    """Parts found with a new pid (restarted by the launcher) or gone this minute."""
    messages: list[str] = field(default_factory=list)

    def row(self) -> dict[str, object]:
        """The flat CSV row."""
        out: dict[str, object] = {
            k: v for k, v in asdict(self).items() if k not in ("processes", "messages")
        }
        for name, fig in self.processes.items():
            out[f"{name}_rss_mb"] = round(fig.rss_mb, 1)
            out[f"{name}_fds"] = fig.open_fds
            out[f"{name}_threads"] = fig.threads
        return out


@dataclass(frozen=True)
class Verdict:
    crashes: int
    errors: int
    log_errors: int
    rss_growth: dict[str, float | None]
    """Per process: RSS at the end over RSS at minute :data:`SETTLE_MINUTES`, minus 1."""
    tick_p99_first_ms: float | None
    tick_p99_last_ms: float | None
    rss_goal_met: bool | None
    """None: the soak was too short to say (no minute after the settling ones)."""

    @property
    def passed(self) -> bool:
        """No crash, no error answer or failure, no error in the logs (the exit status)."""
        return self.crashes == 0 and self.errors == 0 and self.log_errors == 0


def judge(records: list[MinuteRecord]) -> Verdict:
    crashes = sum(r.restarts for r in records)
    errors = sum(r.errors for r in records)
    log_errors = sum(r.log_errors for r in records)
    growth: dict[str, float | None] = {}
    settled = [r for r in records if r.minute >= SETTLE_MINUTES]
    if settled and records:
        first, last = settled[0], records[-1]
        for name, fig in last.processes.items():
            base = first.processes.get(name)
            growth[name] = fig.rss_mb / base.rss_mb - 1.0 if base and base.rss_mb else None
    known = [g for g in growth.values() if g is not None]
    rss_ok = all(g <= RSS_GROWTH_GOAL for g in known) if known else None
    ticks = [r.tick_p99_ms for r in records if r.tick_p99_ms is not None]
    return Verdict(
        crashes=crashes,
        errors=errors,
        log_errors=log_errors,
        rss_growth=growth,
        tick_p99_first_ms=ticks[0] if ticks else None,
        tick_p99_last_ms=ticks[-1] if ticks else None,
        rss_goal_met=rss_ok,
    )


def write(
    records: list[MinuteRecord], verdict: Verdict, out_dir: Path, meta: dict[str, object]
) -> None:
    """``soak.csv`` (one row a minute) and ``soak.json`` (meta, verdict, minutes)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = [r.row() for r in records]
    columns: list[str] = []
    for row in rows:
        columns += [c for c in row if c not in columns]
    with open(out_dir / "soak.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        writer.writerows(rows)
    payload = {
        "meta": meta,
        "verdict": {**asdict(verdict), "passed": verdict.passed},
        "minutes": [asdict(r) for r in records],
    }
    (out_dir / "soak.json").write_text(json.dumps(payload, indent=2))
