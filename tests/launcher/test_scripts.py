"""scripts/lib.sh (demo.sh, test.sh): which environment, python3-venv through apt, the stamp.

The interpreter, apt-get and sudo are stand-ins (shell scripts that log their arguments), so
these tests install nothing; ``.venv`` creation uses the real interpreter without pip.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _script(path: Path, body: str) -> Path:
    path.write_text("#!/usr/bin/env bash\n" + body)
    path.chmod(0o755)
    return path


@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    """A directory with what lib.sh reads, and stand-in apt-get/sudo on PATH."""
    root = tmp_path / "checkout"
    (root / "scripts").mkdir(parents=True)
    for name in ("scripts/lib.sh", "pyproject.toml", "setup.py"):
        shutil.copy(REPO / name, root / name)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    _script(bin_dir / "apt-get", f'echo "apt-get $*" >> {tmp_path}/calls.log\n')
    _script(bin_dir / "sudo", '"$@"\n')
    return root


def _run(checkout: Path, code: str, **env: str) -> subprocess.CompletedProcess[str]:
    path = f"{checkout.parent / 'bin'}:{os.environ['PATH']}"
    base = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
    return subprocess.run(
        ["bash", "-c", f"set -euo pipefail; source scripts/lib.sh; {code}"],
        cwd=checkout,
        env={**base, "PATH": path, **env},
        capture_output=True,
        text=True,
        timeout=120,
    )


def _calls(checkout: Path) -> str:
    log = checkout.parent / "calls.log"
    return log.read_text() if log.exists() else ""


def test_missing_venv_module_installs_python3_venv_with_apt(checkout: Path) -> None:
    # A python3 whose ensurepip is missing until apt-get has run (as on a bare Debian).
    fake = _script(
        checkout.parent / "python3-bare",
        f'if [[ "$*" == *"import ensurepip"* ]] && ! grep -q python3-venv '
        f"{checkout.parent}/calls.log 2>/dev/null; then exit 1; fi\n"
        f'if [[ "$1" == "-m" && "$2" == "venv" ]]; then exec {sys.executable} -m venv '
        f'--without-pip "$3"; fi\nexec {sys.executable} "$@"\n',
    )
    result = _run(checkout, 'ensure_venv; echo "PYTHON=$PYTHON"', BASE_PYTHON=str(fake))
    assert result.returncode == 0, result.stderr
    assert "installing python3-venv" in result.stderr and "creating .venv" in result.stderr
    assert "install -y -qq python3-venv" in _calls(checkout)
    assert "PYTHON=.venv/bin/python" in result.stdout
    assert (checkout / ".venv" / "bin" / "python").exists()
    # Second run: the venv is there, nothing is created or installed.
    again = _run(checkout, "ensure_venv", BASE_PYTHON=str(fake))
    assert again.returncode == 0 and "creating" not in again.stderr
    assert _calls(checkout).count("install") == 1


def test_a_working_python_needs_no_apt(checkout: Path) -> None:
    fake = _script(
        checkout.parent / "python3-ok",
        f'if [[ "$1" == "-m" && "$2" == "venv" ]]; then exec {sys.executable} -m venv '
        f'--without-pip "$3"; fi\nexec {sys.executable} "$@"\n',
    )
    result = _run(checkout, "ensure_venv", BASE_PYTHON=str(fake))
    assert result.returncode == 0, result.stderr
    assert "creating .venv" in result.stderr and _calls(checkout) == ""


def test_too_old_python_is_refused_with_the_version(checkout: Path) -> None:
    old = _script(
        checkout.parent / "python3-old",
        'if [[ "$1" == "--version" ]]; then echo "Python 3.9.2"; exit 0; fi\nexit 1\n',
    )
    result = _run(checkout, "ensure_venv", BASE_PYTHON=str(old))
    assert result.returncode == 1
    assert "Python 3.9.2 is too old" in result.stderr and ">= 3.11" in result.stderr
    assert not (checkout / ".venv").exists()


def test_install_happens_once_until_pyproject_changes(checkout: Path, tmp_path: Path) -> None:
    # An "active venv" whose python logs pip calls instead of installing.
    venv = tmp_path / "active"
    (venv / "bin").mkdir(parents=True)
    _script(
        venv / "bin" / "python",
        f'if [[ "$1" == "-m" && "$2" == "pip" ]]; then echo "pip $*" >> {tmp_path}/calls.log; '
        f'exit 0; fi\nexec {sys.executable} "$@"\n',
    )
    active = {"VIRTUAL_ENV": str(venv)}
    first = _run(checkout, "ensure_project test", **active)
    assert first.returncode == 0, first.stderr
    assert "into the active virtual environment" in first.stderr
    assert _calls(checkout).count("pip install") == 1 and "-e .[test]" in _calls(checkout)
    for code in ("ensure_project test", 'ensure_project ""'):  # a test install covers the demo
        again = _run(checkout, code, **active)
        assert again.returncode == 0 and "nothing to install" in again.stderr, again.stderr
    assert _calls(checkout).count("pip install") == 1
    assert not (checkout / ".venv").exists()
    # Control: a changed pyproject.toml installs again.
    with open(checkout / "pyproject.toml", "a") as toml:
        toml.write("\n# changed\n")
    changed = _run(checkout, 'ensure_project ""', **active)
    assert changed.returncode == 0 and "installing the project into" in changed.stderr
    assert _calls(checkout).count("pip install") == 2
