"""Recorded studies on the sweep engine (process pool or Dask), many seeds per cell
(measurement noise and a small placement jitter).

    msmpy study comparison [--out out/comparison] [--seeds 20] [--workers N | --scheduler ADDR]
    msmpy study far_tools [--out out/far_tools] [--seeds 5]
    msmpy study arms [--out out/arms] [--seeds 3]

``comparison`` (issue #4): the proposed approach against the baselines in the thesis's
comparison scenarios. ``far_tools``: the same controllers with the tools moved step by step
from the default (near) placement to the Fig. 3.23 (far) one, at the thesis's 30 ms period
and, for the PA, at 60 ms and with a 60 ms prediction at 30 ms (FAR_VARIANTS): where each
controller stops converging. ``arms`` (the robot-cell issue): the chapter-4 experiments in the
simulated cell with the Viper arms against the kinematic tools (Table 4.1 with one arm and the
block held, Figs. 4.13-4.14's pushes, Figs. 4.16-4.18 on the block and the hemisphere, Figs.
4.23-4.24's feed-forward ablation), with the arms' joint-limit and joint-speed events.

Writes ``OUT/results.parquet|csv`` (one row per run), ``OUT/<study>.csv`` and
``OUT/<study>.md`` (per cell and controller: success rate, median time to converge, median
final error, median max force, and for the perturbation cell the share of runs whose error
settles under 1 mm for good after the perturbations stop, and their median settling time),
``OUT/<cell>.png`` (median error curve per controller) and, for far_tools,
``OUT/far_tools.png`` (success rate against the tool-feature distance).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import numpy as np

from . import _core
from . import sweep as sw
from .experiment import read_log

#: The example configs the cells start from (run from the repository root, or pass --examples).
EXAMPLES = Path("examples")

#: The PA, the model-free baselines and the PA's ablations (without b; with a
#: finite-difference model Jacobian).
WITH_ABLATIONS = ["pa", "broyden", "local_ls", "wls", "pa_no_b", "pa_fd"]

#: cell -> (example config, fixed overrides, controllers). The thesis's figure each stands for
#: is in its name.
#: The receding-horizon controller (controller.type mpc, issue "A receding-horizon
#: controller") runs beside the PA in every cell.
CELLS = {
    "fig3_18_no_noise": ("fig3_8_dense_plant_sparse_model.yaml", {"sensor.noise": "none"}, WITH_ABLATIONS + ["mpc"]),
    "fig3_19_noise": ("fig3_8_dense_plant_sparse_model.yaml", {}, WITH_ABLATIONS + ["mpc"]),
    "fig3_21_perturbations": ("fig3_21_perturbations.yaml", {}, ["pa", "broyden", "local_ls", "wls", "mpc"]),
    "fig3_23_far_tools": ("fig3_23_far_tools.yaml", {}, ["pa", "broyden", "local_ls", "wls", "mpc"]),
    "table4_1_S-N": ("table4_1_S-N.yaml", {}, ["pa", "pid", "mpc"]),
    "table4_1_S-F": ("table4_1_S-F.yaml", {}, ["pa", "pid", "mpc"]),
    "table4_1_L-N": ("table4_1_L-N.yaml", {}, ["pa", "pid", "mpc"]),
    "table4_1_L-F": ("table4_1_L-F.yaml", {}, ["pa", "pid", "mpc"]),
}

#: Seeds per cell and controller when not given.
DEFAULT_SEEDS = {"comparison": 20, "far_tools": 5, "arms": 3, "perception": 2}

#: arms: every cell with the Viper arms and with the kinematic tools.
ROBOT_TYPES = ["viper", "kinematic"]
#: Table 4.1 with an arm: the Viper 850 on the block's right (its x = 0 face is held, where the
#: thesis's Viper 650 held it), its stick leaning 45 degrees.
TABLE4_1_ARM = {
    "robots.arms": [
        {
            "model": "viper850",
            "position": [0.775, 0.0625, 0.0],
            "rotation": [0.0, 0.0, 3.141592653589793],
            "stick": 0.2,
            "tilt": 45,
        }
    ],
    "robots.max_joint_speed": 1.0,
}
#: cell -> (example config, fixed overrides, controllers): the chapter-4 experiments with arms
#: (their examples carry the arms; robots.type is swept over ROBOT_TYPES).
ARMS_CELLS = {
    **{f"table4_1_{c}_arm": (f"table4_1_{c}.yaml", TABLE4_1_ARM, ["pa"]) for c in ("S-N", "S-F", "L-N", "L-F")},
    "fig4_14_hemisphere_pushed": ("fig4_14_hemisphere_1_feature_2_arms_pushed.yaml", {}, ["pa"]),
    "fig4_16_block": ("fig4_16_block_2_arms.yaml", {}, ["pa", "pa_no_b"]),
    "fig4_16_hemisphere": ("fig4_16_hemisphere_2_arms.yaml", {}, ["pa", "pa_no_b"]),
}

#: perception: the loop closed on two simulated RGB-D cameras alone (the twin tracked on their
#: clouds, the features read from it), beside the same cell on markers.
CLOUD = {
    "sensor.type": "depth",
    "sensor.cameras": [
        {"position": [0.0625, -0.35, 0.5], "look_at": [0.0625, 0.0625, 0.03]},
        {"position": [0.5, 0.0625, 0.45], "look_at": [0.0625, 0.0625, 0.03]},
    ],
    "perception.type": "cloud",
    "perception.gain": 4,
    "perception.integral": 0.5,
}
#: ... and on the cameras' images, as the thesis's real cell (4.2): markers found in the colour
#: images of the same two RGB-D cameras (vpDot2) and lifted by their depth; the twin set on them.
RGBD = {"sensor.type": "rgbd", "sensor.cameras": CLOUD["sensor.cameras"], "perception.type": "image_markers"}
#: The controller keys the Table 4.1 examples set to the thesis's law, at the cell's defaults
#: (CellConfig.defaults(): the law the robustness zoo chose, docs/comparison.md).
DEFAULT_LAW = {
    k: _core.CellConfig.defaults()[k]
    for k in (
        "perception.projection",
        "controller.feedforward",
        "controller.quasi_static",
        "controller.pinv_damping",
        "controller.gain_near",
    )
}
#: ... and as the thesis's real cell had both (4.2): the markers from the images, the twin
#: tracked on the clouds of the same frames (perception.type image_markers+cloud).
RGBD_CLOUDS = {
    **RGBD,
    "perception.type": "image_markers+cloud",
    "perception.projection": 0,
    "perception.gain": CLOUD["perception.gain"],
    "perception.integral": CLOUD["perception.integral"],
}
#: ... and on the clouds alone with the texture of the colour images (KLT tracks pulling the
#: twin along the surface, the features read from it and the tracks near them).
RGBD_TEXTURE = {
    **CLOUD,
    "sensor.type": "rgbd",
    "perception.projection": 0,
    "perception.texture_points": 150,
}
#: How each case is seen and servoed: markers and clouds with the examples' thesis law; markers,
#: the cameras' images, the images with the twin on the clouds, and the clouds with the
#: texture, with the default law.
PERCEPTION_HOWS = {
    "markers": {},
    "cloud": CLOUD,
    "markers_default": DEFAULT_LAW,
    "rgbd": {**DEFAULT_LAW, **RGBD},
    "rgbd_clouds": {**DEFAULT_LAW, **RGBD_CLOUDS},
    "rgbd_texture": {**DEFAULT_LAW, **RGBD_TEXTURE},
}
#: Table 4.1's cells and Fig. 4.15 (S-N with a model 6x too stiff), each seen every way.
_PERCEPTION_CASES = {
    **{f"table4_1_{c}": (f"table4_1_{c}.yaml", {}) for c in ("S-N", "S-F", "L-N", "L-F")},
    "fig4_15_stiff_x6": ("table4_1_S-N.yaml", {"model.stiffness_factor": 6}),
}
PERCEPTION_CELLS = {
    f"{case}_{how}": (example, {**over, **seen}, ["pa"])
    for case, (example, over) in _PERCEPTION_CASES.items()
    for how, seen in PERCEPTION_HOWS.items()
}

#: far_tools: tool placements between fig3_8_dense_plant_sparse_model.yaml's (0) and fig3_23_far_tools.yaml's (1).
FAR_STEPS = (0.0, 0.25, 0.5, 0.75, 1.0)
FAR_CONTROLLERS = ["pa", "broyden", "local_ls", "wls"]


def _points(example: Path, group: str) -> np.ndarray:
    """(K, 3) tool or feature points of an example, read through the one config schema."""
    return np.asarray(getattr(_core.load_config(str(example)), group), float)


#: far_tools variants: cell suffix -> (overrides, controllers, period ms, prediction ms).
FAR_VARIANTS = {
    "": ({}, FAR_CONTROLLERS, 30, 30),
    "_T60ms": ({"controller.rho": 40}, ["pa"], 60, 60),  # the thesis's law at a 60 ms period
    # our extension: a 60 ms prediction (A and b over 2 periods), the command every 30 ms
    "_predict60ms": ({"controller.prediction_periods": 2}, ["pa"], 30, 60),
}


def far_cells(examples: Path = EXAMPLES) -> dict:
    """cell -> (example, overrides, controllers, labels): the Fig. 3.23 cell with its tools at
    near + s (far - near) for s in FAR_STEPS, in the FAR_VARIANTS; labelled with the mean
    distance from each tool to its nearest feature point. Plus Table 4.1's far cells with the
    PA's 60 ms variants."""

    def distance(tools, features) -> float:  # cm, mean over tools of the nearest feature
        d = np.linalg.norm(tools[:, None, :] - features[None, :, :], axis=2).min(axis=1)
        return round(100 * float(d.mean()), 2)

    far_example = examples / "fig3_23_far_tools.yaml"
    near, far = _points(examples / "fig3_8_dense_plant_sparse_model.yaml", "tools"), _points(far_example, "tools")
    features = _points(far_example, "features")
    cells = {}
    for step in FAR_STEPS:
        tools = near + step * (far - near)
        for suffix, (over, controllers, period, prediction) in FAR_VARIANTS.items():
            labels = {
                "far_step": step,
                "tool_distance_cm": distance(tools, features),
                "period_ms": period,
                "prediction_ms": prediction,
            }
            cells[f"far_{step:.2f}{suffix}"] = (
                "fig3_23_far_tools.yaml",
                {"tools.points": tools.round(5).tolist(), **over},
                controllers,
                labels,
            )
    # Table 4.1's far cells with the PA's 60 ms variants
    for case in ("S-F", "L-F"):
        example = f"table4_1_{case}.yaml"
        dist = distance(_points(examples / example, "tools"), _points(examples / example, "features"))
        for suffix, (over, _, period, prediction) in FAR_VARIANTS.items():
            if not suffix:  # the 30 ms runs are the comparison study's
                continue
            labels = {"tool_distance_cm": dist, "period_ms": period, "prediction_ms": prediction}
            cells[f"table4_1_{case}{suffix}"] = (example, over, ["pa"], labels)
    return cells


def cells_of(study: str, examples: Path = EXAMPLES) -> dict:
    """cell -> (example, overrides, controllers, labels, swept): `swept`, keys swept in every
    cell beside the controller and the seed."""
    if study == "comparison":
        return {c: (*v, {}, {}) for c, v in CELLS.items()}
    if study == "far_tools":
        return {c: (*v, {}) for c, v in far_cells(examples).items()}
    if study == "arms":
        return {c: (*v, {}, {"robots.type": ROBOT_TYPES}) for c, v in ARMS_CELLS.items()}
    if study == "perception":
        return {c: (*v, {}, {}) for c, v in PERCEPTION_CELLS.items()}
    raise ValueError(f"study: unknown study '{study}' (comparison | far_tools | arms | perception)")


#: --quick: the same cells on a 300-node block for plant and model, short runs (tests).
QUICK = {
    "plant.nodes": 300,
    "model.nodes": 300,
    "plant.mass": 3.5e-4,
    "plant.stiffness": 13,
    "plant.damping": 0.13,
    "plant.dt": 0.0015,
    "tools.grasp_radius": 0.0,
    "run.duration": 4.0,
    "run.log_nodes_every": 0,
}
#: far_tools --quick: a finer block, on which the near tools (far_0.00, with the 2 mm jitter)
#: and their feature points stay on distinct nodes (at 300 they shared one in 4 of 5 seeds).
QUICK_FAR = {"plant.nodes": 450, "model.nodes": 450}


def select_cells(cells: dict, patterns: Optional[str]) -> dict:
    """The cells whose name matches one of the comma-separated shell patterns (None: all);
    a pattern that matches nothing is an error listing the cells."""
    if not patterns:
        return cells
    import fnmatch

    chosen = {}
    for p in patterns.split(","):
        hit = {c: v for c, v in cells.items() if fnmatch.fnmatchcase(c, p.strip())}
        if not hit:
            raise ValueError(f"--cells: '{p.strip()}' matches no cell of the study ({', '.join(cells)})")
        chosen.update(hit)
    return {c: v for c, v in cells.items() if c in chosen}


def tasks(
    out_dir: str,
    seeds: int,
    quick: bool = False,
    examples: Path = EXAMPLES,
    study: str = "comparison",
    extra: Optional[dict] = None,
    cells: Optional[str] = None,
    controllers_only: Optional[tuple] = None,
) -> list[dict]:
    """The runs of a study; `extra` overrides config keys in every run (msmpy study --set);
    `cells`: comma-separated patterns of the cells to run (msmpy study --cells; None: all);
    `controllers_only`: run only these of each cell's controllers (msmpy study --controllers)."""
    out = []
    for cell, (example, overrides, controllers, labels, swept) in select_cells(
        cells_of(study, examples), cells
    ).items():
        if controllers_only:
            controllers = [c for c in controllers if c in controllers_only]
            if not controllers:
                continue
        spec = {
            "base": str(examples / example),
            "mode": "grid",
            "parameters": {
                "controller.type": controllers,
                **swept,
                "seed": list(range(1, seeds + 1)),
                "jitter": [0.002],
            },
            "overrides": {
                **overrides,
                "run.log_nodes_every": 0,
                **(QUICK if quick else {}),
                **(QUICK_FAR if quick and study == "far_tools" else {}),
                **(extra or {}),
            },
        }
        if quick and "perturbations" in cell:
            spec["overrides"]["run.duration"] = 6.0
        for t in sw.tasks_of(spec, os.path.join(out_dir, cell)):
            t["values"] = {"cell": cell, **labels, **t["values"]}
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


def error_during(log: dict, start: float, end: float) -> float:
    """Mean true error over [start, end) (NaN if the run stopped before `end`)."""
    t, e = log["time"], log["error"]
    if len(t) == 0 or t[-1] < end:
        return float("nan")
    return float(np.mean(e[(t >= start) & (t < end)]))


def aggregate(df, out_dir: str, study: str = "comparison"):
    import pandas as pd

    settle, during = [], []
    for _, r in df.iterrows():
        s = d = float("nan")
        if r["cell"] == "fig3_21_perturbations" and not r["error"]:
            log = read_log(os.path.join(out_dir, r["cell"], "runs", r["run_id"]))
            s = settle_time(log, 30.0)
            d = error_during(log, 5.0, 30.0)
        settle.append(s)
        during.append(d)
    df = df.assign(settle_after_30s=settle, error_during_perturbations=during)
    if "robots.type" in df.columns:  # the arms: how often and how much the safety slowed the tools
        slowed, least = [], []
        for _, r in df.iterrows():
            n = m = float("nan")
            if not r["error"]:
                v = read_log(os.path.join(out_dir, r["cell"], "runs", r["run_id"]))["slowdown"]
                n, m = float((v < 1).sum()), float(v.min()) if len(v) else float("nan")
            slowed.append(n)
            least.append(m)
        df = df.assign(slowed_periods=slowed, min_slowdown=least)
    keys = ["cell", "controller.type"] + [k for k in ("robots.type",) if k in df.columns]
    g = df.groupby(keys, sort=False)
    perturbed = g["cell"].first() == "fig3_21_perturbations"
    table = pd.DataFrame(
        {
            "runs": g.size(),
            "success_rate": g["converged"].mean(),
            "median_time_to_converge_s": g["time_to_converge_s"].median(),
            "median_final_error_mm": 1e3 * g["final_error_m"].median(),
            "median_max_force_N": g["max_reaction_force_N"].median(),
            # perturbation cell: share of runs that settle under 1 mm for good after t = 30 s, and
            # the median settling time of those
            "settled_after_30s_rate": g["settle_after_30s"].apply(lambda v: float(v.notna().mean())).where(perturbed),
            "median_settle_after_30s_s": g["settle_after_30s"].median(),
            # ... and how much the error moves while the perturbations act (mean over 5-30 s)
            "median_error_5_30s_mm": 1e3 * g["error_during_perturbations"].median(),
            "failed_runs": g["error"].apply(lambda s: int((s != "").sum())),
        }
    ).reset_index()
    if "robots.type" in df.columns:  # the arms: how fast the tools went, how often a joint was limited
        arms = pd.DataFrame(
            {
                "median_max_tool_speed_mps": g["max_tool_speed_mps"].median(),
                "median_saturated_periods": g["saturated_periods"].median(),
                "max_joint_limited_periods": g["joint_limited"].max(),
                "max_joint_speed_limited_periods": g["joint_speed_limited"].max(),
                "median_max_stretch": g["max_stretch_ratio"].median(),
                # the safety's slow-down (arm-side: joint margins, condition numbers, clearance)
                "max_slowed_periods": g["slowed_periods"].max(),
                "min_slowdown": g["min_slowdown"].min(),
            }
        ).reset_index()
        table = table.merge(arms, on=keys)
    if study == "perception":
        # What the controller read against the truth at the end (on clouds: the twin's feature
        # points; on markers: the noisy markers), the twin's own drift measure (on markers: from
        # the markers, open loop; on clouds: the largest cloud-to-twin distance), frames refused.
        read = []
        for _, r in df.iterrows():
            e = float("nan")
            if not r["error"]:
                log = read_log(os.path.join(out_dir, r["cell"], "runs", r["run_id"]))
                ok = log["measured"].astype(bool)
                if ok.any():
                    e = float(np.linalg.norm(log["measurement"][ok][-1] - log["truth"][ok][-1], axis=1).max())
            read.append(e)
        df = df.assign(read_to_truth_m=read)
        g = df.groupby(keys, sort=False)
        seen = pd.DataFrame(
            {
                # issue 26's measure: the runs that end within 2 mm of the target in truth
                "within_2mm_rate": g["final_error_m"].apply(lambda e: float((e < 2e-3).mean())),
                "median_read_to_truth_mm": 1e3 * g["read_to_truth_m"].median(),
                "median_final_twin_error_mm": 1e3 * g["final_twin_error_m"].median(),
                "median_lost_measurements": g["lost_measurements"].median(),
            }
        ).reset_index()
        table = table.merge(seen, on=keys)
    labels = [c for c in ("tool_distance_cm", "period_ms", "prediction_ms") if c in df.columns]
    if labels:
        table = table.merge(df.groupby(keys, sort=False)[labels].first().reset_index(), on=keys)
    table = table.dropna(axis=1, how="all")  # columns of checks no cell of the study has
    table.to_csv(os.path.join(out_dir, f"{study}.csv"), index=False)
    with open(os.path.join(out_dir, f"{study}.md"), "w") as f:
        cols = list(table.columns)
        f.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
        for _, r in table.iterrows():
            f.write("| " + " | ".join(f"{v:.3g}" if isinstance(v, float) else str(v) for v in r.values) + " |\n")
    return df, table


def plot_far(table, path: str) -> str:
    """Success rate against the tool-feature distance, one line per controller, period and prediction."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    table = table[table["cell"].str.startswith("far_")]
    groups = table.groupby(["controller.type", "period_ms", "prediction_ms"], sort=False)
    for k, ((ctrl, period, prediction), h) in enumerate(groups):
        h = h.sort_values("tool_distance_cm")
        label = f"{ctrl}, T = {period:.0f} ms" + (f", predicting {prediction:.0f} ms" if prediction != period else "")
        # distinct markers and dashes: lines that coincide stay visible
        ax.plot(
            h["tool_distance_cm"],
            h["success_rate"],
            marker="osD^v<"[k % 6],
            linestyle=("-", "--")[k % 2],
            markersize=8 - k,
            label=label,
        )
    return sw.save_rate_figure(fig, ax, "mean distance tool - nearest feature (cm)", path)


#: Line styles of the median curves, one per controller: coinciding curves stay visible.
CURVE_STYLES = ("-", "--", "-.", ":", (0, (6, 2, 1, 2, 1, 2)), (0, (1, 1)))


def plot_cells(df, out_dir: str) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for cell, g in df.groupby("cell", sort=False):
        fig, ax = plt.subplots(figsize=(7, 4))
        by = ["controller.type"] + [c for c in ("robots.type",) if c in g.columns]
        for k, (group, h) in enumerate(g.groupby(by, sort=False)):
            ctrl = ", ".join(group) if isinstance(group, tuple) else group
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
            ax.plot(
                grid,
                1e3 * np.median(stack, axis=0),
                linestyle=CURVE_STYLES[k % len(CURVE_STYLES)],
                label=f"{ctrl} (median of {len(curves)})",
            )
        ax.set_yscale("log")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("error norm (mm)")
        ax.set_title(cell)
        ax.grid(alpha=0.3, which="both")
        if ax.lines:
            ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(os.path.join(out_dir, f"{cell}.png"))
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def run_study(
    study: str,
    out_dir: str,
    seeds: int = 20,
    workers: Optional[int] = None,
    scheduler: Optional[str] = None,
    quick: bool = False,
    quiet: bool = False,
    examples: Path = EXAMPLES,
    extra: Optional[dict] = None,
    cells: Optional[str] = None,
    controllers: Optional[tuple] = None,
):
    """Runs (or resumes) a study; returns its table (one row per cell and controller).
    `extra`: config keys set in every run (e.g. {"safety.keep_direction": False}); `cells`:
    patterns of the cells to run (select_cells); `controllers`: only these controllers."""
    examples = Path(examples).resolve()
    if not (examples / "fig3_8_dense_plant_sparse_model.yaml").exists():
        raise ValueError(
            f"--examples: no fig3_8_dense_plant_sparse_model.yaml in '{examples}' (run from the repository root)"
        )
    os.makedirs(out_dir, exist_ok=True)
    ts = tasks(out_dir, seeds, quick, examples, study, extra, cells, controllers)
    if not ts:
        which = ",".join(controllers) if controllers else "each cell's own"
        raise ValueError(
            f"study {study}: no run to do (seeds {seeds}, cells {cells or 'all'}, controllers {which}): "
            "check --seeds, --cells and --controllers"
        )
    if not quiet:
        where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local processes"
        n = len(select_cells(cells_of(study, examples), cells))
        print(f"msmpy study {study}: {n} cells, {len(ts)} runs on {where} -> {out_dir}")
    rows = sw.execute(ts, workers, scheduler, quiet)
    import pandas as pd

    df = pd.DataFrame(rows)
    df.to_parquet(os.path.join(out_dir, "results.parquet"), index=False)
    df, table = aggregate(df, out_dir, study)
    df.to_csv(os.path.join(out_dir, "results.csv"), index=False)
    plot_cells(df, out_dir)
    if study == "far_tools":
        plot_far(table, os.path.join(out_dir, "far_tools.png"))
    return table


def comparison(out_dir: str, seeds: int = 20, **kwargs):
    """The comparison study (issue #4); see run_study."""
    return run_study("comparison", out_dir, seeds, **kwargs)
