"""Running experiments from Python: configs in code, Python plants and sensors, the CLI,
crash-safe logs, plots."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import msmpy
from conftest import small_cell_config
from msmpy import sweep

ROOT = Path(__file__).resolve().parents[2]


def small_config():
    return small_cell_config()


def test_config_in_code_runs_and_writes_the_run_folder(tmp_path):
    c = small_config()
    assert c.tools.shape == (3, 3) and c.target.values.shape == (3, 3)
    s = msmpy.run(c, tmp_path, quiet=True)
    assert s["converged"] and s["controller"] == "pa"
    missing = {"scenario", "controller", *sweep.SUMMARY_FIELDS} - set(s)  # what a sweep's table reads
    assert not missing, missing
    assert json.loads((tmp_path / "summary.json").read_text()) == s
    log = msmpy.read_log(tmp_path)
    assert log["command"].shape == (s["periods"], 3, 3) and log["truth"].shape == (s["periods"], 3, 3)
    assert log["summary"] == s and "plant:" in log["config"]


def test_bad_config_names_the_key():
    with pytest.raises(ValueError, match=r"run\.duraton: unknown key"):
        msmpy.parse_config("run: {duraton: 2}")
    with pytest.raises(ValueError, match=r"sensor\.dropout: expected a number >= 0 and <= 0\.999"):
        msmpy.parse_config("sensor: {dropout: 2}")


class LinearPlant(msmpy.Plant):
    """A quasi-static toy object in Python: each feature follows its tool with gain 0.5."""

    def __init__(self, rest):
        super().__init__()
        self.rest = np.array(rest, float)
        self.calls = 0
        self.reset()

    def num_tools(self):
        return len(self.rest)

    def num_features(self):
        return len(self.rest)

    def reset(self):
        self.x = self.rest.copy()

    def features(self):
        return self.x.copy()

    def step(self, u, duration):
        self.calls += 1
        self.x = self.x + 0.5 * np.asarray(u) * duration
        return self.x.copy()


class NoisySensor(msmpy.Sensor):
    """A camera in Python looking at the Python plant: its markers with noise, lost frames."""

    def __init__(self, plant):
        super().__init__()
        self.plant = plant
        self.rng = np.random.default_rng(3)

    def acquire(self, t):
        if 0.5 < t < 0.6:
            return None  # lost
        x = self.plant.features()
        return x + self.rng.uniform(-1e-4, 1e-4, x.shape)


def test_python_plant_and_sensor_replace_the_simulated_ones(tmp_path):
    c = small_config()
    plant = LinearPlant(c.features)
    s = msmpy.run(c, tmp_path, quiet=True, plant=plant, sensor=NoisySensor(plant))
    assert plant.calls == s["periods"] > 0
    assert s["lost_measurements"] >= 1
    # The model's A is not the toy plant's, but A^+ keeps the right signs: the error falls.
    assert s["final_error_m"] < 0.5 * s["initial_error_m"]


def test_run_cli_writes_figures_and_exit_status(tmp_path):
    out = tmp_path / "run"
    cfg = tmp_path / "c.yaml"
    cfg.write_text(small_config().to_yaml())
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(out)], capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr
    assert "converged: True" in r.stdout and "t =" in r.stdout  # progress shown
    for name in ("error.png", "axes.png", "points.png", "twin.png", "log.h5", "summary.json", "config.yaml"):
        assert (out / name).stat().st_size > 0
    r = subprocess.run([sys.executable, "-m", "msmpy", "plot", str(out)], capture_output=True, text=True)
    assert r.returncode == 0 and "error.png" in r.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text("plant: {nodes: many}\n")
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "run", str(bad), "--out", str(tmp_path / "b")], capture_output=True, text=True
    )
    assert r.returncode == 2 and "plant.nodes" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("command", ["run", "plot"])
def test_cli_help(command):
    r = subprocess.run([sys.executable, "-m", "msmpy", command, "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and f"usage: msmpy {command}" in r.stdout


def test_a_killed_run_leaves_a_readable_log_with_every_completed_period(tmp_path):
    cfg = tmp_path / "long.yaml"
    c = small_config()
    c.run.duration = 600.0
    c.run.converge_hold = 1e6  # never stops by itself
    c.run.log_nodes_every = 5
    cfg.write_text(c.to_yaml())
    out = tmp_path / "killed"
    p = subprocess.Popen([sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(out), "--quiet"])
    log_file = out / "log.h5"
    deadline = time.time() + 60
    while time.time() < deadline and not (log_file.exists() and log_file.stat().st_size > 200_000):
        time.sleep(0.05)
    if not (log_file.exists() and log_file.stat().st_size > 200_000):
        p.kill()
        pytest.fail(f"the run wrote no 200 kB of log in 60 s (exit status {p.poll()})")
    time.sleep(0.37)  # somewhere in a period: whatever the moment, every period before it is whole
    p.send_signal(signal.SIGKILL)
    p.wait()
    log = msmpy.read_log(out)
    n = len(log["time"])
    assert n > 10 and log["summary"] is None
    assert np.allclose(np.diff(log["time"]), 0.03)
    assert np.all(np.isfinite(log["truth"])) and np.all(np.isfinite(log["command"]))
    assert np.all(np.isfinite(log["nodes"]))


def test_msm_cell_executable_runs_the_same_engine(tmp_path):
    exe = ROOT / "build" / "apps" / "msm_cell"
    if not exe.exists():
        pytest.fail(f"{exe} not built: run scripts/setup.sh")
    cfg = tmp_path / "c.yaml"
    cfg.write_text(small_config().to_yaml())
    r = subprocess.run([str(exe), str(cfg), "--out", str(tmp_path / "cpp"), "--quiet"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    py = msmpy.run(str(cfg), tmp_path / "py", quiet=True)
    cpp = json.loads((tmp_path / "cpp" / "summary.json").read_text())
    for k in ("periods", "final_error_m", "max_stretch_ratio", "converged"):
        assert cpp[k] == py[k]  # deterministic: same config, same numbers
    r = subprocess.run([str(exe), "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "usage: msm_cell" in r.stdout


def test_a_fem_plant_is_chosen_by_config_and_runs(tmp_path):
    c = msmpy.load_config(str(ROOT / "examples" / "fem_block_on_table.yaml"))
    assert c["plant.physics"] == "fem" and float(c["plant.young"]) == 5000
    c["plant.nodes"], c["model.nodes"], c["tools.grasp_radius"], c["run.duration"] = "300", "300", "0.02", "1.0"
    s = msmpy.run(c, tmp_path, quiet=True)
    assert s["periods"] == 33 and np.isfinite(s["final_error_m"]) and not s["end_reason"].startswith("fault")
    assert "physics: fem" in msmpy.read_log(tmp_path)["config"]
    with pytest.raises(ValueError, match=r"plant\.stiffness.*no MSM parameter"):
        c["plant.stiffness"] = "13"


def test_identification_before_servoing_is_reported_in_the_summary(tmp_path):
    c = msmpy.load_config(str(ROOT / "examples" / "fem_block_3_tools.yaml"))
    for k, v in {
        "identify.enabled": "true",
        "plant.nodes": "300",
        "model.nodes": "300",
        "tools.grasp_radius": "0.02",
        "run.duration": "0.5",
        "identify.periods": "20",
        "identify.settle_periods": "5",
        "identify.max_iterations": "3",
    }.items():
        c[k] = v
    s = msmpy.run(c, tmp_path, quiet=True)
    assert s["identified"] is True
    assert s["identify_trajectory_after_m"] <= s["identify_trajectory_before_m"]
    assert s["identified_stiffness"] > 0 and s["identified_damping"] > 0
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 1542)
    p = msmpy.params_from_material(mesh, 5e3, 200)
    n = np.asarray(mesh.nodes).shape[0]
    assert 1 < p.stiffness[0] < 30 and abs(p.mass * n - 200 * 0.125 * 0.125 * 0.0625) < 1e-9


def test_the_twin_set_on_the_markers_stays_on_a_fem_plant(tmp_path):
    c = msmpy.load_config(str(ROOT / "examples" / "fem_block_3_tools.yaml"))
    assert float(c["perception.projection"]) == 1
    for k, v in {
        "plant.nodes": "300",
        "model.nodes": "300",
        "tools.grasp_radius": "0.02",
        "run.duration": "1.5",
        "identify.enabled": "false",
    }.items():
        c[k] = v
    s = {}
    for p in ("0", "1"):
        c["perception.projection"] = p
        s[p] = msmpy.run(c, tmp_path / p, quiet=True)
    # Open loop the twin drifts millimetres from the object; set on the markers it stays
    # within the noise of them (0.4 mm uniform per axis).
    assert s["0"]["final_twin_error_m"] > 2e-3
    assert s["1"]["final_twin_error_m"] < 0.3 * s["0"]["final_twin_error_m"]


def test_the_quasi_static_jacobian_servoes_the_fem_hemisphere(tmp_path):
    # The FEM hemisphere with 3 tools (examples/fem_hemisphere_3_tools.yaml, the cell's
    # defaults): with the twin's one-period A (the thesis's (3.70)) A is near singular and
    # the PA stalls (the damped inverse, mu = 0.05, keeps it from saturating: 6.6 mm after
    # 1.5 s); with its quasi-static response it converges, unsaturated (at 1.14 s, held to
    # 1.64 s).
    c = msmpy.load_config(str(ROOT / "examples" / "fem_hemisphere_3_tools.yaml"))
    c["run.duration"] = "2.0"
    s = {}
    for qs in ("true", "false"):
        c["controller.quasi_static"] = qs
        s[qs] = msmpy.run(c, tmp_path / qs, quiet=True)
    assert s["true"]["converged"], s["true"]["end_reason"]
    assert s["true"]["saturated_periods"] < 0.2 * s["true"]["periods"]
    assert not s["false"]["converged"]
    assert s["false"]["final_error_m"] > 3 * s["true"]["final_error_m"]
