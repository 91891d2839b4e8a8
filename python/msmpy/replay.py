"""An animation of a run from its log (``msmpy replay RUN_DIR``): the object's surface, the depth
cameras' points where the run logged them (``run.log_cloud_points``), the arms as link chains
with their sticks, the tools, the feature points and their targets, with the error curve
beside it; plus a still of the first and of the last frame.

A frame is drawn at every node snapshot of the log (``run.log_nodes_every`` periods apart, 5 by
default: 0.15 s at the thesis's 30 ms period; the rest shape at t = 0 and the last shape at
the end are always logged). The animation is an MP4 where ffmpeg is installed, else a GIF
(Pillow, which matplotlib brings), played at the run's own pace unless ``fps`` is given.
"""

from __future__ import annotations

import os
import shutil
from typing import Optional

import numpy as np

from .experiment import read_log
from .view import split_clouds

#: At most this many surface nodes, and this many depth points, are drawn (an even subsample):
#: the figure stays light.
MAX_SURFACE_POINTS = 1500
MAX_CLOUD_POINTS = 1500


def frames_of(log: dict) -> tuple[np.ndarray, np.ndarray]:
    """The frames of a replay: the node snapshots' times (K) and, for each, the period whose
    start is nearest (its index in the per-period series)."""
    if "nodes" not in log or len(log.get("nodes_time", [])) == 0:
        raise ValueError("the log has no node snapshots: run with run.log_nodes_every > 0 (the default is 5)")
    if len(log["time"]) == 0:
        raise ValueError("the log holds no period")
    t = np.asarray(log["nodes_time"], float)
    periods = np.clip(np.searchsorted(log["time"], t - 1e-9), 0, len(log["time"]) - 1)
    return t, periods


def clouds_at(log: dict, times) -> list:
    """For each frame time, the depth cameras' points the log holds at it (the latest cloud
    logged at or before it, (K, 3) m), or None: none yet (the first shape precedes any frame),
    or a log without clouds."""
    cloud_times = np.asarray(log.get("cloud_time", []), float)
    if len(cloud_times) == 0:
        return [None] * len(times)
    clouds = split_clouds(log["cloud_xyz"], log["cloud_start"], len(cloud_times))
    latest = np.searchsorted(cloud_times, np.asarray(times, float) + 1e-9, side="right") - 1
    return [clouds[i] if i >= 0 and len(clouds[i]) else None for i in latest]


def _scene_bounds(log: dict, surface: np.ndarray, with_arms: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Equal-aspect axis limits (mm) holding the object over the run, the tools and the
    targets (the close-up), and with `with_arms` the arms' links too (the whole cell)."""
    pts = [log["nodes"][:, surface].reshape(-1, 3), log["target"][0]]
    if "tools" in log and np.isfinite(log["tools"]).all():
        pts.append(log["tools"].reshape(-1, 3))
    if with_arms:
        pts.append(log["arm_links"].reshape(-1, 3))
    p = 1e3 * np.concatenate(pts)
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1.0) * 1.25
    return centre - half, centre + half


def _draw(ax, log: dict, k: int, period: int, surface: np.ndarray, lims, with_arms: bool, cloud=None):
    ax.cla()
    nodes = 1e3 * log["nodes"][k][surface]
    ax.scatter(nodes[:, 0], nodes[:, 1], nodes[:, 2], s=2, c="0.6", alpha=0.5, depthshade=False, label="object")
    if cloud is not None:  # what the depth cameras saw, inside the view's box
        p = 1e3 * cloud[:: max(1, len(cloud) // MAX_CLOUD_POINTS)]
        p = p[((p >= lims[0]) & (p <= lims[1])).all(axis=1)]
        ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=1, c="tab:cyan", alpha=0.4, depthshade=False, label="depth points")
    truth, target = 1e3 * log["truth"][period], 1e3 * log["target"][period]
    ax.scatter(
        target[:, 0], target[:, 1], target[:, 2], s=40, facecolors="none", edgecolors="tab:blue", label="targets"
    )
    ax.scatter(truth[:, 0], truth[:, 1], truth[:, 2], s=14, c="tab:red", label="features")
    if "tools" in log and np.isfinite(log["tools"][period]).all():
        tools = 1e3 * log["tools"][period]
        ax.scatter(tools[:, 0], tools[:, 1], tools[:, 2], s=50, marker="^", c="k", label="tools")
        if with_arms:
            for a, chain in enumerate(1e3 * log["arm_links"][period]):
                path = np.vstack([chain, tools[a]])  # base, shoulder, elbow, wrist, flange, the stick to the tip
                ax.plot(
                    path[:, 0],
                    path[:, 1],
                    path[:, 2],
                    "-o",
                    color=f"C{2 + a}",
                    markersize=3,
                    linewidth=2,
                    label=f"arm {a}",
                )
    ax.set_xlim(lims[0][0], lims[1][0])
    ax.set_ylim(lims[0][1], lims[1][1])
    ax.set_zlim(lims[0][2], lims[1][2])
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.legend(loc="upper left", fontsize=6)


def replay(
    run_dir: str,
    out: Optional[str] = None,
    fps: Optional[float] = None,
    fmt: Optional[str] = None,
    max_frames: int = 400,
) -> dict:
    """Writes the animation (OUT, default RUN_DIR/replay.mp4 or .gif) and the stills
    RUN_DIR/replay_first.png and replay_last.png; returns their paths and the frame count.
    `fmt`: "mp4" (needs ffmpeg), "gif", or None (mp4 where ffmpeg is installed, else gif);
    `max_frames`: longer runs are drawn at every n-th snapshot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation

    log = read_log(run_dir)
    times, periods = frames_of(log)
    if fmt is None:
        fmt = "mp4" if shutil.which("ffmpeg") else "gif"
    if fmt not in ("mp4", "gif"):
        raise ValueError(f"replay: format '{fmt}': mp4 or gif")
    if fmt == "mp4" and not shutil.which("ffmpeg"):
        raise ValueError("replay: an MP4 needs ffmpeg on the PATH (not found); write a GIF (--format gif)")
    out = out or os.path.join(run_dir, f"replay.{fmt}")
    n_nodes = log["nodes"].shape[1]
    surface = np.asarray(log.get("surface", []), int)
    if surface.size == 0:  # an older log: every node
        surface = np.arange(n_nodes)
    surface = surface[:: max(1, len(surface) // MAX_SURFACE_POINTS)]
    with_arms = "arm_links" in log and log["arm_links"].ndim == 4 and "tools" in log
    step = max(1, int(np.ceil(len(times) / max_frames)))
    frames = list(range(0, len(times), step))
    if frames[-1] != len(times) - 1:
        frames.append(len(times) - 1)
    lims = _scene_bounds(log, surface)
    clouds = clouds_at(log, times)
    summary = log["summary"] or {}
    title = (
        f"{summary.get('scenario', os.path.basename(os.path.normpath(run_dir)))} "
        f"({summary.get('controller', '')}, {summary.get('end_reason', 'unfinished')})"
    )

    views = [(lims, "the object")]
    if with_arms:  # the whole cell first, then the close-up
        views.insert(0, (_scene_bounds(log, surface, True), "the cell"))
    fig = plt.figure(figsize=(5.5 * (len(views) + 1), 5))
    axes3 = [fig.add_subplot(1, len(views) + 1, i + 1, projection="3d") for i in range(len(views))]
    axe = fig.add_subplot(1, len(views) + 1, len(views) + 1)
    fig.subplots_adjust(left=0.02, right=0.97, wspace=0.3)  # the 3D z label clear of the error's axis
    axe.plot(log["time"], 1e3 * log["error"], color="tab:red")
    axe.set_xlabel("time (s)")
    axe.set_ylabel(r"$\|x_f - x_f^*\|$ (mm)")
    axe.grid(alpha=0.3)
    cursor = axe.axvline(0.0, color="k", linewidth=1)
    fig.suptitle(title, fontsize=9)

    def update(i):
        k = frames[i]
        for ax, (box, name) in zip(axes3, views):
            _draw(ax, log, k, int(periods[k]), surface, box, with_arms, clouds[k])
            ax.set_title(f"{name}, t = {times[k]:.2f} s", fontsize=9)
        cursor.set_xdata([times[k], times[k]])
        return []

    paths = {}
    for name, i in (("first", 0), ("last", len(frames) - 1)):
        update(i)
        paths[name] = os.path.join(run_dir, f"replay_{name}.png")
        fig.savefig(paths[name], dpi=100)
    if fps is None:  # the run's own pace
        dt = float(np.median(np.diff(times[frames]))) if len(frames) > 1 else 1.0
        fps = min(30.0, max(1.0, 1.0 / dt)) if dt > 0 else 10.0
    anim = animation.FuncAnimation(fig, update, frames=len(frames), blit=False)
    writer = animation.FFMpegWriter(fps=fps) if fmt == "mp4" else animation.PillowWriter(fps=fps)
    anim.save(out, writer=writer, dpi=80)
    plt.close(fig)
    paths["animation"] = out
    paths["frames"] = len(frames)
    return paths
