"""The robustness benchmark (issue "Robust by default, in real time"): a zoo of worlds no
controller setting was tuned on, the finite-element plant drawn over materials, shapes,
model meshes, grasps, tool and feature counts and taught targets, each world run with the
PA as a config leaves it (the cell's defaults), Broyden's model-free estimator and the
nearest-tool P law.

    msmpy study robustness [--worlds 72] [--out out/robustness] [--workers N | --scheduler ADDR]
                           [--controllers pa,broyden,nearest_p] [--set KEY=VALUE ...] [--collect]

``--collect`` tabulates the runs finished so far (a study still running or stopped) without
running anything.

A world is drawn from its index alone (numpy's default_rng(world)), so world 17 is the same
world on every machine and in every subset; ``--set`` applies a controller setting to the PA
runs only (the candidates the defaults were chosen from, docs/comparison.md). Every world's
config says only what a user of a new object knows: its geometry, the plant's physics, the
tools, the features, the taught target, the camera's noise, the model's node count, gravity
and table; nothing of the controller.

Success: every feature point within 2 mm of its target for 0.5 s, within 10 s of servoing.
"""

from __future__ import annotations

import json
import math
import os
from typing import Optional

import numpy as np
import yaml

from . import sweep as sw

#: The shapes: object section, the top surface's candidate points, the height.
SHAPES = ("block", "hemisphere", "plate", "bar")
#: Materials: E (Pa), nu, density (kg/m^3), Rayleigh (alpha 1/s, beta s): no damping to strong (alpha 50 1/s).
YOUNG = (2e3, 5e3, 15e3, 50e3)
POISSON = (0.2, 0.3, 0.45)
DENSITY = (100.0, 300.0, 1000.0)
RAYLEIGH = ((0.0, 0.0), (2.0, 0.0), (5.0, 0.0), (20.0, 0.0), (50.0, 0.0))  # beta would shrink the explicit step 100x
#: Plant node counts and the model's mesh relative to the plant's (never the plant's own).
PLANT_NODES = (600, 1000, 1500)
MODEL_RATIO = (0.4, 0.7, 1.3)
#: Grasps: a single node (0) or a patch of about 1 cm.
GRASP = (0.0, 0.009)
#: The PA as a config leaves it: the cell's defaults (CellConfig.defaults()), chosen on this
#: zoo (docs/comparison.md, "The robustness zoo"): the twin set on the markers, the
#: quasi-static A with a damped inverse, no feed-forward term, the model's parameters as the
#: config leaves them.
DEFAULT_PA: dict = {}
#: The thesis's own law (3.70), the cell's defaults before the zoo chose them
#: (CellConfig.thesis_default()'s controller keys): one-period A and b, Moore-Penrose, the
#: twin open loop.
THESIS_PA = {
    "perception.projection": 0,
    "controller.feedforward": True,
    "controller.quasi_static": False,
    "controller.pinv_damping": 0,
    "controller.gain_near": 0,
}
#: The defaults with the model identified before servoing (2.7 s of excitation).
IDENTIFIED_PA = {"identify.enabled": True}
#: The controllers compared.
CONTROLLERS = ("pa", "broyden", "nearest_p")
#: A slumping world is not a foam: rho g h / E above this is drawn again.
MAX_SAG = 0.12


def _object(shape: str) -> tuple[dict, float]:
    if shape == "block":
        return {"shape": "block", "size": [0.125, 0.125, 0.0625]}, 0.0625
    if shape == "plate":
        return {"shape": "block", "size": [0.16, 0.16, 0.015]}, 0.015
    if shape == "bar":
        return {"shape": "block", "size": [0.24, 0.04, 0.04]}, 0.04
    return {"shape": "hemisphere", "radius": 0.06}, 0.06


def _surface_point(shape: str, rng: np.random.Generator) -> np.ndarray:
    """A point of the top surface, away from its edges."""
    if shape == "hemisphere":
        theta, phi = rng.uniform(math.radians(15), math.radians(55)), rng.uniform(0, 2 * math.pi)
        return 0.06 * np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])
    (sx, sy, sz) = _object(shape)[0]["size"]
    mx, my = min(0.015, 0.25 * sx), min(0.012, 0.25 * sy)
    return np.array([rng.uniform(mx, sx - mx), rng.uniform(my, sy - my), sz])


def _spread(shape: str, rng: np.random.Generator, count: int, apart: float, avoid: list) -> list:
    """`count` surface points at least `apart` from each other and from `avoid`: drawn one by
    one, and drawn again from the first when the first ones leave no room for the rest (a
    placement that fits the first time draws as it always did)."""
    for _ in range(50):
        out: list = []
        for _ in range(2000):
            if len(out) == count:
                return out
            p = _surface_point(shape, rng)
            if all(np.linalg.norm(p - q) >= apart for q in out + avoid):
                out.append(p)
        if len(out) == count:
            return out
    raise RuntimeError(f"zoo: cannot place {count} points {apart} m apart on the {shape}")


CONVERGE_THRESHOLD = 0.002  # m: success is every feature within it, held 0.5 s, within 10 s


def world(index: int) -> tuple[dict, dict]:
    """World `index`: (labels, config tree). Drawn from default_rng(index) alone."""
    rng = np.random.default_rng(index)
    shape = SHAPES[index % len(SHAPES)]  # every shape equally often
    obj, height = _object(shape)
    while True:
        young, poisson, density = rng.choice(YOUNG), rng.choice(POISSON), rng.choice(DENSITY)
        if density * 9.81 * height / young <= MAX_SAG:
            break
    alpha, beta = RAYLEIGH[rng.integers(len(RAYLEIGH))]
    plant_nodes = int(rng.choice(PLANT_NODES))
    model_nodes = max(150, int(round(plant_nodes * rng.choice(MODEL_RATIO))))
    grasp = float(rng.choice(GRASP))
    tools = int(rng.integers(1, 5))
    features = int(rng.integers(1, min(4, tools + 1) + 1))
    apart = {"block": 0.035, "hemisphere": 0.03, "plate": 0.04, "bar": 0.045}[shape]
    tool_points = _spread(shape, rng, tools, apart if tools > 1 else 0.0, [])
    feature_points = _spread(shape, rng, features, 0.015, [p for p in tool_points])
    stroke = rng.uniform(0.005, 0.020)  # the tools' taught displacement, m
    velocities = []
    for _ in range(tools):
        d = rng.normal(size=3)
        d[2] = abs(d[2]) * 0.5  # up or along the surface: a push into the table is not a target
        velocities.append((stroke * d / np.linalg.norm(d)).round(5).tolist())
    labels = {
        "world": index,
        "shape": shape,
        "young_kPa": young / 1e3,
        "poisson": float(poisson),
        "density": float(density),
        "rayleigh_alpha": alpha,
        "rayleigh_beta": beta,
        "plant_nodes": plant_nodes,
        "model_nodes": model_nodes,
        "grasp_radius_mm": 1e3 * grasp,
        "tools": tools,
        "features": features,
        "stroke_mm": round(1e3 * stroke, 2),
    }
    config = {
        "scenario": f"zoo_{index}",
        "seed": int(index) + 1,
        "object": obj,
        "plant": {
            "physics": "fem",
            "nodes": plant_nodes,
            "young": float(young),
            "poisson": float(poisson),
            "density": float(density),
            "rayleigh": [alpha, beta],
            "gravity": [0, 0, -9.81],
            "table": {"height": 0, "friction": 0.5},
        },
        "model": {"nodes": model_nodes, "gravity": [0, 0, -9.81], "table": {"height": 0, "friction": 0.5}},
        "tools": {"points": [p.round(5).tolist() for p in tool_points], "max_speed": 0.05, "grasp_radius": grasp},
        "features": {"points": [p.round(5).tolist() for p in feature_points]},
        "target": {"mode": "teach", "motions": [{"duration": 1.0, "velocities": velocities}], "settle": 2.0},
        "sensor": {"noise": "uniform", "amplitude": 0.0004},
        "run": {"duration": 10, "converge_threshold": CONVERGE_THRESHOLD, "converge_hold": 0.5, "log_nodes_every": 0},
    }
    return labels, config


def tasks(
    out_dir: str,
    worlds: int = 72,
    controllers=CONTROLLERS,
    pa_settings: Optional[dict] = None,
    first: int = 0,
    world_settings: Optional[dict] = None,
) -> list[dict]:
    """The runs: every world (first .. first + worlds - 1) with every controller; `pa_settings`
    (config keys) apply to the model-based controllers' runs only (the PA's, pa*, and the
    MPC's), not to the baselines'; `world_settings` (config keys) to every run, e.g.
    target.min_displacement (another zoo: other run folders)."""
    out = []
    for w in range(first, first + worlds):
        labels, tree = world(w)
        base = yaml.safe_dump(tree, sort_keys=False)
        for ctrl in controllers:
            model_based = ctrl.startswith("pa") or ctrl == "mpc"
            overrides = {
                **(world_settings or {}),
                "controller.type": ctrl,
                **(pa_settings or {} if model_based else {}),
            }
            config = sw.make_config(base, {}, overrides, f"zoo world {w}")
            values = {**labels, "controller.type": ctrl}
            rid = sw.run_id(values, config)
            out.append(
                {"values": values, "run_id": rid, "out_dir": os.path.join(out_dir, "runs", rid), "config": config}
            )
    return out


def table(df):
    """Per controller (and shape): converged share, median time to converge (converged runs),
    median final error, median saturated periods, median one-period prediction error, the
    runs the model watchdog stopped, the plant faults (an element inverted), the runs through
    an element's inversion (plant.inversion recover); the overall rows
    first. Runs that could not start are left out of the rates and counted in `errors`; so
    are, for every controller, the worlds whose taught motion itself broke the plant
    (`untaught`: no target) and those whose features start within the success threshold
    (`already_there`: the taught stroke moved them less; no controller's test)."""
    import pandas as pd

    def rows(g, by):
        return pd.DataFrame(
            {
                "runs": g.size(),
                "converged": g["converged"].mean(),
                "median_time_s": g.apply(lambda h: h.loc[h["converged"] == True, "time_to_converge_s"].median()),  # noqa: E712
                "median_final_error_mm": 1e3 * g["final_error_m"].median(),
                # targets of 5 mm and more (a taught stroke can move the features less)
                "converged_5mm_plus": g.apply(lambda h: h.loc[h["initial_error_m"] >= 0.005, "converged"].mean()),
                "median_initial_error_mm": 1e3 * g["initial_error_m"].median(),
                "median_saturated_periods": g["saturated_periods"].median(),
                "median_prediction_error_mm": 1e3 * g["mean_prediction_error_m"].median(),
                "watchdog_stops": g["end_reason"].apply(
                    lambda s: int(s.fillna("").str.contains("model watchdog").sum())
                ),
                "plant_faults": g["end_reason"].apply(lambda s: int(s.fillna("").str.startswith("fault: plant").sum())),
                # plant.inversion recover: runs in which an element inverted and was pushed back
                "runs_with_inversions": g["plant_inversions"].apply(lambda s: int((s.fillna(0) > 0).sum())),
                "errors": g["error"].apply(lambda s: int((s != "").sum())),
            }
        ).reset_index()

    # A run that could not start (the taught motion itself broke the plant, a world's config
    # refused) is no controller's failure: counted in `errors`, out of the rates.
    bad = df["error"].fillna("") != ""
    errors = df[bad].groupby("controller.type").size()
    df = df[~bad]
    untaught = set(df.loc[df["end_reason"].fillna("").str.startswith("fault: teach"), "world"])
    there = set(df.loc[df["initial_error_m"] < CONVERGE_THRESHOLD, "world"]) - untaught
    shape_of = df.drop_duplicates("world").set_index("world")["shape"]
    df = df[~df["world"].isin(untaught | there)]
    overall = rows(df.groupby("controller.type", sort=False), "controller.type").assign(shape="all")
    overall["errors"] = overall["controller.type"].map(errors).fillna(0).astype(int)
    by_shape = rows(df.groupby(["controller.type", "shape"], sort=False), ["controller.type", "shape"])
    for name, out in (("untaught", untaught), ("already_there", there)):
        overall[name] = len(out)
        by_shape[name] = by_shape["shape"].map(shape_of[sorted(out)].value_counts()).fillna(0).astype(int)
    return pd.concat([overall, by_shape], ignore_index=True)[
        ["controller.type", "shape"] + [c for c in overall.columns if c not in ("controller.type", "shape")]
    ]


def collect(out_dir: str, **study):
    """The runs of this study (tasks()' arguments after out_dir: worlds, controllers,
    pa_settings, first, world_settings) finished so far under OUT/runs, one row per run as
    run() gives them; runs of other configs in the folder are left out."""
    import pandas as pd

    rows = []
    for t in tasks(out_dir, **study):
        path = os.path.join(t["out_dir"], "summary.json")
        if not os.path.exists(path):
            continue
        with open(path) as f:
            summary = json.load(f)
        if summary.get("end_reason") == "interrupted":  # to be run again
            continue
        rows.append({**t["values"], "run_id": t["run_id"], "error": "", **sw.summary_values(summary)})
    return pd.DataFrame(rows)


def write_table(df, out_dir: str):
    """OUT/robustness.{csv,md} from the rows; returns the table."""
    t = table(df)
    t.to_csv(os.path.join(out_dir, "robustness.csv"), index=False)
    with open(os.path.join(out_dir, "robustness.md"), "w") as f:
        cols = list(t.columns)
        f.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
        for _, r in t.iterrows():
            cells = ("-" if v != v else f"{v:.3g}" if isinstance(v, float) else str(v) for v in r.values)  # NaN: -
            f.write("| " + " | ".join(cells) + " |\n")
    return t


def run(
    out_dir: str,
    worlds: int = 72,
    workers: Optional[int] = None,
    scheduler: Optional[str] = None,
    controllers=CONTROLLERS,
    pa_settings: Optional[dict] = None,
    quiet: bool = False,
    first: int = 0,
    world_settings: Optional[dict] = None,
):
    """Runs (or resumes) the zoo; writes OUT/results.{parquet,csv} and OUT/robustness.{csv,md};
    returns the table."""
    import pandas as pd

    os.makedirs(out_dir, exist_ok=True)
    ts = tasks(out_dir, worlds, controllers, pa_settings, first, world_settings)
    if not quiet:
        where = f"Dask scheduler {scheduler}" if scheduler else f"{workers or os.cpu_count()} local processes"
        print(
            f"msmpy study robustness: {worlds} worlds x {len(controllers)} controllers = {len(ts)} runs on {where}"
            f" -> {out_dir}"
        )
    df = pd.DataFrame(sw.execute(ts, workers, scheduler, quiet))
    df.to_parquet(os.path.join(out_dir, "results.parquet"), index=False)
    df.to_csv(os.path.join(out_dir, "results.csv"), index=False)
    return write_table(df, out_dir)
