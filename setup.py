"""Build hook: ship the top-level ``web/`` folder (the console page) inside the wheel.

The page lives at the top of the checkout, beside the packages, so it cannot be package data
of ``server`` (setuptools takes package data only from inside a package). This copies it to
``server/web/`` in the build, which is where :data:`server.app.WEB_DIR` looks first in an
installed wheel; in a checkout (editable install, tests) the server uses ``web/`` itself.
It also builds D* Lite's hot loop, ``robot_core/planning/_dstar_core.c``, as an *optional* C
extension: without a C compiler or Python's headers the build goes on without it and the
planner runs its pure-Python search (``robot_core.planning.dstar_lite.COMPILED_AVAILABLE``).
Everything else about the build is in pyproject.toml.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_py import build_py

WEB_SOURCE = Path(__file__).resolve().parent / "web"


class BuildPyWithWeb(build_py):
    """``build_py`` that also copies ``web/`` to ``<build>/server/web``."""

    def run(self) -> None:
        super().run()
        if not (WEB_SOURCE / "index.html").is_file():
            raise SystemExit(f"cannot build: {WEB_SOURCE}/index.html is missing")
        shutil.copytree(WEB_SOURCE, Path(self.build_lib) / "server" / "web", dirs_exist_ok=True)


DSTAR_CORE = Extension(
    "robot_core.planning._dstar_core",
    sources=["robot_core/planning/_dstar_core.c"],
    extra_compile_args=["-O2"],
    optional=True,  # no compiler: the pure-Python D* Lite (same paths, slower)
)

setup(cmdclass={"build_py": BuildPyWithWeb}, ext_modules=[DSTAR_CORE])
