"""A Python msmpy.Perception and a Python msmpy.Feature inside the C++ loop (msmpy.run_loop):
each is called every period, the loop acts on what it returns, and written to do what the
built-in stage does, it gives the built-in run's commands to the last digit."""

import inspect
import json

import numpy as np

import msmpy
from conftest import run_msmpy
from conftest import small_cell_config


class RecordingRobot(msmpy.Robot):
    """The cell's own robot (the kinematic tools), recording every command sent to it."""

    def __init__(self, inner):
        super().__init__()
        self.inner, self.sent = inner, []

    def name(self):
        return self.inner.name()

    def num_tools(self):
        return self.inner.num_tools()

    def send(self, twists, t):
        self.sent.append(np.array(twists))
        self.inner.send(twists, t)

    def tool_poses(self):
        return self.inner.tool_poses()


class PyMarkers(msmpy.Perception):
    """Marker q is feature point q: the measurement's markers as the percept, or, given a
    built-in perception, that perception's update and percept (its twin correction included).
    `drop_every`: every such call returns None (no data), as a tracker that lost the frame."""

    def __init__(self, inner=None, drop_every=0):
        super().__init__()
        self.inner, self.drop_every, self.calls, self.dropped = inner, drop_every, 0, 0

    def name(self):
        return "python_markers"

    def update(self, measurement, twin):
        self.calls += 1
        if self.drop_every and self.calls % self.drop_every == 0:
            self.dropped += 1
            return None
        if self.inner is not None:
            status = self.inner.update(measurement, twin)
            return self.inner.percept() if status == "ok" else None
        if not measurement.valid:
            return None
        return msmpy.Percept(measurement.markers, measurement.stamp)


class NumpyPoints(msmpy.Feature):
    """The point feature (3.2) in numpy: s the stacked positions, ds/dx = I. Every call is
    counted and compared with the built-in PointFeature on the same input (`gap`)."""

    def __init__(self, nodes):
        super().__init__()
        self._nodes = list(nodes)
        self.builtin = msmpy.PointFeature(3, self._nodes)
        self.calls = {"value": 0, "jacobian": 0, "measure": 0}
        self.gap = 0.0

    def _compare(self, mine, builtin):
        self.gap = max(self.gap, float(np.abs(np.asarray(mine) - np.asarray(builtin)).max()))
        return mine

    def name(self):
        return "numpy_points"

    def dimension(self):
        return 3 * len(self._nodes)

    def coords(self):
        return 3

    def nodes(self):
        return self._nodes

    def value(self, x):
        self.calls["value"] += 1
        return self._compare(np.asarray(x, float).reshape(-1), self.builtin.value(x))

    def jacobian(self, x):
        self.calls["jacobian"] += 1
        return self._compare(np.eye(self.dimension()), self.builtin.jacobian(x))

    def measure(self, percept):
        self.calls["measure"] += 1
        return self._compare(np.asarray(percept.points, float).reshape(-1), self.builtin.measure(percept))


def mismatched_cell_config():
    """The small cell with a plant twice as stiff and less damped than the twin, so that the
    twin drifts from the object and a twin correction changes the run."""
    c = small_cell_config()
    c.plant.params = msmpy.ModelParams(stiffness=[26.0] * 3, damping=0.05)
    c.run.duration = 4.0
    return c


def run(c, perception=None, feature=False):
    """Builds the cell of `c`, swaps in the Python stages asked for and runs the C++ loop:
    (summary, commands sent (periods + 1, M, 3), stages)."""
    cell = msmpy.build_cell(c)
    st = cell.stages
    st.robot = RecordingRobot(st.robot)
    if perception is not None:
        st.perception = perception(cell)
    if feature:
        # The controller computes A_s = (ds/dx) A with its own feature: the PA of the config's
        # options, built on the Python feature.
        st.feature = NumpyPoints(cell.model_features)
        st.controller = msmpy.ProposedController(st.twin.model, st.feature, cell.clock, st.controller.options)
    s = json.loads(msmpy.run_loop(st, cell.target, cell.clock, c.run, cell.world))
    return s, np.array(st.robot.sent), st


def same_run(a, b):
    (sa, ua, _), (sb, ub, _) = a, b
    assert sa["periods"] == sb["periods"] and ua.shape == ub.shape
    assert np.abs(ua - ub).max() <= 1e-12
    assert abs(sa["final_error_m"] - sb["final_error_m"]) <= 1e-12


def test_a_python_perception_reading_the_markers_runs_the_loop_as_the_builtin_one():
    c = small_cell_config()
    c.run.duration = 4.0
    builtin = run(c)
    py = run(c, perception=lambda cell: PyMarkers())
    s, _, st = py
    assert s["converged"] and s["final_error_m"] < 0.2 * s["initial_error_m"], s["end_reason"]
    assert st.perception.calls == s["periods"] > 10  # called once a period from C++
    same_run(builtin, py)


def test_a_python_perception_wrapping_the_builtin_marker_perception_keeps_its_twin_correction():
    c = mismatched_cell_config()
    open_loop = run(c)
    c["perception.projection"] = 1  # the built-in marker perception sets the twin on the markers
    builtin = run(c)
    correction = msmpy.MarkerCorrection(projection=1.0)
    py = run(c, perception=lambda cell: PyMarkers(msmpy.MarkerPerception(3, cell.model_features, correction)))
    s, _, st = py
    assert s["converged"], s["end_reason"]
    assert st.perception.calls == s["periods"]
    # The correction acts through the Python stage: the twin stays on the object...
    assert s["max_twin_error_m"] < 0.3 * open_loop[0]["max_twin_error_m"]
    assert np.abs(open_loop[1][: len(py[1])] - py[1][: len(open_loop[1])]).max() > 1e-4  # ...and changes the run
    same_run(builtin, py)
    assert s["final_twin_error_m"] == builtin[0]["final_twin_error_m"]


def test_a_python_perception_returning_none_holds_the_tools_that_period():
    c = small_cell_config()
    c.run.duration = 4.0
    s, sent, st = run(c, perception=lambda cell: PyMarkers(drop_every=5))
    assert st.perception.dropped > 5 and s["lost_measurements"] == st.perception.dropped
    assert s["converged"], s["end_reason"]
    held = sent[4 : s["periods"] : 5]  # the 5th, 10th, ... calls: periods 4, 9, ...
    assert len(held) == st.perception.dropped and not held.any()
    assert np.abs(sent[: s["periods"]]).sum(axis=(1, 2)).astype(bool).sum() == s["periods"] - st.perception.dropped


def test_a_python_feature_drives_the_pa_in_the_cpp_loop_as_the_builtin_point_feature():
    c = mismatched_cell_config()
    c["perception.projection"] = 1
    builtin = run(c)
    py = run(c, feature=True)
    s, _, st = py
    assert s["converged"] and s["feature"] == "numpy_points", s["end_reason"]
    calls, n = st.feature.calls, s["periods"]
    assert calls["measure"] == n  # the loop measures s every period...
    assert calls["jacobian"] == n  # ...the PA takes ds/dx every update...
    assert calls["value"] == 2 * n + 1  # ...the loop's one-period prediction (before, after) and s*
    assert st.feature.gap <= 1e-12  # the numpy feature is the built-in one on every input of the run
    same_run(builtin, py)
    assert s["final_twin_error_m"] == builtin[0]["final_twin_error_m"]


def test_python_perception_and_feature_together():
    c = mismatched_cell_config()
    builtin = run(c)
    py = run(c, perception=lambda cell: PyMarkers(), feature=True)
    s, _, st = py
    assert s["converged"], s["end_reason"]
    assert st.perception.calls == st.feature.calls["measure"] == s["periods"]
    same_run(builtin, py)


#: A plugin file: this file's own Python stages, registered for a config to name.
PLUGIN = "\n\n".join(
    [
        "import numpy as np\nimport msmpy",
        inspect.getsource(PyMarkers),
        inspect.getsource(NumpyPoints),
        'msmpy.register_feature("numpy_points", lambda config, nodes: NumpyPoints(nodes))\n'
        'msmpy.register_perception("python_markers", lambda config, twin, nodes: PyMarkers())\n',
    ]
)


def test_python_perception_and_feature_registered_from_a_plugin_file_run_from_a_config(tmp_path):
    """`msmpy run CONFIG --plugin FILE.py`: the file registers features.type and perception.type
    written in Python, the config names them, and the C++ loop runs them as the built-in ones."""
    import subprocess
    import sys

    c = small_cell_config()
    c.run.duration = 4.0
    builtin = tmp_path / "builtin.yaml"
    builtin.write_text(c.to_yaml())
    c2 = msmpy.parse_config(c.to_yaml())
    (tmp_path / "plugin.py").write_text(PLUGIN)
    text = c2.to_yaml().replace("type: markers\n  gain", "type: python_markers\n  gain")
    own = tmp_path / "own.yaml"
    own.write_text(text.replace("features:\n  type: points", "features:\n  type: numpy_points"))
    assert "numpy_points" in own.read_text() and "python_markers" in own.read_text()
    runs = {}
    for name, cfg, extra in (("builtin", builtin, []), ("own", own, ["--plugin", str(tmp_path / "plugin.py")])):
        r = run_msmpy("run", str(cfg), "--out", str(tmp_path / name), "--quiet", "--no-plot", *extra, timeout=300)
        assert r.returncode == 0, r.stderr
        runs[name] = json.loads((tmp_path / name / "summary.json").read_text())
    assert runs["own"]["feature"] == "numpy_points"
    assert runs["own"]["periods"] == runs["builtin"]["periods"]
    assert abs(runs["own"]["final_error_m"] - runs["builtin"]["final_error_m"]) <= 1e-12
    # Without the plugin the config names types nobody registered: refused naming the key.
    r = subprocess.run(
        [sys.executable, "-m", "msmpy", "run", str(own), "--out", str(tmp_path / "none"), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 2 and "numpy_points" in r.stderr, r.stderr
