#!/usr/bin/env bash
# The Python module: builds and installs it as a user would (`pip install
# --no-build-isolation .` into a venv made with --system-site-packages from Debian's
# interpreter, whose numpy, pytest, hypothesis and meshio are Debian's packages), then runs
# its tests (tests/python) with pytest from outside the source tree, so that the installed
# package is the one imported.
#
# The CMake build of the module is build-python/cmake (the libraries again, position
# independent: 4 minutes on 2 cores from a fresh clone without ccache, seconds when unchanged
# or cached; ccache is used when installed); the tests take about 10 seconds.
# Usage: scripts/python-check.sh [pytest arguments]
set -euo pipefail
cd "$(dirname "$0")/.."
root="$(pwd)"
# Debian's interpreter: the python3-* packages belong to it (a pyenv one may come first on PATH).
python=/usr/bin/python3
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$python" -m venv --system-site-packages "$work/venv"
"$work/venv/bin/pip" install --no-build-isolation --no-deps --no-index -q "$root"
cd "$work"
"$work/venv/bin/python" -m pytest -q -p no:cacheprovider "$root/tests/python" "$@"
