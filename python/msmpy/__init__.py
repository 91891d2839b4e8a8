"""msmpy: mass-spring models of soft objects and their deformation Jacobian.

The numerics live in the C++ library (``msmpy._core``); this package re-exports them and
adds what is genuinely Python: mesh file I/O through meshio, the command line and plots.

Conventions: SI units; point sets are ``(N, 3)`` float64 arrays (one row per node); tool
velocities ``u`` are ``(M, 3)`` in m/s in the order of ``Model.manipulated``; ``A`` is
``(dim*Q, dim*M)`` and ``b`` is ``(dim*Q,)`` in m/s (thesis eq. 3.69).
"""

from ._core import (  # noqa: F401
    CellConfig,
    Data,
    MsmConfig,
    ObjectConfig,
    PAOptions,
    Plant,
    RunOptions,
    Sensor,
    SensorOptions,
    TargetConfig,
    load_config,
    parse_config,
    run_experiment,
    DeformationJacobian,
    DivergenceError,
    JacobianDiagnostics,
    JacobianOptions,
    Mesh,
    Model,
    ModelParams,
    PropagationRecursion,
    StabilityReport,
    TablePlane,
    TangentJacobian,
    advance,
    analyse_stability,
    build_info,
    critical_damping,
    diagnose,
    elastic_energy,
    hop_distances,
    jacobian_finite_difference,
    jacobian_tangent,
    kinetic_energy,
    make_block,
    make_block_grid,
    make_chain,
    make_disc,
    make_hemisphere,
    max_stable_time_step,
    max_stretch_ratio,
    mesh_from_tetrahedra,
    mesh_from_triangles,
    nearest_node,
    reaction_forces,
    read_tetgen,
    spring_forces,
    step,
    validate,
    velocities,
    write_tetgen,
)
from .experiment import read_log, run  # noqa: F401
from .mesh_io import read_mesh  # noqa: F401

__version__ = "0.1.0"
