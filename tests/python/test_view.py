"""msmpy view: what a run's log shows in rerun (msmpy.view.scene: plain arrays), and the
recording written; msmpy replay's depth points."""

import os

import numpy as np
import pytest

import msmpy
from conftest import rgbd_config, small_cell_config
from msmpy.replay import clouds_at, frames_of, replay
from msmpy.view import scene, split_clouds


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("view") / "run"
    c = small_cell_config()
    c.run.duration = 0.6
    c.run.log_nodes_every = 5
    msmpy.run(c, out, quiet=True)
    return out


def test_the_scene_holds_every_period_and_snapshot(run_dir):
    log = msmpy.read_log(run_dir)
    items = list(scene(log))
    by_path = {}
    for it in items:
        by_path.setdefault(it.path, []).append(it)
    periods = len(log["time"])
    for path in ("cell/measured", "cell/truth", "cell/target", "cell/tools", "error/true_mm", "error/measured_mm"):
        assert len(by_path[path]) == periods, path
    assert len(by_path["cell/object"]) == len(log["nodes_time"])
    np.testing.assert_allclose(by_path["cell/object"][0].data, log["nodes"][0][log["surface"]])
    np.testing.assert_allclose(by_path["cell/truth"][3].data, log["truth"][3])
    np.testing.assert_allclose(by_path["error/true_mm"][-1].data, 1e3 * log["error"][-1])
    assert [it.time for it in by_path["cell/target"]] == list(log["time"])
    # The twin's surface at the same snapshots: its nodes and the model mesh's triangles.
    assert len(by_path["cell/twin"]) == len(log["twin_nodes_time"]) == len(log["nodes_time"])
    vertices, triangles = by_path["cell/twin"][-1].data
    np.testing.assert_array_equal(vertices, log["twin_nodes"][-1])
    assert triangles.shape[1] == 3 and triangles.max() < len(vertices) and len(triangles) > 100
    # A marker sensor sees no cloud: none in the log or the scene.
    assert len(log["cloud_time"]) == 0 and "cell/cloud" not in by_path


def test_the_depth_cameras_points_are_in_the_log_and_the_scene(tmp_path):
    """run.log_cloud_points: at each node snapshot after the first period (the first shape
    precedes any frame), a sample of both cameras' valid points, drawn as cell/cloud."""
    c = rgbd_config()  # 10 periods: snapshots after periods 5 and 10
    c.run.log_nodes_every = 5
    c["run.log_cloud_points"] = 500
    msmpy.run(c, tmp_path / "run", quiet=True)
    log = msmpy.read_log(tmp_path / "run")
    np.testing.assert_allclose(log["cloud_time"], log["nodes_time"][1:])
    clouds = split_clouds(log["cloud_xyz"], log["cloud_start"], len(log["cloud_time"]))
    assert len(clouds) == 2
    for points in clouds:
        assert 400 < len(points) <= 500 and np.isfinite(points).all()
        assert points[:, 2].min() > -5e-3  # the table (z = 0), the block, the tools, a depth noise of mm
    items = [it for it in scene(log) if it.path == "cell/cloud"]
    assert [it.time for it in items] == list(log["cloud_time"])
    np.testing.assert_allclose(items[-1].data, clouds[-1])


def test_the_replay_draws_the_depth_cameras_points(tmp_path):
    """msmpy replay: each frame shows the cloud logged at its snapshot (none at the first, whose
    shape precedes any frame); the stills and the animation are written with them."""
    c = rgbd_config()
    c.run.log_nodes_every = 5
    c["run.log_cloud_points"] = 300
    msmpy.run(c, tmp_path / "run", quiet=True)
    log = msmpy.read_log(tmp_path / "run")
    times, _ = frames_of(log)
    clouds = clouds_at(log, times)
    assert clouds[0] is None and len(clouds) == len(times) == 3
    logged = split_clouds(log["cloud_xyz"], log["cloud_start"], len(log["cloud_time"]))
    for got, want in zip(clouds[1:], logged):
        np.testing.assert_array_equal(got, want)
    assert clouds_at({"cloud_time": []}, times) == [None] * 3  # a log without clouds
    paths = replay(str(tmp_path / "run"), fmt="gif")
    assert paths["frames"] == 3 and os.path.getsize(paths["animation"]) > 0


def test_a_recording_is_written(run_dir, tmp_path):
    from msmpy.view import view  # rerun-sdk: a test dependency (requirements-dev.txt), never skipped

    path = str(tmp_path / "run.rrd")
    assert view(str(run_dir), save=path) == path
    assert (tmp_path / "run.rrd").stat().st_size > 10_000
    with pytest.raises(ValueError, match="nothing to do"):
        view(str(run_dir))


def _items(items):
    def data(it):
        if it.kind == "strips":
            return None
        return np.asarray(it.data[0] if it.kind == "mesh" else it.data, float)

    return [(it.time, it.path, it.kind, data(it)) for it in items]


@pytest.mark.parametrize("cameras", [False, True])
def test_a_run_is_followed_while_it_runs(tmp_path, cameras):
    """follow_log reads the periods as the loop logs them (the run paced on the wall clock, so
    that it lasts), and what it streamed is the whole log's scene, period for period; with
    depth cameras, their clouds too."""
    import os
    import threading

    from msmpy.view import follow_log

    out = tmp_path / "live"
    c = rgbd_config(cameras=1) if cameras else small_cell_config()
    c.run.duration = 1.0
    c.run.realtime = True  # a second of wall time at least
    c.run.converge_hold = 1000.0  # no early end
    c.run.log_nodes_every = 5
    failed = []

    def run():
        try:
            msmpy.run(c, out, quiet=True)
        except Exception as e:  # noqa: BLE001 - reported below, not lost in the thread
            failed.append(e)

    runner = threading.Thread(target=run)
    runner.start()
    parts, before_end = [], []
    try:
        for part in follow_log(str(out), poll=0.05, timeout=60):
            parts.append(part)
            before_end.append(not (out / "summary.json").exists())
    finally:
        runner.join()
    assert not failed, failed
    assert len(parts) >= 3 and before_end[0], "the periods came in as the run went"
    streamed = [it for part in parts for it in scene(part)]
    whole = list(scene(msmpy.read_log(out)))
    assert len(streamed) == len(whole)
    assert any(it.path == "cell/cloud" for it in whole) == cameras
    key = lambda it: (it[1], it[0])  # noqa: E731 - the order differs: snapshots come with their slice
    for a, b in zip(sorted(_items(streamed), key=key), sorted(_items(whole), key=key)):
        assert a[:3] == b[:3]
        if a[3] is not None:
            np.testing.assert_array_equal(a[3], b[3])
    assert os.path.exists(out / "summary.json")


def test_a_follower_takes_a_period_only_once_every_series_holds_it(tmp_path):
    """HDF5 may write one dataset's new extent before another's: a reader can see the time of
    a period (written last) before its measurement, or a cloud's time before all its points.
    follow_log yields a period once every series holds it, and a cloud once the next one's
    start ends it (or the run has ended); CI once saw the time one period ahead."""
    import h5py

    from msmpy.view import follow_log

    run = tmp_path / "run"
    run.mkdir()
    with h5py.File(run / "log.h5", "w", libver="latest") as f:
        g = f.create_group("run")

        def series(name, data, dtype=float):
            data = np.asarray(data, dtype)
            g.create_dataset(name, data=data, maxshape=(None, *data.shape[1:]))

        series("time", [0.0, 0.01, 0.02])  # period 2's time is out, its measurement is not
        series("measurement", np.zeros((2, 1, 3)))
        series("cloud_start", [0, 2], np.int64)  # cloud 1 begun: cloud 0 is complete
        series("cloud_xyz", np.arange(12.0).reshape(4, 3), np.float32)  # 2 + 2 points
        series("cloud_time", [0.0, 0.01])
        series("summary", np.zeros(0), np.uint8)
    calls = []

    def finished():  # running at the first look, ended at the second
        calls.append(1)
        return len(calls) > 1

    parts = list(follow_log(str(run), poll=0.0, timeout=1.0, finished=finished))
    assert len(parts) == 2
    assert len(parts[0]["time"]) == len(parts[0]["measurement"]) == 2
    assert list(parts[0]["cloud_time"]) == [0.0] and parts[0]["clouds"][0].shape == (2, 3)
    assert "measurement" not in parts[1] and list(parts[1]["cloud_time"]) == [0.01]  # the end: the last cloud
    np.testing.assert_array_equal(parts[1]["clouds"][0], np.arange(6.0, 12.0).reshape(2, 3))


def test_msmpy_run_view_save_streams_the_run_into_a_recording(tmp_path):
    from conftest import run_msmpy, small_cell_file

    cfg = small_cell_file(tmp_path, 0.5)
    rrd = tmp_path / "live.rrd"
    r = run_msmpy("run", cfg, "--out", tmp_path / "run", "--no-plot", "--view-save", rrd, timeout=300)
    assert r.returncode in (0, 1), r.stderr
    assert "live view stopped" not in r.stderr
    assert "WARN" not in r.stderr, r.stderr  # e.g. rerun renaming an application id it cannot take
    assert rrd.stat().st_size > 10_000
