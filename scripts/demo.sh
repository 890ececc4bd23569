#!/usr/bin/env bash
# Installs the project and starts the demo: robot-core with the PyBullet sim, and the console.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
"$PYTHON" -m pip install -q --disable-pip-version-check -e .
exec "$PYTHON" -m hexapod demo "$@"
