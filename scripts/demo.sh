#!/usr/bin/env bash
# Sets everything up, then runs the main job: the default simulated experiment (the FEM foam
# block under gravity on a table, three tools holding patches, three feature points, the
# thesis's MSM as written (no identification), the twin set on the markers, 0.4 mm noise;
# examples/default.yaml). Prints progress and the summary, writes out/default/{log.h5,summary.json,error.png,axes.png,points.png,twin.png}.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
# shellcheck disable=SC1091
. .venv/bin/activate
msmpy run examples/default.yaml --out out/default "$@"
