"""The thesis's scenarios (examples/*.yaml: chapter 3, and chapter 4's with arms) run end to end, and their outcome matches the
thesis's qualitatively (converges below a threshold, stays above one, ordering of stretch,
settling after perturbations). Never an exact curve."""

from pathlib import Path

import numpy as np
import pytest

import msmpy

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """Runs an example once per test session: name -> (summary, log)."""
    cache = {}
    root = tmp_path_factory.mktemp("scenarios")

    def get(name):
        if name not in cache:
            out = root / name
            summary = msmpy.run(EXAMPLES / f"{name}.yaml", out, quiet=True)
            cache[name] = (summary, msmpy.read_log(out))
        return cache[name]

    return get


CONVERGING = [
    "fig3_8_dense_plant_sparse_model",
    "fig3_8_dense_model",
    "fig3_9_stiffness_x0.5",
    "fig3_9_stiffness_x1.5",
    "fig3_9_damping_x0.5",
    "fig3_9_damping_x2",
    "fig3_9_stiffness_x1.5_damping_x0.5",
    "fig3_11_disc_underactuated_taught",
    "fig3_12_block_underactuated_taught",
    "fig3_13_disc_overactuated_11_4",
    "fig3_14_disc_5_tools_5_features",
    "fig3_14_disc_9_tools_5_features",
    "fig3_15_block_3_tools",
    "fig3_15_block_5_tools",
    "fig3_24_with_b",
]


@pytest.mark.parametrize("name", CONVERGING)
def test_converges(results, name):
    s, log = results(name)
    if s["end_reason"] == "time_limit":  # runs that keep going after converging (no early stop)
        assert log["error"][-1] < 1e-3
    else:
        assert s["converged"], s["end_reason"]
        assert s["time_to_converge_s"] < 15
    assert s["initial_error_m"] > 5e-3


@pytest.mark.parametrize("name", ["fig3_10_disc_underactuated_arbitrary", "fig3_12_block_underactuated_arbitrary"])
def test_underactuated_arbitrary_targets_end_in_a_local_minimum(results, name):
    s, log = results(name)
    assert not s["converged"] and s["end_reason"] == "time_limit"
    late = log["error"][log["time"] > log["time"][-1] - 3]
    assert late.min() > 3e-3  # stuck well above the 1 mm threshold...
    assert np.ptp(late) < 0.2 * late.mean()  # ...and settled there, not still moving


def test_more_tools_stretch_less_on_the_block_and_converge_faster(results):
    # Figs. 3.14-3.16. On the disc the stretch claim is not reproduced with the
    # direction-keeping saturation (docs/scenarios.md note 4); 9 tools still converge faster.
    few, many = results("fig3_15_block_3_tools")[0], results("fig3_15_block_5_tools")[0]
    assert many["final_stretch_ratio"] < few["final_stretch_ratio"]
    few, many = results("fig3_14_disc_5_tools_5_features")[0], results("fig3_14_disc_9_tools_5_features")[0]
    assert many["converged"] and few["converged"]
    assert many["time_to_converge_s"] < 0.8 * few["time_to_converge_s"]


def test_noise_leaves_an_error_about_the_noise_level(results):
    s, log = results("fig3_19_noise")
    late = log["time"] > 10
    # 0.4 mm uniform on each of 9 coordinates: |noise| ~ 0.4 * sqrt(9 / 3) = 0.69 mm.
    assert 0.3e-3 < np.mean(log["error_measured"][late]) < 1.2e-3
    assert np.mean(log["error"][late]) < 0.6e-3


def test_error_settles_soon_after_the_perturbations_stop(results):
    s, log = results("fig3_21_perturbations")
    t, e = log["time"], log["error"]
    during = e[(t > 5) & (t < 30)].max()
    after = e[t > 40]
    assert during > 2e-3  # the perturbations do move the features...
    assert after.max() < 1e-3  # ...and the error settles once they stop
    assert after.max() < 0.5 * during


def test_feedforward_gives_the_designed_exponential_decrease(results):
    """With b the error follows exp(-lambda t) (3.70); without it, it does not. (The thesis's
    Fig. 3.24 also shows the no-b error oscillating; our cell does not reproduce that part:
    docs/scenarios.md.)"""
    fit = {}
    for name in ("fig3_24_with_b", "fig3_24_without_b"):
        _, log = results(name)
        t, e = log["time"], log["error"]
        keep = t < 3.0
        fit[name] = np.sqrt(np.mean((np.log(e[keep] / e[0]) + 0.9 * t[keep]) ** 2))
    assert fit["fig3_24_with_b"] < 0.15
    assert fit["fig3_24_with_b"] < 0.5 * fit["fig3_24_without_b"]


def test_two_arms_position_two_points_of_the_ball_within_2mm_figs_4_16_4_18(results):
    # The thesis's "within 2 mm in less than 4 s", through the Viper 850 and 650 (robots.type viper).
    s, log = results("fig4_16_hemisphere_2_arms")
    assert s["converged"] and s["time_to_converge_s"] < 4, s["end_reason"]
    assert s["robot_events"] == {"joint_limited": 0, "joint_speed_limited": 0}
    assert log["arm_links"].shape[1:] == (2, 5, 3)  # both arms logged, base to flange


def test_the_pushed_feature_is_driven_back_after_each_push_figs_4_13_4_14(results):
    s, log = results("fig4_14_hemisphere_1_feature_2_arms_pushed")
    t, e = log["time"], log["error"]
    before = e[np.searchsorted(t, 2.0)]  # reached, then pushed at 2 s (small) and 3 s (large)
    small, large = e[(t >= 2.0) & (t < 3.0)].max(), e[(t >= 3.0) & (t < 4.0)].max()
    assert small > before and large > small  # the pushes move the feature, the larger one more...
    assert e[np.searchsorted(t, 4.0)] < 0.2 * large  # ...and it is driven back after each
    assert e[-1] < 1e-4 and s["robot_events"]["joint_limited"] == 0


def test_the_mpc_reaches_the_far_tools_of_fig_3_23(results):
    # A slice of docs/comparison.md's headline (20/20 seeds, median 3.21 s, where the PA's
    # one-period law and every baseline converge in none): the example, seed 1, converges
    # within 5 s with no saturated period and every QP solved.
    s, log = results("fig3_23_far_tools_mpc")
    assert s["converged"] and s["time_to_converge_s"] < 5.0, s["end_reason"]
    assert s["saturated_periods"] == 0 and "qp_statuses" not in s
    assert (log["qp_status"] == 0).all() and log["error"][0] > 0.015


def test_every_example_config_loads_and_round_trips():
    for path in sorted(EXAMPLES.glob("*.yaml")):
        cfg = msmpy.load_config(str(path))
        assert msmpy.parse_config(cfg.to_yaml()).to_yaml() == cfg.to_yaml(), path.name


def test_the_loop_closes_on_the_depth_cameras_alone_table_4_1_s_n(results):
    # Every frame of the two simulated RGB-D cameras is used and the twin's surface stays on
    # their clouds (to the depth noise); the PA converges on what it reads, the twin. The top
    # face's in-plane motion is invisible to depth, so the twin's feature point ends several
    # mm off the marker (docs/perception.md): the controller never read a marker.
    s, log = results("table4_1_S-N_cloud")
    # A frame whose ICP does not converge is refused (held): 1 of 85 here, 0-3 in the study.
    assert s["converged"] and s["lost_measurements"] <= 2, s["end_reason"]
    assert (log["perception_status"] != 0).sum() == s["lost_measurements"]
    assert log["perception_status_names"][0] == "ok"
    used = log["perception_status"] == 0
    assert (log["cloud_points"][used] > 1000).all() and (log["cloud_distance_mean"][used] < 1.5e-3).all()
    read_vs_truth = np.linalg.norm(log["measurement"][-1] - log["truth"][-1], axis=1).max()
    assert read_vs_truth > 2e-3  # the twin, not the markers
    assert log["error_measured"][-1] < 1e-3 and s["final_error_m"] < s["initial_error_m"]


def test_the_texture_sees_the_slide_that_depth_does_not_table_4_1_s_n(results):
    # The same cell on the clouds and 150 KLT corners of the colour images per camera: the
    # tracks pull the twin along the top face and the features read them near the point; the
    # true point lands within 2 mm (recorded 1.53 mm, against 5.76 mm on depth alone).
    s, log = results("table4_1_S-N_texture")
    cloud, _ = results("table4_1_S-N_cloud")
    assert s["converged"] and s["lost_measurements"] <= 2, s["end_reason"]
    assert (log["texture_points"][log["perception_status"] == 0] > 100).all()
    assert s["final_error_m"] < 2e-3
    assert s["final_error_m"] < 0.5 * cloud["final_error_m"]
