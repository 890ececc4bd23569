"""The ``hexapod soak`` subcommand's options (its modules are imported only when it runs)."""

from __future__ import annotations

import argparse


def add_soak_command(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "soak", help="a crowd drives a demo for N minutes; records RSS, fds, tick p99, WS lag"
    )
    add_soak_arguments(p)
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from hexapod.soak.run import run_soak

    return run_soak(args)


def add_soak_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--minutes", type=float, required=True, help="how long to soak")
    parser.add_argument(
        "--url", default=None, help="soak this running demo (default: start hexapod demo)"
    )
    parser.add_argument(
        "--log", default=None, metavar="FILE", help="with --url: the demo's output (for errors "
        "and robot-core's tick p99)",
    )  # fmt: skip
    parser.add_argument("--out", default="soak", metavar="DIR", help="where the results go")
    parser.add_argument("--token", default=None, help="the demo's access token, if it needs one")
    parser.add_argument("--robot-id", default=None, help="default: the console's default robot")
    parser.add_argument("--scene", default="room", help="scene of the demo it starts")
    parser.add_argument("--watchers", type=int, default=4, help="WebSocket watchers at once")
    parser.add_argument("--no-browser", action="store_true", help="no Chromium page reloads")
    parser.add_argument(
        "--browser-3d", action="store_true", help="the page loads the 3D view too (heavy)"
    )
    parser.add_argument("--chromium", default="/usr/bin/chromium")
    parser.add_argument("--seed", type=int, default=0, help="the crowd's random seed")
    parser.add_argument(
        "--pace", type=_positive, default=1.0, help="multiplies the crowd's pauses between actions "
        "(0.5: twice as busy; the page reloads every 20-60 s times this)",
    )  # fmt: skip
    parser.add_argument(
        "--sample-s", type=float, default=60.0, help="seconds between two records (a minute)"
    )


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:  # also refuses nan
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
    return value
