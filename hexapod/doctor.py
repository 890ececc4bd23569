"""``hexapod doctor``: is this machine ready for the demo and the tests? A fix for each failure.

Checks, in order: the Python version (pyproject's ``requires-python``), that the native and web
dependencies import (each in a fresh interpreter, so a crash or a broken shared library is
caught and reported, not fatal), that the demo's default ports are free (naming the process
that holds one, where /proc shows it), and Debian's chromium for the browser tests. The exit
code is 1 when any check fails.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from hexapod.chromium import CHROMIUM_PATH
from hexapod.ports import port_free, port_holder

MIN_PYTHON = (3, 11)
"""pyproject.toml's ``requires-python``."""
IMPORTS: tuple[tuple[str, str], ...] = (
    ("pybullet", "pybullet"),
    ("zenoh", "eclipse-zenoh"),
    ("fastapi", "fastapi"),
    ("viser", "viser"),
)
"""(module, the PyPI distribution that provides it)."""
IMPORT_TIMEOUT_S = 60.0


@dataclass(frozen=True)
class Check:
    """One line of the report: what was checked, whether it passed, and how to fix it."""

    name: str
    ok: bool
    detail: str
    fix: str = ""


def check_python(version: Sequence[int], minimum: tuple[int, int] = MIN_PYTHON) -> Check:
    shown = ".".join(str(part) for part in version[:3])
    if tuple(version[:2]) >= minimum:
        return Check("python", True, f"Python {shown} ({sys.executable})")
    need = ".".join(map(str, minimum))
    return Check(
        "python",
        False,
        f"Python {shown} is too old: the project needs >= {need}",
        f"install Python >= {need} (Debian 12 and Ubuntu 24.04 ship one) and reinstall "
        "with ./scripts/demo.sh",
    )


def check_import(module: str, distribution: str, python: str = sys.executable) -> Check:
    """``import module`` in a fresh ``python``; the last line of its error when it fails."""
    try:
        result = subprocess.run(
            [python, "-c", f"import {module}"],
            capture_output=True,
            text=True,
            timeout=IMPORT_TIMEOUT_S,
        )
    except subprocess.TimeoutExpired:
        return Check(f"import {module}", False, f"import took over {IMPORT_TIMEOUT_S:.0f} s")
    if result.returncode == 0:
        return Check(f"import {module}", True, "imports")
    lines = [line for line in result.stderr.strip().splitlines() if line.strip()]
    reason = lines[-1] if lines else f"exit status {result.returncode}"
    return Check(
        f"import {module}",
        False,
        reason,
        f"{python} -m pip install --force-reinstall '{distribution}' "
        "(or re-run ./scripts/demo.sh, which installs the project into .venv)",
    )


def check_port(port: int, option: str, what: str, host: str = "127.0.0.1") -> Check:
    name = f"port {port}"
    if port_free(port, host):
        return Check(name, True, f"free ({what}, {option})")
    holder = port_holder(port)
    who = f"in use by {holder}" if holder else "in use (by a process this user cannot see)"
    fix = f"stop that process (kill {holder.pid}), or " if holder else ""
    return Check(
        name,
        False,
        f"{who} ({what})",
        f"{fix}let hexapod demo take the next free port, or choose one with {option} PORT",
    )


def check_chromium(path: Path = CHROMIUM_PATH) -> Check:
    if path.is_file() and os.access(path, os.X_OK):
        return Check("chromium", True, f"{path} (for the browser tests)")
    return Check(
        "chromium",
        False,
        f"{path} is missing (only the browser tests need it)",
        "sudo apt-get install chromium (scripts/test.sh does this for you)",
    )


def default_port_checks() -> list[Check]:
    """The demo's three default ports (their one definition is in server and robot_core)."""
    try:
        from hexapod.server.options import DEFAULT_HTTP_PORT, DEFAULT_VISER_PORT
        from robot_core.bus.session import DEFAULT_PORT
    except ImportError as exc:
        return [Check("default ports", False, f"cannot read them: {exc}", "fix the imports above")]
    return [
        check_port(DEFAULT_HTTP_PORT, "--port", "HTTP"),
        check_port(DEFAULT_VISER_PORT, "--viser-port", "3D view"),
        check_port(DEFAULT_PORT, "--zenoh-port", "Zenoh"),
    ]


def all_checks() -> list[Check]:
    checks = [check_python(tuple(sys.version_info[:3]))]
    checks += [check_import(module, dist) for module, dist in IMPORTS]
    checks += default_port_checks()
    checks.append(check_chromium())
    return checks


def report(checks: Sequence[Check], write: Callable[[str], object] = print) -> int:
    """Print one line per check (and the fix under each failure); 1 if any failed, else 0."""
    for check in checks:
        write(f"[{'ok' if check.ok else 'FAIL':4s}] {check.name}: {check.detail}")
        if not check.ok and check.fix:
            write(f"       fix: {check.fix}")
    failed = sum(not check.ok for check in checks)
    write(f"{failed} problem(s) found" if failed else "all checks passed")
    return 1 if failed else 0


def run(_args: argparse.Namespace) -> int:
    """``hexapod doctor``."""
    return report(all_checks())
