#!/usr/bin/env bash
# Runs every thesis scenario in examples/ and prints one line per run (the study behind
# docs/scenarios.md). Results land in out/examples/<name>/.
set -uo pipefail
cd "$(dirname "$0")/.."
[ -x build/apps/msm_cell ] || ./scripts/setup.sh
# shellcheck disable=SC1091
. .venv/bin/activate
for f in examples/*.yaml; do
  [ -L "$f" ] && continue  # default.yaml links to the example it runs
  n=$(basename "$f" .yaml)
  ./build/apps/msm_cell "$f" --out "out/examples/$n" --quiet
  python - "$n" <<'PY'
import json, sys
n = sys.argv[1]
s = json.load(open(f"out/examples/{n}/summary.json"))
t = s["time_to_converge_s"]
print(f"{n:42s} {s['end_reason'][:28]:28s} t_conv {t if t is None else round(t, 2)!s:>6} s  "
      f"final {1e3 * s['final_error_m']:6.2f} mm  stretch final {s['final_stretch_ratio']:.3f} max {s['max_stretch_ratio']:.3f}  "
      f"F_max {s['max_reaction_force_N']:.2f} N  x{s['realtime_factor']:.1f} real time")
PY
done
