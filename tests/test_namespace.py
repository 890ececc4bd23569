"""One namespace (issue 18): the sim, server, scenarios, benchmarks and drivers folders ship as
``hexapod.sim``, ``hexapod.server``, ... so installing the plugin adds no top-level ``sim`` or
``server`` to a user's environment.

The folders stay at the top of the checkout; ``hexapod/<name>`` links to each, and pyproject's
``[tool.hexapod.build]`` maps them for the wheel. Nothing may import a folder by its bare name:
the same file would load twice, as ``sim.camera`` and ``hexapod.sim.camera``.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
with open(ROOT / "pyproject.toml", "rb") as _f:
    PYPROJECT = tomllib.load(_f)
PACKAGE_DIRS: dict[str, str] = PYPROJECT["tool"]["hexapod"]["build"]["package-dirs"]
BARE = set(PACKAGE_DIRS.values())


def _python_files() -> list[Path]:
    listed = subprocess.run(
        ["git", "ls-files", "*.py"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout.split()
    return [ROOT / name for name in listed if not (ROOT / name).is_symlink()]


def _bare_imports(path: Path) -> list[str]:
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found += [f"{path.relative_to(ROOT)}:{node.lineno}: {n}" for n in names
                  if n.split(".")[0] in BARE]  # fmt: skip
    return found


def test_the_five_folders_are_mapped_and_linked_under_hexapod() -> None:
    assert set(PACKAGE_DIRS) == {f"hexapod.{f}" for f in BARE}
    assert sorted(BARE) == ["benchmarks", "drivers", "scenarios", "server", "sim"]
    for name, folder in PACKAGE_DIRS.items():
        link = ROOT / Path(*name.split("."))
        assert link.is_symlink(), f"{link} should link to ../{folder}"
        assert link.resolve() == (ROOT / folder).resolve()


def test_no_module_imports_a_folder_by_its_bare_name() -> None:
    files = _python_files()
    assert len(files) > 200, "the checkout's Python files were not listed"
    bare = [hit for path in files for hit in _bare_imports(path)]
    assert bare == [], "import these as hexapod.<name>:\n" + "\n".join(bare)


def test_the_scan_sees_a_bare_import(tmp_path: Path) -> None:
    """Control: the scan above would catch one."""
    sample = ROOT / "tests" / "_bare_import_sample.py"
    sample.write_text("from sim.camera import DepthCamera\nimport server.app\n")
    try:
        assert len(_bare_imports(sample)) == 2
    finally:
        sample.unlink()


def test_running_the_product_loads_no_bare_folder_name() -> None:
    """In a fresh interpreter: the CLI, the server, the sim backend, every scenario and every
    benchmark module imported, and no ``sim``/``server``/... module among what got loaded."""
    code = (
        "import importlib, sys\n"
        "import hexapod.cli, hexapod.server.app, hexapod.sim.backend, hexapod.drivers\n"
        "from hexapod.scenarios.registry import scenario_names\n"
        "from hexapod import benchmarks\n"
        "scenario_names()\n"
        "for module in benchmarks.BENCHMARKS.values(): importlib.import_module(module)\n"
        f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(BARE)!r}))\n"
    )
    out = (
        subprocess.run(
            [sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True, text=True
        )
        .stdout.strip()
        .splitlines()[-1]
    )
    assert out == "[]", f"loaded under a bare name: {out}"


def test_the_layer_contracts_name_every_launcher_side_module() -> None:
    """sim and drivers may import none of hexapod's own modules; the contracts list them one by
    one (they cannot forbid ``hexapod`` itself, which holds sim), so a new one must be added."""
    contracts = {c["name"]: c for c in PYPROJECT["tool"]["importlinter"]["contracts"]}
    own = sorted(
        f"hexapod.{p.stem}"
        for p in (ROOT / "hexapod").iterdir()
        if not p.is_symlink()
        and p.name not in ("__init__.py", "__main__.py", "__pycache__")
        and (p.suffix == ".py" or (p / "__init__.py").is_file())
    )
    assert "hexapod.client" in own and "hexapod.launcher" in own
    for source in ("hexapod.sim", "hexapod.drivers"):
        (contract,) = [c for c in contracts.values() if c["source_modules"] == [source]]
        missing = set(own) - set(contract["forbidden_modules"])
        assert not missing, f"{contract['name']!r} does not forbid {sorted(missing)}"
