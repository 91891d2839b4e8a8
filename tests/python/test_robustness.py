"""The robustness benchmark's zoo (msmpy study robustness): worlds drawn from their index
alone, each a valid config that says nothing of the controller; a small slice run end to
end, the summary's phase times and the model watchdog's reason in it."""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

import msmpy
from msmpy import sweep, zoo


def _world_runs(tmp_path, world, controller, key, values, world_settings=None):
    """Zoo world `world` run with `controller` once per value of config `key` (None: the
    cell's default): each run's row, none of them an error."""
    rows = {}
    for v in values:
        settings = {} if v is None else {key: v}
        t = zoo.tasks(
            str(tmp_path / f"{key}={v}"),
            worlds=1,
            controllers=(controller,),
            pa_settings=settings,
            first=world,
            world_settings=world_settings,
        )
        rows[v] = sweep.run_task(t[0])
        assert rows[v]["error"] == "", rows[v]["error"]
    return rows


def test_the_table_leaves_out_worlds_without_a_target_or_already_on_it():
    """A world whose taught motion broke the plant has no target, one whose features start
    within the threshold tests no controller: both out of every controller's rates, counted."""
    import pandas as pd

    def run(world, ctrl, converged, initial_mm, end="converged", inversions=0):
        return {
            "world": world,
            "shape": "bar" if world % 2 else "block",
            "controller.type": ctrl,
            "error": "",
            "converged": converged,
            "end_reason": end if converged else (end if end != "converged" else "time_limit"),
            "time_to_converge_s": 2.0 if converged else float("nan"),
            "initial_error_m": initial_mm * 1e-3,
            "final_error_m": 1e-3,
            "saturated_periods": 0,
            "mean_prediction_error_m": 1e-3,
            "plant_inversions": inversions,
        }

    rows = []
    for ctrl, ok in (("pa", True), ("broyden", False)):
        rows += [run(0, ctrl, ok, 9.0, inversions=12 if ok else 0), run(2, ctrl, True, 1.5)]  # world 2: already there
        rows.append(run(1, ctrl, False, float("nan"), end="fault: teach: fem: element 3 inverted"))
    t = zoo.table(pd.DataFrame(rows))
    every = t[t["shape"] == "all"].set_index("controller.type")
    assert every.loc["pa", "runs"] == 1 and every.loc["pa", "converged"] == 1.0
    assert every.loc["broyden", "runs"] == 1 and every.loc["broyden", "converged"] == 0.0
    assert (every["untaught"] == 1).all() and (every["already_there"] == 1).all()
    assert every.loc["pa", "runs_with_inversions"] == 1 and every.loc["broyden", "runs_with_inversions"] == 0
    by_shape = t[t["shape"] == "block"].set_index("controller.type")
    assert by_shape.loc["pa", "already_there"] == 1 and by_shape.loc["pa", "untaught"] == 0


def test_world_settings_reach_every_controllers_run_and_pa_settings_the_model_based_only(tmp_path):
    ts = zoo.tasks(
        str(tmp_path),
        worlds=1,
        controllers=("pa", "broyden"),
        pa_settings={"controller.energy_weight": 0},
        first=5,
        world_settings={"target.min_displacement": 0.005},
    )
    trees = {t["values"]["controller.type"]: yaml.safe_load(t["config"]) for t in ts}
    assert all(tree["target"]["min_displacement"] == 0.005 for tree in trees.values())
    assert trees["pa"]["controller"]["energy_weight"] == 0
    assert "energy_weight" not in trees["broyden"]["controller"]
    plain = zoo.tasks(str(tmp_path), worlds=1, controllers=("pa",), first=5)[0]
    assert plain["run_id"] != ts[0]["run_id"], "another zoo: other run folders"
    from msmpy import cli

    args = ["study", "robustness", "--collect", "--worlds", "1", "--first-world", "5", "--out", str(tmp_path)]
    assert cli.main(args + ["--world-set", "target.min_displacement=0.005"]) == 2  # nothing finished: said


def test_a_world_is_its_index_and_a_valid_config_without_controller_knobs():
    assert zoo.world(17) == zoo.world(17)
    shapes = set()
    # 135 and 163: bars whose first tools left no room for the fourth 45 mm apart (drawn again)
    for w in [*range(0, 200, 7), 135, 163]:
        labels, tree = zoo.world(w)
        shapes.add(labels["shape"])
        assert "controller" not in tree and "identify" not in tree and "perception" not in tree
        assert 1 <= labels["features"] <= min(4, labels["tools"] + 1) and 1 <= labels["tools"] <= 4
        assert 2.0 <= labels["young_kPa"] <= 50.0 and 0.2 <= labels["poisson"] <= 0.45
        assert labels["model_nodes"] != labels["plant_nodes"]  # never the plant's own mesh
        assert labels["density"] * 9.81 * zoo._object(labels["shape"])[1] / (1e3 * labels["young_kPa"]) <= zoo.MAX_SAG
        sweep.make_config(yaml.safe_dump(tree), {}, {}, f"world {w}")  # validated by the C++ schema
    assert shapes == set(zoo.SHAPES)
    tools = np.array(zoo.world(135)[1]["tools"]["points"])
    assert len(tools) == 4 and min(np.linalg.norm(a - b) for i, a in enumerate(tools) for b in tools[i + 1 :]) >= 0.045


def test_pa_settings_reach_the_pa_runs_only(tmp_path):
    ts = zoo.tasks(str(tmp_path), worlds=1, pa_settings={"controller.pinv_damping": 0.01})
    assert [t["values"]["controller.type"] for t in ts] == list(zoo.CONTROLLERS)
    trees = {t["values"]["controller.type"]: yaml.safe_load(t["config"]) for t in ts}
    assert trees["pa"]["controller"]["pinv_damping"] == 0.01
    assert "pinv_damping" not in trees["broyden"]["controller"]
    assert len({t["run_id"] for t in ts}) == 3


@pytest.mark.parametrize("world", [1])
def test_a_zoo_world_runs_and_reports_its_phases(tmp_path, world):
    ts = zoo.tasks(str(tmp_path), worlds=1, controllers=("pa",), first=world)
    row = sweep.run_task(ts[0])
    assert row["error"] == "", row["error"]
    with open(tmp_path / "runs" / ts[0]["run_id"] / "summary.json") as f:
        s = json.load(f)
    phases = s["phase_wall_s"]
    assert {"build", "teach", "servo"} <= set(phases) and all(v >= 0 for v in phases.values())
    assert phases["servo"] == pytest.approx(s["wall_time_s"])
    stages = s["stage_wall_s"]  # the servo loop's periods by stage: the simulated world apart
    assert {"sense", "perceive", "control", "safety", "act", "twin", "world"} <= set(stages)
    assert all(v >= 0 for v in stages.values()) and sum(stages.values()) <= s["wall_time_s"]
    assert np.isfinite(s["final_error_m"])


def test_a_slice_of_the_zoo_converges_with_the_defaults_where_the_thesis_law_breaks(tmp_path):
    """The headline's slice (docs/comparison.md, "The robustness zoo, 86 worlds": the defaults
    converge in 83 of 86 worlds): worlds 1 (a hemisphere, 2 mm) and 3 (a bar, 6 mm) with the PA as a
    config leaves it converge (recorded: at 0.51 s and 1.47 s); with the thesis's law (3.70)
    the PA inverts an element of the foam in world 3."""
    ts = zoo.tasks(str(tmp_path), worlds=3, controllers=("pa",), pa_settings=zoo.DEFAULT_PA, first=1)
    rows = [sweep.run_task(t) for t in ts if t["values"]["world"] in (1, 3)]
    assert [r["error"] for r in rows] == ["", ""]
    assert all(r["converged"] for r in rows), [r["end_reason"] for r in rows]
    thesis = zoo.tasks(str(tmp_path / "thesis"), worlds=1, controllers=("pa",), pa_settings=zoo.THESIS_PA, first=3)
    row = sweep.run_task(thesis[0])
    assert not row["converged"] and row["end_reason"].startswith("fault: plant"), row["end_reason"]


def test_a_plant_that_recovers_inverted_elements_lets_the_defaults_finish_where_the_first_inversion_ended_the_run(
    tmp_path,
):
    """docs/comparison.md, "A plant that survives an inverted element": world 238 (a plate on
    three patch grasps, every target of at least 5 mm) ends with an inverted element at 0.86 mm
    from its target (recorded at 1.29 s, during its hold); with plant.inversion recover the same
    run converges (recorded at 0.90 s) and its summary counts the element steps pushed back."""
    rows = _world_runs(
        tmp_path, 238, "pa", "plant.inversion", (None, "recover"), world_settings={"target.min_displacement": 0.005}
    )
    fault = rows[None]
    assert fault["end_reason"].startswith("fault: plant: fem: element") and "inverted" in fault["end_reason"]
    assert rows["recover"]["converged"], rows["recover"]["end_reason"]
    assert rows["recover"]["plant_inversions"] > 0


def test_the_energy_weighted_inverse_saves_the_plate_the_plain_one_tears(tmp_path):
    """docs/comparison.md, "The energy-weighted inverse": world 54 (a 5 kPa plate under three
    patch grasps, four features, a 34 mm target) converges with the defaults (recorded at
    2.52 s); with the plain damped inverse (energy_weight 0, the defaults before) the tools
    stretch the plate until an element inverts (recorded at 1.62 s)."""
    rows = _world_runs(tmp_path, 54, "pa", "controller.energy_weight", (None, 0))
    assert rows[None]["converged"], rows[None]["end_reason"]
    assert not rows[0]["converged"] and rows[0]["end_reason"].startswith("fault: plant"), rows[0]["end_reason"]


def test_the_mpcs_motion_cost_keeps_the_bar_whole(tmp_path):
    """docs/comparison.md, "The MPC on the quasi-static response": zoo world 31 (a bar under
    patch grasps) converges with the MPC's defaults (the quasi-static prediction, motion weight
    0.1; recorded at 1.20 s); with the motion weight of before (1e-4) the QP drives the tools
    until an element of the bar inverts (recorded at 0.5 s of wall time)."""
    rows = _world_runs(tmp_path, 31, "mpc", "controller.mpc_motion_weight", (None, 1e-4))
    assert rows[None]["converged"], rows[None]["end_reason"]
    assert rows[None]["time_to_converge_s"] < 2.0, rows[None]["time_to_converge_s"]
    assert not rows[1e-4]["converged"] and rows[1e-4]["end_reason"].startswith("fault: plant"), rows[1e-4]["end_reason"]


def test_bearing_contacts_keep_the_default_cells_factorisations_few(tmp_path):
    """docs/benchmarks.md, 2026-12-24: in examples/default.yaml the twin's bottom hovers on the
    table, the nodes touching it change every period and the quasi-static A is factorised
    almost every period (recorded to convergence: 60 factorisations in 60 periods, the
    projection's one among them); with `controller.table_contacts: bearing` a third as often
    (13 in 40), which is what brings the cell alone to real time. Run with an A every period
    (the default computes it every 2nd), so that the count is one per A, and the first order
    within 10 % as then (the default 20 % holds it across some contact changes: 30 in 40)."""
    root = Path(__file__).resolve().parents[2]
    with open(root / "examples" / "default.yaml") as f:
        base = yaml.safe_load(f)
    base["run"].update(duration=1.2, converge_hold=1000)  # the whole 40 periods, converged or not
    counts = {}
    for contacts in ("touching", "bearing"):
        pa = dict(table_contacts=contacts, quasi_static_refresh=1, quasi_static_tolerance=0.1)
        cfg = dict(base, controller=dict(base["controller"], **pa))
        s = msmpy.run(yaml.safe_dump(cfg), tmp_path / contacts, quiet=True)
        counts[contacts] = (s["quasi_static_factorisations"], s["periods"])
    touching, bearing = counts["touching"], counts["bearing"]
    assert touching[0] >= 0.8 * touching[1], counts
    assert bearing[0] <= 0.5 * bearing[1], counts


def test_the_20_percent_first_order_brings_world_13_home(tmp_path):
    """docs/comparison.md, "The first order held to a 20 % residual": zoo world 13 (a 50 kPa
    hemisphere, 2 tools, a 17 mm target) converges with the defaults (recorded at 9.24 s); with
    the 10 % bound of before it ends at its time limit. Both with the constant gain the bound was
    chosen with (the gain's rise of the defaults since brings it home either way)."""
    constant = {"controller.gain_near": 0}
    rows = _world_runs(tmp_path, 13, "pa", "controller.quasi_static_tolerance", (None, 0.1), constant)
    assert rows[None]["converged"], rows[None]["end_reason"]
    assert not rows[0.1]["converged"] and rows[0.1]["end_reason"] == "time_limit", rows[0.1]["end_reason"]


def test_the_guarded_gain_ends_the_slow_tail_where_the_constant_one_stalls(tmp_path):
    """docs/comparison.md, "A gain that rises near the target": on the zoo with every target
    of at least 5 mm, world 21 (a 5 kPa hemisphere, one tool, a 9 mm target) converges with the
    defaults (the gain rising to 6/s near the target, guarded; recorded at 5.73 s) and ends its
    10 s at 2.55 mm with the constant gain of before; world 22 (an undamped plate, three tools)
    converges with the defaults (1.14 s) and, the guard off, swings until an element inverts."""
    md5 = {"target.min_displacement": 0.005}
    slow = _world_runs(tmp_path / "21", 21, "pa", "controller.gain_near", (None, 0), md5)
    assert slow[None]["converged"], slow[None]["end_reason"]
    assert not slow[0]["converged"] and slow[0]["end_reason"] == "time_limit", slow[0]["end_reason"]
    gains = {}  # the log's per-period gain: constant, or rising near the target (held at 0.9 at times)
    for v in (None, 0):
        with h5py.File(tmp_path / "21" / f"controller.gain_near={v}" / "runs" / slow[v]["run_id"] / "log.h5") as f:
            gains[v] = f["run/gain"][:]
    assert np.allclose(gains[0], 0.9)
    assert gains[None].max() > 3 and gains[None].min() == pytest.approx(0.9)
    held = slow[None]["gain_held_periods"]  # the summary counts the periods the guard held it at 0.9
    assert 10 <= held <= np.isclose(gains[None], 0.9).sum() and slow[0]["gain_held_periods"] == 0
    plate = _world_runs(tmp_path / "22", 22, "pa", "controller.gain_trust_periods", (None, 0), md5)
    assert plate[None]["converged"], plate[None]["end_reason"]
    assert plate[0]["end_reason"].startswith("fault: plant"), plate[0]["end_reason"]
