#!/usr/bin/env bash
# System packages the project needs: Debian's Chromium for the browser test and the page
# screenshots (never a browser downloaded by a test tool), and a C compiler with Python's
# headers for D* Lite's compiled hot loop (optional: without them `pip install` builds no
# extension and the planner runs its pure-Python search).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
if ! command -v cc >/dev/null 2>&1; then
    say "installing a C compiler and Python headers for the compiled D* Lite (apt)…"
    apt_install build-essential python3-dev
fi
if command -v chromium >/dev/null 2>&1 || [ -x /usr/bin/chromium ]; then
    exit 0
fi
say "installing chromium for the browser tests (apt)…"
apt_install chromium
