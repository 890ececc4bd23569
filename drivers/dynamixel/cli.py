"""``hexapod servos scan|set-id|center|calibrate|monitor``: argument wiring for the tools."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

from hexapod.drivers.dynamixel import tools
from hexapod.drivers.dynamixel.bus import ServoBus
from hexapod.drivers.dynamixel.calibration import load_calibration
from robot_core.config import load_config
from robot_core.errors import HexapodError

log = logging.getLogger(__name__)

SCAN_BAUDS = (1_000_000, 115_200, 57_600)


def add_servo_commands(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default=None, metavar="FILE.toml", help="robot config")
    parser.add_argument("--port", default=None, help="serial port (default: dynamixel.port)")
    parser.add_argument("--baud", type=int, default=None, help="default: dynamixel.baud_bps")
    parser.add_argument("--timeout-ms", type=float, default=None, help="reply timeout")
    sub = parser.add_subparsers(dest="servo_command", required=True)
    p = sub.add_parser("scan", help="list the IDs that answer; name missing and reset servos")
    p.add_argument("--all-bauds", action="store_true", help=f"try {SCAN_BAUDS}")
    p.add_argument("--max-id", type=int, default=253)
    p = sub.add_parser("set-id", help="give the servo on OLD the ID NEW")
    p.add_argument("old", type=int)
    p.add_argument("new", type=int)
    sub.add_parser("center", help="torque on, every calibrated servo to tick 512 (assembly)")
    p = sub.add_parser("calibrate", help="torque off; the held pose becomes every joint's zero")
    p.add_argument("--out", required=True, metavar="FILE.toml", help="calibration to write")
    p = sub.add_parser("monitor", help="live table of position, load, voltage, temperature")
    p.add_argument("--period", type=float, default=0.5, help="seconds between refreshes")
    p.add_argument("--count", type=int, default=0, help="refreshes (0: until Ctrl-C)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        return _run(args)
    except HexapodError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def _run(args: argparse.Namespace) -> int:
    config = load_config(args.config)
    dxl = config.dynamixel
    calibration = load_calibration(dxl.calibration_path, config.leg)
    port = args.port or dxl.port
    timeout = args.timeout_ms or dxl.packet_timeout_ms
    bauds = [args.baud or dxl.baud_bps]
    if args.servo_command == "scan" and args.all_bauds:
        bauds = list(dict.fromkeys([*bauds, *SCAN_BAUDS]))
    for baud in bauds:
        bus = ServoBus(port, baud, timeout)
        try:
            code = _one(args, bus, calibration)
        finally:
            bus.close()
        if code:
            return code
    return 0


def _one(args: argparse.Namespace, bus: ServoBus, calibration: tools.Calibration) -> int:
    cmd = args.servo_command
    if cmd == "scan":
        report = tools.scan(bus, calibration, range(args.max_id + 1))
        print("\n".join(report.lines()))
        return 0 if not report.missing else 1
    if cmd == "set-id":
        tools.set_id(bus, args.old, args.new)
        print(f"servo {args.old} is now ID {args.new}")
    elif cmd == "center":
        tools.center(bus, calibration.ids)
        print(f"{len(calibration.ids)} servos sent to tick 512")
    elif cmd == "calibrate":
        result = tools.calibrate(bus, calibration)
        Path(args.out).write_text(result.to_toml())
        print(f"calibration written to {args.out}; set dynamixel.calibration_path to use it")
    elif cmd == "monitor":
        shown = 0
        try:
            while args.count == 0 or shown < args.count:
                if shown and sys.stdout.isatty():
                    print("\x1b[H\x1b[J", end="")
                print("\n".join(tools.monitor_rows(bus, calibration)), flush=True)
                shown += 1
                if args.count == 0 or shown < args.count:
                    time.sleep(args.period)
        except KeyboardInterrupt:
            pass
    return 0
