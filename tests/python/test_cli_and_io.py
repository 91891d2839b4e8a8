import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import msmpy


def test_demo_writes_summary_and_plot(tmp_path):
    out = tmp_path / "demo"
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "demo", "--out", str(out), "--duration", "0.3", "--nodes", "300"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "max_prediction_error_rel" in r.stdout
    s = json.loads((out / "summary.json").read_text())
    assert s["periods"] == 10 and s["max_prediction_error_rel"] < 0.05
    assert (out / "demo.png").stat().st_size > 10_000


def test_every_command_has_help():
    for args in (["--help"], ["demo", "--help"], ["info", "--help"]):
        r = subprocess.run([sys.executable, "-m", "msmpy", *args], capture_output=True, text=True)
        assert r.returncode == 0 and "usage: msmpy" in r.stdout


def test_cli_reports_bad_input_without_a_traceback(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "demo", "--out", str(tmp_path), "--nodes", "3"], capture_output=True, text=True
    )
    assert r.returncode == 2 and "approx_nodes" in r.stderr and "Traceback" not in r.stderr


def test_run_set_overrides_config_keys_and_names_bad_ones(tmp_path):
    from conftest import small_cell_config

    cfg = tmp_path / "cell.yaml"
    cfg.write_text(small_cell_config().to_yaml())
    base = [sys.executable, "-m", "msmpy", "run", str(cfg), "--out", str(tmp_path / "run"), "--no-plot", "--quiet"]
    subprocess.run(base + ["--set", "run.duration=0.3", "--set", "controller.type=pid"], capture_output=True, text=True)
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["controller"] == "pid" and s["periods"] == 10
    for bad, words in (
        (["--set", "run.duration"], ["expected KEY=VALUE"]),
        (["--set", "controller.gain=-1"], ["controller.gain"]),
        (["--set", "run.duration.x=1"], ["run.duration.x", "not a mapping"]),
    ):
        r = subprocess.run(base + bad, capture_output=True, text=True)
        assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
        for w in words:
            assert w in r.stderr, (bad, r.stderr)


def test_read_mesh_through_meshio_and_tetgen(tmp_path):
    import meshio  # a test dependency (requirements-dev.txt): never skipped

    block = msmpy.make_block((0.05, 0.05, 0.02), 80)
    path = tmp_path / "block.vtu"
    meshio.write(str(path), meshio.Mesh(block.nodes, [("tetra", block.tetrahedra)]))
    back = msmpy.read_mesh(path)
    assert np.allclose(back.nodes, block.nodes) and back.num_springs == block.num_springs
    msmpy.write_tetgen(block, str(tmp_path / "b"))
    assert msmpy.read_mesh(tmp_path / "b.node").num_nodes == block.num_nodes
    with pytest.raises(ValueError, match="nope.vtu"):
        msmpy.read_mesh(tmp_path / "nope.vtu")


def test_the_config_reference_is_current_and_lists_every_key():
    root = Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, "-m", "msmpy", "config-reference"], capture_output=True, text=True, check=True)
    assert (root / "docs" / "config.md").read_text() == r.stdout, (
        "docs/config.md is stale: msmpy config-reference > docs/config.md"
    )
    for key in msmpy.CellConfig.keys():
        assert f"`{key}`" in r.stdout


def test_config_items_by_dotted_key_are_validated_like_a_file():
    c = msmpy.CellConfig.thesis_default()
    assert c["controller.rho"] == 20 and c["tools.points"][2] == [0.0625, 0.095, 0.0625]
    c["controller.rho"] = 40
    assert c.clock.rho == 40 and msmpy.parse_config(c.to_yaml()).clock.rho == 40
    c["plant.stiffness"] = 20.0  # a scalar, as in YAML
    assert list(c.plant.params.stiffness) == [20.0, 20.0, 20.0]
    with pytest.raises(ValueError, match=r"run\.duration: expected a number > 0"):
        c["run.duration"] = -1
    with pytest.raises(ValueError, match=r"config key 'controller\.gian': unknown"):
        c["controller.gian"] = 1
    with pytest.raises(ValueError, match=r"safety\.force_soft \(3\) must be below"):
        c["safety.force_soft"], c["safety.force_hard"] = 3, 2


def test_replay_of_a_run_without_arms_and_of_one_without_snapshots(tmp_path):
    from conftest import small_cell_config

    c = small_cell_config()
    c.run.duration, c.run.log_nodes_every = 0.6, 10  # 20 periods: snapshots at 0, 0.3, 0.6 s
    msmpy.run(c, tmp_path / "run", quiet=True)
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "replay", str(tmp_path / "run"), "--format", "gif"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert "3 frames" in r.stdout
    for name in ("replay.gif", "replay_first.png", "replay_last.png"):
        assert (tmp_path / "run" / name).stat().st_size > 10_000
    c.run.log_nodes_every = 0
    msmpy.run(c, tmp_path / "bare", quiet=True)
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "replay", str(tmp_path / "bare")], capture_output=True, text=True
    )
    assert r.returncode == 2 and "run.log_nodes_every" in r.stderr and "Traceback" not in r.stderr
