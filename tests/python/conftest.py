import numpy as np
import pytest

import msmpy


@pytest.fixture
def block():
    """Small thesis-proportioned block with three tools on the top face."""
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 200)
    tools = [msmpy.nearest_node(mesh, p) for p in [(0, 0, 0.0625), (0.125, 0, 0.0625), (0.0625, 0.125, 0.0625)]]
    feats = [msmpy.nearest_node(mesh, p) for p in [(0.06, 0.06, 0.0625), (0.03, 0.09, 0.03)]]
    model = msmpy.Model(mesh, msmpy.ModelParams(), tools)
    return model, feats


@pytest.fixture
def u3():
    return np.array([[0.01, 0.0, 0.01], [-0.01, 0.0, 0.0], [0.0, 0.01, -0.01]])


def small_cell_config():
    """A fast cell: the default scenario on a 300-node block for plant and model (sparse
    parameters, single-node grasps, no noise), tools near the features."""
    c = msmpy.CellConfig.thesis_default()
    c.plant.nodes, c.model.nodes = 300, 300
    c.plant.params = msmpy.ModelParams.thesis_sparse()
    c.grasp_radius = 0.0
    c.tools = np.array([[0.03, 0.03, 0.0625], [0.095, 0.03, 0.0625], [0.0625, 0.095, 0.0625]])
    c.features = np.array([[0.045, 0.05, 0.0625], [0.08, 0.05, 0.0625], [0.0625, 0.075, 0.0625]])
    c.sensor.noise = "none"
    c.run.duration = 8.0
    c.run.log_nodes_every = 0
    return c


#: Two RGB-D cameras over the small cell's block, from the front and the side.
RGBD_CAMERAS = [
    {"position": [0.0625, -0.3, 0.5], "look_at": [0.0625, 0.0625, 0.03]},
    {"position": [0.45, 0.0625, 0.45], "look_at": [0.0625, 0.0625, 0.03]},
]


def rgbd_config(cameras=2):
    """The small cell seen by RGB-D cameras (the first `cameras` of RGBD_CAMERAS), the
    markers found in their images, 10 periods of 30 ms."""
    c = small_cell_config()
    c["sensor.type"] = "rgbd"
    c["perception.type"] = "image_markers"
    c["sensor.cameras"] = RGBD_CAMERAS[:cameras]
    c.run.duration = 0.3
    return c


def small_cell_file(tmp_path, duration, name="cell.yaml"):
    """small_cell_config() with this run.duration (s), written as tmp_path/name for the command line."""
    c = small_cell_config()
    c.run.duration = duration
    path = tmp_path / name
    path.write_text(c.to_yaml())
    return path


def run_msmpy(*args, timeout=None):
    """`python -m msmpy ARGS...` in a subprocess (the command line as a user runs it), its
    output captured as text."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "msmpy", *map(str, args)], capture_output=True, text=True, timeout=timeout
    )
