#!/usr/bin/env python3
"""Smoke tests of what a new user runs, for CI and by hand (standard library only).

``python3 scripts/ci_smoke.py wheel``
    Builds the wheel from this checkout's files (copied to a temporary directory, so no stale
    ``build/`` leaks in), installs it into a fresh virtual environment *outside* the checkout,
    and from there: ``hexapod --version``; ``hexapod demo`` on free ports, fetching ``/`` (the
    page), the 3D view's page, ``/api/info`` and one robot state, then SIGINT and a check that
    every process of the demo is gone and its ports are released; and ``hexapod bench --quick``
    (every benchmark) with the runtime dependencies only (the planning benchmark's networkx
    comparison must say it was skipped).

``python3 scripts/ci_smoke.py demo-script``
    The README's first command: ``scripts/demo.sh`` on free ports, the same fetches and stop.

Exit status 0 when everything passed; the first failure stops the run with its reason.
It deliberately imports nothing from the project: it runs before anything is installed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request
import zipfile
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parent.parent
READY_TIMEOUT_S = 600.0
"""Generous: demo.sh may install the project first."""
STOP_TIMEOUT_S = 10.0


class SmokeFailure(Exception):
    """A smoke check failed (the message says which and why)."""


def step(message: str) -> None:
    print(f"== {message}", flush=True)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def listening(port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        return sock.connect_ex(("127.0.0.1", port)) == 0


def fetch(url: str, timeout_s: float = 5.0) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=timeout_s) as response:
            return int(response.status), response.read()
    except urllib.error.HTTPError as exc:
        return int(exc.code), exc.read()


def wait_until(what: str, timeout_s: float, condition: Any, alive: Any) -> Any:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if not alive():
            raise SmokeFailure(f"the demo exited while waiting for {what}")
        try:
            value = condition()
        except (urllib.error.URLError, OSError, ValueError):
            value = None
        if value:
            return value
        time.sleep(0.25)
    raise SmokeFailure(f"timed out after {timeout_s:.0f} s waiting for {what}")


def group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def run(cmd: list[str], **kwargs: Any) -> subprocess.CompletedProcess[str]:
    print("$ " + " ".join(cmd), flush=True)
    result = subprocess.run(cmd, text=True, capture_output=True, **kwargs)
    if result.returncode != 0:
        raise SmokeFailure(
            f"{cmd[0]} exited with {result.returncode}:\n{result.stdout}\n{result.stderr}"
        )
    return result


def smoke_demo(command: list[str], cwd: Path, log_path: Path) -> None:
    """Start ``command`` (a demo) on free ports, check the page, 3D view, API; SIGINT; gone."""
    http, viser, zenoh = free_port(), free_port(), free_port()
    argv = [*command, "--port", str(http), "--viser-port", str(viser), "--zenoh-port", str(zenoh)]
    print("$ " + " ".join(argv), flush=True)
    url = f"http://127.0.0.1:{http}"
    started = time.monotonic()
    with open(log_path, "wb") as log:
        demo = subprocess.Popen(
            argv, cwd=cwd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
        )
    try:
        alive = lambda: demo.poll() is None  # noqa: E731
        info = wait_until("/api/info", READY_TIMEOUT_S, lambda: _json(f"{url}/api/info"), alive)
        robot = wait_until(
            "a robot online",
            READY_TIMEOUT_S,
            lambda: (_json(f"{url}/api/robots") or {}).get("robots"),
            alive,
        )[0]["robot_id"]
        state = wait_until("a state", 30.0, lambda: _json(f"{url}/api/robots/{robot}/state"), alive)
        print(f"   up after {time.monotonic() - started:.1f} s: {url}/ robot {robot!r}, "
              f"mode {state.get('mode')}, seq {state.get('seq')}; /api/info keys "
              f"{sorted(info)[:6]}", flush=True)  # fmt: skip
        status, page = fetch(f"{url}/")
        if status != 200 or b"<html" not in page.lower():
            raise SmokeFailure(f"GET / answered {status} without a page")
        print(f"   GET / -> {status}, {len(page)} bytes of HTML", flush=True)
        status, view = wait_until(
            "the 3D view", 30.0, lambda: (r := fetch(f"http://127.0.0.1:{viser}/")) and r, alive
        )
        if status != 200 or not view:
            raise SmokeFailure(f"the 3D view (port {viser}) answered {status}")
        print(f"   3D view GET / -> {status}, {len(view)} bytes", flush=True)
    except BaseException:
        print(log_path.read_text(errors="replace"), flush=True)
        raise
    finally:
        _stop(demo)
    code = demo.returncode
    if code != 0:
        print(log_path.read_text(errors="replace"), flush=True)
        raise SmokeFailure(f"the demo exited with {code} after SIGINT")
    for port in (http, viser, zenoh):
        deadline = time.monotonic() + 5.0
        while listening(port) and time.monotonic() < deadline:
            time.sleep(0.1)
        if listening(port):
            raise SmokeFailure(f"port {port} still answers after the demo stopped")
    print("   SIGINT: exit 0, every process gone, ports released", flush=True)


def _json(url: str) -> Any:
    status, body = fetch(url)
    return json.loads(body) if status == 200 else None


def _stop(demo: subprocess.Popen[bytes]) -> None:
    """SIGINT the demo (as Ctrl-C would), then check its whole process group is gone."""
    if demo.poll() is None:
        demo.send_signal(signal.SIGINT)
        try:
            demo.wait(timeout=STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired as exc:
            os.killpg(demo.pid, signal.SIGKILL)
            demo.wait()
            raise SmokeFailure(
                f"the demo did not stop within {STOP_TIMEOUT_S} s of SIGINT"
            ) from exc
    deadline = time.monotonic() + 5.0
    while group_alive(demo.pid) and time.monotonic() < deadline:
        time.sleep(0.1)
    if group_alive(demo.pid):
        os.killpg(demo.pid, signal.SIGKILL)
        raise SmokeFailure("processes of the demo were still running after it exited")


def copy_checkout(target: Path) -> None:
    """The checkout's tracked and untracked-but-not-ignored files (the working tree as is)."""
    listed = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard", "-z"],
        cwd=REPO, check=True, capture_output=True,
    ).stdout.decode().split("\0")  # fmt: skip
    for name in filter(None, listed):
        source = REPO / name
        if source.is_symlink():  # hexapod/sim -> ../sim and the like: links, as in a clone
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            os.symlink(os.readlink(source), target / name)
        elif source.is_file():
            (target / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target / name)


def smoke_wheel(work: Path) -> None:
    source, dist, venv, outside = work / "src", work / "dist", work / "venv", work / "run"
    for folder in (source, dist, outside):
        folder.mkdir()
    step("wheel: build from a copy of the checkout")
    copy_checkout(source)
    run([sys.executable, "-m", "venv", str(venv)])
    python = venv / "bin" / "python"
    started = time.monotonic()
    run([str(python), "-m", "pip", "wheel", "-q", "--no-deps", str(source), "-w", str(dist)])
    (wheel,) = dist.glob("*.whl")
    print(f"   {wheel.name} in {time.monotonic() - started:.0f} s", flush=True)
    with zipfile.ZipFile(wheel) as archive:
        tops = sorted({n.split("/")[0] for n in archive.namelist() if "/" in n})
    code = [t for t in tops if not t.endswith((".dist-info", ".data"))]
    if code != ["hexapod", "robot_core"]:
        raise SmokeFailure(f"the wheel's top-level packages are {code}, not hexapod and robot_core")
    print(f"   top-level packages: {', '.join(code)}", flush=True)
    step("wheel: install into a fresh venv outside the checkout (runtime dependencies only)")
    started = time.monotonic()
    run([str(python), "-m", "pip", "install", "-q", str(wheel)], cwd=outside)
    print(f"   installed in {time.monotonic() - started:.0f} s", flush=True)
    shutil.rmtree(source)  # nothing may come from the copy any more
    where = run(
        [str(python), "-c", "import hexapod.server as server, hexapod.server.app as a; "
         "print(server.__file__); print(a.WEB_DIR)"],
        cwd=outside,
    ).stdout.split()  # fmt: skip
    for path in where:
        if not path.startswith(str(venv)):
            raise SmokeFailure(f"{path} is not inside the fresh venv {venv}")
    print(f"   server from {where[0]}, page from {where[1]}", flush=True)
    absent = run(
        [str(python), "-c", "import importlib.util as u; "
         "print([m for m in ('networkx', 'pytest') if u.find_spec(m) is None])"],
        cwd=outside,
    ).stdout.strip()  # fmt: skip
    print(f"   test-only packages absent: {absent}", flush=True)
    compiled = run(
        [str(python), "-c", "from robot_core.planning.dstar_lite import COMPILED_AVAILABLE as c; "
         "print(c)"],
        cwd=outside,
    ).stdout.strip()  # fmt: skip
    print(f"   D* Lite's compiled hot loop built: {compiled}", flush=True)
    if compiled != "True" and shutil.which("cc"):
        raise SmokeFailure("a C compiler is here but the wheel has no compiled D* Lite")
    hexapod = str(venv / "bin" / "hexapod")
    print("   " + run([hexapod, "--version"], cwd=outside).stdout.strip(), flush=True)
    step("wheel: hexapod demo from the installed wheel")
    smoke_demo([hexapod, "demo"], outside, work / "demo.log")
    step("wheel: hexapod bench --quick (every benchmark, runtime dependencies only)")
    started = time.monotonic()
    results = json.loads(run([hexapod, "bench", "--quick", "--json"], cwd=outside).stdout)
    missing = {"control", "planning", "mapping", "latency"} - set(results)
    if missing:
        raise SmokeFailure(f"hexapod bench ran without {sorted(missing)}")
    planning, latency = results["planning"], results["latency"]
    if "networkx" in absent and "skipped" not in str(planning.get("networkx", "")):
        raise SmokeFailure("the planning benchmark did not say it skipped networkx")
    print(
        f"   {sorted(results)} in {time.monotonic() - started:.0f} s; D* Lite replan median "
        f"{planning['ms']['dstar_lite']['median']:.2f} ms; networkx: "
        f"{planning.get('networkx', 'compared')}; REST→joint target p95 idle "
        f"{_handed_over_p95(latency)} ms at the hand-over to the hardware, "
        f"{latency['rest_teleop_to_joint_target_idle']['p95_ms']} ms to the state published "
        "after the sim's step; publish→WebSocket: "
        f"{latency['publish_to_websocket_idle']}",
        flush=True,
    )


def _handed_over_p95(latency: dict[str, Any]) -> str:
    """REST → joint targets handed to the hardware, p95 idle (from robot-core's trace)."""
    parts = latency.get("rest_teleop_breakdown_idle")
    if not isinstance(parts, dict):
        return f"? ({parts})"
    return str(parts["rest_to_targets_sent"]["p95_ms"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("what", choices=["wheel", "demo-script"])
    parser.add_argument("--keep", action="store_true", help="keep the temporary directory")
    args = parser.parse_args()
    work = Path(tempfile.mkdtemp(prefix=f"hexapod-smoke-{args.what}-"))
    started = time.monotonic()
    try:
        if args.what == "wheel":
            smoke_wheel(work)
        else:
            step("demo-script: ./scripts/demo.sh")
            smoke_demo(["bash", str(REPO / "scripts" / "demo.sh")], REPO, work / "demo.log")
    except SmokeFailure as exc:
        print(f"SMOKE FAILED ({args.what}): {exc}", file=sys.stderr, flush=True)
        return 1
    finally:
        if not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    print(f"== {args.what} smoke passed in {time.monotonic() - started:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
