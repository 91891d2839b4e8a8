"""Nothing lost, nothing silent (Python and command-line side): each fault injected into a
real run or command, and what the user gets: an exit status, one line naming the problem,
a run folder that holds every finished period. The C++ side is tests/cpp/reliability."""

import csv
import json
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import msmpy
from conftest import small_cell_config, small_cell_file

ROOT = Path(__file__).resolve().parents[2]
MSM_CELL = ROOT / "build" / "apps" / "msm_cell"


def long_config(tmp_path):
    """The default scenario made to run on (no early convergence): about 10 s of wall time."""
    c = msmpy.load_config(str(ROOT / "examples" / "fig3_8_dense_plant_sparse_model.yaml"))
    c.run.duration, c.run.converge_threshold = 60.0, 1e-9
    path = tmp_path / "long.yaml"
    path.write_text(c.to_yaml())
    return path


def wait_for_rows(out, rows=5, timeout=60.0):
    t0 = time.time()
    while time.time() - t0 < timeout:
        if (out / "log.h5").exists():
            try:
                if len(msmpy.read_log(out)["time"]) >= rows:
                    return
            except Exception:  # the file is being created
                pass
        time.sleep(0.2)
    raise AssertionError("the run did not start")


def assert_complete_periods(out):
    log = msmpy.read_log(out)
    n = len(log["time"])
    assert n > 0
    for key in ("command", "measurement", "truth", "error", "safety"):
        assert len(log[key]) == n, key
    assert np.all(np.diff(log["time"]) > 0)  # no zero row at the end
    return log


@pytest.mark.parametrize("command,sig,code", [("msm_cell", signal.SIGTERM, 143), ("msmpy", signal.SIGINT, 130)])
def test_an_interrupted_run_stops_the_tools_and_finishes_its_log_and_summary(tmp_path, command, sig, code):
    cfg, out = long_config(tmp_path), tmp_path / "run"
    cmd = (
        [str(MSM_CELL), str(cfg), "--out", str(out), "--quiet"]
        if command == "msm_cell"
        else [sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(out), "--quiet", "--no-plot"]
    )
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_rows(out)
    p.send_signal(sig)
    _, err = p.communicate(timeout=30)
    assert p.returncode == code, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["end_reason"] == "interrupted"
    log = assert_complete_periods(out)
    assert len(log["time"]) == summary["periods"] and log["summary"] == summary


def test_a_run_folder_is_never_overwritten_silently(tmp_path):
    cfg = small_cell_file(tmp_path, 0.3)
    c = msmpy.load_config(str(cfg))
    out = tmp_path / "run"
    run = [sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(out), "--quiet", "--no-plot"]
    assert subprocess.run(run, capture_output=True).returncode == 1  # ran, did not converge in 0.3 s
    r = subprocess.run(run, capture_output=True, text=True)
    assert r.returncode == 2 and "is not empty" in r.stderr and "--overwrite" in r.stderr
    assert subprocess.run(run + ["--overwrite"], capture_output=True).returncode == 1
    with pytest.raises(ValueError, match="is not empty"):
        msmpy.run(c, out, quiet=True)
    # The folder is judged before the cell is built (settling, teaching, identification take
    # minutes on a big cell): a config that cannot be built is not reached...
    bad = msmpy.parse_config(c.to_yaml())
    tools = np.array(bad.tools)
    tools[1] = tools[0]
    bad.tools = tools
    with pytest.raises(ValueError, match="is not empty"):
        msmpy.run(bad, out, quiet=True)
    # With --overwrite the old run is removed only once the new one is built.
    with pytest.raises(ValueError, match="map to the same plant node"):
        msmpy.run(bad, out, quiet=True, overwrite=True)
    assert (out / "summary.json").exists() and (out / "log.h5").exists()
    # ...and into a new folder it fails on its own error, leaving no empty folder behind.
    with pytest.raises(ValueError, match="map to the same plant node"):
        msmpy.run(bad, tmp_path / "new", quiet=True)
    assert not (tmp_path / "new").exists()


def test_a_full_disk_ends_the_run_naming_the_file_and_the_log_reads_back_whole(tmp_path):
    c = small_cell_config()
    c.run.log_nodes_every = 1
    cfg, out = tmp_path / "c.yaml", tmp_path / "run"
    cfg.write_text(c.to_yaml())

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes past the limit fail (EFBIG) instead
        resource.setrlimit(resource.RLIMIT_FSIZE, (400 * 1024, resource.RLIM_INFINITY))

    r = subprocess.run(
        [str(MSM_CELL), str(cfg), "--out", str(out), "--quiet"], preexec_fn=small_disk, capture_output=True, text=True
    )
    assert r.returncode == 3, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert "log.h5" in summary["end_reason"] and "File too large" in summary["end_reason"]
    log = assert_complete_periods(out)
    assert len(log["time"]) == summary["periods"]
    assert np.all(log["nodes_time"] >= 0) and np.abs(log["nodes"][-1]).max() > 0  # no all-zero snapshot


def test_bad_inputs_get_one_line_and_exit_2(tmp_path):
    def msmpy_run(*args):
        return subprocess.run(
            [sys.executable, "-m", "msmpy", "run", *args, "--out", str(tmp_path / "o"), "--no-plot"],
            capture_output=True,
            text=True,
        )

    empty = tmp_path / "empty.yaml"
    empty.write_text("# nothing\n")
    for args, words in [
        ((str(empty),), "empty"),
        ((str(ROOT / "examples"),), "is a folder"),
        ((str(ROOT / "examples/fig3_8_dense_plant_sparse_model.yaml"), "--set", "controller.gain=[1, 2"), "--set"),
        (
            (str(ROOT / "examples/fig3_8_dense_plant_sparse_model.yaml"), "--set", "controller.gian=2"),
            "controller.gian",
        ),
    ]:
        r = msmpy_run(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    dup = tmp_path / "dup.yaml"
    dup.write_text("seed: 1\nrun: {duration: 1}\nrun: {duration: 2}\n")
    for args in [(str(dup),), (str(dup), "--set", "seed=3")]:  # the engine and --set agree: an error
        r = msmpy_run(*args)
        assert r.returncode == 2 and "duplicate key" in r.stderr and "3" in r.stderr, r.stderr
    r = msmpy_run(str(ROOT / "examples/fig3_8_dense_plant_sparse_model.yaml"), "--set", "controller.gain=[1, 2")
    assert "line 1, column" in r.stderr


def test_exit_codes_of_msm_cell_are_those_of_the_readme(tmp_path):
    r = subprocess.run([str(MSM_CELL), "--help"], capture_output=True, text=True)
    for words in ("0 converged", "1 not converged", "2 bad usage", "3 a fault", "130 / 143"):
        assert words in r.stdout
    readme = (ROOT / "README.md").read_text()
    for words in ("| 0 |", "| 1 |", "| 2 |", "| 3 |", "| 130 / 143 |"):
        assert words in readme


class NanPlant(msmpy.Plant):
    def __init__(self, rest, bad_at=5):
        super().__init__()
        self.rest, self.k, self.bad_at = np.array(rest, float), 0, bad_at

    def num_tools(self):
        return 3

    def num_features(self):
        return 3

    def reset(self):
        self.k = 0

    def features(self):
        return self.rest.copy()

    def step(self, u, duration):
        self.k += 1
        x = self.rest + 0.5 * np.asarray(u) * duration * self.k
        if self.k >= self.bad_at:
            x[1, 2] = np.nan
        return x


def test_a_python_plant_returning_nan_is_a_plant_fault(tmp_path):
    c = small_cell_config()
    s = msmpy.run(c, tmp_path, quiet=True, plant=NanPlant(c.features))
    assert s["end_reason"].startswith("fault: plant:") and "non-finite" in s["end_reason"]
    assert s["periods"] == 5


class StringPlant(NanPlant):
    def num_tools(self):
        return "3"


def test_a_python_plant_returning_the_wrong_type_is_named(tmp_path):
    with pytest.raises(RuntimeError, match=r"msmpy\.Plant\.num_tools\(\) must return int, got str"):
        msmpy.run(small_cell_config(), tmp_path, quiet=True, plant=StringPlant(small_cell_config().features))


def write_sweep(tmp_path, overrides="{run.duration: 0.3}", values="[1, 2]"):
    base = small_cell_config()
    (tmp_path / "base.yaml").write_text(base.to_yaml())
    path = tmp_path / "s.yaml"
    path.write_text(f"base: base.yaml\nparameters: {{seed: {values}}}\noverrides: {overrides}\n")
    return path


def test_a_resumed_sweep_whose_configs_changed_runs_them_again(tmp_path):
    path = write_sweep(tmp_path)
    sweep = [sys.executable, "-m", "msmpy", "sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1"]
    r = subprocess.run(sweep, capture_output=True, text=True)
    assert r.returncode == 1 and "0 already done" in r.stdout, r.stderr  # its short runs converge in none
    r = subprocess.run(sweep, capture_output=True, text=True)
    assert "2 already done" in r.stdout
    write_sweep(tmp_path, overrides="{run.duration: 0.6}")  # an edited override: not "already done"
    r = subprocess.run(sweep, capture_output=True, text=True)
    assert "0 already done" in r.stdout and "2 earlier runs" in r.stdout and "run again" in r.stdout
    with open(tmp_path / "out" / "results.csv") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["periods"]) for r in rows] == [20, 20], rows  # 0.6 s = 20 periods in every row, run again


def test_a_bad_value_in_a_sweep_names_the_run_and_the_key(tmp_path):
    path = write_sweep(tmp_path, overrides="{run.duration: 0.3}", values="[1, -3]")
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "sweep", str(path), "--out", str(tmp_path / "out")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2 and 'sweep run {"seed": -3}' in r.stderr and "seed" in r.stderr, r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("base: base.yaml\nparameters: {seed: [1, 2}\n")
    r = subprocess.run([sys.executable, "-m", "msmpy", "sweep", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "line 2, column" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def sweep_processes(marker):
    out = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if marker in line and "ps -eo" not in line]


def children(pid: int) -> list[int]:
    """The processes whose parent is `pid`."""
    out = subprocess.run(["ps", "-eo", "pid,ppid"], capture_output=True, text=True).stdout.split("\n")[1:]
    return [int(a) for a, b in (line.split() for line in out if line.strip()) if int(b) == pid]


def alive(pids: list[int]) -> list[int]:
    """Those of `pids` still running (zombies count as gone)."""
    out = []
    for pid in pids:
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().split(") ")[-1].split()[0] != "Z":
                    out.append(pid)
        except FileNotFoundError:
            pass
    return out


@pytest.mark.parametrize("how", ["sigint", "kill"])
def test_a_sweep_stopped_leaves_no_worker_running(tmp_path, how):
    base = msmpy.load_config(str(ROOT / "examples" / "fig3_8_dense_plant_sparse_model.yaml"))
    (tmp_path / "base.yaml").write_text(base.to_yaml())
    path = tmp_path / "s.yaml"
    path.write_text(
        "base: base.yaml\nparameters: {seed: [1, 2, 3, 4]}\noverrides: {run.duration: 60, "
        "run.converge_threshold: 1.0e-9}\n"
    )
    out = tmp_path / f"out_{how}"
    # SIGINT at its default in the sweep: a test runner started in the background by a
    # non-interactive shell inherits it ignored, and Ctrl-C would then never reach Python.
    p = subprocess.Popen(
        [sys.executable, "-m", "msmpy", "sweep", str(path), "--out", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    t0 = time.time()
    while not list(out.glob("runs/*/log.h5")) and time.time() - t0 < 60:
        time.sleep(0.2)
    time.sleep(1.0)
    workers = children(p.pid)
    assert len(workers) >= 2, workers  # the pool's workers (and the resource tracker)
    if how == "sigint":
        os.killpg(os.getpgid(p.pid), signal.SIGINT) if False else p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
        assert p.returncode == 130 and "run the same command again to resume" in err, err
    else:
        p.kill()
        p.communicate(timeout=30)
    t0 = time.time()
    while (sweep_processes(str(out)) or alive(workers)) and time.time() - t0 < 30:
        time.sleep(0.5)
    assert sweep_processes(str(out)) == []
    assert alive(workers) == []


def test_a_config_that_cannot_be_written_is_an_error_not_an_empty_file(tmp_path):
    c = small_cell_config()
    cfg, out = tmp_path / "c.yaml", tmp_path / "run"
    cfg.write_text(c.to_yaml())

    def tiny_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (200, resource.RLIM_INFINITY))  # config.yaml is ~3 kB

    r = subprocess.run(
        [str(MSM_CELL), str(cfg), "--out", str(out), "--quiet"], preexec_fn=tiny_disk, capture_output=True, text=True
    )
    assert r.returncode == 3
    assert "cannot write" in r.stderr and "config.yaml" in r.stderr and "File too large" in r.stderr
    assert not (out / "summary.json").exists()  # nothing claims the run happened


def fem_config(tmp_path, name="fem.yaml", **keys):
    """The FEM block on its table, small (300 nodes), with `keys` set ("plant.settle": 1000, ...)."""
    c = msmpy.load_config(str(ROOT / "examples" / "fem_block_on_table.yaml"))
    c.plant.nodes = c.model.nodes = 300
    c.grasp_radius = 0.02
    for k, v in keys.items():
        c[k] = v
    path = tmp_path / name
    path.write_text(c.to_yaml())
    return path


@pytest.mark.parametrize("command,sig,code", [("msm_cell", signal.SIGTERM, 143), ("msmpy", signal.SIGINT, 130)])
def test_a_signal_while_the_plant_settles_stops_it_there_and_says_so(tmp_path, command, sig, code):
    """Issue 29: SIGTERM during the set-up was not honoured for a minute. Here a 3000-node plant
    settles for 60 s of simulated time (about 15 s of wall time): the signal ends it at its next
    step."""
    cfg = fem_config(tmp_path, **{"plant.settle": 60.0, "plant.nodes": 3000, "tools.grasp_radius": 0.01})
    out = tmp_path / "run"
    cmd = (
        [str(MSM_CELL), str(cfg), "--out", str(out), "--quiet"]
        if command == "msm_cell"
        else [sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(out), "--quiet", "--no-plot"]
    )
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while not out.exists() and time.time() - t0 < 60:  # the run has started (its handler is set)
        time.sleep(0.1)
    time.sleep(1.0)  # meshing a 300-node block takes well under this: the plant is settling
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)  # a hang fails here
    assert p.returncode == code, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["end_reason"] == "interrupted" and summary["end_phase"] == "settle", summary
    assert summary["periods"] == 0 and summary["final_error_m"] is None
    assert (out / "config.yaml").exists()


def test_a_signal_while_the_meshes_are_built_stops_after_them_and_a_later_one_at_once(tmp_path):
    """TetGen meshes a big plant and the model's stability analysis passes over its springs for
    seconds, with no step of their own to stop at. One SIGTERM (150 000 nodes) ends the run at
    the first phase after them (interrupted, 143, its summary written); a second one 2.5 s
    later (400 000 nodes: still meshing) ends the process at once (143, no summary)."""
    for signals, nodes in ((1, 150000), (2, 400000)):
        c = small_cell_config()
        c["plant.nodes"], c["run.max_nodes"] = str(nodes), "5000000"
        cfg = tmp_path / f"big{signals}.yaml"
        cfg.write_text(c.to_yaml())
        out = tmp_path / f"run{signals}"
        p = subprocess.Popen([str(MSM_CELL), str(cfg), "--out", str(out), "--quiet"], stderr=subprocess.PIPE, text=True)
        t0 = time.time()
        while not out.exists() and time.time() - t0 < 60:  # the run has started (its handler is set)
            time.sleep(0.05)
        time.sleep(0.2)
        p.send_signal(signal.SIGTERM)
        if signals == 2:
            time.sleep(2.5)  # a second press within 2 s would be the same request
            p.send_signal(signal.SIGTERM)
        _, err = p.communicate(timeout=120)  # a hang fails here
        assert p.returncode == 143, err
        if signals == 1:  # the meshes built, then stopped: its summary says so
            summary = json.loads((out / "summary.json").read_text())
            assert summary["end_reason"] == "interrupted" and summary["periods"] == 0, summary
        else:  # ended at once, inside the meshing: no summary was written
            assert not (out / "summary.json").exists()


def test_expensive_settings_are_refused_in_the_first_second_naming_the_key_and_the_estimate(tmp_path):
    # Under a bound of 60 s the default material (about 5 s of plant) runs and a nearly
    # incompressible one (its stable step 1.8x smaller: 2 min) is refused.
    for keys, words in [
        ({"plant.young": 1e12}, ("run.max_plant_cost = 600", "plant.young", "min")),
        ({"plant.poisson": 0.4999, "run.max_plant_cost": 60}, ("run.max_plant_cost = 60", "plant.poisson")),
        ({"plant.nodes": 5000000}, ("plant.nodes = 5000000", "run.max_nodes")),
    ]:
        cfg = tmp_path / "big.yaml"
        c = msmpy.load_config(str(ROOT / "examples" / "fem_block_on_table.yaml"))
        for k, v in keys.items():
            c[k] = v
        cfg.write_text(c.to_yaml())
        r = subprocess.run(
            [str(MSM_CELL), str(cfg), "--out", str(tmp_path / "o"), "--quiet"],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert r.returncode == 2, (keys, r.stderr)
        assert all(w in r.stderr for w in words), (keys, r.stderr)
        assert not (tmp_path / "o").exists()  # nothing was started
    c = msmpy.load_config(str(ROOT / "examples" / "fem_block_on_table.yaml"))
    c["run.max_plant_cost"], c.run.duration = 60, 0.03
    assert msmpy.run(c, tmp_path / "ok", quiet=True)["periods"] == 1


def test_a_fault_during_the_identification_keeps_a_run_folder_that_says_where(tmp_path):
    """Issue 29: identify.speed 0.25 with tools.max_speed 0.25 inverts an element; the run
    exited 3 with no folder and a message that did not say it came from the identification."""
    cfg = fem_config(tmp_path, **{"identify.enabled": True, "identify.speed": 0.25, "tools.max_speed": 0.25})
    out = tmp_path / "run"
    r = subprocess.run(
        [str(MSM_CELL), str(cfg), "--out", str(out), "--quiet"], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 3, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["end_reason"].startswith("fault: identification: "), summary["end_reason"]
    assert summary["end_phase"] == "identification" and "identification" in r.stderr
    assert (out / "config.yaml").exists()


def test_a_sweep_in_which_nothing_converged_exits_1(tmp_path):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        f"base: {ROOT / 'examples' / 'fig3_8_dense_plant_sparse_model.yaml'}\n"
        "overrides: {run.duration: 0.1, plant.nodes: 300, model.nodes: 300}\n"
        "parameters: {controller.gain: [0.5, 0.9]}\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "sweep", str(sweep), "--out", str(tmp_path / "s"), "--workers", "1", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 1 and "none of the 2 runs converged" in r.stderr, r.stderr


def test_a_log_that_is_not_a_run_log_is_bad_input_naming_the_file(tmp_path):
    (tmp_path / "log.h5").write_bytes(b"not an HDF5 file at all")
    for command in (["replay", str(tmp_path)], ["shape", str(tmp_path), str(tmp_path / "shape.xyz")]):
        r = subprocess.run([sys.executable, "-m", "msmpy", *command], capture_output=True, text=True, timeout=120)
        assert r.returncode == 2, (command, r.stderr)
        assert str(tmp_path / "log.h5") in r.stderr and "not a run log" in r.stderr, r.stderr


def test_a_truncated_log_is_refused_in_seconds(tmp_path):
    """A log cut short (a copy that lost most of it): in SWMR mode HDF5 retried the missing
    metadata for minutes; read_log refuses it within its probe's 5 s, naming the file (a log
    that lost only its last write to a full disk still reads: the test of the full disk)."""
    c = small_cell_config()
    c.run.duration = 0.3
    msmpy.run(c, tmp_path / "whole", quiet=True)
    cut = tmp_path / "cut"
    cut.mkdir()
    (cut / "log.h5").write_bytes((tmp_path / "whole" / "log.h5").read_bytes()[:20000])
    with pytest.raises(ValueError, match="truncated"):
        msmpy.read_log(cut)


def test_command_line_mistakes_are_refused_naming_the_option(tmp_path):
    from conftest import run_msmpy

    (tmp_path / "empty.yaml").write_text("")
    (tmp_path / "list.yaml").write_text("- a\n- b\n")
    (tmp_path / "bad_plugin.py").write_text("x = (\n")
    cfg = tmp_path / "c.yaml"
    cfg.write_text(small_cell_config().to_yaml())
    out = tmp_path / "out"
    for args, words in [
        (("run", tmp_path / "empty.yaml", "--out", out, "--set", "run.duration=1"), ["empty.yaml", "empty"]),
        (("run", tmp_path / "list.yaml", "--out", out, "--set", "run.duration=1"), ["list.yaml", "a mapping"]),
        (("run", cfg, "--out", out, "--set", "run..duration=1"), ["run..duration", "an empty part"]),
        (("run", cfg, "--out", out, "--set", "run.duration="), ["run.duration", "empty value"]),
        (("run", cfg, "--out", out, "--plugin", tmp_path / "bad_plugin.py"), ["bad_plugin.py", "line 1"]),
        (("run", cfg, "--out", out, "--view-save", "/nonexistent/x.rrd"), ["--view-save", "/nonexistent"]),
        (("replay", out, "--fps", "0"), ["--fps", "> 0"]),
        (("sweep", cfg, "--workers", "0"), ["--workers", "> 0"]),
        (("study", "far_tools", "--seeds", "0"), ["--seeds", "> 0"]),
        (("plot-estimate", tmp_path / "none.csv", "--out", tmp_path / "p.png"), ["none.csv"]),
    ]:
        r = run_msmpy(*args, timeout=120)
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert "Traceback" not in r.stderr and all(w in r.stderr for w in words), (args, r.stderr)
    assert not (out / "log.h5").exists()  # nothing ran


def test_sweep_files_with_no_runs_or_bad_sections_are_refused_naming_the_key(tmp_path):
    from msmpy import sweep

    (tmp_path / "base.yaml").write_text(small_cell_config().to_yaml())
    for body, words in [
        ("mode: random\nsamples: 0\nparameters: {controller.gain: {min: 0.5, max: 1}}", "samples"),
        ("mode: random\nsamples: 3\nparameters: {controller.gain: {min: 1, max: 0.5}}", "min 1.0 is above max 0.5"),
        ("mode: random\nparameters: {controller.gain: {min: -1, max: 1, log: true}}", "log: true needs min > 0"),
        ("mode: random\nparameters: {controller.gain: {min: x, max: 1}}", "controller.gain.min"),
        ("parameters: {seed: [1, 2]}\noverrides: 7", "overrides"),
    ]:
        path = tmp_path / "s.yaml"
        path.write_text("base: base.yaml\n" + body + "\n")
        with pytest.raises(ValueError, match=words):
            sweep.load_sweep(str(path))


def test_a_robot_whose_tool_poses_turn_non_finite_ends_the_run_as_a_fault(tmp_path):
    """Where the arms are is no longer known: the tools get nothing more, the run ends as a
    fault naming the robot's tool, and the log keeps every period before it."""

    class Blind(msmpy.Robot):
        def __init__(self, tools):
            super().__init__()
            self.tools, self.sent = tools, 0

        def num_tools(self):
            return self.tools.num_tools()

        def send(self, twists, t):
            self.sent += 1
            self.tools.send(twists, t)

        def stop(self, t):
            self.tools.send(np.zeros((self.num_tools(), 3)), t)

        def tool_poses(self):
            poses = np.asarray(self.tools.tool_poses(), float)
            return poses * np.nan if self.sent >= 5 else poses

    msmpy.register_robot("blind_after_5", lambda config, tools: Blind(tools))
    c = small_cell_config()
    c["robots.type"], c.run.duration = "blind_after_5", 1.0
    s = msmpy.run(c, tmp_path / "run", quiet=True)
    assert s["end_reason"].startswith("fault: robot: tool 0's pose is not finite (Blind)"), s["end_reason"]
    assert s["periods"] == 6 and msmpy.exit_code(s["converged"], s["end_reason"]) == 3
    log = assert_complete_periods(tmp_path / "run")
    assert len(log["time"]) == 6 and np.isnan(log["tools"][-1]).all() and np.isfinite(log["tools"][:-1]).all()
