"""A run in the rerun viewer (rerun-sdk, the robotics community's log viewer):
``msmpy view RUN_DIR`` opens it, ``--save run.rrd`` writes a recording to open later
(``rerun run.rrd``) or share.

Per period, on the timeline ``time`` (the run's, s): the feature points as measured (the
perception's percept: markers found in the images, the twin's nodes on clouds), their true
positions (simulated cells), the targets, the tools, the arms' link chains; at each node
snapshot (``run.log_nodes_every``) the object's surface nodes; the errors (true and measured,
mm) and the perception's status as time series. What is drawn is :func:`scene` (plain
arrays, tested); :func:`view` hands it to rerun.
"""

from __future__ import annotations

import os
from typing import Iterator, NamedTuple, Optional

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
}


class Item(NamedTuple):
    """One thing to draw: at `time` (s), under `path`, points (K, 3) m, a line strip set
    (list of (L, 3)) or a scalar."""

    time: float
    path: str
    kind: str  # "points" | "strips" | "scalar"
    data: object


def scene(log: dict) -> Iterator[Item]:
    """What a run's log shows, in time order per kind (see the module's doc)."""
    surface = np.asarray(log.get("surface", []), int)
    for k, t in enumerate(np.asarray(log.get("nodes_time", []), float)):
        nodes = log["nodes"][k]
        yield Item(float(t), "cell/object", "points", nodes[surface] if len(surface) else nodes)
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


def view(run_dir: str, save: Optional[str] = None, spawn: bool = False) -> Optional[str]:
    """Sends the run of `run_dir` to rerun: to the file `save` (.rrd), to a viewer it spawns
    (`spawn`), or both; returns `save`."""
    try:
        import rerun as rr
    except ImportError as e:  # pragma: no cover - rerun-sdk is in requirements-dev.txt
        raise ImportError("msmpy view needs rerun-sdk (pip install rerun-sdk)") from e
    if not save and not spawn:
        raise ValueError("msmpy view: nothing to do (give --save FILE.rrd, or open a viewer: --spawn)")
    log = read_log(run_dir)
    scenario = (log.get("summary") or {}).get("scenario", os.path.basename(os.path.abspath(run_dir)))
    rec = rr.RecordingStream(f"msmservo/{scenario}")
    if save:
        rec.save(save)
    if spawn:
        rec.spawn(connect=True)
    rec.log("cell", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for item in scene(log):
        rec.set_time("time", duration=item.time)
        colour = COLOURS.get(item.path.split("/")[-1])
        if item.kind == "points":
            radius = 0.0008 if item.path == "cell/object" else 0.0025
            rec.log(item.path, rr.Points3D(item.data, colors=colour, radii=radius))
        elif item.kind == "strips":
            rec.log(item.path, rr.LineStrips3D(item.data, colors=colour, radii=0.01))
        else:
            rec.log(item.path, rr.Scalars(item.data))
    rec.flush()
    if save:
        rec.disconnect()
    return save
