#!/usr/bin/env bash
# Sets everything up, then runs the main job: the default simulated experiment (thesis
# Fig. 3.8: 3D block, M = Q = 3, dense plant, sparse model, 0.4 mm sensor noise). Prints
# progress and the summary, writes out/default/{log.h5,summary.json,error.png,axes.png,points.png,twin.png}.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# shellcheck disable=SC1091
. .venv/bin/activate
msmpy run examples/default.yaml --out out/default "$@"
