"""A run in the rerun viewer (rerun-sdk, the robotics community's log viewer):
``msmpy view RUN_DIR`` opens it, ``--save run.rrd`` writes a recording to open later
(``rerun run.rrd``) or share; ``--follow`` streams a run while it runs (``msmpy run CONFIG
--view`` does both), from the log the run writes: the HDF5 log is flushed every period in
SWMR mode, so the viewer reads what the loop has written and never slows it (a real cell's
loop is the same).

Per period, on the timeline ``time`` (the run's, s): the feature points as measured (the
perception's percept: markers found in the images, the twin's nodes on clouds), their true
positions (simulated cells), the targets, the tools, the arms' link chains; at each node
snapshot (``run.log_nodes_every``) the object's surface nodes, the twin's surface (a
mesh) and, with depth cameras, a sample of their points (``run.log_cloud_points``); the
errors (true and measured, mm) and the perception's status as time series. What is drawn
is :func:`scene` (plain arrays, tested); :func:`view` hands it to rerun.
"""

from __future__ import annotations

import os
import re
import time
from typing import Callable, Iterator, NamedTuple, Optional

import numpy as np

from .experiment import read_log

#: Colours (RGB) of the scene's parts.
COLOURS = {
    "measured": (220, 35, 30),
    "truth": (40, 160, 60),
    "target": (40, 90, 220),
    "tools": (60, 60, 60),
    "object": (150, 150, 150),
    "arms": (230, 150, 30),
    "twin": (70, 150, 200),
    "cloud": (200, 170, 110),
}


class Item(NamedTuple):
    """One thing to draw: at `time` (s), under `path`, points (K, 3) m, a line strip set
    (list of (L, 3)), a triangle mesh ((N, 3) m vertices, (F, 3) indices) or a scalar."""

    time: float
    path: str
    kind: str  # "points" | "strips" | "mesh" | "scalar"
    data: object


def split_clouds(xyz, start, count: int) -> list:
    """The first `count` clouds of the log's cloud_xyz (K, 3) and cloud_start: cloud j from
    its start to the next one's (the last: to the end of `xyz`)."""
    start = np.asarray(start, np.int64)
    ends = [int(start[j + 1]) if j + 1 < len(start) else len(xyz) for j in range(count)]
    return [np.asarray(xyz[int(start[j]) : ends[j]], float).reshape(-1, 3) for j in range(count)]


def scene(log: dict) -> Iterator[Item]:
    """What a run's log shows, in time order per kind (see the module's doc). The clouds are
    the log's (cloud_xyz, cloud_start, cloud_time) or, from :func:`follow_log`, ``clouds``."""
    surface = np.asarray(log.get("surface", []), int)
    for k, t in enumerate(np.asarray(log.get("nodes_time", []), float)):
        nodes = log["nodes"][k]
        yield Item(float(t), "cell/object", "points", nodes[surface] if len(surface) else nodes)
    triangles = np.asarray(log.get("twin_triangles", np.zeros((0, 3))), int).reshape(-1, 3)
    if len(triangles):
        for k, t in enumerate(np.asarray(log.get("twin_nodes_time", []), float)):
            yield Item(float(t), "cell/twin", "mesh", (np.asarray(log["twin_nodes"][k], float), triangles))
    cloud_times = np.asarray(log.get("cloud_time", []), float)
    if len(cloud_times):
        clouds = log.get("clouds")
        if clouds is None:
            clouds = split_clouds(log["cloud_xyz"], log["cloud_start"], len(cloud_times))
        for t, points in zip(cloud_times, clouds):
            if len(points):
                yield Item(float(t), "cell/cloud", "points", np.asarray(points, float))
    for h, t in enumerate(np.asarray(log["time"], float)):
        t = float(t)
        for name in ("measurement", "truth", "target", "tools"):
            if name not in log:
                continue
            p = np.asarray(log[name][h], float).reshape(-1, 3)
            p = p[np.isfinite(p).all(axis=1)]
            if len(p):
                yield Item(t, f"cell/{'measured' if name == 'measurement' else name}", "points", p)
        if "arm_links" in log and np.ndim(log["arm_links"]) == 4:  # (periods, arms, chain points, 3)
            yield Item(t, "cell/arms", "strips", [np.asarray(chain, float) for chain in log["arm_links"][h]])
        for name, path in (("error", "error/true_mm"), ("error_measured", "error/measured_mm")):
            if name in log and np.isfinite(log[name][h]):
                yield Item(t, path, "scalar", 1e3 * float(log[name][h]))
        if "perception_status" in log:
            yield Item(t, "perception/status", "scalar", float(log["perception_status"][h]))


#: The log's series the scene reads: per period, and per node snapshot.
PERIOD_SERIES = ("time", "measurement", "truth", "target", "tools", "arm_links", "error", "error_measured")
PERIOD_SERIES += ("perception_status",)
SNAPSHOTS = (("nodes", "nodes_time"), ("twin_nodes", "twin_nodes_time"))  # each snapshot series and its times
CLOUD_SERIES = ("cloud_time", "cloud_start", "cloud_xyz")  # refreshed in this order: the time is written last


def follow_log(
    run_dir: str,
    poll: float = 0.1,
    timeout: float = 30.0,
    finished: Optional[Callable[[], bool]] = None,
    since: Optional[float] = None,
) -> Iterator[dict]:
    """The log of a run being written, in slices: each a dict of the scene's series (the
    periods and node snapshots that have come since the last slice; ``surface`` in each), as
    :func:`scene` reads them. Waits up to `timeout` s for the log to appear (one written
    before `since`, a time.time(), is an earlier run's: it waits for the new one); ends once
    the run has written its summary (or `finished()` says so) and the last periods are read."""
    import h5py

    path = os.path.join(os.fspath(run_dir), "log.h5")
    deadline = time.monotonic() + timeout
    f = None
    while f is None:
        try:
            if since is not None and os.stat(path).st_mtime < since:
                raise OSError("an earlier run's log")
            f = h5py.File(path, "r", swmr=True)
            if "run" not in f or "time" not in f["run"]:  # created, not yet started
                f.close()
                f = None
        except OSError:
            f = None
        if f is None:
            if time.monotonic() > deadline or (finished is not None and finished()):
                raise ValueError(f"no run log appeared at '{path}' within {timeout:g} s")
            time.sleep(poll)
    with f:
        g = f["run"]
        static = {k: g[k][()] for k in ("surface", "twin_triangles") if k in g}
        done = {"period": 0, "cloud_time": 0, **{times: 0 for _, times in SNAPSHOTS}}

        def ended() -> bool:
            summary = g["summary"]
            summary.refresh()
            return bool(len(bytes(summary[()]))) or (finished is not None and finished())

        while True:
            last = ended()  # read before the series: what was written before the end is all there
            for k in (*PERIOD_SERIES, *(k for pair in SNAPSHOTS for k in pair), *CLOUD_SERIES):
                if k in g:
                    g[k].refresh()
            # A period is in the log once every series shows it: the writer appends its time last,
            # but HDF5 may write one dataset's new extent to the file before another's (SWMR
            # orders the flushes, not the datasets within one), so a reader can see the time of
            # a period whose measurement is not there yet. Everything before the writer's last
            # flush is complete.
            n = min(len(g[k]) for k in PERIOD_SERIES if k in g)
            if "surface" in g and not len(static.get("surface", ())):  # written just after the log opens
                g["surface"].refresh()
                static["surface"] = g["surface"][()]
            out: dict = dict(static)
            new = n > done["period"]
            if new:
                for k in PERIOD_SERIES:
                    if k in g:
                        out[k] = g[k][done["period"] : n]
                done["period"] = n
            for series, times in SNAPSHOTS:  # a snapshot is in the log when its time is
                m = min(len(g[times]), len(g[series])) if times in g else 0
                if m > done[times]:
                    out[series] = g[series][done[times] : m]
                    out[times] = g[times][done[times] : m]
                    done[times], new = m, True
            m = min(len(g["cloud_time"]), len(g["cloud_start"])) if "cloud_time" in g else 0
            if not last:  # a cloud's points end at the next one's start: complete once it is there
                m = min(m, len(g["cloud_start"]) - 1)
            if m > done["cloud_time"]:
                lo = done["cloud_time"]
                starts = g["cloud_start"][lo:]
                out["cloud_time"] = g["cloud_time"][lo:m]
                out["clouds"] = split_clouds(g["cloud_xyz"], starts, m - lo)
                done["cloud_time"], new = m, True
            if "time" not in out:
                out["time"] = np.zeros(0)
            if new:
                yield out
            if last:
                return
            time.sleep(poll)


def _recording(name: str, save: Optional[str], spawn: bool):
    try:
        import rerun as rr
    except ImportError as e:  # pragma: no cover - rerun-sdk is in requirements-dev.txt
        raise ImportError("msmpy view needs rerun-sdk (pip install rerun-sdk)") from e
    if not save and not spawn:
        raise ValueError("msmpy view: nothing to do (give --save FILE.rrd, or open a viewer: --spawn)")
    # rerun's application ids are entry names (letters, digits, '_' and '-'); others it renames with a warning
    rec = rr.RecordingStream("msmservo-" + re.sub(r"[^A-Za-z0-9_-]", "-", name))
    if save:
        rec.save(save)
    if spawn:
        rec.spawn(connect=True)
    rec.log("cell", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    return rr, rec


def _send(rr, rec, items: Iterator[Item]) -> None:
    for item in items:
        rec.set_time("time", duration=item.time)
        colour = COLOURS.get(item.path.split("/")[-1])
        if item.kind == "points":
            radius = {"cell/object": 0.0008, "cell/cloud": 0.0005}.get(item.path, 0.0025)
            rec.log(item.path, rr.Points3D(item.data, colors=colour, radii=radius))
        elif item.kind == "strips":
            rec.log(item.path, rr.LineStrips3D(item.data, colors=colour, radii=0.01))
        elif item.kind == "mesh":
            vertices, triangles = item.data
            rec.log(item.path, rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles, albedo_factor=colour))
        else:
            rec.log(item.path, rr.Scalars(item.data))
    rec.flush()


def view(
    run_dir: str,
    save: Optional[str] = None,
    spawn: bool = False,
    follow: bool = False,
    timeout: float = 30.0,
    finished: Optional[Callable[[], bool]] = None,
    since: Optional[float] = None,
) -> Optional[str]:
    """Sends the run of `run_dir` to rerun: to the file `save` (.rrd), to a viewer it spawns
    (`spawn`), or both; returns `save`. `follow`: the run is still going (or about to start):
    its periods are sent as the loop writes them, until it ends (:func:`follow_log`)."""
    name = os.path.basename(os.path.abspath(run_dir))
    if not follow:
        log = read_log(run_dir)
        name = (log.get("summary") or {}).get("scenario", name)
    rr, rec = _recording(name, save, spawn)
    if follow:
        for part in follow_log(run_dir, timeout=timeout, finished=finished, since=since):
            _send(rr, rec, scene(part))
    else:
        _send(rr, rec, scene(log))
    if save:
        rec.disconnect()
    return save
