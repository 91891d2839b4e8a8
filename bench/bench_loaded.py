"""The default loop beside a CPU-bound neighbour (issue "Robust by default, in real time":
threads that never hurt). Runs the same short experiment with the default threads and with
OMP_NUM_THREADS=1, each once on an idle machine and once beside processes spinning on all
cores but one, and prints the wall times and their ratios.

    python bench/bench_loaded.py [CONFIG] [--duration 1]

A default that is slower than one thread, loaded or not, is the failure this measures.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import subprocess
import sys
import time

from bench_loop import run_command


def _spin(stop) -> None:
    x = 0
    while not stop.is_set():
        x = (x * 1103515245 + 12345) % 2147483648


def run_once(config: str, duration: float, threads: str | None) -> float:
    env = dict(os.environ)
    env.pop("OMP_NUM_THREADS", None)
    if threads is not None:
        env["OMP_NUM_THREADS"] = threads
    cmd = run_command(config, "out/bench_loaded", ["identify.enabled=false", f"run.duration={duration}"])
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=False, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("config", nargs="?", default="examples/default.yaml")
    ap.add_argument("--duration", type=float, default=1.0)
    args = ap.parse_args()
    rows = []
    for loaded in (False, True):
        stop = mp.Event()
        spinners = (
            [mp.Process(target=_spin, args=(stop,)) for _ in range(max(1, (os.cpu_count() or 2) - 1))] if loaded else []
        )
        for p in spinners:
            p.start()
        try:
            default = run_once(args.config, args.duration, None)
            one = run_once(args.config, args.duration, "1")
        finally:
            stop.set()
            for p in spinners:
                p.join()
        rows.append((loaded, default, one))
    print(f"{'neighbour':>10} {'default threads (s)':>20} {'OMP_NUM_THREADS=1 (s)':>22} {'ratio':>7}")
    for loaded, default, one in rows:
        print(f"{'busy' if loaded else 'idle':>10} {default:20.2f} {one:22.2f} {default / one:7.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
