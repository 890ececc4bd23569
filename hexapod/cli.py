"""The ``hexapod`` command: scenarios, benchmarks and (later) the launcher."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import sys
from pathlib import Path

from hexapod.scenarios.registry import ScenarioOptions, run_scenario, scenario_names


def _cmd_scenario(args: argparse.Namespace) -> int:
    names = scenario_names()
    if args.seeds is not None or args.name == "all" or "," in args.name:
        from hexapod.scenario_seeds import run_seed_table

        return run_seed_table(args, names)
    if args.name not in names:
        print(f"unknown scenario {args.name!r}; known: {', '.join(names)}", file=sys.stderr)
        return 2
    options = ScenarioOptions(
        seed=args.seed,
        plot_path=Path(args.plot) if args.plot else None,
        ideal_sensors=args.ideal_sensors,
        extra={"goals": args.goals} if getattr(args, "goals", None) is not None else {},
    )
    if args.record or args.foxglove is not None:
        from hexapod.recording.scenario import run_recorded

        result = run_recorded(args.name, options, args)
    else:
        result = run_scenario(args.name, options)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print(f"scenario {result.name}: {'PASSED' if result.passed else 'FAILED'}")
        for key, value in result.metrics.items():
            print(f"  {key}: {value}")
        for c in result.criteria:
            print(f"  [{'ok' if c.passed else 'FAIL'}] {c.name}: {c.detail}")
    return 0 if result.passed else 1


def _cmd_bench(args: argparse.Namespace) -> int:
    from hexapod import benchmarks

    names = benchmarks.available()
    if args.only:
        unknown = set(args.only) - set(names)
        if unknown:
            print(
                f"unknown benchmark(s) {sorted(unknown)}; known: {', '.join(names)}",
                file=sys.stderr,
            )
            return 2
        names = args.only
    results = {}
    for name in names:
        minutes = args.minutes if name == "realtime" else None
        # With --json stdout is the JSON document alone: a benchmark's own report goes to stderr.
        with contextlib.redirect_stdout(sys.stderr if args.json else sys.stdout):
            results[name] = benchmarks.run(name, quick=args.quick, minutes=minutes)
        if not args.json:
            print(f"[{name}]")
            for key, value in results[name].items():
                print(f"  {key:40s} {value}")
            sys.stdout.flush()
    if args.json:
        print(json.dumps(results, indent=2))
    return 0


def _add_bus_commands(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """``core``, ``server``, ``router`` and ``demo``; each imports its part only when it runs."""
    from hexapod import launcher
    from hexapod.recording.options import add_recording_arguments

    p = sub.add_parser("core", help="run robot-core for one robot on the Zenoh bus")
    launcher.add_core_arguments(p)
    add_recording_arguments(p)
    p.set_defaults(func=launcher.run_core)

    p = sub.add_parser(
        "server", help="run the console server (REST, WebSocket, web remote, 3D view)"
    )
    launcher.add_server_arguments(p)
    p.set_defaults(func=launcher.run_server)

    from hexapod.shared_world import add_world_arguments

    p = sub.add_parser(
        "world", help="several robot-cores in ONE shared sim world, each its own robot on the bus"
    )
    add_world_arguments(p)
    p.set_defaults(func=launcher.run_world)

    p = sub.add_parser(
        "router", help="a Zenoh router relaying between robots and consoles (docs/deploy.md)"
    )
    launcher.add_router_arguments(p)
    p.set_defaults(func=launcher.run_router)

    p = sub.add_parser("demo", help="robot-core with the sim plus the server; prints the URL")
    launcher.add_demo_arguments(p)
    add_recording_arguments(p)
    p.set_defaults(func=launcher.run_demo)

    from hexapod.recording import arguments

    p = sub.add_parser("record", help="record one robot from the bus to MCAP (or serve Foxglove)")
    arguments.add_record_arguments(p)
    p.set_defaults(func=arguments.run_record)

    p = sub.add_parser("replay", help="play a recording on the bus as a robot marked replay")
    arguments.add_replay_arguments(p)
    p.set_defaults(func=arguments.run_replay)


def _version() -> str:
    """The installed distribution's version (pyproject.toml's, once installed)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(DISTRIBUTION)
    except PackageNotFoundError:
        return "unknown (not installed: pip install -e .)"


DISTRIBUTION = "hexapod-console"


def _cmd_doctor(args: argparse.Namespace) -> int:
    from hexapod import doctor

    return doctor.run(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hexapod", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="debug logging")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("scenario", help="run a headless, scored scenario")
    p.add_argument(
        "name", help="scenario name (hexapod scenarios lists them), several as a,b, or all"
    )
    p.add_argument("--json", action="store_true", help="print metrics as JSON")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--seeds",
        metavar="LIST",
        help="run these seeds (e.g. 0-19 or 0,3,5-7) in parallel and summarise them",
    )
    p.add_argument("--workers", type=int, help="parallel processes for --seeds (default: cores)")
    p.add_argument(
        "--markdown", action="store_true", help="with --seeds: print the docs/scenarios.md table"
    )
    p.add_argument("--jsonl", metavar="FILE", help="with --seeds: append each run's JSON")
    p.add_argument(
        "--resume",
        action="store_true",
        help="with --jsonl: keep the runs the file holds and run only the missing ones",
    )
    p.add_argument("--plot", metavar="FILE.png", help="write a figure of the run")
    p.add_argument(
        "--goals", type=int, default=None, help="planning-random: goals in a row (default 25)"
    )
    p.add_argument(
        "--ideal-sensors",
        action="store_true",
        help="exact sensors (default: IMU, depth, FSR noise and servo quantisation)",
    )
    from hexapod.recording.options import add_recording_arguments

    add_recording_arguments(p)
    p.set_defaults(func=_cmd_scenario)

    p = sub.add_parser("bench", help="print measured performance figures")
    p.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="control, planning, plan-replay, mapping, latency, realtime, servo-bus, recording",
    )
    p.add_argument("--quick", action="store_true", help="shorter runs")
    p.add_argument(
        "--minutes", type=float, default=None, help="realtime: minutes per run (default 1)"
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_bench)

    _add_bus_commands(sub)

    p = sub.add_parser(
        "doctor", help="check Python, dependencies, default ports and chromium; prints fixes"
    )
    p.set_defaults(func=_cmd_doctor)
    p = sub.add_parser("servos", help="servo tools: scan, set-id, center, calibrate, monitor")
    from hexapod.drivers.dynamixel.cli import add_servo_commands

    add_servo_commands(p)

    from hexapod.soak.options import add_soak_command

    add_soak_command(sub)

    p = sub.add_parser("scenarios", help="list the scenarios")
    p.set_defaults(
        func=lambda a: print("\n".join(f"{k:24s} {v}" for k, v in scenario_names().items())) or 0
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    return int(args.func(args))


if __name__ == "__main__":
    sys.exit(main())
