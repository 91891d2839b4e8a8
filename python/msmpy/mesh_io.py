"""Mesh files through meshio (VTK, VTU, Gmsh .msh, ...) and TetGen files (C++ reader)."""

from __future__ import annotations

import os

import numpy as np

from . import _core


def read_mesh(path: str | os.PathLike) -> _core.Mesh:
    """Read a volumetric (tetra) or planar (triangle) mesh.

    ``.node``/``.ele`` (or a TetGen stem) go to the C++ TetGen reader; any other format
    goes through meshio (``pip install meshio``). Tetrahedra make a 3D mesh; without
    them, triangles with all z = 0 make a planar mesh. Errors name the file.
    """
    path = os.fspath(path)
    stem, ext = os.path.splitext(path)
    if ext in (".node", ".ele"):
        return _core.read_tetgen(stem)
    if not os.path.exists(path):
        raise ValueError(f"cannot open '{path}': no such file")
    try:
        import meshio
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise RuntimeError(f"reading '{path}' needs meshio: pip install meshio") from e
    try:
        m = meshio.read(path)
    except Exception as e:  # meshio raises many types; keep the file name in the message
        raise ValueError(f"cannot read '{path}': {e}") from e
    points = np.ascontiguousarray(m.points, dtype=np.float64)
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    cells = {c.type: c.data for c in m.cells}
    if "tetra" in cells:
        return _core.mesh_from_tetrahedra(points, np.ascontiguousarray(cells["tetra"], dtype=np.int32))
    if "triangle" in cells:
        if np.any(np.abs(points[:, 2]) > 1e-12):
            raise ValueError(f"'{path}': a triangle mesh must be planar (z = 0) to become a 2D model")
        return _core.mesh_from_triangles(points, np.ascontiguousarray(cells["triangle"], dtype=np.int32))
    raise ValueError(f"'{path}' has no tetra or triangle cells (found: {', '.join(cells) or 'none'})")
