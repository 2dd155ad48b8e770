#!/usr/bin/env bash
# Builds the `oodwatch` Python package (python/oodwatch, maturin and pyo3) from
# this checkout and installs it into the .venv of scripts/setup-python.sh, with
# what its tests need (python/oodwatch/test-requirements.txt, pinned).
#
# Usage: scripts/setup-python-package.sh
# Environment: OODWATCH_VENV (default <repo>/.venv).
set -euo pipefail
cd "$(dirname "$0")/.."

venv="${OODWATCH_VENV:-$PWD/.venv}"
scripts/setup-python.sh
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-input \
    -r python/oodwatch/test-requirements.txt
# maturin, the build backend, runs from the venv (no build isolation: the pinned
# one, and no download at build time).
PATH="$venv/bin:$PATH" "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    --no-input --no-build-isolation --force-reinstall --no-deps python/oodwatch
"$venv/bin/python" -c 'import oodwatch; print("setup-python-package: oodwatch", oodwatch.__version__, "from", oodwatch.__file__)'
