"""msmpy: mass-spring models of soft objects and their deformation Jacobian.

The numerics live in the C++ library (``msmpy._core``); this package re-exports them and
adds what is genuinely Python: mesh file I/O through meshio, the command line and plots.

Conventions: SI units; point sets are ``(N, 3)`` float64 arrays (one row per node); tool
velocities ``u`` are ``(M, 3)`` in m/s in the order of ``Model.manipulated``; ``A`` is
``(dim*Q, dim*M)`` and ``b`` is ``(dim*Q,)`` in m/s (thesis eq. 3.69).
"""

from ._core import *  # noqa: F401,F403  (every binding; documented in _core.pyi)
from ._core import DivergenceError  # noqa: F401
from .experiment import read_log, run  # noqa: F401
from .mesh_io import read_mesh  # noqa: F401

__version__ = "0.1.0"
