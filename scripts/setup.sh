#!/usr/bin/env bash
# Sets up a fresh machine for MEIA.
#   scripts/setup.sh        the main set-up (make demo, make test): system library for Open3D, a .venv
#                           with CPU torch first, then the package.
#   scripts/setup.sh test   the test-only system packages (make test): the Debian package chromium, which
#                           tests/eval/test_report.py drives headless to screenshot report.html.
# As root, missing Debian packages are installed with apt-get; otherwise the script says what to install.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

# apt_need <package> <why>: install a Debian package as root, or stop with the command to run.
apt_need() {
  if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
    echo "[setup] installing $1 ($2)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$1" >/dev/null
  else
    echo "[setup] $2: the system package $1 is missing; run 'sudo apt-get install $1' and retry" >&2
    exit 1
  fi
}

if [ "${1:-}" = "test" ]; then
  if ! command -v chromium >/dev/null && [ ! -x /usr/bin/chromium ]; then
    apt_need chromium "headless browser for the report.html screenshot test"
  fi
  echo "[setup] test packages: $( (command -v chromium || echo /usr/bin/chromium) )"
  exit 0
elif [ -n "${1:-}" ]; then
  echo "[setup] unknown argument '$1' (use no argument, or 'test')" >&2
  exit 2
fi

if ! ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; then
  apt_need libusb-1.0-0 "needed by open3d-cpu"
fi

if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
# torch first and pinned: an unpinned torch pulls a multi-GB CUDA build.
.venv/bin/python -m pip install -q "torch==2.13.0"
.venv/bin/python -m pip install -q -e ".[all,dev]"
echo "[setup] done: $(.venv/bin/python -c 'import meia; print("meia", meia.__version__)')"
