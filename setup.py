"""Build hooks: ship the top-level ``web/`` folder (the console page) inside the wheel, and map
packages to folders when pyproject.toml's ``[tool.hexapod.build]`` asks for it.

The page lives at the top of the checkout, beside the packages, so it cannot be package data
of the server (setuptools takes package data only from inside a package). This copies it to
the server package's ``web/`` folder in the build, which is where the server's ``WEB_DIR``
looks first in an installed wheel; in a checkout (editable install, tests) the server uses
``web/`` itself.

``[tool.hexapod.build]`` (absent: pyproject's ``[tool.setuptools.packages.find]`` decides)::

    packages = ["robot_core", "hexapod"]          # found in place, with their subpackages
    package-dirs = { "hexapod.sim" = "sim" }      # shipped as hexapod.sim from the sim/ folder

so a folder at the top of the checkout ships under the project's one namespace without moving.
Everything else about the build is in pyproject.toml.
"""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path
from typing import Any

from setuptools import find_packages, setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
WEB_SOURCE = ROOT / "web"
SERVER_FOLDER = "server"
"""The folder of the console server's package (it may ship under another name)."""


def build_table() -> dict[str, Any]:
    """pyproject.toml's ``[tool.hexapod.build]`` ({} when absent), checked."""
    with open(ROOT / "pyproject.toml", "rb") as f:
        table = tomllib.load(f).get("tool", {}).get("hexapod", {}).get("build", {})
    unknown = set(table) - {"packages", "package-dirs"}
    if unknown:
        raise SystemExit(f"[tool.hexapod.build]: unknown key(s) {sorted(unknown)}")
    for name, folder in table.get("package-dirs", {}).items():
        if not (ROOT / folder / "__init__.py").is_file():
            raise SystemExit(f"[tool.hexapod.build] package-dirs: {name} = {folder!r}: no package")
    return dict(table)


def packages_and_dirs(table: dict[str, Any]) -> tuple[list[str], dict[str, str]]:
    """Every package to ship and the folder of each mapped one."""
    dirs: dict[str, str] = dict(table.get("package-dirs", {}))
    mapped = [p for name in dirs for p in (name, f"{name}.*")]
    roots = [p for name in table.get("packages", []) for p in (name, f"{name}.*")]
    packages = find_packages(str(ROOT), include=roots, exclude=mapped)
    for name, folder in dirs.items():
        packages += [name] + [f"{name}.{sub}" for sub in find_packages(str(ROOT / folder))]
    return sorted(packages), dirs


def shipped_name(folder: str, dirs: dict[str, str]) -> str:
    """The package name the folder ``folder`` ships as."""
    return next((name for name, f in dirs.items() if f == folder), folder)


TABLE = build_table()
PACKAGES, PACKAGE_DIRS = packages_and_dirs(TABLE) if TABLE else ([], {})


class BuildPyWithWeb(build_py):
    """``build_py`` that also copies ``web/`` into the server package's build folder."""

    def run(self) -> None:
        super().run()
        if not (WEB_SOURCE / "index.html").is_file():
            raise SystemExit(f"cannot build: {WEB_SOURCE}/index.html is missing")
        server = Path(self.build_lib, *shipped_name(SERVER_FOLDER, PACKAGE_DIRS).split("."))
        shutil.copytree(WEB_SOURCE, server / "web", dirs_exist_ok=True)


if TABLE:
    setup(cmdclass={"build_py": BuildPyWithWeb}, packages=PACKAGES, package_dir=PACKAGE_DIRS)
else:
    setup(cmdclass={"build_py": BuildPyWithWeb})
