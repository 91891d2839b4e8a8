#!/usr/bin/env python3
"""Every example's summary, to show that a redesign keeps results.

    python scripts/example_summaries.py --out before.json            # record
    python scripts/example_summaries.py --out after.json --compare before.json

Runs each examples/*.yaml (msmpy run, quiet) and keeps its summary.json less the wall-clock
fields (wall_time_s, realtime_factor, phase_wall_s, stage_wall_s, max_qp_time_s, overruns); --compare lists every
example whose summary differs from the recorded one, field by field (exit 1 if any).
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
WALL_CLOCK = {"wall_time_s", "realtime_factor", "phase_wall_s", "stage_wall_s", "max_qp_time_s", "overruns"}


def summaries(pattern):
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for cfg in sorted((ROOT / "examples").glob(pattern)):
            run = pathlib.Path(tmp) / cfg.stem
            p = subprocess.run(
                [sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(run), "--quiet"],
                capture_output=True,
                text=True,
            )
            summary_file = run / "summary.json"
            if summary_file.exists():
                s = json.loads(summary_file.read_text())
                out[cfg.stem] = {k: v for k, v in s.items() if k not in WALL_CLOCK}
            else:
                out[cfg.stem] = {"exit": p.returncode, "stderr": p.stderr.strip().splitlines()[-1:]}
            print(f"{cfg.stem}: {out[cfg.stem].get('end_reason', out[cfg.stem].get('stderr'))}", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="where the summaries go (JSON)")
    ap.add_argument("--compare", help="a recorded file to compare with")
    ap.add_argument(
        "--ignore", nargs="*", default=[], help="fields left out of the comparison (a field added on purpose)"
    )
    ap.add_argument("--examples", default="*.yaml", help="glob in examples/ (default *.yaml)")
    a = ap.parse_args()
    now = summaries(a.examples)
    pathlib.Path(a.out).write_text(json.dumps(now, indent=1, sort_keys=True) + "\n")
    if not a.compare:
        return 0
    before = json.loads(pathlib.Path(a.compare).read_text())
    changed = 0
    for name in sorted(set(before) | set(now)):
        b, n = before.get(name, {}), now.get(name, {})
        diff = {
            k: (b.get(k), n.get(k))
            for k in sorted(set(b) | set(n))
            if k not in WALL_CLOCK | set(a.ignore) and b.get(k) != n.get(k)
        }
        if diff:
            changed += 1
            print(f"{name}: " + "; ".join(f"{k}: {x!r} -> {y!r}" for k, (x, y) in diff.items()))
    print(f"{changed} of {len(now)} examples changed")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
