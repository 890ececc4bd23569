"""The "imperfect sensors vs ideal" table of docs/sim.md: scenarios × seeds, both sensor modes.

    python scripts/sensor_table.py [--seeds 0-2] [--jobs 2] [--save DIR]   # run, print markdown
    python scripts/sensor_table.py --load DIR                            # print from saved JSON
    python scripts/sensor_table.py --only mapping --save DIR             # (re)run some

Each run is ``hexapod scenario NAME --seed S --json`` with and without ``--ideal-sensors``
(in-process, ``--jobs`` processes in parallel); ``--save`` keeps every result as
``DIR/NAME_{noisy,ideal}_SEED.json`` (the file layout ``--load`` reads).
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

SCENARIOS = (
    "balance",
    "turn",
    "walk",
    "fsr-stone",
    "mapping",
    "planning-static",
    "planning-dynamic",
)
MODES = ("noisy", "ideal")

Metric = tuple[str, Callable[[dict[str, Any]], float]]


def _worst_balance_tilt(m: dict[str, Any]) -> float:
    return max(r["max_body_tilt_deg"] for r in m["runs"].values())


METRICS: dict[str, tuple[Metric, ...]] = {
    "balance": (
        ("worst body tilt of the 3 platform runs (°)", _worst_balance_tilt),
        (
            "rock ±8°: rms body tilt (°)",
            lambda m: m["runs"]["rock ±8° at 0.2 Hz"]["rms_body_tilt_deg"],
        ),
    ),
    "turn": (
        ("heading error (°)", lambda m: m["heading_error_deg"]),
        ("position drift (m)", lambda m: m["position_drift_m"]),
    ),
    "walk": (
        ("distance / commanded", lambda m: m["distance_ratio"]),
        ("lateral drift (m)", lambda m: m["lateral_drift_m"]),
        ("odometry error (m)", lambda m: m["odometry_error_m"]),
    ),
    "fsr-stone": (
        ("RF sole − stone top (m)", lambda m: m["rf_sole_height_on_stone_m"] - m["stone_height_m"]),
        ("max tilt (°)", lambda m: m["max_tilt_deg"]),
    ),
    "mapping": (
        ("tolerant IoU", lambda m: m["iou_tolerant"]),
        ("false obstacle share (%)", lambda m: 100 * m["false_obstacle_share"]),
        ("removed box cleared after (s)", lambda m: m["removed_box_cleared_after_s"]),
    ),
    "planning-static": (
        ("final distance to goal (m)", lambda m: m["final_distance_to_goal_m"]),
        ("walked / shortest", lambda m: m["length_ratio"]),
        ("collisions", lambda m: len(m["collisions"])),
    ),
    "planning-dynamic": (
        ("final distance to goal (m)", lambda m: m["final_distance_to_goal_m"]),
        ("walked / shortest", lambda m: m["length_ratio"]),
        ("collisions", lambda m: len(m["collisions"])),
    ),
}


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-", 1)
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def _run(job: tuple[str, str, int]) -> tuple[str, str, int, dict[str, Any]]:
    from hexapod.scenarios.registry import ScenarioOptions, run_scenario

    name, mode, seed = job
    result = run_scenario(name, ScenarioOptions(seed=seed, ideal_sensors=mode == "ideal"))
    return name, mode, seed, result.to_json()


def _fmt(v: float) -> str:
    if isinstance(v, int) or (isinstance(v, float) and v.is_integer() and abs(v) >= 1):
        return str(int(v))
    if not math.isfinite(v):
        return str(v)
    return f"{v:.3g}" if abs(v) < 10 else f"{v:.1f}"


def markdown(results: dict[tuple[str, str, int], dict[str, Any]]) -> str:
    """One row per metric: the imperfect-sensor seeds, then the ideal-sensor seeds."""
    seeds = {m: sorted({s for (_, mode, s) in results if mode == m}) for m in MODES}

    def span(m: str) -> str:
        got = seeds[m]
        return (
            "—" if not got else f"seed {got[0]}" if len(got) == 1 else f"seeds {got[0]}–{got[-1]}"
        )

    lines = [
        f"| scenario | metric | imperfect sensors, {span('noisy')} "
        f"| ideal sensors, {span('ideal')} |",
        "|---|---|---|---|",
    ]
    for name in SCENARIOS:
        if not any((name, m, s) in results for m in MODES for s in seeds[m]):
            continue
        cells = []
        for mode in MODES:
            runs = [results[(name, mode, s)] for s in seeds[mode] if (name, mode, s) in results]
            cells.append(f"{sum(bool(r['passed']) for r in runs)}/{len(runs)}")
        lines.append(f"| **{name}** | passed | {cells[0]} | {cells[1]} |")
        for label, get in METRICS[name]:
            cells = []
            for mode in MODES:
                runs = [results[(name, mode, s)] for s in seeds[mode] if (name, mode, s) in results]
                cells.append(" / ".join(_fmt(get(r["metrics"])) for r in runs) or "—")
            lines.append(f"| | {label} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--seeds", default="0-2")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--save", type=Path, default=None)
    parser.add_argument("--load", type=Path, default=None)
    parser.add_argument("--only", nargs="+", choices=SCENARIOS, default=None, help="run these")
    parser.add_argument(
        "--ideal-seeds",
        default=None,
        help="seeds of the ideal-sensor runs (default: --seeds; with nothing random left "
        "they are the same for every seed)",
    )
    args = parser.parse_args()
    seeds = _seeds(args.seeds)
    results: dict[tuple[str, str, int], dict[str, Any]] = {}
    if args.load is not None:
        for name in SCENARIOS:
            for mode in MODES:
                for seed in range(100):
                    path = args.load / f"{name}_{mode}_{seed}.json"
                    if path.exists() and path.stat().st_size:
                        results[(name, mode, seed)] = json.loads(path.read_text())
    else:
        names = args.only or SCENARIOS
        ideal_seeds = _seeds(args.ideal_seeds) if args.ideal_seeds else seeds
        jobs = [(n, "noisy", s) for n in names for s in seeds]
        jobs += [(n, "ideal", s) for n in names for s in ideal_seeds]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for name, mode, seed, result in pool.map(_run, jobs):
                results[(name, mode, seed)] = result
                if args.save is not None:
                    args.save.mkdir(parents=True, exist_ok=True)
                    (args.save / f"{name}_{mode}_{seed}.json").write_text(json.dumps(result))
    print(markdown(results))


if __name__ == "__main__":
    main()
