"""msmpy: mass-spring models of soft objects and their deformation Jacobian.

The numerics live in the C++ library (``msmpy._core``); this package re-exports them and
adds what is genuinely Python: mesh file I/O through meshio, the command line and plots.

Every binding is a flat name (``msmpy.ProposedController``) and also sits in the submodule of
the C++ stage folder that defines it (``msmpy.controller.ProposedController``: the same
object): ``msmpy.core``, ``model``, ``jacobian``, ``estimation``, ``sensor``, ``perception``, ``features``,
``controller``, ``safety``, ``robots``, ``cell`` (``msmpy.stages()`` lists them).

Conventions: SI units; point sets are ``(N, 3)`` float64 arrays (one row per node); tool
velocities ``u`` are ``(M, 3)`` in m/s in the order of ``Model.manipulated``; ``A`` is
``(dim*Q, dim*M)`` and ``b`` is ``(dim*Q,)`` in m/s (thesis eq. 3.69).
"""

import sys as _sys
import types as _types

from . import _core
from ._core import *  # noqa: F401,F403  (every binding; documented in _core.pyi)
from ._core import DivergenceError  # noqa: F401
from .experiment import read_log, run  # noqa: F401
from .mesh_io import read_mesh  # noqa: F401

__version__ = "0.1.0"


def _stage_module(stage: str, names) -> _types.ModuleType:
    """The submodule msmpy.<stage>: the bindings that cpp/bindings/<stage>_py.cpp (and the
    files bound with it) define, as _core recorded them while binding."""
    module = _types.ModuleType(
        f"{__name__}.{stage}", f"msmpy's bindings of the C++ stage {stage}/ (the same objects as msmpy.NAME)."
    )
    for name in names:
        setattr(module, name, getattr(_core, name))
    module.__all__ = list(names)
    _sys.modules[module.__name__] = module
    return module


for _stage, _names in _core._stages().items():
    globals()[_stage] = _stage_module(_stage, _names)


def stages() -> dict:
    """Stage -> the names of its bindings (msmpy.<stage>.<name>, also msmpy.<name>)."""
    return {stage: list(names) for stage, names in _core._stages().items()}
