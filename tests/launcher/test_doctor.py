"""hexapod doctor: each check passes and fails for the right reason, with a fix; exit codes."""

from __future__ import annotations

import os
import re
import socket
import stat
import sys
import tomllib
from pathlib import Path

import pytest

from hexapod import doctor
from hexapod.cli import main
from hexapod.stack import free_port

REPO = Path(__file__).resolve().parents[2]


def test_python_version_check() -> None:
    assert doctor.check_python((3, 11, 2)).ok
    old = doctor.check_python((3, 9, 18))
    assert not old.ok and "3.9.18" in old.detail and ">= 3.11" in old.fix


def test_minimum_python_is_the_one_of_pyproject_and_of_the_scripts() -> None:
    requires = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["requires-python"]
    wanted = ".".join(map(str, doctor.MIN_PYTHON))
    assert requires == f">={wanted}"
    assert f'MIN_PYTHON="{wanted}"' in (REPO / "scripts" / "lib.sh").read_text()


def test_import_check_reports_the_error_and_a_pip_fix() -> None:
    assert doctor.check_import("json", "json").ok
    missing = doctor.check_import("no_such_module_hexapod", "no-such-dist")
    assert not missing.ok
    assert "ModuleNotFoundError" in missing.detail and "no_such_module_hexapod" in missing.detail
    assert "pip install" in missing.fix and "no-such-dist" in missing.fix


def test_port_check_names_the_holder() -> None:
    assert doctor.check_port(free_port(), "--port", "HTTP").ok
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        busy = doctor.check_port(sock.getsockname()[1], "--port", "HTTP")
    assert not busy.ok
    assert f"pid {os.getpid()}" in busy.detail and "--port" in busy.fix


def test_chromium_check(tmp_path: Path) -> None:
    assert not doctor.check_chromium(tmp_path / "chromium").ok
    fake = tmp_path / "chromium"
    fake.write_text("#!/bin/sh\n")
    assert not doctor.check_chromium(fake).ok  # not executable
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    assert doctor.check_chromium(fake).ok


def test_report_prints_a_fix_per_failure_and_exits_non_zero() -> None:
    lines: list[str] = []
    good = doctor.Check("a", True, "fine")
    bad = doctor.Check("b", False, "broken", "do this")
    assert doctor.report([good, bad], lines.append) == 1
    assert lines[1].startswith("[FAIL] b: broken") and lines[2].strip() == "fix: do this"
    assert doctor.report([good], [].append) == 0


def test_version_is_the_installed_one(capsys: pytest.CaptureFixture[str]) -> None:
    version = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["version"]
    with pytest.raises(SystemExit) as exited:
        main(["--version"])
    assert exited.value.code == 0
    out = capsys.readouterr().out
    assert re.fullmatch(rf"hexapod {re.escape(version)}\s*", out)


def test_doctor_command_runs_every_check(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["doctor"])
    out = capsys.readouterr().out
    for name in ("python", "import pybullet", "import zenoh", "import fastapi", "import viser",
                 "port 8000", "port 8080", "port 7447", "chromium"):  # fmt: skip
        assert f"] {name}: " in out
    assert code == (1 if "[FAIL]" in out else 0)
    assert sys.executable in out
