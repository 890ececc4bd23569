#!/usr/bin/env bash
# Installs what the tests need and runs every check: lint, format, types, layer rules, and the
# whole pytest suite (unit, property, sim, scenario, real-process and real-browser tests).
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"

bash scripts/install-system.sh
"$PYTHON" -m pip install -q --disable-pip-version-check -e '.[test]'

echo "== ruff check";   "$PYTHON" -m ruff check .
echo "== ruff format";  "$PYTHON" -m ruff format --check .
echo "== mypy";         "$PYTHON" -m mypy
echo "== import rules"; "$PYTHON" -c "import sys; from importlinter.cli import lint_imports; sys.exit(lint_imports())"
echo "== pytest";       "$PYTHON" -m pytest "$@"
