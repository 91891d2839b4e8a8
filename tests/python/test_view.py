"""msmpy view: what a run's log shows in rerun (msmpy.view.scene: plain arrays), and the
recording written."""

import numpy as np
import pytest

import msmpy
from conftest import small_cell_config
from msmpy.view import scene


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


def test_a_recording_is_written(run_dir, tmp_path):
    pytest.importorskip("rerun")
    from msmpy.view import view

    path = str(tmp_path / "run.rrd")
    assert view(str(run_dir), save=path) == path
    assert (tmp_path / "run.rrd").stat().st_size > 10_000
    with pytest.raises(ValueError, match="nothing to do"):
        view(str(run_dir))
