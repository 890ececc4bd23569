#!/usr/bin/env bash
# Installs the project (into the active virtual environment, or .venv in the checkout) and
# starts the demo: robot-core with the PyBullet sim, and the console. Options go to
# `hexapod demo` (e.g. --port 8001 --scene empty). A second run installs nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
ensure_project ""
say "starting the demo (Ctrl-C stops it)…"
exec "$PYTHON" -m hexapod demo "$@"
