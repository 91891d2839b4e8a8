#!/usr/bin/env bash
# Sets everything up, then runs the main job: a simulated experiment that prints a summary
# and writes a plot (out/demo/demo.png).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# shellcheck disable=SC1091
. .venv/bin/activate
msmpy demo --out out/demo "$@"
