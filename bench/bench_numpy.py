"""msmpy against the numpy code a user would otherwise write, in the same process.

    pytest bench/bench_numpy.py --benchmark-columns=min,median,mean --benchmark-sort=name

Both sides compute the same thing (checked below before timing): one model step (3.3),
and a positioning control period (20 steps with the applied command, then the free
rollout with the tangent T = dx/du for M = 3 tools, A and b for Q = 3 features).
"""

import numpy as np
import pytest

import msmpy

SIZE = (0.125, 0.125, 0.0625)
TOOLS = [(0, 0, 0.0625), (0.125, 0, 0.0625), (0.0625, 0.125, 0.0625)]
FEATS = [(0.06, 0.06, 0.0625), (0.03, 0.09, 0.03), (0.1, 0.1, 0.0)]
RHO = 20


class NumpyMSM:
    """The mass-spring model and its tangent rollout in vectorised numpy."""

    def __init__(self, mesh, params, tools):
        self.i, self.j = mesh.springs[:, 0].astype(np.intp), mesh.springs[:, 1].astype(np.intp)
        self.l0 = np.linalg.norm(mesh.nodes[self.j] - mesh.nodes[self.i], axis=1)
        self.k = params.stiffness[0]
        self.n = mesh.num_nodes
        self.dt = params.dt
        self.h = params.dt**2 / params.mass
        self.c = 1 - params.dt * params.damping / params.mass
        self.tools = np.array(tools)
        self.free = np.ones(self.n, bool)
        self.free[self.tools] = False

    def forces(self, x):
        d = x[self.j] - x[self.i]
        L = np.linalg.norm(d, axis=1)
        a = self.k * (1 - self.l0 / L)
        f = a[:, None] * d
        out = np.zeros_like(x)
        np.add.at(out, self.i, f)
        np.add.at(out, self.j, -f)
        return out, d, L

    def step(self, x, xp, u):
        f, _, _ = self.forces(x)
        xn = x + self.c * (x - xp) + self.h * f
        xn[self.tools] = x[self.tools] + self.dt * u
        return xn, x

    def period(self, x, xp, u, feats):
        for _ in range(RHO):
            x, xp = self.step(x, xp, u)
        X, XP = x.copy(), xp.copy()
        C = 3 * len(self.tools)
        T, TP = np.zeros((self.n, 3, C)), np.zeros((self.n, 3, C))
        for _ in range(RHO):
            f, d, L = self.forces(X)
            a = self.k * (1 - self.l0 / L)
            b = self.k * self.l0 / L**3
            w = T[self.j] - T[self.i]  # (S, 3, C)
            g = a[:, None, None] * w + (b[:, None] * d)[:, :, None] * np.einsum("sa,sac->sc", d, w)[:, None, :]
            acc = np.zeros_like(T)
            np.add.at(acc, self.i, g)
            np.add.at(acc, self.j, -g)
            TN = T + self.c * (T - TP) + self.h * acc
            TN[self.tools] = T[self.tools]
            for l, node in enumerate(self.tools):
                for ax in range(3):
                    TN[node, ax, 3 * l + ax] += self.dt
            T, TP = TN, T
            X, XP = X + self.c * (X - XP) + self.h * f, X
            X[self.tools] = XP[self.tools]
        A = ((T - TP)[feats] / self.dt).reshape(3 * len(feats), C)
        bvec = ((X - XP)[feats] / self.dt).reshape(-1)
        return x, xp, A, bvec


@pytest.fixture(scope="module", params=[1542, 7710], ids=lambda n: f"{n}nodes")
def scene(request):
    mesh = msmpy.make_block(SIZE, request.param)
    tools = [msmpy.nearest_node(mesh, p) for p in TOOLS]
    feats = [msmpy.nearest_node(mesh, p) for p in FEATS]
    params = msmpy.ModelParams.thesis_sparse()
    model = msmpy.Model(mesh, params, tools)
    data = msmpy.Data(model)
    u = np.array([[0.01, 0.0, 0.01], [-0.01, 0.01, 0.0], [0.0, 0.01, -0.01]])
    msmpy.advance(model, data, u, 100)
    npm = NumpyMSM(mesh, params, tools)
    # Same numbers before timing anything.
    x, xp, A, b = npm.period(data.x.copy(), data.x_prev.copy(), 1e-4 * u, feats)
    d2 = data.copy()
    msmpy.advance(model, d2, 1e-4 * u, RHO)
    J = msmpy.jacobian_tangent(model, d2, feats)
    assert np.allclose(x, d2.x, atol=1e-12) and np.allclose(A, J.A, atol=1e-10) and np.allclose(b, J.b, atol=1e-10)
    return model, data, npm, feats, u


def test_step_msmpy(benchmark, scene):
    model, data, _, _, u = scene
    d = data.copy()
    benchmark(msmpy.step, model, d, 1e-4 * u)


def test_step_numpy(benchmark, scene):
    _, data, npm, _, u = scene
    benchmark(npm.step, data.x.copy(), data.x_prev.copy(), 1e-4 * u)


def test_period_msmpy(benchmark, scene):
    model, data, _, feats, u = scene
    d = data.copy()
    jac = msmpy.TangentJacobian(model, feats)

    def period():
        msmpy.advance(model, d, 1e-4 * u, RHO)
        return jac.compute(d)

    benchmark(period)


def test_period_numpy(benchmark, scene):
    _, data, npm, feats, u = scene
    benchmark.pedantic(npm.period, args=(data.x.copy(), data.x_prev.copy(), 1e-4 * u, feats), rounds=3)
