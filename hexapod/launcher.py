"""``hexapod demo``: robot-core (with the sim) and the server as two processes on loopback.

The launcher starts the parts as processes rather than importing them, so no layer rule bends
for it: ``python -m robot_core.bus.node`` listens on a loopback Zenoh endpoint and
``python -m hexapod.server`` connects to it. It prints the URL once the server answers, and on
Ctrl-C or SIGTERM stops both within :data:`STOP_TIMEOUT_S` (SIGTERM, then SIGKILL). A part that
dies is restarted with a back-off and logged (:mod:`hexapod.supervisor`); meanwhile the page
says which one is down ("server offline" or "<robot>: offline").
"""

from __future__ import annotations

import argparse
import logging
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from types import FrameType

from hexapod.ports import PortError, PortRequest, choose_ports
from hexapod.server.options import DEFAULT_HTTP_PORT, DEFAULT_VISER_PORT, add_server_arguments
from hexapod.supervisor import Supervised
from robot_core.bus.node import add_core_arguments
from robot_core.bus.router import add_router_arguments
from robot_core.bus.session import DEFAULT_PORT

__all__ = [
    "add_core_arguments",
    "add_demo_arguments",
    "add_router_arguments",
    "add_server_arguments",
    "run_core",
    "run_demo",
    "run_router",
    "run_server",
    "run_world",
]

log = logging.getLogger(__name__)

STOP_TIMEOUT_S = 1.5
READY_TIMEOUT_S = 30.0
SUPERVISE_PERIOD_S = 0.1


def run_core(args: argparse.Namespace) -> int:
    """``hexapod core``: robot-core in this process (imported only now)."""
    from hexapod.recording.options import wants_recording
    from robot_core.bus import node

    if wants_recording(args):
        from hexapod.recording.alongside import run_core_recorded

        return run_core_recorded(args)
    return node.run(args)


def run_world(args: argparse.Namespace) -> int:
    """``hexapod world``: several robot-cores in one shared sim world, in this process."""
    from hexapod import shared_world

    return shared_world.run(args)


def run_router(args: argparse.Namespace) -> int:
    """``hexapod router``: a Zenoh router in this process."""
    from robot_core.bus import router

    return router.run(args)


def run_server(args: argparse.Namespace) -> int:
    """``hexapod server``: the console server in this process (imported only now)."""
    from hexapod.server import app

    return app.run(args)


def add_demo_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default="127.0.0.1", help="HTTP address; 0.0.0.0 to serve a LAN")
    parser.add_argument(
        "--token", default=None, help="access token off-localhost (default: made up, printed)"
    )
    parser.add_argument(
        "--public-view", action="store_true", help="off-localhost: watching needs no token"
    )
    busy = "; when the default is busy, the next free port"
    parser.add_argument(
        "--port", type=int, default=None, help=f"HTTP port (default {DEFAULT_HTTP_PORT}{busy})"
    )
    parser.add_argument(
        "--viser-port", type=int, default=None, help=f"3D view port (default {DEFAULT_VISER_PORT})"
    )
    parser.add_argument(
        "--zenoh-port", type=int, default=None, help=f"loopback Zenoh port (default {DEFAULT_PORT})"
    )
    parser.add_argument("--scene", default="room", help="sim scene (fair: the trade-fair booth)")
    parser.add_argument(
        "--no-attract", action="store_true", help="no attract mode (fair scene; docs/fair.md)"
    )
    parser.add_argument("--hardware", default="sim", help="hardware backend (sim or fake)")
    parser.add_argument("--robot-id", default=None, help="robot id (default: from the config)")
    parser.add_argument(
        "--robots",
        type=int,
        default=1,
        metavar="N",
        help="N robot-cores (ids <robot-id or 'robot'>-1..N, each in its own sim world) "
        "through a Zenoh router on the Zenoh port (docs/deploy.md)",
    )
    parser.add_argument(
        "--shared-world",
        action="store_true",
        help="with --robots N: all robots in ONE sim world (they see each other as obstacles; "
        "one process, `hexapod world`) instead of a world each",
    )
    parser.add_argument("--config", default=None, metavar="FILE.toml", help="robot config")
    parser.add_argument(
        "--no-camera", action="store_true", help="sim without the depth camera (no map, no mode 5)"
    )
    parser.add_argument(
        "--ideal-sensors",
        action="store_true",
        help="sim with exact sensors (no IMU/depth/FSR noise, no servo quantisation)",
    )


def resolve_ports(args: argparse.Namespace) -> None:
    """Set the three ports on ``args``: a port given must be free (else PortInUse naming it,
    its holder and the option), a busy default moves to the next free port (logged)."""
    http_host = args.host or "0.0.0.0"
    wanted = [
        ("--port", "HTTP", args.port, DEFAULT_HTTP_PORT, http_host),
        ("--viser-port", "3D view", args.viser_port, DEFAULT_VISER_PORT, http_host),
        ("--zenoh-port", "Zenoh", args.zenoh_port, DEFAULT_PORT, "127.0.0.1"),
    ]
    requests = [
        PortRequest(option, what, default if given is None else given, given is not None, host)
        for option, what, given, default, host in wanted
    ]
    args.port, args.viser_port, args.zenoh_port = choose_ports(requests)


def child_commands(args: argparse.Namespace) -> tuple[list[str], list[str]]:
    """The robot-core and server command lines of ``hexapod demo``."""
    endpoint = f"tcp/127.0.0.1:{args.zenoh_port}"
    common = [*(["--config", args.config] if args.config else [])]
    core = [
        sys.executable, "-m", "robot_core.bus.node", "--listen", endpoint,
        "--hardware", args.hardware, "--scene", args.scene, *common,
        *(["--robot-id", args.robot_id] if args.robot_id else []),
        *(["--ideal-sensors"] if getattr(args, "ideal_sensors", False) else []),
        *(["--no-camera"] if getattr(args, "no_camera", False) else []),
    ]  # fmt: skip
    server = [
        sys.executable, "-m", "hexapod.server", "--connect", endpoint, "--host", args.host,
        "--port", str(args.port), "--viser-port", str(args.viser_port), *common,
        *(["--token", args.token] if getattr(args, "token", None) else []),
        *(["--public-view"] if getattr(args, "public_view", False) else []),
        *(["--no-attract"] if getattr(args, "no_attract", False) else []),
    ]  # fmt: skip
    return core, server


def demo_commands(args: argparse.Namespace) -> list[tuple[str, list[str]]]:
    """The parts of ``hexapod demo`` by name: robot-core and server, or with ``--robots N``
    (N > 1) a router, N robot-cores and the server (:mod:`hexapod.fleet`)."""
    if getattr(args, "robots", 1) != 1 or getattr(args, "shared_world", False):
        from hexapod.fleet import fleet_commands

        return fleet_commands(args)
    core, server = child_commands(args)
    return [("robot-core", core), ("server", server)]


def recorder_command(args: argparse.Namespace) -> list[str] | None:
    """The recorder's command line of ``hexapod demo --record/--foxglove``, or None."""
    from hexapod.recording.options import recording_argv, wants_recording

    if not wants_recording(args):
        return None
    endpoint = f"tcp/127.0.0.1:{args.zenoh_port}"
    return [
        sys.executable, "-m", "hexapod.recording", "--connect", endpoint,
        *(["--config", args.config] if args.config else []),
        *(["--robot-id", args.robot_id] if args.robot_id else []), *recording_argv(args),
    ]  # fmt: skip


def wait_http(url: str, timeout_s: float, give_up: Callable[[], bool]) -> bool:
    """True once ``url`` answers 200; False on timeout or as soon as ``give_up()`` is true."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not give_up():
        try:
            with urllib.request.urlopen(url, timeout=1.0) as response:
                if response.status == 200:
                    return True
        except (urllib.error.URLError, OSError):
            pass
        time.sleep(0.1)
    return False


def stop_all(processes: list[subprocess.Popen[bytes]], timeout_s: float = STOP_TIMEOUT_S) -> None:
    """SIGTERM every running process, SIGKILL what is left after ``timeout_s``."""
    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + timeout_s
    for process in processes:
        remaining = max(0.0, deadline - time.monotonic())
        try:
            process.wait(timeout=remaining)
        except subprocess.TimeoutExpired:
            log.warning("pid %d did not stop in time: killing it", process.pid)
            process.kill()
            process.wait()


def run_demo(args: argparse.Namespace) -> int:
    """Run the demo until Ctrl-C/SIGTERM or until a part exits; returns the exit code."""
    stop = threading.Event()

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        log.info("%s: stopping the demo", signal.Signals(signum).name)
        stop.set()

    try:
        resolve_ports(args)
    except PortError as exc:
        log.error("%s", exc)
        return 2
    try:
        commands = demo_commands(args)
    except ValueError as exc:
        log.error("%s", exc)
        return 2
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    record_cmd = recorder_command(args)
    if record_cmd is not None:
        from hexapod.recording.alongside import check_recording_arguments

        problem = check_recording_arguments(args)
        if problem is not None:
            log.error("%s", problem)
            return 2
    recorder = [Supervised("recorder", record_cmd)] if record_cmd is not None else []
    parts = [Supervised(name, command) for name, command in commands]
    try:
        for part in recorder + parts:  # the recorder first, so it hears the others start
            part.start()
        parts += recorder  # and signalled last, so it records the others' last words
        host = "127.0.0.1" if args.host in ("0.0.0.0", "") else args.host
        url = f"http://{host}:{args.port}/"

        def give_up() -> bool:
            return stop.is_set() or not all(part.running() for part in parts)

        if wait_http(f"{url}api/info", READY_TIMEOUT_S, give_up):
            log.info("remote ready: %s  (API docs: %sdocs) — Ctrl-C stops everything", url, url)
        while not stop.is_set():
            for part in parts:
                part.poll()
            stop.wait(SUPERVISE_PERIOD_S)
        return 0
    finally:
        stop_all([part.process for part in parts if part.process is not None])
