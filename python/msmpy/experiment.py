"""Running cell experiments from Python and reading their logs.

``run(config, out_dir)`` runs the same C++ engine as ``msm_cell``; ``config`` is a path, YAML
text, or a ``CellConfig`` built in code. A Python ``Plant`` or ``Sensor`` subclass can replace
the simulated one. ``read_log(out_dir)`` returns the per-period arrays of log.h5.
"""

from __future__ import annotations

import json
import os
from typing import Optional, Union

import numpy as np

from . import _core

ConfigLike = Union[str, os.PathLike, _core.CellConfig]


def as_config(config: ConfigLike) -> _core.CellConfig:
    """A CellConfig from a CellConfig, a YAML file path, or YAML text."""
    if isinstance(config, _core.CellConfig):
        return config
    text = os.fspath(config)
    if os.path.exists(text):
        return _core.load_config(text)
    if "\n" not in text and text.endswith((".yaml", ".yml")):
        raise ValueError(f"config: cannot open '{text}'")
    return _core.parse_config(text)


def run(
    config: ConfigLike,
    out_dir: Union[str, os.PathLike],
    quiet: bool = False,
    plant: Optional[_core.Plant] = None,
    sensor: Optional[_core.Sensor] = None,
    overwrite: bool = False,
) -> dict:
    """Run an experiment; returns the summary (also in out_dir/summary.json). ``out_dir`` must
    be new or empty unless ``overwrite``. Ctrl-C (SIGINT) or SIGTERM stops the run at the next
    period: the tools get a zero twist, the log and the summary are finished and
    ``end_reason`` is ``"interrupted"``."""
    summary = _core.run_experiment(as_config(config), os.fspath(out_dir), quiet, plant, sensor, overwrite)
    return json.loads(summary)


#: The log's series that are not per period: node snapshots and what draws them.
SNAPSHOT_SERIES = ("nodes", "nodes_time", "surface", "twin_nodes", "twin_nodes_time", "twin_triangles")
SNAPSHOT_SERIES += ("cloud_xyz", "cloud_start", "cloud_time")  # depth points at the snapshots (run.log_cloud_points)


#: Walks a log's metadata in SWMR mode, every group and series (the child process of
#: _check_not_truncated): where a cut-short file makes HDF5 retry.
_PROBE = """
import sys, h5py
with h5py.File(sys.argv[1], "r", swmr=True) as f:
    for g in f.values():
        for k in getattr(g, "keys", lambda: [])():
            g[k].shape
"""


def _check_not_truncated(h5py, path: str, timeout: float = 5.0) -> None:
    """A log shorter than its stored end of file: readable in SWMR mode when only its last write
    was lost (a full disk: the writer cut the rows back), but when more is gone HDF5 retries the
    missing metadata for minutes. Such a file is read first in a child process, for at most
    `timeout` s, and refused when that fails. A whole file (or a killed run's, still marked as
    open for writing) costs one plain open."""
    try:
        h5py.File(path, "r").close()
        return
    except OSError as e:
        if "truncated" not in str(e):
            return
        why = str(e)
    import subprocess
    import sys

    try:
        ok = subprocess.run([sys.executable, "-c", _PROBE, path], capture_output=True, timeout=timeout).returncode == 0
    except subprocess.TimeoutExpired:
        ok = False
    if not ok:
        raise ValueError(f"'{path}' is truncated ({os.path.getsize(path)} bytes) and unreadable: {why}")


def read_log(out_dir: Union[str, os.PathLike], run: str = "run") -> dict:
    """The per-period arrays of ``out_dir/log.h5`` as numpy arrays (copies), plus ``config``
    (YAML text) and ``summary`` (dict, or None if the run did not finish), and for a series
    whose values or columns are named (perception_status, point_state, qp_status, qp_slack)
    ``<series>_names``. Works on the log of a run that was killed: it is opened in SWMR mode."""
    import h5py

    path = os.path.join(os.fspath(out_dir), "log.h5")
    if not os.path.exists(path):
        raise ValueError(f"no log at '{path}'")
    _check_not_truncated(h5py, path)
    try:
        f = h5py.File(path, "r", swmr=True)
    except OSError as e:
        raise ValueError(f"'{path}' is not a run log (HDF5): {e}") from None
    with f:
        if run not in f or "time" not in f[run]:
            raise ValueError(f"'{path}' is not a run log: it has no '{run}' group with a 'time' series")
        g = f[run]
        out = {k: g[k][()] for k in g.keys() if k not in ("config", "summary")}
        out["config"] = g["config"][()].decode() if isinstance(g["config"][()], bytes) else str(g["config"][()])
        if "robot_events" in g:  # the bits' names, in order
            bits = g["robot_events"].attrs.get("bits", b"")
            out["robot_event_names"] = (bits.decode() if isinstance(bits, bytes) else str(bits)).split(",")
        for k in g.keys():  # the names of a series' values or columns (perception_status,
            # point_state, qp_status, qp_slack): "<series>_names", a note in brackets dropped
            if "names" in g[k].attrs:
                names = g[k].attrs["names"]
                names = (names.decode() if isinstance(names, bytes) else str(names)).split(" (")[0]
                out[f"{k}_names"] = names.split(",")
        raw = bytes(g["summary"][()])
        out["summary"] = json.loads(raw.decode()) if raw else None
    n = len(out["time"])  # every series is cut to the periods completed in all of them
    for k, v in out.items():
        if isinstance(v, np.ndarray) and k not in SNAPSHOT_SERIES and len(v) > n:
            out[k] = v[:n]
    return out
