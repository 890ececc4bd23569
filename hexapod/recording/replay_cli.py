"""``hexapod replay FILE.mcap [--speed 2] [--loop]``: the recording on the bus, and a console.

By default it also starts the console server (as ``hexapod demo`` does) connected to the
replay, and prints the URL; ``--no-server`` only publishes (for a console already running,
with ``--listen``/``--connect``). Ctrl-C or SIGTERM stops both.
"""

from __future__ import annotations

import argparse
import logging
import subprocess
import sys
import threading
from pathlib import Path

from hexapod.recording.readback import load_recording
from hexapod.recording.replay import ReplayNode
from hexapod.recording.timeline import check_speed
from robot_core.bus.node import install_stop_signals
from robot_core.bus.session import Endpoints, endpoints_from_args, open_session

log = logging.getLogger(__name__)


def run_replay(args: argparse.Namespace) -> int:
    from hexapod import launcher

    stop = threading.Event()
    install_stop_signals(stop)
    try:
        check_speed(args.speed)
        recording = load_recording(Path(args.file))
        if args.no_server:
            endpoints = endpoints_from_args(args, Endpoints.robot_default())
        else:
            endpoints = Endpoints(listen=(f"tcp/127.0.0.1:{args.zenoh_port}",))
    except (ValueError, OSError) as exc:
        log.error("%s", exc)
        return 2
    robot_id = args.robot_id or recording.robot_id
    server: subprocess.Popen[bytes] | None = None
    session = open_session(endpoints)
    node = None
    try:
        node = ReplayNode(session, recording, robot_id, args.speed, args.loop)
        if not args.no_server:
            server = subprocess.Popen([
                sys.executable, "-m", "hexapod.server", "--connect", endpoints.listen[0],
                "--host", args.host, "--port", str(args.port),
                "--viser-port", str(args.viser_port),
            ])  # fmt: skip
            url = (
                f"http://{'127.0.0.1' if args.host in ('0.0.0.0', '') else args.host}:{args.port}/"
            )

            def give_up() -> bool:
                return stop.is_set() or (server is not None and server.poll() is not None)

            if launcher.wait_http(f"{url}api/info", launcher.READY_TIMEOUT_S, give_up):
                log.info("replay console: %s?robot=%s — Ctrl-C stops", url, robot_id)
        node.run(stop)
        return 0
    finally:
        if server is not None:
            launcher.stop_all([server])
        if node is not None:
            node.close()
        session.close()
