#!/usr/bin/env bash
# System packages the project needs: Debian's Chromium for the browser test and the page
# screenshots (never a browser downloaded by a test tool).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib.sh
if command -v chromium >/dev/null 2>&1 || [ -x /usr/bin/chromium ]; then
    exit 0
fi
say "installing chromium for the browser tests (apt)…"
apt_install chromium
