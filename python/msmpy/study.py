"""The comparison study of issue #4: the proposed approach against the baselines in the
thesis's comparison scenarios, many seeds per cell (measurement noise and a small
placement jitter), on the sweep engine (process pool or Dask).

    msmpy study comparison --out out/study [--seeds 20] [--workers N | --scheduler ADDR]

Writes ``OUT/results.parquet|csv`` (one row per run), ``OUT/comparison.csv`` and
``OUT/comparison.md`` (per cell and controller: success rate, median time to converge,
median final error, median max force, and for the perturbation cell the median time the
error settles under 1 mm after the perturbations stop), and ``OUT/<cell>.png`` (median
error curve per controller).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import numpy as np

from . import sweep as sw
from .experiment import read_log

#: The example configs the cells start from (run from the repository root, or pass --examples).
EXAMPLES = Path("examples")

#: cell -> (example config, fixed overrides, controllers). The thesis's figure each stands for
#: is in its name.
CELLS = {
    "fig3_18_no_noise": ("default.yaml", {"sensor.noise": "none"}, ["pa", "broyden", "local_ls", "wls"]),
    "fig3_19_noise": ("default.yaml", {}, ["pa", "broyden", "local_ls", "wls"]),
    "fig3_21_perturbations": ("fig3_21_perturbations.yaml", {}, ["pa", "broyden", "local_ls", "wls"]),
    "fig3_23_far_tools": ("fig3_23_far_tools.yaml", {}, ["pa", "broyden", "local_ls", "wls"]),
    "table4_1_S-N": ("table4_1_S-N.yaml", {}, ["pa", "pid"]),
    "table4_1_S-F": ("table4_1_S-F.yaml", {}, ["pa", "pid"]),
    "table4_1_L-N": ("table4_1_L-N.yaml", {}, ["pa", "pid"]),
    "table4_1_L-F": ("table4_1_L-F.yaml", {}, ["pa", "pid"]),
}

#: --quick: the same cells on a 300-node block for plant and model, short runs (tests).
QUICK = {"plant.nodes": 300, "model.nodes": 300, "plant.mass": 3.5e-4, "plant.stiffness": 13,
         "plant.damping": 0.13, "plant.dt": 0.0015, "tools.grasp_radius": 0.0, "run.duration": 4.0,
         "run.log_nodes_every": 0}


def tasks(out_dir: str, seeds: int, quick: bool = False, examples: Path = EXAMPLES) -> list[dict]:
    out = []
    for cell, (example, overrides, controllers) in CELLS.items():
        spec = {"base": str(examples / example), "mode": "grid",
                "parameters": {"controller.type": controllers, "seed": list(range(1, seeds + 1)), "jitter": [0.002]},
                "overrides": {**overrides, "run.log_nodes_every": 0, **(QUICK if quick else {})}}
        if quick and "perturbations" in cell:
            spec["overrides"]["run.duration"] = 6.0
        for t in sw.tasks_of(spec, os.path.join(out_dir, cell)):
            t["values"] = {"cell": cell, **t["values"]}
            out.append(t)
    return out


def settle_time(log: dict, after: float, threshold: float = 1e-3) -> float:
    """First time after `after` from which the true error stays under `threshold` (NaN: never)."""
    t, e = log["time"], log["error"]
    bad = np.nonzero((t >= after) & (e >= threshold))[0]
    if len(bad) == 0:
        return float(t[np.searchsorted(t, after)]) if np.any(t >= after) else float("nan")
    last = bad[-1]
    return float(t[last + 1]) if last + 1 < len(t) else float("nan")


def aggregate(df, out_dir: str):
    import pandas as pd

    settle = []
    for _, r in df.iterrows():
        s = float("nan")
        if r["cell"] == "fig3_21_perturbations" and not r["error"]:
            s = settle_time(read_log(os.path.join(out_dir, r["cell"], "runs", r["run_id"])), 30.0)
        settle.append(s)
    df = df.assign(settle_after_30s=settle)
    g = df.groupby(["cell", "controller.type"], sort=False)
    table = pd.DataFrame({
        "runs": g.size(),
        "success_rate": g["converged"].mean(),
        "median_time_to_converge_s": g["time_to_converge_s"].median(),
        "median_final_error_mm": 1e3 * g["final_error_m"].median(),
        "median_max_force_N": g["max_reaction_force_N"].median(),
        "median_settle_after_30s_s": g["settle_after_30s"].median(),
        "failed_runs": g["error"].apply(lambda s: int((s != "").sum())),
    }).reset_index()
    table.to_csv(os.path.join(out_dir, "comparison.csv"), index=False)
    with open(os.path.join(out_dir, "comparison.md"), "w") as f:
        cols = list(table.columns)
        f.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
        for _, r in table.iterrows():
            f.write("| " + " | ".join(f"{v:.3g}" if isinstance(v, float) else str(v) for v in r.values) + " |\n")
    return df, table


def plot_cells(df, out_dir: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for cell, g in df.groupby("cell", sort=False):
        fig, ax = plt.subplots(figsize=(7, 4))
        for ctrl, h in g.groupby("controller.type", sort=False):
            curves = []
            for _, r in h[h["error"] == ""].iterrows():
                log = read_log(os.path.join(out_dir, cell, "runs", r["run_id"]))
                curves.append((log["time"], log["error"]))
            if not curves:
                continue
            t_end = max(c[0][-1] for c in curves)
            grid = np.linspace(0, t_end, 300)
            # a run that stopped (converged or diverged) holds its last error
            stack = np.array([np.interp(grid, t, e) for t, e in curves])
            ax.plot(grid, 1e3 * np.median(stack, axis=0), label=f"{ctrl} (median of {len(curves)})")
        ax.set_yscale("log")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("error norm (mm)")
        ax.set_title(cell)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(os.path.join(out_dir, f"{cell}.png"))
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def comparison(out_dir: str, seeds: int = 20, workers: Optional[int] = None, scheduler: Optional[str] = None,
               quick: bool = False, quiet: bool = False, examples: Path = EXAMPLES):
    examples = Path(examples).resolve()
    if not (examples / "default.yaml").exists():
        raise ValueError(f"--examples: no default.yaml in '{examples}' (run from the repository root)")
    os.makedirs(out_dir, exist_ok=True)
    ts = tasks(out_dir, seeds, quick, examples)
    if not quiet:
        where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local processes"
        print(f"msmpy study comparison: {len(CELLS)} cells, {len(ts)} runs on {where} -> {out_dir}")
    rows = sw.execute(ts, workers, scheduler, quiet)
    import pandas as pd

    df = pd.DataFrame(rows)
    df.to_parquet(os.path.join(out_dir, "results.parquet"), index=False)
    df, table = aggregate(df, out_dir)
    df.to_csv(os.path.join(out_dir, "results.csv"), index=False)
    plot_cells(df, out_dir)
    return table
