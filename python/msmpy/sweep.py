"""Parameter sweeps over cell configs, on a local process pool or a Dask cluster.

A sweep file (YAML)::

    base: ../examples/default.yaml      # the config every run starts from (path relative to this file)
    mode: grid                          # grid (every combination) | random (``samples`` draws)
    samples: 20                         # random mode
    seed: 0                             # random mode: the draw
    parameters:                         # config keys (dotted paths of the YAML schema) -> values
      model.stiffness_factor: [0.25, 0.5, 1, 2, 4, 8]          # a list: grid values / random choices
      model.damping_factor: {min: 0.25, max: 4, log: true}     # a range: random mode only
      controller.type: [pa, broyden]
      seed: [1, 2, 3]
      jitter: [0.0]                     # special: move tool and feature points by up to this (m), seeded
    overrides: {run.duration: 10}       # fixed changes to the base

Every run gets its own folder ``OUT/runs/<id>`` (``id`` from its parameter values), so a
sweep is resumable: runs with a summary.json are not run again. A failing run is recorded
with its error and does not stop the sweep. Results: ``OUT/results.parquet`` and
``OUT/results.csv`` (swept values + the summary fields + run id + error), and
``OUT/sweep.png`` (success rate against the first parameter, one line per value of the
second).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Callable, Iterable, Optional

import numpy as np
import yaml

from . import _core

SUMMARY_FIELDS = ["converged", "end_reason", "time_to_converge_s", "initial_error_m", "final_error_m",
                  "max_tool_speed_mps", "max_reaction_force_N", "max_stretch_ratio", "final_stretch_ratio",
                  "periods", "lost_measurements", "wall_time_s", "realtime_factor"]


def load_sweep(path: str) -> dict:
    """Reads and checks a sweep file; errors name the key."""
    with open(path) as f:
        spec = yaml.safe_load(f) or {}
    if not isinstance(spec, dict):
        raise ValueError(f"sweep '{path}': expected a mapping at the top")
    unknown = set(spec) - {"base", "mode", "samples", "seed", "parameters", "overrides", "out"}
    if unknown:
        raise ValueError(f"sweep '{path}': unknown key(s) {sorted(unknown)}")
    if "base" not in spec:
        raise ValueError(f"sweep '{path}': base: missing (the config every run starts from)")
    spec["base"] = os.path.join(os.path.dirname(os.path.abspath(path)), spec["base"])
    spec.setdefault("mode", "grid")
    if spec["mode"] not in ("grid", "random"):
        raise ValueError(f"sweep '{path}': mode: expected grid | random, got '{spec['mode']}'")
    params = spec.get("parameters") or {}
    if not isinstance(params, dict) or not params:
        raise ValueError(f"sweep '{path}': parameters: expected a mapping of config keys to values")
    for key, values in params.items():
        if isinstance(values, dict):
            if spec["mode"] != "random" or not {"min", "max"} <= set(values):
                raise ValueError(f"sweep '{path}': parameters.{key}: a range {{min, max}} needs mode: random")
        elif not isinstance(values, list) or not values:
            raise ValueError(f"sweep '{path}': parameters.{key}: expected a non-empty list or {{min, max}}")
    return spec


def expand(spec: dict) -> list[dict]:
    """The parameter sets of a sweep, in a fixed order."""
    params = spec["parameters"]
    keys = list(params)
    if spec["mode"] == "grid":
        return [dict(zip(keys, combo)) for combo in itertools.product(*(params[k] for k in keys))]
    rng = np.random.default_rng(spec.get("seed", 0))
    out = []
    for _ in range(int(spec.get("samples", 10))):
        point = {}
        for k in keys:
            v = params[k]
            if isinstance(v, dict):
                lo, hi = float(v["min"]), float(v["max"])
                point[k] = float(math.exp(rng.uniform(math.log(lo), math.log(hi))) if v.get("log") else rng.uniform(lo, hi))
            else:
                point[k] = v[int(rng.integers(len(v)))]
        out.append(point)
    return out


def _set(tree: dict, dotted: str, value: Any) -> None:
    node = tree
    parts = dotted.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
        if not isinstance(node, dict):
            raise ValueError(f"config key '{dotted}': '{p}' is not a mapping in the config")
    node[parts[-1]] = value


def parse_assignments(items: Iterable[str]) -> dict:
    """``["controller.rho=40", "sensor.noise=none"]`` -> ``{"controller.rho": 40, ...}`` (values are YAML)."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"--set '{item}': expected KEY=VALUE, e.g. controller.rho=40")
        out[key.strip()] = yaml.safe_load(value)
    return out


def make_config(base_yaml: str, values: dict, overrides: Optional[dict] = None, source: str = "sweep run") -> str:
    """The YAML of one run: the base with the overrides and the swept values applied.
    ``jitter`` (m) moves every tool and feature point by a seeded uniform amount."""
    tree = yaml.safe_load(base_yaml)
    for k, v in {**(overrides or {}), **values}.items():
        if k == "jitter":
            continue
        _set(tree, k, v)
    jitter = float(values.get("jitter", (overrides or {}).get("jitter", 0.0)))
    if jitter > 0:
        rng = np.random.default_rng(int(tree.get("seed", 1)) + 7919)
        for group in ("tools", "features"):
            pts = np.array(tree[group]["points"], float)
            delta = rng.uniform(-jitter, jitter, pts.shape)
            if tree.get("object", {}).get("shape") == "disc":
                delta[:, 2] = 0
            tree[group]["points"] = (pts + delta).tolist()
    text = yaml.safe_dump(tree, sort_keys=False)
    _core.parse_config(text, source)  # validate now: a bad value fails with its key
    return text


def run_id(values: dict) -> str:
    return hashlib.sha1(json.dumps(values, sort_keys=True, default=str).encode()).hexdigest()[:12]


def run_task(task: dict) -> dict:
    """Runs one configuration (in a worker process); never raises."""
    out = task["out_dir"]
    row = {**task["values"], "run_id": task["run_id"], "error": ""}
    summary_path = os.path.join(out, "summary.json")
    try:
        if os.path.exists(summary_path):  # resumed: done before
            with open(summary_path) as f:
                summary = json.load(f)
        else:
            summary = json.loads(_core.run_experiment(_core.parse_config(task["config"], "sweep run"), out, True))
        row.update({k: summary.get(k) for k in SUMMARY_FIELDS})
    except Exception as e:  # recorded, the sweep goes on
        row.update({k: None for k in SUMMARY_FIELDS})
        row["converged"] = False
        row["error"] = f"{type(e).__name__}: {e}"
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, "error.txt"), "w") as f:
            f.write(row["error"] + "\n")
    return row


def tasks_of(spec: dict, out_dir: str) -> list[dict]:
    base = _core.load_config(spec["base"]).to_yaml()
    tasks = []
    for values in expand(spec):
        rid = run_id(values)
        tasks.append({"values": values, "run_id": rid, "out_dir": os.path.join(out_dir, "runs", rid),
                      "config": make_config(base, values, spec.get("overrides"))})
    return tasks


def _progress(done: int, total: int, quiet: bool, t0: float) -> None:
    if quiet:
        return
    width = 30
    filled = int(width * done / max(1, total))
    sys.stdout.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {time.time() - t0:5.0f} s")
    sys.stdout.flush()
    if done == total:
        sys.stdout.write("\n")


def execute(tasks: list[dict], workers: Optional[int] = None, scheduler: Optional[str] = None,
            quiet: bool = False) -> list[dict]:
    """Runs the tasks on a process pool (default) or the Dask scheduler at ``scheduler``."""
    rows: list[dict] = []
    t0 = time.time()
    if scheduler:
        from distributed import Client, as_completed as dask_completed

        with Client(scheduler) as client:
            futures = client.map(run_task, tasks, pure=False)
            for fut in dask_completed(futures):
                rows.append(fut.result())
                _progress(len(rows), len(tasks), quiet, t0)
    elif workers == 1:
        for task in tasks:
            rows.append(run_task(task))
            _progress(len(rows), len(tasks), quiet, t0)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for fut in as_completed([pool.submit(run_task, t) for t in tasks]):
                rows.append(fut.result())
                _progress(len(rows), len(tasks), quiet, t0)
    order = {t["run_id"]: i for i, t in enumerate(tasks)}
    return sorted(rows, key=lambda r: order[r["run_id"]])


def write_results(rows: list[dict], out_dir: str, params: Iterable[str]):
    import pandas as pd

    df = pd.DataFrame(rows)
    df.to_csv(os.path.join(out_dir, "results.csv"), index=False)
    df.to_parquet(os.path.join(out_dir, "results.parquet"), index=False)
    plot_success(df, list(params), os.path.join(out_dir, "sweep.png"))
    return df


def plot_success(df, params: list[str], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = params[0]
    group = next((p for p in params[1:] if p not in ("seed", "jitter")), None)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name, g in (df.groupby(group) if group else [("all", df)]):
        rate = g.groupby(x)["converged"].mean()
        ax.plot(rate.index, rate.values, "o-", label=f"{group} = {name}" if group else "success rate")
    if df[x].dtype.kind in "fi" and (df[x] > 0).all() and df[x].max() / df[x].min() > 8:
        ax.set_xscale("log")
    save_rate_figure(fig, ax, x, path)


def save_rate_figure(fig, ax, xlabel: str, path: str) -> str:
    """The common end of a success-rate figure: labels, range, grid, legend, PNG."""
    import matplotlib.pyplot as plt

    ax.set_xlabel(xlabel)
    ax.set_ylabel("success rate (converged)")
    ax.set_ylim(-0.05, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def run_sweep(path: str, out_dir: Optional[str] = None, workers: Optional[int] = None,
              scheduler: Optional[str] = None, quiet: bool = False):
    """Loads, runs (resuming) and tabulates a sweep; returns the results as a DataFrame."""
    spec = load_sweep(path)
    out_dir = out_dir or spec.get("out") or os.path.join("out", "sweeps", os.path.splitext(os.path.basename(path))[0])
    os.makedirs(out_dir, exist_ok=True)
    tasks = tasks_of(spec, out_dir)
    if not quiet:
        done = sum(os.path.exists(os.path.join(t["out_dir"], "summary.json")) for t in tasks)
        where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local processes"
        print(f"msmpy sweep: {len(tasks)} runs ({done} already done) on {where} -> {out_dir}")
    rows = execute(tasks, workers, scheduler, quiet)
    return write_results(rows, out_dir, spec["parameters"].keys())
