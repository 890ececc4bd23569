"""Servo-bus timing: one tick's SYNC WRITE plus its round-robin reads, through the real
dynamixel-sdk against the AX-12 emulator with wire time at the given baud.

The emulator runs in a child process (as a real bus is outside this process), answering on a
pty; it holds every reply until the request and the reply would have crossed a half-duplex
bus at ``baud`` (10 bits per byte) plus the servo's return delay, so the figures are
software + emulated wire time. The target (issue 17) is ≤ 3 ms per tick at 1 Mbps.
The wire-only figure is the arithmetic floor: what the bytes alone cost at that baud; the
driver's CPU time (this thread's, waits excluded) is what a slower computer multiplies. The
wall-clock figures depend on how busy the machine is: the 1-minute load average is printed.

Usage: ``hexapod bench --only servo-bus`` or ``python -m hexapod.benchmarks.servo_bus``.
"""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
import os
import statistics
import time
from multiprocessing.connection import Connection
from typing import Any

from hexapod.drivers.dynamixel.backend import DynamixelHardware
from hexapod.drivers.dynamixel.bus import ServoBus
from hexapod.drivers.dynamixel.calibration import stock_calibration
from hexapod.drivers.dynamixel.control_table import GOAL_LENGTH, TELEMETRY_LENGTH
from hexapod.drivers.emulator import phantomx_bus
from robot_core.config import RobotConfig
from robot_core.hardware import JointCommand
from robot_core.kinematics import standing_joint_angles

TARGET_MS = 3.0


def wire_ms(baud_bps: int, reads: int, return_delay_us: float) -> float:
    """Bytes on the wire per tick: one sync write of 18 servos, ``reads`` 8-byte reads."""
    sync_write = 8 + 18 * (1 + GOAL_LENGTH)
    read_round_trip = 8 + 6 + TELEMETRY_LENGTH
    bits = 10 * (sync_write + reads * read_round_trip)
    return 1e3 * bits / baud_bps + reads * return_delay_us / 1e3


def _serve(conn: Connection, baud: int) -> None:
    config = RobotConfig()
    calibration = stock_calibration(config.leg)
    with phantomx_bus(calibration, standing_joint_angles(config), wire_baud_bps=baud) as bus:
        conn.send(bus.port_path)
        conn.recv()  # until the parent is done


def measure(baud: int, reads_per_tick: int, ticks: int) -> dict[str, float]:
    base = RobotConfig()
    config = dataclasses.replace(
        base,
        odometry=dataclasses.replace(base.odometry, feet_source="commanded"),
        dynamixel=dataclasses.replace(
            base.dynamixel, baud_bps=baud, reads_per_tick=reads_per_tick, packet_timeout_ms=20.0
        ),
    )
    parent, child = mp.get_context("fork").Pipe()
    server = mp.get_context("fork").Process(target=_serve, args=(child, baud), daemon=True)
    server.start()
    try:
        port = parent.recv()
        bus = ServoBus(port, baud, config.dynamixel.packet_timeout_ms)
        hw = DynamixelHardware(config, bus, stock_calibration(config.leg), sleep=lambda s: None)
        try:
            q = standing_joint_angles(config)
            hw.reset(q)
            times, cpu = [], []
            for k in range(ticks):
                q_k = q.copy()
                q_k[::3] += 0.02 * (k % 2)  # every coxa moves a little: a real write each tick
                start, start_cpu = time.perf_counter(), time.thread_time()
                hw.step(JointCommand(0.0, q_k))
                times.append(time.perf_counter() - start)
                cpu.append(time.thread_time() - start_cpu)
        finally:
            hw.close()
    finally:
        parent.send("stop")
        server.join(timeout=5)
    times_ms = sorted(t * 1e3 for t in times)
    return {
        "median_ms": round(statistics.median(times_ms), 3),
        "p95_ms": round(times_ms[int(0.95 * (len(times_ms) - 1))], 3),
        "max_ms": round(times_ms[-1], 3),
        "wire_only_ms": round(wire_ms(baud, reads_per_tick, config.dynamixel.return_delay_us), 3),
        "driver_cpu_median_ms": round(1e3 * statistics.median(cpu), 3),
        "load_average_1min": round(os.getloadavg()[0], 1),
    }


def run(quick: bool = False) -> dict[str, Any]:
    ticks = 100 if quick else 400
    reads = RobotConfig().dynamixel.reads_per_tick
    result: dict[str, Any] = {"target_ms_at_1mbps": TARGET_MS, "reads_per_tick": reads}
    for baud in (1_000_000, 115_200):
        for key, value in measure(baud, reads, ticks).items():
            result[f"tick_{baud}bps_{key}"] = value
    full = measure(1_000_000, 18, ticks // 4)
    result["tick_1000000bps_all_18_reads_median_ms"] = full["median_ms"]
    result["tick_1000000bps_all_18_reads_wire_only_ms"] = full["wire_only_ms"]
    return result


if __name__ == "__main__":
    for name, value in run().items():
        print(f"{name:44s} {value}")
