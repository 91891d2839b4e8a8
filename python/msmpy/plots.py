"""Figures of a run in the thesis's style, from its log: error norm against time, per-axis
errors of each feature, a 3D view of the initial, final and target feature points, and the
twin's health (its one-period prediction of the feature motion, its drift from the
markers)."""

from __future__ import annotations

import os

from .experiment import read_log


def plot_run(out_dir: str) -> list[str]:
    """Writes error.png, axes.png, points.png and twin.png into out_dir; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = read_log(out_dir)
    if len(log["time"]) == 0:
        raise ValueError(f"'{out_dir}/log.h5' holds no period")
    t = log["time"]
    summary = log["summary"] or {}
    title = f"{summary.get('scenario', '')} ({summary.get('controller', '')}, {summary.get('end_reason', 'unfinished')})"
    paths = []

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, 1e3 * log["error"], label="true")
    ax.plot(t, 1e3 * log["error_measured"], alpha=0.6, label="measured")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"$\|x_f - x_f^*\|$ (mm)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    paths.append(os.path.join(out_dir, "error.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    err = log["truth"] - log["target"]  # (T, Q, 3)
    Q = err.shape[1]
    fig, axes = plt.subplots(Q, 1, figsize=(7, 1.9 * Q + 0.6), sharex=True, squeeze=False)
    for q in range(Q):
        a = axes[q, 0]
        for k, name in enumerate("xyz"):
            a.plot(t, 1e3 * err[:, q, k], label=name)
        a.set_ylabel(f"feature {q + 1} (mm)")
        a.grid(alpha=0.3)
    axes[0, 0].legend(ncol=3, fontsize=8)
    axes[-1, 0].set_xlabel("time (s)")
    fig.suptitle("per-axis errors " + title, fontsize=9)
    fig.tight_layout()
    paths.append(os.path.join(out_dir, "axes.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    for pts, style, label in ((log["truth"][0], "o", "initial"), (log["truth"][-1], "^", "final"),
                              (log["target"][-1], "x", "target")):
        ax.scatter(*(1e3 * pts.T), marker=style, s=40, label=label)
    if "nodes" in log and len(log["nodes"]):
        nodes = log["nodes"][-1]
        ax.scatter(*(1e3 * nodes[:: max(1, len(nodes) // 600)].T), s=1, color="0.7", label="object (last logged)")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    paths.append(os.path.join(out_dir, "points.png"))
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    if "prediction_error" in log:
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(t, 1e3 * log["measured_motion"], label="measured feature motion per period")
        ax.plot(t, 1e3 * log["prediction_error"], label="error of the twin's prediction of it")
        ax.plot(t, 1e3 * log["twin_error"], label="twin to measured markers (max)")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("mm")
        ax.set_title("the twin " + title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        paths.append(os.path.join(out_dir, "twin.png"))
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    return paths


def print_summary(summary: dict) -> None:
    for key, value in summary.items():
        if isinstance(value, float):
            print(f"{key:>22}: {value:.4g}")
        else:
            print(f"{key:>22}: {value}")

