"""``python -m hexapod.drivers.emulator``: an emulated PhantomX servo bus to try the real-robot path
without a robot. Prints the pty to put in ``dynamixel.port``; Ctrl-C stops it."""

from __future__ import annotations

import argparse
import logging
import signal
import threading

from hexapod.drivers.dynamixel.calibration import load_calibration
from hexapod.drivers.emulator.phantomx import phantomx_bus
from robot_core.config import load_config

log = logging.getLogger("hexapod.drivers.emulator")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m hexapod.drivers.emulator", description=__doc__)
    parser.add_argument("--config", default=None, metavar="FILE.toml", help="robot config")
    parser.add_argument("--baud", type=float, default=None, help="emulate wire time at this baud")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s")
    config = load_config(args.config)
    calibration = load_calibration(config.dynamixel.calibration_path, config.leg)
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with phantomx_bus(calibration, wire_baud_bps=args.baud) as bus:
        print(bus.port_path, flush=True)
        log.info("18 emulated AX-12As on %s (IDs %s)", bus.port_path, list(calibration.ids))
        stop.wait()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
