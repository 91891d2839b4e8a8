"""The whole default closed loop against real time (issue "Robust by default, in real time").
Runs the default cell (examples/default.yaml: the FEM plant, the twin set on the markers,
the quasi-static A, the log) for a fixed servo time without stopping at convergence, then
the same with one part of the controller's work switched off at a time, and prints the wall
time per 30 ms period and the real-time factor (the summary's `realtime_factor`: simulated
servo time / wall time of the servo loop; 1 is real time).

    python bench/bench_loop.py [CONFIG] [--duration 2]

The rows say where a period's time goes: the difference between the default and a row
without the projection (or the quasi-static A) is that part's cost; the row without both
is the plant, the twin's step, the tangent A and the log; the last, the P law without the
projection, is the simulated plant, the twin's step and the log alone. "The cell alone" is a
period less the simulated world's advance (the summary's stage_wall_s: what a real cell would
compute); the stages of the defaults' period follow the table.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

VARIANTS = (
    ("the defaults (the quasi-static A every 2nd period)", []),
    ("the quasi-static A every period", ["controller.quasi_static_refresh=1"]),
    ("first order within 10 % (the default before)", ["controller.quasi_static_tolerance=0.1"]),
    ("the plain damped inverse (energy_weight 0)", ["controller.energy_weight=0"]),
    ("quasi-static A every 3rd period", ["controller.quasi_static_refresh=3"]),
    ("the A's table contacts bearing, not touching", ["controller.table_contacts=bearing"]),
    ("without the projection on the markers", ["perception.projection=0"]),
    ("one-period (tangent) A instead of the quasi-static", ["controller.quasi_static=false"]),
    ("without both", ["perception.projection=0", "controller.quasi_static=false"]),
    ("no model-based law (nearest-tool P), no projection", ["controller.type=nearest_p", "perception.projection=0"]),
)


def run_command(config: str, out: str, sets: list[str]) -> list[str]:
    """`python -m msmpy run CONFIG` into `out` (overwritten, quiet), with --set for each of `sets`."""
    cmd = [sys.executable, "-m", "msmpy", "run", config, "--out", out, "--overwrite", "--quiet", "--no-plot"]
    for s in sets:
        cmd += ["--set", s]
    return cmd


def run_once(config: str, duration: float, sets: list[str], out: str) -> dict:
    cmd = run_command(config, out, [f"run.duration={duration}", "run.converge_hold=1000", *sets])
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?", default="examples/default.yaml")
    ap.add_argument("--duration", type=float, default=2.0)
    args = ap.parse_args()
    print(
        f"{'variant':<52} {'ms per period':>14} {'real-time factor':>17} {'the cell alone, ms':>19} {'its factor':>11}"
    )
    stages = None
    for name, sets in VARIANTS:
        s = run_once(args.config, args.duration, sets, "out/bench_loop")
        n = s["periods"]
        period_s = s["wall_time_s"] / n
        control_period = period_s * s["realtime_factor"]  # the control period, s
        cell_s = period_s - s.get("stage_wall_s", {}).get("world", 0.0) / n  # less the simulated world
        print(
            f"{name:<52} {1e3 * period_s:>14.1f} {s['realtime_factor']:>17.2f} {1e3 * cell_s:>19.1f}"
            f" {control_period / cell_s:>11.2f}"
        )
        if stages is None:
            stages = (s.get("stage_wall_s", {}), n)
    print("\nthe defaults, per stage (the summary's stage_wall_s), ms per period:")
    for stage, seconds in sorted(stages[0].items(), key=lambda kv: -kv[1]):
        print(f"  {stage:<10} {1e3 * seconds / stages[1]:8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
