"""What a stage written in Python costs when the C++ loop calls it every period: the time
of Controller.update() called from C++ (the GIL taken back, numpy arrays in and out) for a
trivial Python controller, against the C++ PID (a trivial C++ controller) and the PA.
Run: python bench/bench_stages.py (bench/run.sh runs it); the figures are in
docs/benchmarks.md. Not a test: wall-clock figures depend on the machine."""

import numpy as np

import msmpy
from msmpy import _core


class Zero(msmpy.Controller):
    def name(self):
        return "zero"

    def num_tools(self):
        return 3

    def dimension(self):
        return 9

    def update(self, s, s_star, twin, t):
        return np.zeros((3, 3))


class Delegate(Zero):
    """A Python controller that wraps the C++ PA (a user adding logging around it)."""

    def __init__(self, inner):
        super().__init__()
        self.inner = inner

    def update(self, s, s_star, twin, t):
        return self.inner.update(s, s_star, twin, t)


def per_call(ctrl, s, twin, n):
    _core._time_controller_calls(ctrl, s, s, twin, max(1, n // 10))  # warm-up
    return min(_core._time_controller_calls(ctrl, s, s, twin, n) for _ in range(5))


def main():
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), 1542)
    tools = [
        msmpy.nearest_node(mesh, p) for p in [(0.03, 0.03, 0.0625), (0.095, 0.03, 0.0625), (0.0625, 0.095, 0.0625)]
    ]
    feats = [
        msmpy.nearest_node(mesh, p) for p in [(0.04, 0.045, 0.0625), (0.085, 0.045, 0.0625), (0.0625, 0.08, 0.0625)]
    ]
    twin = msmpy.ModelTwin(msmpy.Model(mesh, msmpy.ModelParams(), tools), msmpy.ControlClock())
    feature = msmpy.PointFeature(3, feats)
    s = feature.value(twin.positions(feats))
    pa = msmpy.ProposedController(twin.model, feature, twin.clock)
    pid = msmpy.PidController(3, 3, msmpy.PidOptions())
    rows = [
        ("C++ PID (trivial C++ stage)", per_call(pid, s, twin, 20000)),
        ("Python controller returning zeros", per_call(Zero(), s, twin, 20000)),
        ("C++ PA, 1542-node twin", per_call(pa, s, twin, 50)),
        ("Python controller wrapping the C++ PA", per_call(Delegate(pa), s, twin, 50)),
    ]
    print(f"{'controller.update() called from C++':45s} {'per call':>12s}")
    for name, t in rows:
        print(f"{name:45s} {1e6 * t:9.1f} us")
    print(
        f"Python stage overhead: {1e6 * (rows[1][1] - rows[0][1]):.1f} us per call (zeros - C++ PID); "
        f"{1e6 * (rows[3][1] - rows[2][1]):.1f} us (wrapper - PA)"
    )


if __name__ == "__main__":
    main()
