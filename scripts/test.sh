#!/usr/bin/env bash
# Installs what the tests need (the project with its test extras into the active virtual
# environment or .venv, and Debian's chromium) and runs every check: lint, format, types, layer
# rules, and the whole pytest suite (unit, property, sim, scenario, real-process and
# real-browser tests). Arguments go to pytest. A second run installs nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
ensure_project test
bash scripts/install-system.sh

echo "== ruff check";   "$PYTHON" -m ruff check .
echo "== ruff format";  "$PYTHON" -m ruff format --check .
echo "== mypy";         "$PYTHON" -m mypy
echo "== import rules"; "$PYTHON" -c "import sys; from importlinter.cli import lint_imports; sys.exit(lint_imports())"
echo "== pytest";       "$PYTHON" -m pytest "$@"
