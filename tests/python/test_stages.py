"""Every stage usable on its own from Python, Python stages inside the C++ loop, and what
happens when a Python stage misbehaves."""

import json
import runpy
from pathlib import Path

import numpy as np
import pytest

import msmpy
from conftest import run_msmpy, small_cell_config, small_cell_file

ROOT = Path(__file__).resolve().parents[2]


def test_own_loop_example_converges_on_an_object_that_is_not_the_librarys():
    example = runpy.run_path(str(ROOT / "examples" / "python" / "own_loop.py"))
    errors = example["main"](quiet=True)
    assert errors[0] > 5e-3 and errors[-1] < 1e-3


def test_the_five_line_controller():
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 200)
    twin = msmpy.ModelTwin(msmpy.Model(mesh, msmpy.ModelParams(), [0, 5, 9]), msmpy.ControlClock())
    feature = msmpy.PointFeature(3, [20, 40])
    pa = msmpy.ProposedController(twin.model, feature, twin.clock, msmpy.PAOptions(gain=0.9))
    x = twin.positions(feature.nodes())
    u = pa.update(feature.value(x), feature.value(x + 0.001), twin, 0.0)
    assert u.shape == (3, 3) and np.isfinite(u).all() and np.abs(u).max() > 0
    assert pa.A.shape == (6, 9) and pa.diagnostics().rank == 6
    twin.advance(u)
    assert np.allclose(twin.last_command, u)


def test_the_mpc_in_a_users_own_loop():
    # msmpy.MpcController as the PA is used: update, then applied() with what was sent; its
    # QP's report, plan and prediction; the speed bound holds without a safety filter.
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 200)
    twin = msmpy.ModelTwin(msmpy.Model(mesh, msmpy.ModelParams(), [0, 5, 9]), msmpy.ControlClock())
    feature = msmpy.PointFeature(3, [20, 40])
    opts = msmpy.MpcOptions(horizon=6, max_speed=0.02, max_stretch=2.0)
    mpc = msmpy.MpcController(twin.model, feature, twin.clock, opts)
    x = twin.positions(feature.nodes())
    target = feature.value(x + 0.003)
    for _ in range(5):
        u = mpc.update(feature.value(twin.positions(feature.nodes())), target, twin, 0.0)
        twin.advance(u)
        mpc.applied(u)
    assert u.shape == (3, 3) and np.isfinite(u).all()
    assert np.linalg.norm(u, axis=1).max() <= 0.02 * (1 + 1e-6)
    q = mpc.diagnostics().qp
    assert q.status_name == "solved" and q.iterations >= 0 and set(q.slack) == {"stretch", "force", "workspace"}
    assert mpc.plan.shape == (6, 9) and mpc.predicted.shape == (6, 6)
    err0 = np.linalg.norm(feature.value(x) - target)
    assert np.linalg.norm(feature.value(twin.positions(feature.nodes())) - target) < err0
    with pytest.raises(ValueError, match="MpcOptions: horizon"):
        msmpy.MpcController(twin.model, feature, twin.clock, msmpy.MpcOptions(horizon=0))


def test_an_mpc_run_logs_every_qp(tmp_path):
    cfg = small_cell_config()
    cfg["controller.type"] = "mpc"
    cfg["controller.mpc_horizon"] = 3
    cfg["run.duration"] = 0.6
    summary = msmpy.run(cfg, tmp_path / "mpc", quiet=True)
    log = msmpy.read_log(tmp_path / "mpc")
    n = len(log["time"])
    assert summary["controller"] == "mpc" and summary["max_qp_time_s"] > 0
    assert log["qp_slack_names"] == ["stretch", "force", "workspace"] and log["qp_slack"].shape == (n, 3)
    assert log["qp_status_names"][0] == "solved" and (log["qp_status"] == 0).all()
    assert (log["qp_iterations"] >= 0).all() and (log["qp_time"] > 0).all() and (log["qp_slack"] == 0).all()


def test_options_take_keywords_and_name_unknown_ones():
    assert msmpy.PAOptions(gain=0.5, prediction_periods=2).prediction_periods == 2
    assert msmpy.SafetyOptions(max_speed=0.1).max_speed == 0.1
    with pytest.raises(AttributeError, match="no option 'gian'"):
        msmpy.PAOptions(gian=0.5)


class PyController(msmpy.Controller):
    """A proportional law in Python: u = -k (s - s*) per feature point (M = Q)."""

    def __init__(self, fail_at=None, shape=None):
        super().__init__()
        self.calls, self.fail_at, self.shape = 0, fail_at, shape

    def name(self):
        return "python_p"

    def num_tools(self):
        return 3

    def dimension(self):
        return 9

    def update(self, s, s_star, twin, t):
        self.calls += 1
        if self.calls == self.fail_at:
            raise ValueError("my controller broke")
        if self.shape:
            return np.zeros(self.shape)
        return -0.9 * (s - s_star).reshape(3, 3)


def run_with(controller, duration=3.0):
    c = small_cell_config()
    c.run.duration = duration
    cell = msmpy.build_cell(c)
    stages = cell.stages
    stages.controller = controller
    return json.loads(msmpy.run_loop(stages, cell.target, cell.clock, c.run, cell.world))


def test_a_python_controller_runs_in_the_cpp_loop():
    ctrl = PyController()
    s = run_with(ctrl)
    assert s["controller"] == "python_p" and ctrl.calls == s["periods"] > 10
    assert s["final_error_m"] < 0.5 * s["initial_error_m"]


def test_a_python_stage_that_raises_stops_the_run_naming_the_stage_and_method():
    s = run_with(PyController(fail_at=5))
    assert s["end_reason"].startswith("error: msmpy.Controller.update() raised ValueError: my controller broke")
    assert s["periods"] == 4


def test_a_python_stage_returning_the_wrong_shape_stops_the_run():
    s = run_with(PyController(shape=(2, 3)))
    assert "msmpy.Controller.update()" in s["end_reason"] and "(3, 3)" in s["end_reason"] and s["periods"] == 0


class BadRobot(msmpy.Robot):
    def num_tools(self):
        return "3"

    def send(self, twists, t):
        pass

    def tool_poses(self):
        return np.zeros((3, 3))


def test_a_python_robot_returning_a_string_gets_a_message_naming_method_and_type():
    c = small_cell_config()
    cell = msmpy.build_cell(c)
    stages = cell.stages
    stages.robot = BadRobot()
    with pytest.raises(RuntimeError, match=r"msmpy.Robot.num_tools\(\) must return int, got str"):
        msmpy.run_loop(stages, cell.target, cell.clock, c.run, cell.world)


def test_a_python_controller_registered_by_name_is_a_config_type(tmp_path):
    msmpy.register_controller("python_p", lambda config, twin, feature: PyController())
    assert "python_p" in msmpy.registered_types("controller")
    c = small_cell_config()
    c.controller = "python_p"
    c.run.duration = 1.0
    s = msmpy.run(c, tmp_path, quiet=True)
    assert s["controller"] == "python_p" and s["periods"] > 0
    with pytest.raises(ValueError, match=r"controller\.type: expected one of .*python_p"):
        msmpy.parse_config("controller: {type: kalman}")


class RecordingRobot(msmpy.Robot):
    def __init__(self, world):
        super().__init__()
        self.world, self.sent = world, []

    def num_tools(self):
        return 3

    def send(self, twists, t):
        self.sent.append(np.array(twists))
        self.world.command(twists)

    def tool_poses(self):
        return self.world.tool_points


class PySensor(msmpy.Sensor):
    def __init__(self, world):
        super().__init__()
        self.world = world

    def acquire(self, t):
        return msmpy.Measurement(t, True, self.world.markers)


def test_python_sensor_and_robot_around_the_simulated_world():
    c = small_cell_config()
    cell = msmpy.build_cell(c)
    stages = cell.stages
    stages.robot = RecordingRobot(cell.world)
    stages.sensor = PySensor(cell.world)
    s = json.loads(msmpy.run_loop(stages, cell.target, cell.clock, c.run, cell.world))
    assert s["converged"], s["end_reason"]
    assert len(stages.robot.sent) == s["periods"] + 1  # every period's command, then the stop at the end
    assert not stages.robot.sent[-1].any() and stages.robot.sent[-2].any()


def test_safety_filter_from_python():
    f = msmpy.SafetyFilter(msmpy.SafetyOptions(max_speed=0.05, keep_direction=True), msmpy.ControlClock(), 2)
    out = f.filter(np.array([[0.1, 0, 0], [0.01, 0, 0]]), 0.0)
    assert out.saturated and np.allclose(out.command, [[0.05, 0, 0], [0.005, 0, 0]])
    held = f.filter(None, 0.03, measured=False)
    assert held.held and not held.command.any()
    nan = f.filter(np.array([[np.nan, 0, 0], [0, 0, 0]]), 0.06)
    assert nan.non_finite and not nan.command.any()


def test_a_mesh_from_another_simulator_reaches_a_config_without_files(tmp_path):
    src = msmpy.make_block((0.125, 0.125, 0.0625), 300)
    tets = src.tetrahedra[:, [0, 1, 3, 2]]  # the other orientation convention
    mesh = msmpy.mesh_from_tetrahedra(src.nodes, tets)  # accepted, flipped to ours
    assert mesh.num_springs == src.num_springs
    with pytest.raises(ValueError, match=r"tetrahedra: entry 0 is 0\.5, not an integer"):
        msmpy.mesh_from_tetrahedra(src.nodes, np.full((1, 4), 0.5))
    c = small_cell_config()
    c.object.mesh = mesh
    c.run.duration = 1.0
    s = msmpy.run(c, tmp_path, quiet=True)
    assert s["periods"] > 0 and (tmp_path / "object.node").exists()
    again = msmpy.load_config(str(tmp_path / "config.yaml"))  # the run folder reloads
    assert again.object.shape == "file"
    with pytest.raises(ValueError, match=r"object\.shape: .*set from code"):
        msmpy.parse_config("object: {shape: mesh}")


def test_model_api_offers_what_the_cell_does():
    p = msmpy.ModelParams(stiffness=20.0, mass=7e-5, damping=0.05)
    assert list(p.stiffness) == [20.0] * 3
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 2000)
    n = msmpy.stable_substeps(mesh, p, 1.5e-3)
    assert n >= 2  # light and stiff: unstable at 1.5 ms
    p.dt = 1.5e-3 / n
    twin = msmpy.ModelTwin(msmpy.Model(mesh, p, [0]), msmpy.ControlClock(1.5e-3, 20, n))
    assert twin.clock.model_steps == 20 * n


def test_fixed_nodes_from_several_boxes_and_points():
    c = msmpy.parse_config(
        "fixed: {boxes: [[[0, 0, 0], [0.001, 0.125, 0.0625]], [[0.124, 0, 0], [0.125, 0.125, 0.0625]]], "
        "points: [[0.06, 0.06, 0]]}"
    )
    assert len(c.fixed_boxes) == 2 and c.fixed_points.shape == (1, 3)
    assert msmpy.parse_config(c.to_yaml()).to_yaml() == c.to_yaml()
    with pytest.raises(ValueError, match=r"fixed\.boxes\[0\]: expected .*min <= max"):
        msmpy.parse_config("fixed: {boxes: [[[1, 0, 0], [0, 1, 1]]]}")


def test_the_online_identifier_from_python_and_in_the_cell():
    # From Python: a twin kept on a stiffer, less damped object (its state copied every
    # period, as the twin set on the markers keeps it), its model refined from the motion.
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 150)
    tools, nodes = [0, 5], [20, 40, 60]
    obj = msmpy.Model(mesh, msmpy.ModelParams(stiffness=[26.0] * 3, damping=0.05), tools)
    state = msmpy.Data(obj)
    twin = msmpy.ModelTwin(msmpy.Model(mesh, msmpy.ModelParams(), tools), msmpy.ControlClock())
    ident = msmpy.OnlineIdentifier(
        twin.model, nodes, twin.clock.model_steps, msmpy.OnlineIdentifyOptions(fit_spring_damping=False)
    )
    rng = np.random.default_rng(1)
    for k in range(150):
        u = 0.02 * np.sin(0.3 * k + np.arange(6).reshape(2, 3))
        ident.begin_period(state, u, state.x[nodes] + rng.uniform(-2e-5, 2e-5, (3, 3)))
        msmpy.advance(obj, state, u, twin.clock.model_steps)
        model = ident.end_period(state.x[nodes] + rng.uniform(-2e-5, 2e-5, (3, 3)))
        if model is not None:
            twin.set_model(model)
    assert ident.updates > 3 and ident.observations == 150
    assert twin.model.params.damping == ident.model.params.damping != 0.13
    # Moved from the start (13 N/m, 0.13 N s/m) toward the object's (26, 0.05); how close
    # it gets is tested against a known truth in tests/cpp/model/test_identification.cpp.
    assert 16.0 < ident.model.params.stiffness[0] < 30.0 and ident.model.params.damping < 0.1
    assert ident.window_error < 0.5 * ident.window_error_start
    # In the cell: identify.online builds the identifier the loop feeds.
    c = small_cell_config()
    c.plant.params = msmpy.ModelParams(stiffness=[26.0] * 3, damping=0.05)
    c["identify.online"] = True
    c.run.duration = 2.0
    cell = msmpy.build_cell(c)
    assert cell.stages.identifier is not None
    s = json.loads(msmpy.run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world))
    assert s["online_identified"] and s["online_updates"] > 0
    assert s["online_window_error_m"] < s["online_window_error_start_m"]


def test_the_viper_arms_from_python(tmp_path):
    # robots.type viper (msm::visp, registered when msmpy is built with ViSP): the arms of
    # examples/fig4_16_block_2_arms.yaml, set from Python; an arm out of reach is refused.
    c = msmpy.load_config(str(ROOT / "examples/fig4_16_block_2_arms.yaml"))
    assert c.robot == "viper" and [a.model for a in c.arms] == ["viper850", "viper650"]
    c.run.duration = 0.3
    s = msmpy.run(c, tmp_path / "arms", quiet=True)
    assert s["periods"] == 10 and s["end_reason"] == "time_limit"
    # The log holds what a replay draws: the tools, each arm's link chain from its base, the
    # arms' events per period, the rest shape, a snapshot every 5 periods and the last shape.
    log = msmpy.read_log(tmp_path / "arms")
    assert log["tools"].shape == (10, 2, 3) and log["arm_links"].shape == (10, 2, 5, 3)
    assert np.allclose(log["tools"][0], c.tools, atol=1e-3)  # the tips start on the tool points
    assert np.allclose(log["arm_links"][:, 0, 0], [-0.65, 0.0625, 0.0])  # arm 0's base, where the config puts it
    assert np.allclose(log["arm_links"][:, 1, 0], [0.775, 0.0625, 0.0])
    assert np.linalg.norm(log["arm_links"][0, :, 4] - log["tools"][0], axis=1).max() == pytest.approx(0.2, abs=1e-6)
    assert log["robot_event_names"] == ["joint_limited", "joint_speed_limited"] and not log["robot_events"].any()
    assert np.allclose(log["nodes_time"], [0.0, 0.15, 0.3])
    assert np.isfinite(log["nodes"]).all()
    n = log["nodes"].shape[1]
    assert 0 < len(log["surface"]) < n and log["surface"].min() >= 0 and log["surface"].max() < n
    from msmpy.replay import replay

    paths = replay(str(tmp_path / "arms"), fmt="gif")
    assert paths["frames"] == 3
    for k in ("animation", "first", "last"):
        assert Path(paths[k]).stat().st_size > 10_000
    arms = c.arms
    arms[1].position = [3.0, 0.0625, 0.0]
    c.arms = arms
    with pytest.raises(ValueError, match=r"robots.arms\[1\].*cannot reach.*mm short"):
        msmpy.run(c, tmp_path / "far", quiet=True)


@pytest.mark.parametrize(
    "capture",
    [[], ["--images"], ["--images", "--tag", "0"]],
    ids=["noisy poses", "poses measured in images", "poses measured in images of an AprilTag"],
)
def test_msm_calibrate_recovers_an_arms_base_from_a_simulated_session(tmp_path, capture):
    # The whole path without hardware: a simulated session (arm 1 of the example moved through
    # 20 poses, the camera seeing a marker on its effector with 0.5 mm / 0.1 degree of noise, or
    # with --images a four-dot target there (or AprilTag 0) whose pose is measured in the
    # camera's images),
    # the calibration, and its cMf used as the arm's base_file.
    import subprocess

    exe = ROOT / "build" / "apps" / "msm_calibrate"
    example = ROOT / "examples/fig4_16_block_2_arms.yaml"
    pairs, base = tmp_path / "pairs.txt", tmp_path / "cMf.txt"
    r = subprocess.run(
        [str(exe), "--simulate", str(example), "--arm", "1", "--poses", "20", *capture, "--out", str(pairs)],
        capture_output=True,
        text=True,
    )
    if capture:
        target = "AprilTag 0" if "--tag" in capture else "a four-dot target"
        assert f"measured in the images of {target}" in pairs.read_text().splitlines()[0]
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(exe), str(pairs), "--out", str(base)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "residuals: rms" in r.stdout and "VVS" not in r.stdout  # ViSP's own prints silenced
    cMf = np.loadtxt(base)
    assert np.linalg.norm(cMf[:3, 3] - [0.775, 0.0625, 0.0]) < 3e-3  # the config's base of the Viper 650
    assert np.allclose(cMf[:3, :3], np.diag([-1.0, -1.0, 1.0]), atol=0.01)  # turned by pi about z
    c = msmpy.load_config(str(example))
    arms = c.arms
    arms[1].base_file = str(base)
    c.arms, c.run.duration = arms, 0.3
    assert msmpy.run(c, tmp_path / "calibrated", quiet=True)["periods"] == 10
    r = subprocess.run([str(exe), str(tmp_path / "missing.txt"), "--out", str(base)], capture_output=True, text=True)
    assert r.returncode == 2 and "cannot open" in r.stderr


def test_msm_calibrate_gives_a_camera_rigs_extrinsics(tmp_path):
    # Camera 1 of the two-camera RGB-D cell in camera 0's frame, from the four-dot target placed
    # above the block and measured in both cameras' images.
    import re
    import subprocess

    exe = ROOT / "build" / "apps" / "msm_calibrate"
    out = tmp_path / "c0Mc1.txt"
    cmd = [str(exe), "--cameras", str(ROOT / "examples/table4_1_S-N_rgbd.yaml"), "--poses", "12", "--out", str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    mm, deg = map(float, re.search(r"against the config's cameras: ([0-9.]+) mm, ([0-9.]+) deg", r.stdout).groups())
    assert mm < 1.0 and deg < 0.2, r.stdout
    M = np.loadtxt(out)
    assert M.shape == (4, 4) and np.allclose(M[:3, :3] @ M[:3, :3].T, np.eye(3), atol=1e-9)
    r = subprocess.run(cmd[:3] + ["--camera", "2", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and "2 sensor.cameras, camera 2 asked" in r.stderr


def test_msm_build_model_gives_the_model_a_cell_servoes_with(tmp_path):
    # Thesis 4.1.1 without hardware: the S-N cell's frames recorded from its two simulated
    # cameras (sensor.record; the block on a table, which they must see), the block's MSM
    # built from them (msm_build_model --frames),
    # and the same cell servoed with that model (model.file) instead of the generated one.
    import subprocess

    exe = ROOT / "build" / "apps" / "msm_build_model"
    frames, stem = tmp_path / "frames", tmp_path / "block"
    r = run_msmpy(
        "run",
        str(ROOT / "examples/table4_1_S-N_cloud.yaml"),
        "--out",
        str(tmp_path / "record"),
        "--quiet",
        "--set",
        f"sensor.record={frames}",
        "--set",
        "run.duration=0.03",
        "--set",
        "plant.table={height: 0.0, friction: 0.5}",
    )
    assert r.returncode == 1 and (frames / "index.txt").exists(), r.stderr  # 1: not converged (0.03 s)
    r = subprocess.run(
        [str(exe), "--frames", str(frames), "--out", str(stem), "--nodes", "1542"], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    assert "2 frame(s)" in r.stdout and "written:" in r.stdout
    mesh = msmpy.read_tetgen(str(stem))
    assert abs(mesh.num_nodes / 1542 - 1) < 0.05
    lo, hi = mesh.nodes.min(axis=0), mesh.nodes.max(axis=0)  # the block [0, 0.125]^2 x [0, 0.0625]
    assert np.allclose(lo, [0, 0, 0], atol=4e-3) and np.allclose(hi, [0.125, 0.125, 0.0625], atol=4e-3)
    c = msmpy.load_config(str(ROOT / "examples/table4_1_S-N.yaml"))
    c.model.file = str(stem)
    # The built block's face x = 0 lies within the measurement's few mm, not within the
    # example's 1 mm box: the clamp's box grows to hold it.
    c.fixed_box = [[-0.005, -0.005, -0.005], [0.005, 0.13, 0.07]]
    s = msmpy.run(c, tmp_path / "servo", quiet=True)
    assert s["converged"] and s["final_error_m"] < 1e-3, s["end_reason"]
    # What cannot be built is refused with its reason.
    r = subprocess.run(
        [str(exe), "--frames", str(tmp_path / "none"), "--out", str(stem)], capture_output=True, text=True
    )
    assert r.returncode == 2 and "no recording" in r.stderr
    c.model.file = str(tmp_path / "missing")
    with pytest.raises(ValueError, match="model.file"):
        msmpy.run(c, tmp_path / "missing_model", quiet=True)


def test_msm_estimate_refuses_what_it_cannot_estimate(tmp_path):
    # A record that deforms nothing (the tools held) gives no estimate, only the start: it is
    # refused naming the axes instead of reported with exit 0; a negative damping is refused.
    import subprocess

    exe = ROOT / "build" / "apps" / "msm_estimate"
    cfg = tmp_path / "c.yaml"
    cfg.write_text(small_cell_config().to_yaml())
    ok = subprocess.run([str(exe), "--config", str(cfg), "--steps", "40"], capture_output=True, text=True)
    assert ok.returncode == 0 and "pass 2 K" in ok.stdout, ok.stderr
    r = subprocess.run(
        [str(exe), "--config", str(cfg), "--steps", "40", "--displacement", "0", "0", "0"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "nothing to estimate K along x, y, z" in r.stderr, r.stderr
    r = subprocess.run([str(exe), "--config", str(cfg), "--damping", "-1"], capture_output=True, text=True)
    assert r.returncode == 2 and "--damping: -1 is not a finite number in [0, inf]" in r.stderr, r.stderr


def test_every_app_reads_its_command_line_the_same_way(tmp_path):
    """One reader for the four apps (apps/command_line.hpp): the same messages and exit codes
    for an unknown option, a missing value, a number that is not one, and --help."""
    import subprocess

    apps = ROOT / "build" / "apps"
    cfg = tmp_path / "c.yaml"
    cfg.write_text(small_cell_config().to_yaml())
    cases = {
        "msm_cell": [str(cfg), "--out", str(tmp_path / "o")],
        "msm_estimate": ["--config", str(cfg)],
        "msm_calibrate": [
            "--simulate",
            str(ROOT / "examples/fig4_16_block_2_arms.yaml"),
            "--out",
            str(tmp_path / "p.txt"),
        ],
        "msm_build_model": ["--config", str(cfg), "--out", str(tmp_path / "m")],
    }
    for app, base in cases.items():
        r = subprocess.run([str(apps / app), "--help"], capture_output=True, text=True)
        assert r.returncode == 0 and r.stdout.startswith(f"usage: {app}"), (app, r.stderr)
        r = subprocess.run([str(apps / app), *base, "--bogus"], capture_output=True, text=True)
        assert r.returncode == 2 and f"{app}: unexpected argument '--bogus'" in r.stderr and "usage:" in r.stderr, (
            r.stderr
        )
        r = subprocess.run(
            [str(apps / app), *base[:-1]], capture_output=True, text=True
        )  # the last option's value gone
        assert r.returncode == 2 and "expects 1 value" in r.stderr, (app, r.stderr)
    numbers = {
        "msm_estimate": ["--config", str(cfg), "--dt", "fast"],
        "msm_calibrate": cases["msm_calibrate"] + ["--noise", "nan", "0"],
        "msm_build_model": cases["msm_build_model"] + ["--voxel", "-1"],
    }
    for app, args in numbers.items():
        r = subprocess.run([str(apps / app), *args], capture_output=True, text=True)
        assert r.returncode == 2 and f"{app}: {args[-2] if app != 'msm_calibrate' else '--noise'}: " in r.stderr, (
            r.stderr
        )
    assert not (tmp_path / "p.txt").exists()  # the NaN noise wrote no pairs file (it did: issue 29)
    # A simulated session on a config without simulated arms names its robots.type.
    r = subprocess.run(
        [str(apps / "msm_calibrate"), "--simulate", str(cfg), "--out", str(tmp_path / "q.txt")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and "has robots.type kinematic: a simulated session moves a simulated arm" in r.stderr, (
        r.stderr
    )


def test_msmpy_plot_estimate_draws_msm_estimates_csv_and_refuses_another(tmp_path):
    import subprocess
    import sys

    csv = tmp_path / "y2.csv"
    rows = ["pass,step,kx,ky,kz,error"] + [
        f"{p},{t},{30 / (1 + t)},{30 / (1 + t)},{30 / (1 + t)},0" for p in (1, 2) for t in range(10)
    ]
    csv.write_text("\n".join(rows) + "\n")
    out = tmp_path / "fig.png"
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "plot-estimate", str(csv), "--out", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    assert out.stat().st_size > 1000
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "plot-estimate", str(bad), "--out", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 2 and "not a CSV of msm_estimate" in r.stderr


def test_a_python_robot_registered_by_name_runs_from_msmpy_run(tmp_path):
    # examples/python/own_robot.py: a lagged velocity loop in front of the kinematic tools,
    # registered as robots.type python_lagged and loaded by msmpy run --plugin.

    cfg = small_cell_file(tmp_path, 4.0)
    c = msmpy.load_config(str(cfg))
    plugin = ROOT / "examples/python/own_robot.py"
    r = run_msmpy(
        "run",
        str(cfg),
        "--out",
        str(tmp_path / "run"),
        "--quiet",
        "--no-plot",
        "--plugin",
        str(plugin),
        "--set",
        "robots.type=python_lagged",
    )
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["converged"] and "type: python_lagged" in (tmp_path / "run" / "config.yaml").read_text()
    # The lag is felt: the commands differ from what the same cell sends through kinematic tools.
    direct = msmpy.run(c, tmp_path / "direct", quiet=True)
    assert direct["converged"] and s["time_to_converge_s"] != direct["time_to_converge_s"]
    r = run_msmpy("run", str(cfg), "--out", str(tmp_path / "bad"), "--quiet", "--plugin", str(tmp_path / "missing.py"))
    assert r.returncode == 2 and "--plugin" in r.stderr and "missing.py" in r.stderr
