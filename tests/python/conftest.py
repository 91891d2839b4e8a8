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
