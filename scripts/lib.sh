# Shared by scripts/demo.sh and scripts/test.sh (sourced, not run).
#
# ensure_project EXTRAS   ensure_venv, then install_project EXTRAS ("" for the demo, "test")
#   Uses the active virtual environment, or else `.venv` in the checkout (created when missing,
#   with the python3-venv package installed through apt where `python3 -m venv` is missing), and
#   installs the project into it (editable) — but only when pyproject.toml or setup.py changed
#   since the last install (a stamp file in the environment holds their hash). Sets PYTHON.
#
# apt_install PACKAGE...  installs Debian/Ubuntu packages (through sudo when not root).

MIN_PYTHON="3.11"

say() { printf '%s\n' "$*" >&2; }
die() { say "error: $*"; exit 1; }

apt_install() {
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null 2>&1 || die "need root to install $*: run 'apt-get install $*' as root"
        sudo="sudo"
    fi
    command -v apt-get >/dev/null 2>&1 || die "no apt-get here: install $* with your system's package manager"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@" >/dev/null
}

_python_ok() {  # the interpreter runs and is new enough
    "$1" -c "import sys; sys.exit(sys.version_info < tuple(map(int, '$MIN_PYTHON'.split('.'))))" \
        2>/dev/null
}

_install_hash() {  # what an install depends on: the build files and the interpreter
    { cat pyproject.toml setup.py; "$PYTHON" -c "import sys; print(sys.version)"; } |
        sha256sum | cut -d' ' -f1
}

ensure_venv() {  # sets PYTHON, ENV_DIR and ENV_WHERE
    local base
    if [ -n "${VIRTUAL_ENV:-}" ]; then
        ENV_DIR="$VIRTUAL_ENV"
        ENV_WHERE="the active virtual environment ($VIRTUAL_ENV)"
        PYTHON="$VIRTUAL_ENV/bin/python"
        [ -x "$PYTHON" ] || die "VIRTUAL_ENV=$VIRTUAL_ENV has no bin/python: deactivate it or fix it"
        return 0
    fi
    ENV_DIR=".venv"
    ENV_WHERE=".venv"
    PYTHON=".venv/bin/python"
    _python_ok "$PYTHON" && return 0
    base="${BASE_PYTHON:-python3}"
    command -v "$base" >/dev/null 2>&1 ||
        die "$base not found: install Python >= $MIN_PYTHON (apt-get install python3 python3-venv)"
    _python_ok "$base" ||
        die "$("$base" --version 2>&1) is too old: the project needs Python >= $MIN_PYTHON"
    if ! "$base" -c "import ensurepip, venv" >/dev/null 2>&1; then
        say "installing python3-venv ('$base -m venv' is missing)…"
        apt_install python3-venv
        "$base" -c "import ensurepip, venv" >/dev/null 2>&1 ||
            die "'$base -m venv' is still missing after installing python3-venv"
    fi
    rm -rf .venv
    say "creating .venv with $("$base" --version 2>&1) ($(command -v "$base"))…"
    "$base" -m venv .venv
}

install_project() {  # EXTRAS: "" or "test"; needs ensure_venv first
    local extras="$1" kind="${1:-base}" want target="."
    want="$(_install_hash)"
    # One stamp per install kind ("base" or "test"); a test install is a base install too.
    if [ "$(cat "$ENV_DIR/.hexapod-installed-$kind" 2>/dev/null)" = "$want" ]; then
        say "the project is already installed in $ENV_WHERE (pyproject.toml unchanged): nothing to install"
        return 0
    fi
    [ -n "$extras" ] && target=".[$extras]"
    say "installing the project${extras:+ and its $extras extras} into $ENV_WHERE (pip; a few minutes the first time)…"
    "$PYTHON" -m pip install -q --disable-pip-version-check -e "$target"
    printf '%s\n' "$want" >"$ENV_DIR/.hexapod-installed-base"
    if [ -n "$extras" ]; then printf '%s\n' "$want" >"$ENV_DIR/.hexapod-installed-$kind"; fi
}

ensure_project() {
    ensure_venv
    install_project "$1"
}
