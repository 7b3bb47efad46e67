# Sourced by scripts/demo and scripts/test: make .venv ready, idempotently.
#  - system library libusb-1.0-0 (Open3D's wheel loads it): installed when root, else the command to run
#  - .venv with the package and its dev and cluster extras, reinstalled only when pyproject.toml or setup.py changed
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

PYTHON_BIN=${PYTHON:-python3}
if ! command -v "$PYTHON_BIN" >/dev/null 2>&1; then
    echo "vantage setup: $PYTHON_BIN not found; install Python 3.11 or newer" >&2; exit 1
fi
if ! "$PYTHON_BIN" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "vantage setup: Python 3.11+ needed, $("$PYTHON_BIN" -V) found (set PYTHON=python3.11)" >&2; exit 1
fi

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else return 1; fi; }

have_libusb() {
    ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0' && return 0
    ls /usr/lib/*/libusb-1.0.so.0 /lib/*/libusb-1.0.so.0 /usr/lib/libusb-1.0.so.0 >/dev/null 2>&1
}
if [ "$(uname -s)" = Linux ] && ! have_libusb; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "vantage setup: installing libusb-1.0-0 (Open3D needs it)" >&2
        apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 >/dev/null
    else
        echo "vantage setup: Open3D needs libusb-1.0.so.0; run: sudo apt-get install -y libusb-1.0-0" >&2
        exit 1
    fi
fi

if [ ! -x .venv/bin/python ]; then
    if ! "$PYTHON_BIN" -m venv .venv >/dev/null 2>&1; then
        rm -rf .venv
        if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
            apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null
            "$PYTHON_BIN" -m venv .venv
        else
            echo "vantage setup: Python's venv module is missing; run: sudo apt-get install -y python3-venv" >&2
            exit 1
        fi
    fi
fi

stamp=$(cat pyproject.toml setup.py | "$PYTHON_BIN" -c 'import hashlib,sys; print(hashlib.sha256(sys.stdin.buffer.read()).hexdigest())')
if [ "$(cat .venv/.setup-stamp 2>/dev/null || true)" != "$stamp" ]; then
    echo "vantage setup: installing the package and its dependencies into .venv (first run takes a few minutes)" >&2
    .venv/bin/python -m pip install --quiet --upgrade pip
    .venv/bin/python -m pip install --quiet -e '.[dev,cluster]'
    echo "$stamp" > .venv/.setup-stamp
fi
