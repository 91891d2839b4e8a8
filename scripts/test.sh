#!/usr/bin/env bash
# Sets everything up, then runs all tests: the C++ tests (ctest) and the Python tests (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# shellcheck disable=SC1091
. .venv/bin/activate
ctest --test-dir build --output-on-failure -j2 -LE python
python -m pytest -q tests/python
