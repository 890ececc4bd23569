"""``hexapod soak`` for real: the 1-minute CI variant of the 2-hour soak (docs/soak.md), and a
control in which robot-core is killed mid-soak and the soak fails."""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.processes import REPO

CHROMIUM = "/usr/bin/chromium"

pytestmark = [pytest.mark.processes]


def _soak(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    log = open(out.parent / f"{out.name}.log", "wb")  # noqa: SIM115 (closed with the process)
    return subprocess.Popen(
        [sys.executable, "-m", "hexapod", "soak", "--out", str(out), *extra],
        cwd=REPO, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
    )  # fmt: skip


def _finish(process: subprocess.Popen[bytes], timeout_s: float) -> int:
    try:
        return process.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
        raise


@pytest.mark.browser
@pytest.mark.timeout(480)
@pytest.mark.skipif(shutil.which(CHROMIUM) is None, reason="Debian chromium is not installed")
def test_one_minute_soak_passes_and_records_every_half_minute(tmp_path: Path) -> None:
    # Two records, as the 2-minute variant gave until 2026-12-25, in half its time: a record
    # every 30 s, and a crowd twice as busy (pace 0.5: the page reloads every 10-30 s).
    out = tmp_path / "soak"
    extra = ("--minutes", "1", "--sample-s", "30", "--pace", "0.5", "--watchers", "3")
    code = _finish(_soak(out, *extra), timeout_s=360)
    output = (tmp_path / "soak.log").read_text(errors="replace")
    minutes = json.loads((out / "soak.json").read_text())["minutes"]
    assert code == 0, (output[-2000:], [m["messages"] for m in minutes])
    with open(out / "soak.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["minute"]) for r in rows] == [1, 2]
    for row in rows:
        for part in ("server", "robot-core"):
            assert float(row[f"{part}_rss_mb"]) > 20, row
            assert int(row[f"{part}_fds"]) > 3 and int(row[f"{part}_threads"]) > 1, row
        assert int(row["ws_states"]) > 0 and int(row["requests"]) > 0, row
    assert any(r["tick_p99_ms"] for r in rows), "robot-core logged no loop stats"
    assert sum(int(r["reloads"]) for r in rows) >= 1, "the page was never reloaded"
    verdict = json.loads((out / "soak.json").read_text())["verdict"]
    assert verdict["passed"] and verdict["crashes"] == 0
    assert (out / "soak.png").stat().st_size > 10_000


@pytest.mark.timeout(300)
def test_a_robot_core_killed_mid_soak_fails_it(tmp_path: Path) -> None:
    from hexapod.soak.procstats import ProcessNotFound, find_demo_processes

    out = tmp_path / "soak"
    process = _soak(out, "--minutes", "0.5", "--sample-s", "10", "--no-browser")
    log_path = tmp_path / "soak.log"
    deadline = time.monotonic() + 150
    port = None
    while port is None and time.monotonic() < deadline and process.poll() is None:
        text = log_path.read_text(errors="replace")
        if "soak minute 1" in text:
            port = int(text.split("started hexapod demo at http://127.0.0.1:")[1].split()[0])
        time.sleep(0.5)
    assert port is not None, log_path.read_text(errors="replace")[-3000:]
    try:
        core = find_demo_processes(port)["robot-core"]
    except ProcessNotFound as exc:
        pytest.fail(str(exc))
    os.kill(core, signal.SIGKILL)
    code = _finish(process, timeout_s=150)
    output = log_path.read_text(errors="replace")
    assert code == 1, output[-3000:]
    verdict = json.loads((out / "soak.json").read_text())["verdict"]
    assert verdict["crashes"] >= 1, verdict
