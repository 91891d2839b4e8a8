"""Sweeps: expansion, validation, a process pool and a Dask LocalCluster giving the same
table, resuming, failures recorded without stopping the sweep."""

import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import yaml

import msmpy
from conftest import run_msmpy, small_cell_config
from msmpy import sweep

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def write_small_sweep(folder):
    c = small_cell_config()
    c.run.duration = 6.0
    (folder / "base.yaml").write_text(c.to_yaml())
    spec = {
        "base": "base.yaml",
        "mode": "grid",
        "parameters": {"model.stiffness_factor": [0.5, 2.0], "tools.grasp_radius": [0.0, 0.05]},
    }
    path = folder / "sweep.yaml"
    path.write_text(yaml.safe_dump(spec))
    return str(path)


@pytest.fixture
def small_sweep(tmp_path):
    return write_small_sweep(tmp_path)


@pytest.fixture(scope="module")
def pool_sweep(tmp_path_factory):
    """The small sweep run once on a local process pool: (sweep file, output folder, table)."""
    folder = tmp_path_factory.mktemp("pool_sweep")
    path = write_small_sweep(folder)
    out = folder / "pool"
    return path, out, sweep.run_sweep(path, str(out), workers=2, quiet=True)


def test_grid_and_random_expansion():
    grid = sweep.expand({"mode": "grid", "parameters": {"a": [1, 2], "b": ["x", "y", "z"]}})
    assert len(grid) == 6 and grid[0] == {"a": 1, "b": "x"}
    spec = {
        "mode": "random",
        "samples": 50,
        "seed": 3,
        "parameters": {"k": {"min": 0.25, "max": 8, "log": True}, "c": ["pa", "broyden"]},
    }
    pts = sweep.expand(spec)
    assert len(pts) == 50 and pts == sweep.expand(spec)  # seeded
    ks = np.array([p["k"] for p in pts])
    assert ks.min() >= 0.25 and ks.max() <= 8 and {p["c"] for p in pts} == {"pa", "broyden"}


def test_bad_sweeps_name_the_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: x.yaml\nparameters: {a: {min: 1, max: 2}}\n")
    with pytest.raises(ValueError, match=r"parameters\.a: a range .* needs mode: random"):
        sweep.load_sweep(str(bad))
    bad.write_text("base: x.yaml\nparameters: {a: [1]}\nworkers: 3\n")
    with pytest.raises(ValueError, match="unknown key"):
        sweep.load_sweep(str(bad))
    base = msmpy.CellConfig.thesis_default().to_yaml()
    with pytest.raises(ValueError, match="controller.gain"):
        sweep.make_config(base, {"controller.gain": -1})


def test_jitter_moves_points_reproducibly():
    base = msmpy.CellConfig.thesis_default().to_yaml()
    a = yaml.safe_load(sweep.make_config(base, {"seed": 4, "jitter": 0.002}))
    b = yaml.safe_load(sweep.make_config(base, {"seed": 4, "jitter": 0.002}))
    c = yaml.safe_load(sweep.make_config(base, {"seed": 5, "jitter": 0.002}))
    ref = np.array(yaml.safe_load(base)["tools"]["points"])
    moved = np.array(a["tools"]["points"])
    assert a == b and a != c
    assert 0 < np.abs(moved - ref).max() <= 0.002


def test_a_pool_sweep_records_failures_writes_its_tables_and_resumes(pool_sweep):
    path, pool_out, df = pool_sweep
    assert len(df) == 4
    held = df["tools.grasp_radius"] == 0.05  # the tools would hold the features: the run fails...
    assert df.loc[held, "error"].str.contains("grasp_radius").all()
    assert df.loc[~held, "converged"].all()  # ...and the others still ran
    for f in ("results.csv", "results.parquet", "sweep.png"):
        assert (pool_out / f).stat().st_size > 0
    assert pd.read_parquet(pool_out / "results.parquet").shape == df.shape
    # Resume: nothing is run again.
    stamps = {p: os.path.getmtime(p) for p in pool_out.glob("runs/*/summary.json")}
    again = sweep.run_sweep(path, str(pool_out), workers=2, quiet=True)
    assert {p: os.path.getmtime(p) for p in pool_out.glob("runs/*/summary.json")} == stamps
    pd.testing.assert_frame_equal(
        again.drop(columns=["wall_time_s", "realtime_factor"]), df.drop(columns=["wall_time_s", "realtime_factor"])
    )


def test_a_dask_cluster_gives_the_pools_table(pool_sweep, tmp_path):
    import distributed  # a test dependency (requirements-dev.txt): never skipped

    path, _, df = pool_sweep
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask_df = sweep.run_sweep(path, str(tmp_path / "dask"), scheduler=cluster.scheduler_address, quiet=True)
    cols = ["run_id", "converged", "final_error_m", "periods", "error"]
    pd.testing.assert_frame_equal(dask_df[cols], df[cols])


def test_sweep_cli(small_sweep, tmp_path):
    r = subprocess.run([sys.executable, "-m", "msmpy", "sweep", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--scheduler" in r.stdout
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "sweep", small_sweep, "--out", str(tmp_path / "cli"), "--workers", "2"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 3, r.stderr  # runs failed: exit 3, as a run's fault (README's table)
    assert "4 runs, 2 converged, 2 failed" in r.stdout and "2 of 4 runs failed" in r.stderr


def test_comparison_study_quick_writes_its_table_and_figures(tmp_path):
    from msmpy import study

    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    table = study.comparison(str(tmp_path), seeds=2, workers=2, quick=True, quiet=True, examples=examples)
    assert set(table["cell"]) == set(study.CELLS)
    assert (table["runs"] == 2).all()
    per_cell = {c: set(v[2]) for c, v in study.CELLS.items()}
    for cell, g in table.groupby("cell"):
        assert set(g["controller.type"]) == per_cell[cell]
    for name in ("comparison.md", "comparison.csv", "results.parquet", "results.csv", "fig3_18_no_noise.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert "| cell | controller.type | runs | success_rate" in (tmp_path / "comparison.md").read_text()


def test_far_tools_study_quick_maps_success_against_distance(tmp_path):
    from msmpy import study

    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    table = study.run_study("far_tools", str(tmp_path), seeds=1, workers=2, quick=True, quiet=True, examples=examples)
    cells = study.far_cells(study.Path(examples))
    assert set(table["cell"]) == set(cells)
    assert (table["failed_runs"] == 0).all(), table.loc[table["failed_runs"] > 0, "cell"].tolist()
    dist = table.groupby("cell")["tool_distance_cm"].first()
    assert dist["table4_1_S-F_T60ms"] > 3
    assert dist["far_0.00"] < dist["far_0.50"] < dist["far_1.00"]  # the steps move the tools away
    assert set(table.loc[table["prediction_ms"] == 60, "controller.type"]) == {"pa"}
    assert set(table.loc[table["cell"] == "far_1.00_predict60ms", "period_ms"]) == {30}
    assert (tmp_path / "far_tools.md").stat().st_size > 0
    assert (tmp_path / "far_tools.png").stat().st_size > 10_000


def test_a_study_with_a_failed_run_exits_3_naming_its_cell(tmp_path):
    """As a sweep: a run that failed (here refused at its build) is no silent row of the table."""
    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    r = run_msmpy(
        *("study", "comparison", "--quick", "--seeds", "1", "--cells", "fig3_18_no_noise", "--controllers", "pa"),
        *("--set", "run.max_nodes=10", "--examples", examples, "--out", tmp_path / "s", "--quiet"),
    )
    assert r.returncode == 3, r.stderr
    assert "1 of 1 runs failed, in fig3_18_no_noise" in r.stderr and "results.csv" in r.stderr, r.stderr
    errors = pd.read_csv(tmp_path / "s" / "results.csv")["error"]
    assert errors.str.contains("run.max_nodes").all()


def test_arms_study_quick_runs_every_cell_with_the_arms_and_the_kinematic_tools(tmp_path):
    from msmpy import study

    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    table = study.run_study("arms", str(tmp_path), seeds=1, workers=2, quick=True, quiet=True, examples=examples)
    assert set(table["cell"]) == set(study.ARMS_CELLS)
    assert (table["failed_runs"] == 0).all()
    assert set(table["robots.type"]) == {"viper", "kinematic"}
    viper = table[table["robots.type"] == "viper"].set_index(["cell", "controller.type"])
    kinematic = table[table["robots.type"] == "kinematic"].set_index(["cell", "controller.type"])
    assert (viper["max_joint_limited_periods"] >= 0).all()  # the arms report their events
    assert kinematic["max_joint_limited_periods"].isna().all()  # the kinematic tools have none
    assert ((table["min_slowdown"] > 0) & (table["min_slowdown"] <= 1)).all()  # read from every run's log
    # Near the features the arms change little: the same outcome, the same time to converge.
    near = ("table4_1_S-N_arm", "pa")
    assert viper.loc[near, "success_rate"] == kinematic.loc[near, "success_rate"] == 1
    assert abs(viper.loc[near, "median_time_to_converge_s"] - kinematic.loc[near, "median_time_to_converge_s"]) < 0.1
    assert "| cell | controller.type | robots.type |" in (tmp_path / "arms.md").read_text()


def test_perception_study_quick_runs_every_cell_on_markers_clouds_and_images(tmp_path):
    from msmpy import study

    examples = os.path.join(os.path.dirname(__file__), "..", "..", "examples")
    table = study.run_study("perception", str(tmp_path), seeds=1, workers=2, quick=True, quiet=True, examples=examples)
    assert set(table["cell"]) == set(study.PERCEPTION_CELLS)
    assert (table["failed_runs"] == 0).all()
    t = table.set_index("cell")
    # On markers the controller reads the markers (noise-level off the truth); on clouds it reads
    # the twin, which differs from the truth once the object moves.
    assert (t.loc[[c for c in t.index if c.endswith("_markers")], "median_read_to_truth_mm"] < 1.5).all()
    # On the RGB-D images the controller reads the markers found there: as close to the truth.
    rgbd = [c for c in t.index if c.endswith("_rgbd") or c.endswith("_rgbd_clouds")]
    assert len(rgbd) == 10 and (t.loc[rgbd, "median_read_to_truth_mm"] < 1.5).all()
    assert (t.loc[rgbd, "median_lost_measurements"] == 0).all()
    # A slice of docs/perception.md's headline: the near cell and Fig. 4.15 land within 2 mm in
    # truth on the images (with the twin set on the markers, and tracked on the clouds).
    near = [f"{case}_{how}" for case in ("table4_1_S-N", "fig4_15_stiff_x6") for how in ("rgbd", "rgbd_clouds")]
    assert (t.loc[near, "within_2mm_rate"] == 1).all() and (t.loc[near, "success_rate"] == 1).all()
    assert (t.loc[[c for c in t.index if c.endswith("_cloud")], "median_read_to_truth_mm"] > 0.01).all()
    runs = pd.read_csv(tmp_path / "results.csv")
    cloud = runs[runs["cell"].str.endswith("_cloud")]
    for _, r in cloud.iterrows():  # every cloud run was tracked on the cameras' clouds
        log = msmpy.read_log(tmp_path / r["cell"] / "runs" / r["run_id"])
        assert (log["cloud_points"][log["measured"].astype(bool)] > 100).all()
        assert log["perception_status_names"][0] == "ok"


def test_settle_time_and_error_during():
    from msmpy import study

    t = np.arange(0, 50, 0.5)
    e = np.where(t < 35, 5e-3, 2e-4)
    assert study.settle_time({"time": t, "error": e}, 30.0) == 35.0
    assert np.isnan(study.settle_time({"time": t, "error": np.full_like(t, 5e-3)}, 30.0))
    assert study.error_during({"time": t, "error": e}, 5.0, 30.0) == 5e-3
    assert np.isnan(study.error_during({"time": t[t < 20], "error": e[t < 20]}, 5.0, 30.0))  # stopped early


def test_a_sweep_over_seeds_changes_the_sensors_draw():
    # The base is written out in full before the swept values are applied: the sensor's seed
    # must follow the top-level seed unless set on its own (a bug once made every seed of a
    # sweep draw the same noise).
    from msmpy.sweep import make_config

    base = msmpy.load_config(os.path.join(ROOT, "examples", "fig3_8_dense_plant_sparse_model.yaml")).to_yaml()
    for seed in (2, 7):
        c = msmpy.parse_config(make_config(base, {"seed": seed}))
        assert c.sensor.seed == seed and c["sensor.seed"] is None  # not written: it follows seed
    own = msmpy.parse_config(make_config(base, {"seed": 7, "sensor.seed": 3}))
    assert own.sensor.seed == 3 and int(own["seed"]) == 7
    assert msmpy.parse_config(own.to_yaml()).sensor.seed == 3
