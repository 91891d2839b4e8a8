"""The simulated experiment of the README's first command (until the closed loop lands).

The thesis's sparse block (1542 nodes) is deformed by three tools on its top face, one
control period (rho = 20 model steps, 30 ms) at a time. Before each period the model
predicts the feature velocities at its end, v = A u + b (3.69), from the tangent-rollout
Jacobian; after it, the prediction is compared with what the model actually did. The
summary reports the prediction error, the deformation and the timings; the plot shows the
feature paths and predicted vs obtained feature speeds.
"""

from __future__ import annotations

import json
import os
import time

import numpy as np

from . import _core

TOOLS = [(0.0, 0.0, 0.0625), (0.125, 0.0, 0.0625), (0.0625, 0.125, 0.0625)]  # m, on the top face
FEATURES = [(0.0625, 0.0625, 0.0625), (0.03, 0.09, 0.03), (0.1, 0.1, 0.0)]


def command(t: float) -> np.ndarray:
    """Smooth tool velocities (M, 3) in m/s: lift and spread, then return."""
    s = np.sin(np.pi * t / 1.0)  # one 2 s cycle
    return 0.02 * s * np.array([[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.0, 0.7, 0.8]])


def run(out_dir: str, duration: float = 2.0, nodes: int = 1542, quiet: bool = False) -> dict:
    os.makedirs(out_dir, exist_ok=True)
    mesh = _core.make_block((0.125, 0.125, 0.0625), nodes)
    tools = [_core.nearest_node(mesh, p) for p in TOOLS]
    feats = [_core.nearest_node(mesh, p) for p in FEATURES]
    model = _core.Model(mesh, _core.ModelParams.thesis_sparse(), tools)
    data = _core.Data(model)
    opts = _core.JacobianOptions(rho=20)
    jac = _core.TangentJacobian(model, feats, opts)
    period = opts.rho * model.dt
    periods = int(round(duration / period))
    t_step = t_jac = 0.0
    rows = []
    for k in range(periods):
        u = command(k * period)
        t0 = time.perf_counter()
        J = jac.compute(data)
        t1 = time.perf_counter()
        _core.advance(model, data, u, opts.rho)
        t2 = time.perf_counter()
        t_jac += t1 - t0
        t_step += t2 - t1
        v_pred = J.A @ u.reshape(-1) + J.b
        v = _core.velocities(model, data)[feats].reshape(-1)
        rows.append(
            (
                k * period,
                np.linalg.norm(v),
                np.linalg.norm(v_pred),
                np.linalg.norm(v - v_pred),
                *data.x[feats].reshape(-1),
            )
        )
    log = np.array(rows)
    speeds = log[:, 1]
    rel_err = log[:, 3] / np.maximum(speeds, 1e-12)
    moving = speeds > 0.1 * speeds.max()
    summary = {
        "scenario": "open-loop deformation of the sparse thesis block, A u + b predicted every period",
        "nodes": mesh.num_nodes,
        "springs": mesh.num_springs,
        "stability_h_over_limit": model.stability.h / model.stability.h_limit,
        "periods": periods,
        "max_prediction_error_rel": float(rel_err[moving].max()),
        "median_prediction_error_rel": float(np.median(rel_err[moving])),
        "max_feature_displacement_m": float(
            np.linalg.norm((log[:, 4:].reshape(len(log), -1, 3) - mesh.nodes[feats][None]), axis=2).max()
        ),
        "max_stretch_ratio": _core.max_stretch_ratio(model, data),
        "final_reaction_force_N": float(np.linalg.norm(_core.reaction_forces(model, data), axis=1).max()),
        "model_ms_per_period": 1e3 * t_step / periods,
        "jacobian_ms_per_period": 1e3 * t_jac / periods,
        "realtime_factor": period * periods / (t_step + t_jac),
    }
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    np.savetxt(
        os.path.join(out_dir, "log.csv"),
        log,
        delimiter=",",
        header="t_s,|v|_mps,|v_pred|_mps,|v-v_pred|_mps,"
        + ",".join(f"f{q}_{a}" for q in range(len(feats)) for a in "xyz"),
    )
    plot(log, mesh.nodes[feats], os.path.join(out_dir, "demo.png"))
    if not quiet:
        for key, value in summary.items():
            print(f"{key:>30}: {value:.4g}" if isinstance(value, float) else f"{key:>30}: {value}")
        print(f"{'figure':>30}: {os.path.join(out_dir, 'demo.png')}")
    return summary


def plot(log: np.ndarray, rest: np.ndarray, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(11, 4.2))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    paths = log[:, 4:].reshape(len(log), -1, 3)
    for q in range(paths.shape[1]):
        ax.plot(*(1e3 * paths[:, q].T), label=f"feature {q + 1}")
        ax.scatter(*(1e3 * rest[q]), marker="o", color="k", s=12)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.set_title("feature paths (dots: rest)")
    ax.legend(fontsize=8)
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.plot(log[:, 0], 1e3 * log[:, 1], label="obtained |v_f|")
    ax2.plot(log[:, 0], 1e3 * log[:, 2], "--", label="predicted |A u + b|")
    ax2.plot(log[:, 0], 1e3 * log[:, 3], label="|error|")
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("feature speed (mm/s)")
    ax2.set_title("one-period prediction (3.69)")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
