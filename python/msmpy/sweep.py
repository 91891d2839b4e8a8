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
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Callable, Iterable, Optional

import numpy as np
import yaml

from . import _core

SUMMARY_FIELDS = [
    "converged",
    "end_reason",
    "time_to_converge_s",
    "initial_error_m",
    "final_error_m",
    "max_tool_speed_mps",
    "max_reaction_force_N",
    "max_stretch_ratio",
    "final_stretch_ratio",
    "periods",
    "lost_measurements",
    "saturated_periods",
    "held_periods",
    "gain_held_periods",
    "halted_periods",
    "max_twin_error_m",
    "final_twin_error_m",
    "mean_prediction_error_m",
    "wall_time_s",
    "realtime_factor",
]
#: Fields a summary writes only when they are not their default (here): plant_inversions, a FEM
#: plant's recovered element inversions (plant.inversion recover).
OPTIONAL_SUMMARY_FIELDS = {"plant_inversions": 0}
#: The robots' event counts (summary's robot_events, the arms' periods limited), one column each.
ROBOT_EVENT_FIELDS = ["joint_limited", "joint_speed_limited"]


def summary_values(summary: dict) -> dict:
    """A run's summary.json as a study's columns: SUMMARY_FIELDS, then the OPTIONAL_SUMMARY_FIELDS
    (their default where the summary leaves them out)."""
    return {
        **{k: summary.get(k) for k in SUMMARY_FIELDS},
        **{k: summary.get(k, v) for k, v in OPTIONAL_SUMMARY_FIELDS.items()},
    }


class _StrictLoader(yaml.SafeLoader):
    """YAML as the C++ schema reads it: a duplicate key is an error, not a silent last value."""


def _strict_mapping(loader, node, deep=False):
    seen = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key '{key}' (first at line {seen[key] + 1})", key_node.start_mark
            )
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _strict_mapping)


def load_yaml(text: str, source: str):
    """Parses YAML text; a syntax error or a duplicate key is a ValueError of one line naming
    `source`, the line and the column."""
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(e, "problem", None) or str(e)
        raise ValueError(f"{source}: {where}{problem}") from None


def load_sweep(path: str) -> dict:
    """Reads and checks a sweep file; errors name the key."""
    with open(path) as f:
        spec = load_yaml(f.read(), f"sweep '{path}'") or {}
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
            lo, hi = (
                _number(values["min"], path, f"parameters.{key}.min"),
                _number(values["max"], path, f"parameters.{key}.max"),
            )
            if not lo <= hi:
                raise ValueError(f"sweep '{path}': parameters.{key}: min {lo} is above max {hi}")
            if values.get("log") and lo <= 0:
                raise ValueError(f"sweep '{path}': parameters.{key}: log: true needs min > 0, got {lo}")
        elif not isinstance(values, list) or not values:
            raise ValueError(f"sweep '{path}': parameters.{key}: expected a non-empty list or {{min, max}}")
    samples = spec.get("samples", 10)
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise ValueError(f"sweep '{path}': samples: expected a whole number >= 1, got {samples!r}")
    if not isinstance(spec.get("overrides") or {}, dict):
        raise ValueError(f"sweep '{path}': overrides: expected a mapping of config keys, got {spec['overrides']!r}")
    return spec


def _number(v: Any, path: str, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"sweep '{path}': {key}: expected a finite number, got {v!r}")
    return float(v)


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
                point[k] = float(
                    math.exp(rng.uniform(math.log(lo), math.log(hi))) if v.get("log") else rng.uniform(lo, hi)
                )
            else:
                point[k] = v[int(rng.integers(len(v)))]
        out.append(point)
    return out


def _set(tree: dict, dotted: str, value: Any) -> None:
    node = tree
    parts = dotted.split(".")
    if not all(parts):
        raise ValueError(f"config key '{dotted}': an empty part (keys are section.key, e.g. run.duration)")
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
        out[key.strip()] = load_yaml(value, f"--set '{item}'")
    return out


def make_config(base_yaml: str, values: dict, overrides: Optional[dict] = None, source: str = "sweep run") -> str:
    """The YAML of one run: the base with the overrides and the swept values applied.
    ``jitter`` (m) moves every tool and feature point by a seeded uniform amount."""
    tree = load_yaml(base_yaml, source)
    if tree is None:
        _core.parse_config(base_yaml, source)  # an empty config is refused, saying where to start
    if not isinstance(tree, dict):
        raise ValueError(
            f"config '{source}': expected a mapping of sections (object, plant, ...), got a {type(tree).__name__}"
        )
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


def run_id(values: dict, config: str = "") -> str:
    """A run's identity: its swept values and its whole resolved config, so that a resumed
    sweep whose base or overrides changed runs the changed configs again."""
    text = json.dumps(values, sort_keys=True, default=str) + "\n" + config
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def _done(out: str) -> bool:
    """A run is done when its summary exists and it was not interrupted."""
    path = os.path.join(out, "summary.json")
    if not os.path.exists(path):
        return False
    with open(path) as f:
        return json.load(f).get("end_reason") != "interrupted"


_stopping = False  # set in a worker once it was told to stop: it starts no further run


def _on_stop(signum, frame):  # a worker's SIGTERM between runs (the C++ run has its own)
    global _stopping
    _stopping = True


def run_task(task: dict) -> dict:
    """Runs one configuration (in a worker process); never raises."""
    global _stopping
    out = task["out_dir"]
    row = {**task["values"], "run_id": task["run_id"], "error": ""}
    summary_path = os.path.join(out, "summary.json")
    if _stopping:  # the sweep is stopping: this run is left for the resume
        row.update({k: None for k in SUMMARY_FIELDS + list(OPTIONAL_SUMMARY_FIELDS) + ROBOT_EVENT_FIELDS})
        row.update(converged=False, end_reason="interrupted", error="not started: the sweep was stopped")
        return row
    try:
        if _done(out):  # resumed: done before
            with open(summary_path) as f:
                summary = json.load(f)
        else:
            stale = os.path.join(out, "error.txt")
            if os.path.exists(stale):
                os.remove(stale)
            # The sweep owns its run folders: an unfinished run's files are replaced.
            summary = json.loads(
                _core.run_experiment(_core.parse_config(task["config"], "sweep run"), out, True, overwrite=True)
            )
        row.update(summary_values(summary))
        events = summary.get("robot_events") or {}
        row.update({k: events.get(k) for k in ROBOT_EVENT_FIELDS})
        _stopping = _stopping or summary.get("end_reason") == "interrupted"
    except Exception as e:  # recorded, the sweep goes on
        row.update({k: None for k in SUMMARY_FIELDS + list(OPTIONAL_SUMMARY_FIELDS) + ROBOT_EVENT_FIELDS})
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
        try:
            config = make_config(base, values, spec.get("overrides"))
        except ValueError as e:
            raise ValueError(f"sweep run {json.dumps(values, default=str)}: {e}") from None
        rid = run_id(values, config)
        tasks.append({"values": values, "run_id": rid, "out_dir": os.path.join(out_dir, "runs", rid), "config": config})
    return tasks


def _exit_with_parent() -> None:
    """Worker initialiser: when the sweep's main process goes, however it went, the worker's
    run stops at its next period (SIGTERM, Linux's parent-death signal: end_reason
    interrupted, run again on resume) and the worker exits (a watch thread: a worker blocked
    on the pool's queue would otherwise wait for ever)."""
    import signal as _signal
    import threading

    parent = os.getppid()
    _signal.signal(_signal.SIGTERM, _on_stop)  # between runs; during one the run stops at its next period
    _signal.signal(_signal.SIGINT, _on_stop)  # Ctrl-C reaches the whole process group
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(_signal.SIGTERM))  # PR_SET_PDEATHSIG
    except OSError:  # not Linux: the watch thread below still ends the worker
        pass

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os.kill(os.getpid(), _signal.SIGTERM)  # stops a run in progress at its next period
        time.sleep(3.0)  # time to finish that period's log row and summary
        os._exit(143)  # the pool's queue would hold the worker for ever

    threading.Thread(target=watch, daemon=True).start()


def stale_runs(tasks: list[dict], out_dir: str) -> list[str]:
    """Run folders of an earlier version of the sweep (configs that changed since)."""
    runs = os.path.join(out_dir, "runs")
    ids = {t["run_id"] for t in tasks}
    return sorted(d for d in os.listdir(runs) if d not in ids) if os.path.isdir(runs) else []


def _progress(done: int, total: int, quiet: bool, t0: float) -> None:
    if quiet:
        return
    width = 30
    filled = int(width * done / max(1, total))
    sys.stdout.write(f"\r  [{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {time.time() - t0:5.0f} s")
    sys.stdout.flush()
    if done == total:
        sys.stdout.write("\n")


class SweepInterrupted(Exception):
    """Ctrl-C during a sweep: the pool is stopped; the same command resumes it."""

    def __init__(self, done: int, total: int):
        super().__init__(
            f"interrupted after {done} of {total} runs; run the same command again to resume "
            "(finished runs are kept, interrupted ones run again)"
        )


def execute(
    tasks: list[dict], workers: Optional[int] = None, scheduler: Optional[str] = None, quiet: bool = False
) -> list[dict]:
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
        # Spawned workers, not forks of this process: a fork of a process that has run OpenMP
        # code (libgomp's pool: ViSP's, the FEM's) or librealsense's threads can hang in the
        # child. Spawned, they are still this process's children (the parent-death signal).
        pool = ProcessPoolExecutor(
            max_workers=workers, initializer=_exit_with_parent, mp_context=multiprocessing.get_context("spawn")
        )
        try:
            for fut in as_completed([pool.submit(run_task, t) for t in tasks]):
                rows.append(fut.result())
                _progress(len(rows), len(tasks), quiet, t0)
        except KeyboardInterrupt:
            # Ctrl-C reaches the workers too; `kill -INT` of this process alone does not: SIGTERM
            # stops each worker's run at its next period (its log and summary finished).
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                if proc.is_alive():
                    proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            raise SweepInterrupted(len(rows), len(tasks)) from None
        pool.shutdown(wait=True)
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
    for name, g in df.groupby(group) if group else [("all", df)]:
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


def run_sweep(
    path: str,
    out_dir: Optional[str] = None,
    workers: Optional[int] = None,
    scheduler: Optional[str] = None,
    quiet: bool = False,
):
    """Loads, runs (resuming) and tabulates a sweep; returns the results as a DataFrame."""
    spec = load_sweep(path)
    out_dir = out_dir or spec.get("out") or os.path.join("out", "sweeps", os.path.splitext(os.path.basename(path))[0])
    os.makedirs(out_dir, exist_ok=True)
    tasks = tasks_of(spec, out_dir)
    if not quiet:
        done = sum(_done(t["out_dir"]) for t in tasks)
        where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local processes"
        print(f"msmpy sweep: {len(tasks)} runs ({done} already done) on {where} -> {out_dir}")
        stale = stale_runs(tasks, out_dir)
        if stale:
            print(
                f"msmpy sweep: {len(stale)} earlier runs in {os.path.join(out_dir, 'runs')} no longer match the "
                "sweep (its base or overrides changed): the changed configs run again"
            )
    rows = execute(tasks, workers, scheduler, quiet)
    return write_results(rows, out_dir, spec["parameters"].keys())
