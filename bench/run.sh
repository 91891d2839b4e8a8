#!/usr/bin/env bash
# Runs every benchmark (C++ Google Benchmark, then msmpy vs numpy) on one core each (the
# FEM plant of bench_sim uses the OpenMP threads: OMP_NUM_THREADS=1 for one core),
# 3 repetitions, reporting medians: the command behind docs/benchmarks.md.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x build/bench/bench_core ] && [ -x build/bench/bench_sim ] || ./scripts/setup.sh
# shellcheck disable=SC1091
. .venv/bin/activate
./build/bench/bench_core --benchmark_min_time=0.5 --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_filter="${1:-.}" | grep -E "Benchmark|----|_median"
./build/bench/bench_sim --benchmark_min_time=0.5 --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_filter="${1:-.}" | grep -E "Benchmark|----|_median"
if [ -x build/bench/bench_perception ]; then  # built with PCL
  ./build/bench/bench_perception --benchmark_min_time=0.5 --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true --benchmark_filter="${1:-.}" | grep -E "Benchmark|----|_median"
fi
python -m pytest bench/bench_numpy.py -q --benchmark-columns=min,median --benchmark-sort=name
python bench/bench_stages.py
