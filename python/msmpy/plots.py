"""Figures of a run in the thesis's style, from its log: error norm against time, per-axis
errors of each feature, a 3D view of the initial, final and target feature points, and the
twin's health (its one-period prediction of the feature motion, its drift from the
markers)."""

from __future__ import annotations

import os
import warnings

from .experiment import read_log


def plot_run(out_dir: str) -> list[str]:
    """Writes error.png, axes.png (up to 12 points), shape.png (shape features), points.png and
    twin.png into out_dir; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = read_log(out_dir)
    if len(log["time"]) == 0:
        raise ValueError(f"'{out_dir}/log.h5' holds no period")
    t = log["time"]
    summary = log["summary"] or {}
    title = (
        f"{summary.get('scenario', '')} ({summary.get('controller', '')}, {summary.get('end_reason', 'unfinished')})"
    )
    paths = []

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, 1e3 * log["error"], label="true")
    ax.plot(t, 1e3 * log["error_measured"], alpha=0.6, label="measured")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"$\|x_f - x_f^*\|$ (mm)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    paths.append(_save(plt, fig, out_dir, "error.png"))

    if summary.get("feature", "points") != "points" and "feature_error" in log:
        paths.append(_plot_shape(plt, log, t, title, out_dir))
    err = log["truth"] - log["target"]  # (T, Q, 3)
    Q = err.shape[1]
    if Q <= 12:  # a contour's or a surface's per-axis errors are unreadable: the shape plot says it
        paths.append(_plot_axes(plt, err, t, title, out_dir))
    paths.append(_plot_points(plt, log, title, out_dir))
    if "prediction_error" in log:
        paths.append(_plot_twin(plt, log, t, title, out_dir))
    return paths


def _save(plt, fig, out_dir, name):
    fig.tight_layout()
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot_shape(plt, log, t, title, out_dir):
    """Chapter 5's two errors: |s - s*| (Figs. 5.2, 5.11) and the Hausdorff distance between
    the measured and the target points (Figs. 5.3, 5.12)."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    a.plot(t, log["feature_error"])
    a.set_ylabel(r"$\|s - s^*\|$ (feature units)")
    a.set_yscale("log")
    a.grid(alpha=0.3)
    b.plot(t, 1e3 * log["hausdorff"])
    b.set_ylabel("Hausdorff distance (mm)")
    b.set_xlabel("time (s)")
    b.grid(alpha=0.3)
    a.set_title("shape " + title, fontsize=9)
    return _save(plt, fig, out_dir, "shape.png")


def _plot_axes(plt, err, t, title, out_dir):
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
    return _save(plt, fig, out_dir, "axes.png")


def _plot_points(plt, log, title, out_dir):
    """Initial, final and target points: in the plane for a planar object (Fig. 5.1), in 3D
    otherwise (Fig. 5.10)."""
    sets = ((log["truth"][0], "o", "initial"), (log["truth"][-1], "^", "final"), (log["target"][-1], "x", "target"))
    planar = all(abs(pts[:, 2]).max() < 1e-12 for pts, _, _ in sets)
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot() if planar else fig.add_subplot(projection="3d")
    many = log["truth"].shape[1] > 12
    for pts, style, label in sets:
        xyz = 1e3 * pts.T
        ax.scatter(*(xyz[:2] if planar else xyz), marker=style, s=12 if many else 40, label=label)
    feature = (log["summary"] or {}).get("feature", "points")
    if feature in ("contour_fourier", "moments"):  # the fitted contours (Fig. 5.1) or ellipsoids (Fig. 5.10)
        from . import _core

        harmonics = _core.parse_config(log["config"]).harmonics
        for pts, style, label in sets[1:]:
            shape = fitted_shape(feature, pts, harmonics)
            if planar:
                ax.plot(*(1e3 * shape[:, :2].T), "-" if label == "final" else "--", lw=1, label=f"fitted ({label})")
            else:
                ax.plot_wireframe(
                    *(1e3 * shape),
                    lw=0.4,
                    alpha=0.5,
                    color="C1" if label == "final" else "C2",
                    label=f"ellipsoid of equal moments ({label})",
                )
    if "nodes" in log and len(log["nodes"]):
        nodes = 1e3 * log["nodes"][-1][:: max(1, len(log["nodes"][-1]) // 600)].T
        ax.scatter(*(nodes[:2] if planar else nodes), s=1, color="0.7", label="object (last logged)")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    if planar:
        ax.set_aspect("equal")
    else:
        ax.set_zlabel("z (mm)")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    return _save(plt, fig, out_dir, "points.png")


def fitted_shape(feature: str, points, harmonics: int = 8, n: int = 200):
    """What the feature fits to the points (K, 3), m, to draw beside them: for ``contour_fourier``
    the contour rho(theta) of its coefficients, (n, 3); for ``moments`` the ellipsoid of the same
    centroid, axes and second moments, (3, m, m) grids of x, y, z. The ellipsoid's semi-axes
    a_i follow from the lengths l_i of (5.25) as for points spread over an ellipsoid's surface
    (C / w = diag(a_i^2) / 3): a_i^2 = 3/2 sum_j l_j^2 - 3 l_i^2."""
    import numpy as np

    from . import _core

    points = np.asarray(points, dtype=float)
    idx = list(range(len(points)))
    if feature == "contour_fourier":
        f = _core.ContourFourierFeature(idx, harmonics)
        return f.reconstruct(f.value(points), np.linspace(-np.pi, np.pi, n))
    if feature == "moments":
        centroid, axes, lengths = _core.MomentsFeature(idx).axes(points)
        a = np.sqrt(np.clip(1.5 * np.sum(lengths**2) - 3 * lengths**2, 0, None))
        u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 24), np.linspace(0, np.pi, 12))
        unit = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)])  # (3, m, m)
        return np.asarray(centroid)[:, None, None] + np.einsum("ij,j,jkl->ikl", axes, a, unit)
    raise ValueError(f"fitted_shape: no drawing for feature '{feature}' (contour_fourier | moments)")


def _plot_twin(plt, log, t, title, out_dir):
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, 1e3 * log["measured_motion"], label="measured feature motion per period")
    ax.plot(t, 1e3 * log["prediction_error"], label="error of the twin's prediction of it")
    ax.plot(t, 1e3 * log["twin_error"], label="twin to measured markers (max)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("mm")
    ax.set_title("the twin " + title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(plt, fig, out_dir, "twin.png")


def print_summary(summary: dict) -> None:
    for key, value in summary.items():
        if isinstance(value, float):
            print(f"{key:>22}: {value:.4g}")
        else:
            print(f"{key:>22}: {value}")


def plot_estimates(csv_paths: list[str], out: str, axis: str = "kx") -> str:
    """Figs. 4.2-4.3 from msm_estimate's CSV files (one curve per file, labelled by its name):
    K along the steps of both passes, the second pass after a dashed line. Returns `out`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 4))
    steps = 0
    for path in csv_paths:
        if not os.path.isfile(path):
            raise ValueError(f"no file '{path}'")
        what = f"'{path}' is not a CSV of msm_estimate (columns pass, step, kx, ky, kz, error)"
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # an empty file: refused below, not warned about
                data = np.genfromtxt(path, delimiter=",", names=True)
        except (ValueError, IndexError):
            raise ValueError(what) from None
        names = data.dtype.names or ()
        if data.size == 0 or not {axis, "pass", "step"} <= set(names) or not (data["pass"] == 1).any():
            raise ValueError(what)
        steps = max(steps, int(data["step"][data["pass"] == 1].max()) + 1)
        ax.plot(np.arange(len(data)), data[axis], label=os.path.splitext(os.path.basename(path))[0])
    ax.axvline(steps, ls="--", color="k", lw=0.8)
    ax.set_xlabel("step (deformation)")
    ax.set_ylabel(f"${axis[0].upper()}_{axis[1]}$ (N/m)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(plt, fig, os.path.dirname(out) or ".", os.path.basename(out))
