"""The claims tier (issue 29, "prove the headline"): for each headline table of the docs that
no other test asserts, a small slice (a seed or two of the same study cells, the same example
configs, through the commands and functions the docs give) checked for the claim's direction
and a loose bound. Every assert message names the doc and the table it backs.

    python -m pytest -q -m claims tests/python        # a few minutes on 2 cores

Already asserted elsewhere, not repeated here: the chapter-3 scenarios (test_scenarios.py, the
table of docs/scenarios.md), the MPC example on Fig. 3.23 without jitter (test_scenarios.py),
the robustness zoo's slice (test_robustness.py), the perception study's near cells
(test_sweep.py), the arms against the kinematic tools on Table 4.1 S-N (test_sweep.py), the
quasi-static A on the FEM hemisphere (test_experiment.py), chapter 5's examples
(tests/cpp/features/test_shape_servoing.cpp).
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import msmpy
from msmpy import study, sweep

pytestmark = pytest.mark.claims

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

#: study -> cell -> (controllers, seeds, config keys set in every run of the cell): the slices of
#: `msmpy study comparison` and `msmpy study far_tools` run by the `studies` fixture, in one pool.
SLICES = {
    "comparison": {
        "fig3_18_no_noise": (("pa", "broyden", "local_ls", "pa_no_b"), 1, None),
        "fig3_19_noise": (("pa", "broyden"), 2, None),
        "table4_1_S-N": (("pa", "pid", "mpc"), 1, None),
    },
    "far_tools": {
        "far_0.25": (("pa", "broyden", "local_ls"), 1, None),
        "far_1.00_T60ms": (("pa",), 1, None),
    },
}


def msmpy_cli(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "msmpy", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )


def finish(proc):
    out, err = proc.communicate(timeout=600)
    return proc.returncode, out, err


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """The study slices of SLICES on 2 local processes: study -> its table (study.aggregate, the
    rows of the docs' tables) indexed by (cell, controller.type)."""
    root = tmp_path_factory.mktemp("studies")
    tasks = {}
    for name, cells in SLICES.items():
        tasks[name] = [
            t
            for cell, (controllers, seeds, extra) in cells.items()
            for t in study.tasks(
                str(root / name),
                seeds,
                examples=EXAMPLES,
                study=name,
                extra=extra,
                cells=cell,
                controllers_only=controllers,
            )
        ]
    rows = sweep.execute([t for ts in tasks.values() for t in ts], workers=2, quiet=True)
    tables = {}
    for name in SLICES:
        df = pd.DataFrame([r for r in rows if r["cell"] in SLICES[name]])
        _, table = study.aggregate(df, str(root / name), name)
        tables[name] = table.set_index(["cell", "controller.type"])
    return tables


def rows(table, cell):
    t = table.loc[cell]
    assert (t["failed_runs"] == 0).all(), f"{cell}: runs that could not be built"
    return t


def test_fig3_18_every_controller_converges_and_the_pa_is_fastest(studies):
    t = rows(studies["comparison"], "fig3_18_no_noise")
    doc = "docs/comparison.md, 'The comparison cells' (rerun with the direction-keeping saturation), fig3_18_no_noise"
    for c in ("pa", "broyden", "local_ls"):
        assert t.loc[c, "success_rate"] == 1, f"{doc}: {c} converges (recorded 20/20)"
    pa = t.loc["pa", "median_time_to_converge_s"]
    for c in ("broyden", "local_ls"):
        assert pa < 0.6 * t.loc[c, "median_time_to_converge_s"], (
            f"{doc}: the PA is fastest (recorded 2.82 s against {c}'s 7.7-8.4 s, their 5.2 s of exploration included)"
        )
    # The ablation of b (docs/comparison.md, 'Against the thesis', Fig. 3.24 row, "no"): without b
    # the PA converges faster, not slower, with about 2.5x the tool force.
    no_b = t.loc["pa_no_b"]
    assert no_b["success_rate"] == 1 and no_b["median_time_to_converge_s"] < pa, (
        f"{doc}: pa_no_b converges, faster than the PA (recorded 1.65 s against 2.82 s)"
    )
    assert no_b["median_max_force_N"] > 1.5 * t.loc["pa", "median_max_force_N"], (
        f"{doc}: pa_no_b pushes with about 2.5x the PA's tool force (recorded 2.35 N against 0.89 N)"
    )


def test_fig3_19_broyden_fails_under_noise_where_the_pa_converges(studies):
    t = rows(studies["comparison"], "fig3_19_noise")
    doc = (
        "docs/comparison.md, 'The comparison cells' and 'Against the thesis' (Fig. 3.19: Broyden fails), fig3_19_noise"
    )
    assert t.loc["pa", "runs"] == 2 and t.loc["pa", "success_rate"] == 1, f"{doc}: the PA converges (recorded 20/20)"
    assert t.loc["pa", "median_final_error_mm"] < 1.2, f"{doc}: the PA settles near the noise level (recorded 0.75 mm)"
    assert t.loc["broyden", "success_rate"] == 0, f"{doc}: Broyden converges in none (recorded 0/20)"
    assert t.loc["broyden", "median_final_error_mm"] > 2 * t.loc["pa", "median_final_error_mm"], (
        f"{doc}: Broyden ends far above the PA (recorded 4.85 mm against 0.75 mm)"
    )


def test_table4_1_near_cell_the_pa_beats_the_pid_and_the_mpc_keeps_up(studies):
    t = rows(studies["comparison"], "table4_1_S-N")
    doc = "docs/comparison.md, 'The comparison cells', table4_1_S-N"
    assert (t.loc[["pa", "pid"], "success_rate"] == 1).all(), (
        f"{doc}: the PA and the PID converge (recorded 20/20 each)"
    )
    pa = t.loc["pa", "median_time_to_converge_s"]
    assert pa < 0.6 * t.loc["pid", "median_time_to_converge_s"], (
        f"{doc} and 'Against the thesis' (Table 4.1 row): the PA is about 2.5x faster than the PID "
        "(recorded 2.07 s / 5.55 s)"
    )
    mpc = (
        "docs/comparison.md, 'A receding-horizon controller': where the PA converges the MPC does, within 1.2x its time"
    )
    assert t.loc["mpc", "success_rate"] == 1, f"{mpc} (Table 4.1 S-N: 5/5)"
    assert t.loc["mpc", "median_time_to_converge_s"] <= 1.2 * pa, f"{mpc} (Table 4.1 S-N: 2.07 s against 2.07 s, 1.00x)"


def test_far_tools_a_bit_far_zhu_fails_and_a_60ms_period_reaches_4_4_cm(studies):
    t = studies["far_tools"]
    near = rows(t, "far_0.25")
    doc = "docs/comparison.md, 'How far is too far' and 'Against the thesis' (Fig. 3.23, tools 'a bit far')"
    assert near["tool_distance_cm"].iloc[0] == pytest.approx(2.4, abs=0.1)
    assert near.loc["pa", "success_rate"] == 1 and near.loc["broyden", "success_rate"] == 1, (
        f"{doc}: at 2.4 cm the PA and Broyden converge (recorded 5/5 each)"
    )
    assert near.loc["local_ls", "success_rate"] == 0, f"{doc}: at 2.4 cm Zhu's local LS fails (recorded 1/5)"
    assert near.loc["pa", "median_time_to_converge_s"] < near.loc["broyden", "median_time_to_converge_s"], (
        f"{doc}: the PA converges before Broyden (recorded 2.6 s against 7.7 s)"
    )
    far = rows(t, "far_1.00_T60ms")
    assert far["tool_distance_cm"].iloc[0] == pytest.approx(4.4, abs=0.1)
    assert far.loc["pa", "success_rate"] == 1, (
        f"{doc}: at 4.4 cm the PA converges with a 60 ms period (recorded 3/5), where at 30 ms "
        "it fails (0/5; test_fig3_23_the_mpc_converges_where_the_pa_stalls_saturated)"
    )


def test_fig3_23_the_mpc_converges_where_the_pa_stalls_saturated(tmp_path):
    # The command of docs/comparison.md's receding-horizon section, sliced: seed 1 (with its
    # jitter), the PA beside the MPC, 10 s instead of 20 (the MPC's recorded runs end by 4.4 s).
    out = tmp_path / "comparison_mpc"
    code, _, err = finish(
        msmpy_cli(
            "study",
            "comparison",
            "--out",
            out,
            "--controllers",
            "pa,mpc",
            "--cells",
            "fig3_23_far_tools",
            "--seeds",
            1,
            "--workers",
            2,
            "--set",
            "run.duration=10",
            "--quiet",
        )
    )
    assert code == 0, err
    runs = pd.read_csv(out / "results.csv", dtype={"error": str}).set_index("controller.type")
    assert (runs["error"].fillna("") == "").all(), runs["error"]
    doc = "docs/comparison.md, 'A receding-horizon controller', Fig. 3.23 row"
    mpc, pa = runs.loc["mpc"], runs.loc["pa"]
    assert mpc["converged"] and mpc["time_to_converge_s"] < 5.0, f"{doc}: the MPC converges (20/20, 2.85-4.38 s)"
    assert mpc["saturated_periods"] == 0, f"{doc}: no MPC period saturated"
    assert not pa["converged"] and pa["final_error_m"] > 10e-3, f"{doc}: the PA converges in none (ends at 39.5 mm)"
    assert pa["saturated_periods"] >= 0.9 * pa["periods"], (
        "docs/comparison.md, 'Why the far cells fail': the PA's commands saturate in every period"
    )
    table = pd.read_csv(out / "comparison.csv").set_index("controller.type")
    assert table.loc["mpc", "success_rate"] == 1 and table.loc["pa", "success_rate"] == 0, f"{doc}: the study's table"


def test_the_default_example_converges_where_the_thesis_law_saturates(tmp_path):
    # README.md ('A plant of other physics') and docs/comparison.md ('The examples follow'):
    # examples/default.yaml converges at 0.69 s with the cell's defaults; its comment: with the
    # thesis's law every period saturates. Both at once, through msmpy run.
    thesis = [
        "--set",
        "controller.feedforward=true",
        "--set",
        "controller.quasi_static=false",
        "--set",
        "controller.pinv_damping=0",
        "--set",
        "perception.projection=0",
        "--set",
        "controller.gain_near=0",
        "--set",
        "run.duration=4",
    ]
    run = ("run", EXAMPLES / "default.yaml", "--quiet", "--no-plot", "--out")
    procs = {"default": msmpy_cli(*run, tmp_path / "default"), "thesis": msmpy_cli(*run, tmp_path / "thesis", *thesis)}
    codes = {k: finish(p) for k, p in procs.items()}
    s = {k: json.loads((tmp_path / k / "summary.json").read_text()) for k in procs}
    doc = "README.md ('A plant of other physics': the robustness zoo chose the defaults) and examples/default.yaml"
    assert codes["default"][0] == 0, codes["default"][2]
    assert s["default"]["converged"] and s["default"]["time_to_converge_s"] < 3.0, (
        f"{doc}: the default cell converges (seed 1 at 0.69 s)"
    )
    assert s["default"]["saturated_periods"] == 0, f"{doc}: with the defaults no period saturates"
    assert codes["thesis"][0] == 1 and not s["thesis"]["converged"], (
        f"{doc}: with the thesis's law (3.70) the error never holds under 2 mm"
    )
    assert s["thesis"]["saturated_periods"] >= 0.9 * s["thesis"]["periods"], (
        f"{doc}: with the thesis's law every period saturates (333 of 333)"
    )
    assert s["default"]["final_error_m"] < s["thesis"]["final_error_m"]


def test_the_msm_robustness_map_fails_only_too_soft_and_too_damped(tmp_path):
    # docs/scenarios.md, 'Robustness to the model's parameters': msmpy sweep studies/robustness.yaml,
    # its corners x0.25 and x6 stiffness against x0.5 and x4 damping.
    spec = yaml.safe_load((ROOT / "studies" / "robustness.yaml").read_text())
    spec["base"] = str(EXAMPLES / "fig3_8_dense_plant_sparse_model.yaml")
    spec["parameters"] = {"model.stiffness_factor": [0.25, 6], "model.damping_factor": [0.5, 4]}
    path = tmp_path / "robustness.yaml"
    path.write_text(yaml.safe_dump(spec))
    code, _, err = finish(msmpy_cli("sweep", path, "--out", tmp_path / "out", "--workers", 2, "--quiet"))
    assert code == 0, err
    df = pd.read_csv(tmp_path / "out" / "results.csv", dtype={"error": str})
    assert (df["error"].fillna("") == "").all() and len(df) == 4
    runs = df.set_index(["model.stiffness_factor", "model.damping_factor"])
    doc = "docs/scenarios.md, 'Robustness to the model's parameters'"
    soft_damped = runs.loc[(0.25, 4.0)]
    assert not soft_damped["converged"] and soft_damped["final_error_m"] > 5e-3, (
        f"{doc}: a model 4x too soft with 4x the damping stalls (recorded at 16.7 mm)"
    )
    assert runs.loc[(0.25, 0.5), "converged"], f"{doc}: 4x too soft with half the damping converges (recorded 5.5 s)"
    for d in (0.5, 4.0):
        assert runs.loc[(6.0, d), "converged"], (
            f"{doc}: x6 stiffness does not fail (Fig. 4.15's real cell did), damping x{d}"
        )
    assert all(runs.loc[k, "time_to_converge_s"] < 10 for k in [(0.25, 0.5), (6.0, 0.5), (6.0, 4.0)]), (
        f"{doc}: recorded 5.5 s, 4.9 s and 3.5 s"
    )


def test_the_arms_examples_converge_as_with_kinematic_tools_and_without_b_the_ball_is_faster(tmp_path):
    doc = "docs/robot_cell.md, 'The chapter-4 experiments with arms', the examples' table"
    c = msmpy.load_config(str(EXAMPLES / "fig4_16_block_2_arms.yaml"))
    arms = msmpy.run(c, tmp_path / "block_arms", quiet=True)
    c["robots.type"] = "kinematic"
    kinematic = msmpy.run(c, tmp_path / "block_kinematic", quiet=True)
    assert arms["converged"] and arms["time_to_converge_s"] < 3.5, f"{doc}: fig4_16_block_2_arms converges (2.43 s)"
    assert arms["robot_events"] == {"joint_limited": 0, "joint_speed_limited": 0}, f"{doc}: no arm meets a limit"
    assert kinematic["converged"], f"{doc}: with kinematic tools too (2.49 s)"
    assert abs(arms["time_to_converge_s"] - kinematic["time_to_converge_s"]) < 0.2, (
        f"{doc}: the arms change the time to converge little (at most 0.06 s)"
    )
    # Figs. 4.23-4.24: without b the thesis's ball fails; here it converges, faster than with b.
    c = msmpy.load_config(str(EXAMPLES / "fig4_16_hemisphere_2_arms.yaml"))
    with_b = msmpy.run(c, tmp_path / "ball", quiet=True)
    c.controller = "pa_no_b"
    no_b = msmpy.run(c, tmp_path / "ball_no_b", quiet=True)
    assert with_b["converged"] and no_b["converged"], f"{doc}: both ball runs converge (0.87 s, 0.48 s)"
    assert no_b["time_to_converge_s"] < with_b["time_to_converge_s"], (
        f"{doc} and 'One thesis result is not reproduced': without b the ball converges faster (0.48 s against 0.87 s)"
    )


def test_the_far_cells_plant_carries_little_of_a_far_tools_motion():
    doc = "docs/perception.md, 'No controller could reach L-F's target in this world'"
    moved = {}
    for cell in ("L-F", "L-N"):  # the same taught tool motion, the tool 5 cm or 1.5 cm from the feature
        c = msmpy.load_config(str(EXAMPLES / f"table4_1_{cell}.yaml"))
        c["target.mode"] = "teach"
        c["target.settle"] = 2.0
        c["target.motions"] = [{"duration": 1.0, "velocities": [[0.03, -0.025, 0.008]]}]
        built = msmpy.build_cell(c)
        moved[cell] = float(np.linalg.norm(built.target - built.world.markers))
    assert moved["L-F"] < 0.005, f"{doc}: a 41 mm tool motion moves L-F's far feature 2.9 mm (7 %)"
    assert moved["L-N"] > 4 * moved["L-F"], f"{doc}: ... and L-N's near one 23.7 mm"
