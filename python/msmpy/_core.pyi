"""
msm: mass-spring models of soft objects and their deformation Jacobian (C++ core of msmpy)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ArmConfig', 'ArmDriver', 'CalibrationCapture', 'CaptureOptions', 'Cell', 'CellConfig', 'ClockConfig', 'ContourFourierFeature', 'ControlClock', 'Controller', 'ControllerDiagnostics', 'Data', 'DeformationJacobian', 'DepthFrame', 'DivergenceError', 'DotTarget', 'EstimatedJacobianController', 'EstimatorOptions', 'ExtrinsicsResult', 'EyeToHandResult', 'Feature', 'JacobianDiagnostics', 'JacobianOptions', 'KinematicArmDriver', 'KinematicTools', 'MarkerCamera', 'MarkerCorrection', 'MarkerNoise', 'MarkerPerception', 'Measurement', 'Mesh', 'Model', 'ModelParams', 'ModelTwin', 'MomentsFeature', 'MpcController', 'MpcOptions', 'MsmConfig', 'ObjectConfig', 'OnlineIdentifier', 'OnlineIdentifyOptions', 'PAOptions', 'Percept', 'Perception', 'PidController', 'PidOptions', 'PinholeCamera', 'Plant', 'PointFeature', 'PropagationRecursion', 'ProposedController', 'QpReport', 'RigCapture', 'RigCaptureOptions', 'Robot', 'RunOptions', 'SafetyFilter', 'SafetyOptions', 'SafetyOutcome', 'Sensor', 'SensorOptions', 'SimWorld', 'SphericalFourierFeature', 'StabilityReport', 'Stages', 'TableContact', 'TablePlane', 'TagTarget', 'TangentJacobian', 'TargetConfig', 'advance', 'analyse_stability', 'build_cell', 'build_info', 'calibrate_eye_to_hand', 'calibration_joint_poses', 'camera_extrinsics', 'camera_looking_at', 'capture_calibration', 'capture_rig', 'config_reference', 'contour_fourier_thesis_jacobian', 'contour_nodes', 'critical_damping', 'diagnose', 'elastic_energy', 'exit_code', 'hausdorff_distance', 'have_apriltag', 'hop_distances', 'jacobian_finite_difference', 'jacobian_quasi_static', 'jacobian_tangent', 'kinetic_energy', 'load_config', 'make_block', 'make_block_grid', 'make_chain', 'make_clock', 'make_disc', 'make_hemisphere', 'max_stable_time_step', 'max_stretch_ratio', 'measure_target_pose', 'mesh_from_tetrahedra', 'mesh_from_triangles', 'nearest_node', 'params_from_material', 'parse_config', 'pseudo_inverse', 'qp_status_name', 'reaction_forces', 'read_calibration_pairs', 'read_points', 'read_tetgen', 'register_controller', 'register_feature', 'register_perception', 'register_robot', 'registered_types', 'render_target', 'resting_on_table', 'run_experiment', 'run_loop', 'spherical_fourier_thesis_jacobian', 'spring_forces', 'stable_substeps', 'step', 'surface_nodes', 'validate', 'velocities', 'viper_flange_pose', 'weighted_damped_inverse', 'write_calibration_pairs', 'write_points', 'write_tetgen', 'write_transform']
class DivergenceError(RuntimeError):
    pass
class Mesh:
    """
    Geometry and topology of an object (SI units).
    
    Arrays are read-only views into the mesh, kept alive by it: ``nodes`` (N, 3) rest
    positions in m; ``springs`` (S, 2), ``tetrahedra`` (T, 4), ``triangles`` (F, 3),
    ``contour`` (E, 2) node indices. Planar meshes (dim 2) lie in z = 0, chains (dim 1) on x.
    Build one with the ``make_*`` functions, ``mesh_from_*`` or ``read_tetgen``.
    """
    def __repr__(self) -> str:
        ...
    @property
    def contour(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def dim(self) -> int:
        ...
    @property
    def nodes(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def num_nodes(self) -> int:
        ...
    @property
    def num_springs(self) -> int:
        ...
    @property
    def springs(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def surface_nodes(self) -> list[int]:
        """
        Sorted indices of the surface (3D), contour (2D) or end (1D) nodes (a copy).
        """
    @property
    def tetrahedra(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def triangles(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
class TablePlane:
    """
    Support plane z = height (m); friction in [0, 1] scales the tangential slip.
    """
    def __init__(self, height: typing.SupportsFloat | typing.SupportsIndex = 0.0, friction: typing.SupportsFloat | typing.SupportsIndex = 0.5) -> None:
        ...
    @property
    def friction(self) -> float:
        ...
    @friction.setter
    def friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ModelParams:
    """
    Physical and numerical parameters (defaults: the thesis's
    sparse 3D block, sec. 3.2.1.1). dt (s), mass (kg per node) or masses (N,), stiffness
    (kx, ky, kz) in N/m or spring_stiffness (S, 3) per spring, damping D_v (N s/m), gravity
    (m/s^2), table (TablePlane or None), max_stretch (divergence guard, L / l0).
    """
    table: TablePlane | None
    @staticmethod
    def thesis_dense() -> ModelParams:
        """
        m = 0.07 g, k = 8 N/m, D = 0.05 N s/m (unstable at dt = 1.5 ms on a tetrahedral block)
        """
    @staticmethod
    def thesis_sparse() -> ModelParams:
        """
        m = 0.35 g, k = 13 N/m, D = 0.13 N s/m
        """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def damping(self) -> float:
        """
        absolute damping D_v of (3.1) (N s/m, >= 0)
        """
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dt(self) -> float:
        """
        the integration step, s
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        gravity, world frame (m/s^2)
        """
    @gravity.setter
    def gravity(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def mass(self) -> float:
        """
        mass of each node (kg, > 0)
        """
    @mass.setter
    def mass(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def masses(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @masses.setter
    def masses(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def max_stretch(self) -> float:
        """
        divergence guard: a spring longer than this x its rest length stops the run (> 1)
        """
    @max_stretch.setter
    def max_stretch(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def spring_damping(self) -> float:
        """
        damping of every spring on its ends' relative velocity, c (v_j - v_i) (N s/m, >= 0)
        """
    @spring_damping.setter
    def spring_damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def spring_dampings(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        optional per-spring c (S,) in N s/m, mesh order (empty: spring_damping for all)
        """
    @spring_dampings.setter
    def spring_dampings(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def spring_stiffness(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @spring_stiffness.setter
    def spring_stiffness(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def stiffness(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        (kx, ky, kz) of every spring in N/m; a number sets all three (as in YAML)
        """
    @stiffness.setter
    def stiffness(self, arg1: typing.Any) -> None:
        ...
class StabilityReport:
    """
    Linear stability of the explicit scheme at rest.
    """
    @property
    def damping_ratio(self) -> float:
        """
        dt D / m (< 2)
        """
    @property
    def h(self) -> float:
        """
        dt^2 lambda_max
        """
    @property
    def h_limit(self) -> float:
        """
        2 (2 - dt D/m)
        """
    @property
    def lambda_max(self) -> float:
        """
        largest eigenvalue of M^-1 K, 1/s^2
        """
    @property
    def max_stable_dt(self) -> float:
        """
        s, with a 10 % margin
        """
    @property
    def stable(self) -> bool:
        ...
class Model:
    """
    Immutable mass-spring model (thesis ch. 3).
    
    Model(mesh, params=ModelParams(), manipulated=[], fixed=[]): ``manipulated`` nodes are
    driven by tool velocities, ``fixed`` nodes never move. Raises ValueError for bad input,
    including an unstable dt (with the largest stable dt in the message).
    """
    def __init__(self, mesh: Mesh, params: ModelParams = ..., manipulated: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [], fixed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> None:
        ...
    @property
    def dim(self) -> int:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def fixed(self) -> list[int]:
        ...
    @property
    def manipulated(self) -> list[int]:
        ...
    @property
    def mesh(self) -> Mesh:
        ...
    @property
    def num_manipulated(self) -> int:
        ...
    @property
    def num_nodes(self) -> int:
        ...
    @property
    def num_springs(self) -> int:
        ...
    @property
    def params(self) -> ModelParams:
        ...
    @property
    def stability(self) -> StabilityReport:
        ...
class Data:
    """
    Mutable state of one simulation of a Model.
    
    ``x`` and ``x_prev`` are read-only (N, 3) views (m) kept alive by the Data; change them with
    ``set_state``. ``external_force`` (N, 3) N is held constant until replaced (the constraint
    forces f_c of (4.6)).
    """
    def __init__(self, model: Model) -> None:
        ...
    def copy(self) -> Data:
        """
        An independent copy of the state.
        """
    def reset(self, model: Model) -> None:
        """
        Back to the rest shape, at rest.
        """
    def set_external_force(self, force: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        External forces (N, 3) in N, held until replaced (copied).
        """
    def set_state(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], x_prev: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Positions and previous positions, (N, 3) m each (copied).
        """
    @property
    def external_force(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def steps(self) -> int:
        ...
    @property
    def time(self) -> float:
        """
        s
        """
    @property
    def x(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def x_prev(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
class JacobianOptions:
    """
    Options of the Jacobian computations.
    
    rho: model sub-steps per control period; locality: skip nodes the tools' influence cannot
    reach (tangent, exact); fd_velocity: finite-difference step in m/s; num_threads: tangent
    threads (each propagates a share of the columns).
    """
    locality: bool
    def __init__(self, rho: typing.SupportsInt | typing.SupportsIndex = 20, locality: bool = True, fd_velocity: typing.SupportsFloat | typing.SupportsIndex = 1e-05, num_threads: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        ...
    @property
    def fd_velocity(self) -> float:
        ...
    @fd_velocity.setter
    def fd_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def num_threads(self) -> int:
        ...
    @num_threads.setter
    def num_threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def rho(self) -> int:
        ...
    @rho.setter
    def rho(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class DeformationJacobian:
    """
    A and b of (3.69) for one control period.
    
    A: (dim*Q, dim*M) numpy array (copy), dimensionless: rows (x, y[, z]) per node of
    interest, columns per tool. b: (dim*Q,) m/s, the free-response velocity (3.68).
    """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class JacobianDiagnostics:
    """
    Singular values (descending), rank, condition number.
    """
    @property
    def condition_number(self) -> float:
        ...
    @property
    def rank(self) -> int:
        ...
    @property
    def singular_values(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class TangentJacobian:
    """
    Tangent-rollout A and b with preallocated buffers.
    
    TangentJacobian(model, nodes, options=JacobianOptions()); ``compute(data)`` returns a
    DeformationJacobian (copies) and releases the GIL. Keeps ``model`` alive.
    """
    def __init__(self, model: Model, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], options: JacobianOptions = ...) -> None:
        ...
    def compute(self, data: Data) -> DeformationJacobian:
        ...
    @property
    def nodes(self) -> list[int]:
        ...
    @property
    def work_fraction(self) -> float:
        ...
class TableContact:
    """
    Which free nodes the quasi-static response holds on the
    table: within ``band`` m above it (0: touching it) and pressed into it by at least ``load``
    times their weight (-inf: no load asked). ``TableContact.touching()`` is the default,
    ``TableContact.bearing()`` the hovering nodes that carry load (docs/comparison.md).
    """
    @staticmethod
    def bearing() -> TableContact:
        ...
    @staticmethod
    def touching() -> TableContact:
        ...
    def __init__(self) -> None:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def band(self) -> float:
        """
        m above the table (0: touching it, within 1e-9 m)
        """
    @band.setter
    def band(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def load(self) -> float:
        """
        times the node's weight (-inf: no load asked)
        """
    @load.setter
    def load(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PropagationRecursion:
    """
    The thesis's literal recursion (3.45)-(3.49).
    
    PropagationRecursion(model, data, nodes, rho, history_periods=-1): ``data`` must be at rest.
    ``advance(data, u)`` runs one control period with u (M, 3) m/s; ``compute(data)`` gives A
    and b; b sums the last ``history_periods`` periods (-1: all). Keeps ``model`` alive.
    """
    def __init__(self, model: Model, data: Data, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], rho: typing.SupportsInt | typing.SupportsIndex, history_periods: typing.SupportsInt | typing.SupportsIndex = -1) -> None:
        ...
    def advance(self, data: Data, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def compute(self, data: Data) -> DeformationJacobian:
        ...
    def gamma(self, node: typing.SupportsInt | typing.SupportsIndex, tool: typing.SupportsInt | typing.SupportsIndex, q: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        gamma^(q)_{node, tool} now (3, 3): d x_node / d Delta_tool(q).
        """
    @property
    def steps(self) -> int:
        ...
class ControlClock:
    """
    The one clock of a loop: controller dt (s), rho model steps per
    period (period = rho dt), the model's and the plant's sub-steps per dt. Immutable.
    """
    def __init__(self, dt: typing.SupportsFloat | typing.SupportsIndex = 0.0015, rho: typing.SupportsInt | typing.SupportsIndex = 20, model_substeps: typing.SupportsInt | typing.SupportsIndex = 1, plant_substeps: typing.SupportsInt | typing.SupportsIndex = 1) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def time(self, h: typing.SupportsInt | typing.SupportsIndex) -> float:
        """
        start time of period h, s
        """
    @property
    def dt(self) -> float:
        ...
    @property
    def model_dt(self) -> float:
        ...
    @property
    def model_steps(self) -> int:
        """
        twin steps per period
        """
    @property
    def model_substeps(self) -> int:
        ...
    @property
    def period(self) -> float:
        """
        control period, s
        """
    @property
    def plant_dt(self) -> float:
        ...
    @property
    def plant_substeps(self) -> int:
        ...
    @property
    def rho(self) -> int:
        ...
class ModelTwin:
    """
    The model running beside the object (Model + Data +
    applied commands + constraint forces f_c). ModelTwin(model, clock): the model's dt must be
    clock.model_dt. advance(u) makes one control period with tools at u (M, 3) m/s.
    """
    def __init__(self, model: Model, clock: ControlClock = ...) -> None:
        ...
    def advance(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        one control period with the tools at u (M, 3), m/s; DivergenceError on blow-up
        """
    def positions(self, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        (K, 3) positions of `nodes`, m (a copy)
        """
    def reset(self) -> None:
        """
        back to the rest state (the mesh's, or the settled one)
        """
    def set_constraint_forces(self, f: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        constraint forces f_c (4.6) in N, (N, 3), held until replaced
        """
    def set_model(self, model: Model) -> None:
        """
        replaces the model by one of other parameters on the same mesh, tools, fixed nodes and dt (state kept)
        """
    def settle(self, seconds: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        settles the twin `seconds` with the tools still (its gravity, table) and makes that its rest
        """
    @property
    def clock(self) -> ControlClock:
        ...
    @property
    def constraint_forces(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def data(self) -> Data:
        """
        the twin's state (a view kept alive by the twin)
        """
    @property
    def last_command(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def model(self) -> Model:
        ...
    @property
    def num_tools(self) -> int:
        ...
class OnlineIdentifyOptions:
    """
    Options of the online identification (identify.online_*).
    """
    fit_damping: bool
    fit_spring_damping: bool
    fit_stiffness: bool
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def every(self) -> int:
        """
        periods between the online updates of the model (in [1, 100000])
        """
    @every.setter
    def every(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def fd_step(self) -> float:
        ...
    @fd_step.setter
    def fd_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def forgetting(self) -> float:
        """
        weight per period of the periods observed before (1: none forgotten) (> 0 and <= 1)
        """
    @forgetting.setter
    def forgetting(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_step(self) -> float:
        """
        largest change of a log-parameter per update (> 0)
        """
    @max_step.setter
    def max_step(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def noise(self) -> float:
        """
        std of one coordinate of a measured one-period motion (the prior's weight) (m, > 0)
        """
    @noise.setter
    def noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prior(self) -> float:
        """
        std of a log-parameter's change per update allowed by the prior (> 0)
        """
    @prior.setter
    def prior(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class OnlineIdentifier:
    """
    Refines a twin's model
    during servoing from each period's measured motion of `nodes` (identify.online). Per period:
    begin_period(twin.data, u, measured) before the twin advances, end_period(measured_next) at the
    next measurement, which returns the new model (or None) for twin.set_model.
    """
    def __init__(self, model: Model, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], steps_per_period: typing.SupportsInt | typing.SupportsIndex, options: OnlineIdentifyOptions = ...) -> None:
        ...
    def begin_period(self, state: Data, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], measured: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def discard(self) -> None:
        ...
    def end_period(self, measured: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> Model:
        """
        the new model when this period's update changed it, else None
        """
    @property
    def log_factors(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def model(self) -> Model:
        ...
    @property
    def observations(self) -> int:
        ...
    @property
    def updates(self) -> int:
        ...
    @property
    def window_error(self) -> float:
        """
        RMS one-period prediction error per point over the last `every` periods, m
        """
    @property
    def window_error_start(self) -> float:
        """
        the same of the start model on the same periods, m
        """
class PinholeCamera:
    """
    A pinhole camera without distortion: width, height (pixels),
    px, py, u0, v0 (vpCameraParameters), pose (4 x 4 wMc, the camera frame in the control frame).
    """
    def __init__(self, **kwargs) -> None:
        ...
    def project(self, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        the pixel (u, v) where a control-frame point is seen
        """
    @property
    def height(self) -> int:
        ...
    @height.setter
    def height(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pose(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @pose.setter
    def pose(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]) -> None:
        ...
    @property
    def px(self) -> float:
        ...
    @px.setter
    def px(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def py(self) -> float:
        ...
    @py.setter
    def py(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def u0(self) -> float:
        ...
    @u0.setter
    def u0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v0(self) -> float:
        ...
    @v0.setter
    def v0(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def width(self) -> int:
        ...
    @width.setter
    def width(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class DepthFrame:
    """
    One camera's frame: camera (PinholeCamera), depth ((H, W) float32, m
    along the optical axis, 0 invalid) and colour ((H, W, 3) uint8 RGB registered with the depth, or None).
    """
    camera: PinholeCamera
    def __init__(self, camera: PinholeCamera, depth: typing.Annotated[numpy.typing.ArrayLike, numpy.float32], colour: typing.Any = None) -> None:
        ...
    @property
    def colour(self) -> typing.Any:
        ...
    @property
    def depth(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float32], "[m, n]"]:
        ...
class Measurement:
    """
    One acquisition: stamp (s), valid, markers (K, 3) m, frames (DepthFrame list).
    """
    valid: bool
    def __init__(self, stamp: typing.SupportsFloat | typing.SupportsIndex, valid: bool = True, markers: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] = ..., frames: collections.abc.Sequence[DepthFrame] = []) -> None:
        ...
    @property
    def frames(self) -> list[DepthFrame]:
        ...
    @frames.setter
    def frames(self, arg0: collections.abc.Sequence[DepthFrame]) -> None:
        ...
    @property
    def markers(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @markers.setter
    def markers(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def stamp(self) -> float:
        ...
    @stamp.setter
    def stamp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Sensor:
    """
    Base class of a sensor (subclass it in Python).
    
    Implement acquire(t) -> None (nothing arrived), an (Q, 3) array of marker positions in m
    (valid, stamped t), or a Measurement; optionally reset() and name().
    """
    def __init__(self) -> None:
        ...
    def acquire(self, t: typing.SupportsFloat | typing.SupportsIndex) -> Measurement:
        ...
    def name(self) -> str:
        ...
    def reset(self) -> None:
        ...
class SensorOptions:
    """
    Simulated marker tracker: noise (none | uniform | gaussian), amplitude (m), dropout probability, latency (periods), seed.
    """
    noise: str
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def amplitude(self) -> float:
        """
        uniform: max |noise| per axis; gaussian: sigma (m, >= 0)
        """
    @amplitude.setter
    def amplitude(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dropout(self) -> float:
        """
        probability that a measurement is lost (any sensor.type) (>= 0 and <= 0.999)
        """
    @dropout.setter
    def dropout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def latency(self) -> int:
        """
        periods of delay, any sensor.type (a measurement keeps its stamp) (in [0, 1000])
        """
    @latency.setter
    def latency(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class MarkerNoise:
    """
    Noise, dropouts and latency of a marker tracker, seeded: apply(truth (K, 3), t).
    """
    def __init__(self, options: SensorOptions) -> None:
        ...
    def apply(self, truth: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], t: typing.SupportsFloat | typing.SupportsIndex) -> Measurement:
        ...
    def reset(self) -> None:
        ...
class Percept:
    """
    What the features read: stamp (s), valid, points (Q, 3) m.
    """
    valid: bool
    def __init__(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], stamp: typing.SupportsFloat | typing.SupportsIndex = 0.0, valid: bool = True) -> None:
        ...
    @property
    def points(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @points.setter
    def points(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def stamp(self) -> float:
        ...
    @stamp.setter
    def stamp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def twin_error(self) -> float:
        """
        largest observed point to twin node distance, m (NaN: unknown)
        """
    @twin_error.setter
    def twin_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Perception:
    """
    Base class of perception.
    
    update(measurement, twin) turns a Measurement into the percept (returns a Percept, an
    (Q, 3) array of feature points, or None for no data) and may correct the twin
    (twin.set_constraint_forces). percept() is the last result.
    """
    def __init__(self) -> None:
        ...
    def name(self) -> str:
        ...
    def percept(self) -> Percept:
        ...
    def update(self, measurement: Measurement, twin: ModelTwin) -> str:
        """
        returns the status: ok | no data | non-finite measurement
        """
class MarkerCorrection:
    """
    The twin corrections of the marker perception:
    gain K (N/m; 0: none) and max_force (N per node; 0: no limit) of the constraint forces (4.7),
    stable below 2 D_v / T; projection (fraction of the gap in [0, 1]; 0: none) and max_shift (m per
    measurement; 0: no limit) of the state moved onto the markers, the free nodes following
    quasi-statically.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def gain(self) -> float:
        """
        markers, cloud: K of the constraint forces (4.7) pulling the twin's marker nodes to the measured markers, or its surface nodes to the cloud (0: the twin runs open loop) (N/m, >= 0)
        """
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_force(self) -> float:
        """
        markers, cloud: saturation of each constraint force (0: none) (N, >= 0)
        """
    @max_force.setter
    def max_force(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_shift(self) -> float:
        """
        markers: saturation of each marker's shift per measurement (0: none) (m, >= 0)
        """
    @max_shift.setter
    def max_shift(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def projection(self) -> float:
        """
        markers: fraction of each marker's gap closed at each measurement by moving the twin's state, the other free nodes following quasi-statically (0: off; 1: marker nodes put on the markers; image_markers: as markers; other perception types: 0) (>= 0 and <= 1)
        """
    @projection.setter
    def projection(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MarkerPerception(Perception):
    """
    Marker q is feature point q,
    seen at twin node nodes[q]; with a correction gain the constraint forces (4.7) pull the
    twin's marker nodes to the measured markers. percept().twin_error: the drift, m.
    """
    def __init__(self, num_points: typing.SupportsInt | typing.SupportsIndex, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [], correction: MarkerCorrection = ...) -> None:
        ...
class Feature:
    """
    Base class of a feature s (ViSP's vpBasicFeature).
    
    Implement name(), dimension(), coords() (2 or 3), nodes() (the twin's nodes s depends on),
    value(x) with x (K, 3) the positions of nodes() -> (dim s,), jacobian(x) -> ds/dx
    (dim s, coords*K), measure(percept) -> (dim s,). The controller's A_s = (ds/dx) A.
    """
    def __init__(self) -> None:
        ...
    def condition(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        how well s is determined at x, in [0, 1] (logged each period as feature_condition)
        """
    def coords(self) -> int:
        ...
    def dimension(self) -> int:
        ...
    def jacobian(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        ds/dx as a dense (dim s, coords*K) array (a copy)
        """
    def measure(self, percept: Percept) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def name(self) -> str:
        ...
    def nodes(self) -> list[int]:
        ...
    def target(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        s* of target points (K, 3); a feature with a reference (moments: R*) sets it
        """
    def track(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        follows the measured points once per period (moments: the order and signs of the axes)
        """
    def value(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class PointFeature(Feature):
    """
    Feature points (3.2): s = stacked
    positions of Q nodes (dim per point), ds/dx = I. PointFeature(dim, nodes).
    """
    def __init__(self, dim: typing.SupportsInt | typing.SupportsIndex, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
class ContourFourierFeature(Feature):
    """
    2D contour Fourier
    descriptors (5.13): s = (x_g, y_g, a_0, a_1, b_1, ..., a_p, b_p), dim 2 p + 3, of the contour nodes
    given in order along it. ContourFourierFeature(nodes, harmonics).
    """
    def __init__(self, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], harmonics: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def reconstruct(self, s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], theta: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        the contour rho(theta) of s at the angles theta: (n, 3) points
        """
    @property
    def harmonics(self) -> int:
        ...
class SphericalFourierFeature(Feature):
    """
    3D spherical
    Fourier descriptors (5.4): s = (x_g, y_g, z_g, a_00, ..., d_pq), dim 4 (p + 1)(q + 1) - 2 (p + q), of
    the surface nodes. SphericalFourierFeature(nodes, p, q).
    """
    def __init__(self, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], p: typing.SupportsInt | typing.SupportsIndex, q: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class MomentsFeature(Feature):
    """
    3D moments (5.25): s = (x_g, y_g,
    z_g, r1, r2, l1, l2, l3, theta-u of R R*^T), dim 11, of the surface nodes. target(points) sets R*;
    track(points) keeps the axes' order and signs between periods. MomentsFeature(nodes).
    """
    def __init__(self, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> None:
        ...
    def axes(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]]:
        """
        the ellipsoid: (centroid, axes as columns, lengths)
        """
    def eigen_gap(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        the smallest relative gap between the inertia matrix's eigenvalues
        """
class QpReport:
    """
    One period's QP (controller mpc): status (qp_status_name),
    iterations, active inequality rows, solve_time_s, predict_time_s, slack (stretch m, force N,
    workspace m), predicted_error.
    """
    @property
    def active(self) -> int:
        ...
    @property
    def iterations(self) -> int:
        ...
    @property
    def predict_time_s(self) -> float:
        ...
    @property
    def predicted_error(self) -> float:
        ...
    @property
    def slack(self) -> dict:
        """
        the soft constraints' slack by name: stretch (m), force (N), workspace (m)
        """
    @property
    def solve_time_s(self) -> float:
        ...
    @property
    def status(self) -> int:
        ...
    @property
    def status_name(self) -> str:
        ...
class ControllerDiagnostics:
    """
    rank, sigma_min, condition of A_s; the PA's gain (held or not); A_pinv used; qp (mpc).
    """
    @property
    def A_pinv(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def condition(self) -> float:
        ...
    @property
    def gain(self) -> float:
        """
        the PA's lambda of this period, 1/s (NaN: others)
        """
    @property
    def gain_held(self) -> bool:
        """
        the PA's gain guard held lambda at controller.gain where its schedule rose
        """
    @property
    def qp(self) -> QpReport | None:
        """
        a QP-solving controller's report (None otherwise)
        """
    @property
    def rank(self) -> int:
        ...
    @property
    def sigma_min(self) -> float:
        ...
class Controller:
    """
    Base class of a controller.
    
    Implement name(), num_tools(), dimension() (size of s) and update(s, s_star, twin, t) ->
    (M, 3) tool velocities in m/s; optionally applied(u) (what the robots received).
    """
    def __init__(self) -> None:
        ...
    def applied(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def diagnostics(self) -> ControllerDiagnostics:
        ...
    def dimension(self) -> int:
        ...
    def name(self) -> str:
        ...
    def num_tools(self) -> int:
        ...
    def update(self, s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], s_star: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], twin: ModelTwin, t: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        (M, 3) tool velocities, m/s, for the coming period
        """
class PAOptions:
    """
    Options of the proposed approach (3.70): gain lambda (1/s),
    feedforward (-A^+ b), pinv_damping mu, pinv_rel_tol, locality, threads, finite_difference,
    fd_velocity (m/s), prediction_periods (1: the thesis's (3.70)), quasi_static (A = the twin's
    quasi-static response), energy_weight (the damped inverse weighted by the elastic energy a
    command stores). PAOptions(gain=0.7, ...).
    """
    finite_difference: bool
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def energy_weight(self) -> float:
        """
        quasi_static, pinv_damping > 0: the damped inverse's regulariser mu^2 (I + energy_weight S / (tr S / 3M)), S the twin's tool stiffness: the command that strains the object least (0: mu^2 I); mpc: the same metric on its motion cost (>= 0)
        """
    @energy_weight.setter
    def energy_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fd_velocity(self) -> float:
        ...
    @fd_velocity.setter
    def fd_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feedforward(self) -> bool:
        """
        include -A^+ b (pa_no_b: always off)
        """
    @feedforward.setter
    def feedforward(self, arg0: bool) -> None:
        ...
    @property
    def gain(self) -> float:
        """
        lambda of (3.70) (and of the estimators) (1/s, > 0)
        """
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain_near(self) -> float:
        """
        lambda at zero error: the gain rises from controller.gain far from the target to this at it, gain + (gain_near - gain) exp(-|e|_inf / gain_scale) (ViSP's vpAdaptiveGain; at most gain: constant); pa (1/s, >= 0)
        """
    @gain_near.setter
    def gain_near(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain_scale(self) -> float:
        """
        gain_near: the feature error |e|_inf at which the gain's rise has fallen to 1/e (m, > 0)
        """
    @gain_scale.setter
    def gain_scale(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain_trust_periods(self) -> int:
        """
        gain_near: the rise holds only while none of this many last periods' measured feature motion missed the A's prediction for the command applied by more than gain_trust_ratio x the run's median miss (else: the constant gain; 0: always) (in [0, 1000])
        """
    @gain_trust_periods.setter
    def gain_trust_periods(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def gain_trust_ratio(self) -> float:
        """
        see gain_trust_periods (>= 1)
        """
    @gain_trust_ratio.setter
    def gain_trust_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def locality(self) -> bool:
        """
        tangent Jacobian: skip nodes the influence cannot reach (exact)
        """
    @locality.setter
    def locality(self, arg0: bool) -> None:
        ...
    @property
    def pinv_damping(self) -> float:
        """
        mu of the damped pseudo-inverse (0: Moore-Penrose) (>= 0)
        """
    @pinv_damping.setter
    def pinv_damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pinv_rel_tol(self) -> float:
        ...
    @pinv_rel_tol.setter
    def pinv_rel_tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prediction_periods(self) -> int:
        """
        A and b predict over this many periods (1: the thesis's (3.70)) (in [1, 1000])
        """
    @prediction_periods.setter
    def prediction_periods(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def quasi_static(self) -> bool:
        """
        A = the twin's quasi-static response (the limit of prediction_periods -> inf); mpc: its prediction, instead of the step response
        """
    @quasi_static.setter
    def quasi_static(self, arg0: bool) -> None:
        ...
    @property
    def quasi_static_refresh(self) -> int:
        """
        quasi_static: recompute A every this many periods (1: every period) (in [1, 100000])
        """
    @quasi_static_refresh.setter
    def quasi_static_refresh(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def quasi_static_tolerance(self) -> float:
        """
        quasi_static: the A to first order between factorisations while the last solution's relative residual is at most this (0: exact every time; docs/benchmarks.md) (>= 0 and <= 1)
        """
    @quasi_static_tolerance.setter
    def quasi_static_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def table_contact(self) -> TableContact:
        """
        quasi_static: the twin's nodes its A holds on the table (TableContact)
        """
    @table_contact.setter
    def table_contact(self, arg0: TableContact) -> None:
        ...
    @property
    def threads(self) -> int:
        """
        tangent Jacobian threads (in [1, 64])
        """
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ProposedController(Controller):
    """
    The proposed
    approach (3.70)/(5.10): u = -lambda A_s^+ (s - s*) - A_s^+ b_s with A and b of the twin.
    ProposedController(model, feature, clock, options); update(s, s_star, twin, t).
    """
    def __init__(self, model: Model, feature: Feature, clock: ControlClock = ..., options: PAOptions = ...) -> None:
        ...
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        A_s of the last update
        """
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        b_s of the last update (0 where the law does not use it: the quasi-static A without the feed-forward term)
        """
    @property
    def options(self) -> PAOptions:
        ...
class MpcOptions:
    """
    Options of the receding-horizon controller
    (msm/controller/mpc.hpp): horizon H (periods), refresh (periods between step responses),
    gain (the reference's rate, 1/s), reference, feedforward (the twin's free response),
    terminal_weight, motion_weight, rate_weight, slack_weight, max_speed (m/s),
    max_acceleration (m/s^2, 0: none), max_stretch (ratio, 0: none), max_force (N, 0: none),
    workspace ((2, 3) min and max corners, or None), locality, max_iterations, tolerance,
    quasi_static, table_contact, energy_weight (the prediction from the quasi-static response).
    MpcOptions(horizon=10, ...). Checked when the controller is built.
    """
    feedforward: bool
    locality: bool
    workspace: typing.Any
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def energy_weight(self) -> float:
        """
        quasi_static: the motion cost's metric I + energy_weight S / (tr S / 3M)
        """
    @energy_weight.setter
    def energy_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain(self) -> float:
        ...
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def horizon(self) -> int:
        """
        mpc: control periods predicted (H) (in [1, 200])
        """
    @horizon.setter
    def horizon(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_acceleration(self) -> float:
        ...
    @max_acceleration.setter
    def max_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_force(self) -> float:
        """
        mpc: bound on each axis of the twin's reaction at each tool (soft; 0: safety.force_soft, when that is set) (N, >= 0)
        """
    @max_force.setter
    def max_force(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        mpc: the QP solver's iteration limit (in [1, 100000])
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_speed(self) -> float:
        ...
    @max_speed.setter
    def max_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_stretch(self) -> float:
        """
        mpc: bound on the tools' springs' length / rest length (soft; 0: safety.stretch_soft, when that is set) (>= 0)
        """
    @max_stretch.setter
    def max_stretch(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def motion_weight(self) -> float:
        """
        mpc: weight of the tools' displacement per period (quasi_static: in the energy metric) (>= 0)
        """
    @motion_weight.setter
    def motion_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def quasi_static(self) -> bool:
        """
        predict from the twin's quasi-static response (the PA's A), no rollout
        """
    @quasi_static.setter
    def quasi_static(self, arg0: bool) -> None:
        ...
    @property
    def rate_weight(self) -> float:
        """
        mpc: weight of its change from period to period (>= 0)
        """
    @rate_weight.setter
    def rate_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reference(self) -> bool:
        """
        mpc: track the exponential of (3.70) at rate controller.gain (false: the target at every period)
        """
    @reference.setter
    def reference(self, arg0: bool) -> None:
        ...
    @property
    def refresh(self) -> int:
        """
        mpc: the twin's step response is recomputed every this many periods (in [1, 100000])
        """
    @refresh.setter
    def refresh(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def slack_weight(self) -> float:
        """
        mpc: weight of a soft constraint's violation (per mm, N, mm) (> 0)
        """
    @slack_weight.setter
    def slack_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def table_contact(self) -> TableContact:
        """
        quasi_static: the twin's nodes its prediction holds on the table (TableContact)
        """
    @table_contact.setter
    def table_contact(self, arg0: TableContact) -> None:
        ...
    @property
    def terminal_weight(self) -> float:
        """
        mpc: weight of the last period's feature error (the others: 1) (> 0)
        """
    @terminal_weight.setter
    def terminal_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        mpc: the QP solver's absolute tolerance (mm-scaled units) (> 0)
        """
    @tolerance.setter
    def tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MpcController(Controller):
    """
    Receding horizon over the
    twin (thesis 6.2.1.3): every period a QP over H periods of the twin's step response (or of its
    quasi-static response, options.quasi_static) (proxsuite),
    speed / acceleration bounds hard, workspace / stretch / force soft with named slack; the first
    period applied. MpcController(model, feature, clock, options); update(s, s_star, twin, t) as the
    PA's, then applied(u) with what the robots received; diagnostics().qp, plan, predicted.
    """
    def __init__(self, model: Model, feature: Feature, clock: ControlClock = ..., options: MpcOptions = ...) -> None:
        ...
    def last_qp(self) -> dict:
        """
        the last period's QP: 1/2 z'Hz + g'z, l <= Cz <= u, lbox <= z <= ubox (z in mm per period; +-1e20: no bound)
        """
    @property
    def options(self) -> MpcOptions:
        ...
    @property
    def plan(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        the last plan: (H, dim M) tool velocities, m/s, period by period
        """
    @property
    def predicted(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        the feature the plan predicts: (H, dim s), s(1) .. s(H)
        """
    @property
    def report(self) -> QpReport:
        """
        the last QP's report
        """
class EstimatorOptions:
    """
    Options of the model-free estimators (see baselines.hpp).
    """
    kind: str
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def alpha(self) -> float:
        """
        broyden: update speed (> 0 and <= 1)
        """
    @alpha.setter
    def alpha(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def confidence(self) -> float:
        """
        wls: a row is updated only above this RMS of ds (m, >= 0)
        """
    @confidence.setter
    def confidence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dim(self) -> int:
        ...
    @dim.setter
    def dim(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def excitation(self) -> float:
        """
        local_ls, wls: fit only along directions excited above this fraction (> 0 and <= 1)
        """
    @excitation.setter
    def excitation(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def explore_periods(self) -> int:
        """
        estimators: periods of each exploratory motion (in [1, 100000])
        """
    @explore_periods.setter
    def explore_periods(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def explore_settle(self) -> int:
        """
        estimators: still periods around each exploratory motion (in [1, 100000])
        """
    @explore_settle.setter
    def explore_settle(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def explore_speed(self) -> float:
        """
        estimators: speed of the exploratory motions (m/s, > 0)
        """
    @explore_speed.setter
    def explore_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def forgetting(self) -> float:
        """
        wls: weight of a pair k periods old = forgetting^k (> 0 and <= 1)
        """
    @forgetting.setter
    def forgetting(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gain(self) -> float:
        ...
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def horizon(self) -> int:
        """
        periods each (ds, dq) pair spans (0: the method's default) (in [0, 100000])
        """
    @horizon.setter
    def horizon(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_motion(self) -> float:
        """
        pairs with less tool motion are skipped (0: the method's default) (m, >= 0)
        """
    @min_motion.setter
    def min_motion(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        ...
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pinv_damping(self) -> float:
        ...
    @pinv_damping.setter
    def pinv_damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def window(self) -> int:
        """
        local_ls, wls: pairs in the fit (in [1, 100000])
        """
    @window.setter
    def window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class EstimatedJacobianController(Controller):
    """
    Broyden / local LS / WLS baselines: EstimatedJacobianController(num_tools, num_points, options).
    """
    def __init__(self, num_tools: typing.SupportsInt | typing.SupportsIndex, num_points: typing.SupportsInt | typing.SupportsIndex, options: EstimatorOptions) -> None:
        ...
    @property
    def jacobian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class PidOptions:
    """
    PID (4.8): kp (1/s), ki (1/s^2), kd, period (s), dim.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def dim(self) -> int:
        ...
    @dim.setter
    def dim(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def kd(self) -> float:
        """
        pid (>= 0)
        """
    @kd.setter
    def kd(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ki(self) -> float:
        """
        pid (1/s^2, >= 0)
        """
    @ki.setter
    def ki(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp(self) -> float:
        """
        pid, nearest_p (1/s, >= 0)
        """
    @kp.setter
    def kp(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        ...
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PidController(Controller):
    """
    PidController(num_tools, num_points, options); needs M = Q.
    """
    def __init__(self, num_tools: typing.SupportsInt | typing.SupportsIndex, num_points: typing.SupportsInt | typing.SupportsIndex, options: PidOptions) -> None:
        ...
class SafetyOptions:
    """
    The safety layer: max_speed (m/s, <= 0.25), keep_direction,
    max_acceleration (m/s^2, 0 off), watchdog_periods, stretch_soft/hard (twin L/l0, 0 off),
    force_soft/hard (N, 0 off), max_overruns (0: count only), max_faults, min_feature_condition (0 off); the arm-side
    joint_margin_soft/hard (rad), condition_soft/hard, clearance_soft/hard (m), link_radius (m), workspace_margin (m); the
    model watchdog error_growth (x the first error, 0 off), error_growth_min (m), opposite_periods (0 off),
    opposite_min_motion (m).
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def clearance_hard(self) -> float:
        """
        ... at which they stop (m, >= 0)
        """
    @clearance_hard.setter
    def clearance_hard(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clearance_soft(self) -> float:
        """
        arms: the distance between two arms' link capsules below which the tools slow (0: off) (m, >= 0)
        """
    @clearance_soft.setter
    def clearance_soft(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def condition_hard(self) -> float:
        """
        ... at which they stop (MoveIt Servo's 30) (>= 0)
        """
    @condition_hard.setter
    def condition_hard(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def condition_soft(self) -> float:
        """
        arms: the condition number of an arm's Jacobian above which the tools slow (MoveIt Servo's 17; 0: off) (>= 0)
        """
    @condition_soft.setter
    def condition_soft(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def error_growth(self) -> float:
        """
        model watchdog: the measured error above this x its first value (and above error_growth_min) holds the tools and ends the run (0: off) (>= 0)
        """
    @error_growth.setter
    def error_growth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def error_growth_min(self) -> float:
        """
        ... and above this (m, >= 0)
        """
    @error_growth_min.setter
    def error_growth_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force_hard(self) -> float:
        """
        ... at which they stop and the run ends (0: off) (N, >= 0)
        """
    @force_hard.setter
    def force_hard(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force_soft(self) -> float:
        """
        reaction force at a tool above which the tools slow down (0: off) (N, >= 0)
        """
    @force_soft.setter
    def force_soft(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_margin_hard(self) -> float:
        """
        ... this near stops them and ends the run (rad, >= 0)
        """
    @joint_margin_hard.setter
    def joint_margin_hard(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_margin_soft(self) -> float:
        """
        arms: a joint this near its limit slows the tools (0: off) (rad, >= 0)
        """
    @joint_margin_soft.setter
    def joint_margin_soft(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def keep_direction(self) -> bool:
        """
        saturate with one factor for all tools (the command's direction kept); false: each tool clipped on its own
        """
    @keep_direction.setter
    def keep_direction(self, arg0: bool) -> None:
        ...
    @property
    def link_radius(self) -> float:
        """
        arms: the radius of their link capsules (m, >= 0)
        """
    @link_radius.setter
    def link_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_acceleration(self) -> float:
        """
        limit on the change of a tool's velocity (0: off) (m/s^2, >= 0)
        """
    @max_acceleration.setter
    def max_acceleration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_faults(self) -> int:
        """
        non-finite commands or measurements in a row that end the run (in [1, 100000])
        """
    @max_faults.setter
    def max_faults(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_overruns(self) -> int:
        """
        late periods in a row that end the run (0: count only) (in [0, 100000])
        """
    @max_overruns.setter
    def max_overruns(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_speed(self) -> float:
        ...
    @max_speed.setter
    def max_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_feature_condition(self) -> float:
        """
        the measured feature's condition (logged as feature_condition) below which the tools are held still, its interaction matrix not trusted (0: off) (>= 0 and <= 1)
        """
    @min_feature_condition.setter
    def min_feature_condition(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def opposite_min_motion(self) -> float:
        """
        ... both displacements longer than this (m, >= 0)
        """
    @opposite_min_motion.setter
    def opposite_min_motion(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def opposite_periods(self) -> int:
        """
        model watchdog: the features' measured displacement over this many periods against the twin's predicted one (both above opposite_min_motion) ends the run (0: off; off by default: the twin's motion after a projection on the markers is no prediction) (in [0, 100000])
        """
    @opposite_periods.setter
    def opposite_periods(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stretch_hard(self) -> float:
        """
        ... at which they stop and the run ends (0: off) (>= 0)
        """
    @stretch_hard.setter
    def stretch_hard(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stretch_soft(self) -> float:
        """
        twin spring stretch L/l0 above which the tools slow down (0: off) (>= 0)
        """
    @stretch_soft.setter
    def stretch_soft(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def watchdog_periods(self) -> int:
        """
        no fresh measurement (by stamp) for this many periods: halt (in [1, 100000])
        """
    @watchdog_periods.setter
    def watchdog_periods(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def workspace_margin(self) -> float:
        """
        the slow-down band inside safety.workspace (m, >= 0)
        """
    @workspace_margin.setter
    def workspace_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SafetyOutcome:
    """
    What the filter did this period; command (M, 3) m/s.
    """
    @property
    def accel_limited(self) -> bool:
        ...
    @property
    def command(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def halted(self) -> bool:
        ...
    @property
    def held(self) -> bool:
        ...
    @property
    def ill_conditioned(self) -> bool:
        ...
    @property
    def model_watchdog(self) -> bool:
        ...
    @property
    def non_finite(self) -> bool:
        ...
    @property
    def resumed(self) -> bool:
        ...
    @property
    def saturated(self) -> bool:
        ...
    @property
    def slowdown(self) -> float:
        ...
    @property
    def stop(self) -> str:
        ...
class SafetyFilter:
    """
    The filter between controller and robots.
    filter(command (M, 3) or None, t, measured, stamp, twin=None, tool_forces=None, overrun=False, non_finite=False,
    feature_condition=nan).
    """
    def __init__(self, options: SafetyOptions, clock: ControlClock, num_tools: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def filter(self, command: typing.Any, t: typing.SupportsFloat | typing.SupportsIndex, measured: bool = True, stamp: typing.SupportsFloat | typing.SupportsIndex = 0.0, twin: ModelTwin = None, tool_forces: typing.Any = None, overrun: bool = False, non_finite: bool = False, feature_condition: typing.SupportsFloat | typing.SupportsIndex = ...) -> SafetyOutcome:
        ...
    def reset(self) -> None:
        ...
    @property
    def options(self) -> SafetyOptions:
        ...
class Robot:
    """
    Base class of the robots of a cell (subclass in Python).
    
    Implement num_tools(), send(twists (M, 3) m/s, t) and tool_poses() -> (M, 3) m; optionally
    tool_forces() -> (M, 3) N or None, reset(), name().
    """
    def __init__(self) -> None:
        ...
    def name(self) -> str:
        ...
    def num_tools(self) -> int:
        ...
    def reset(self) -> None:
        ...
    def send(self, twists: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], t: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def stop(self, t: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def tool_forces(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    def tool_poses(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
class ObjectConfig:
    """
    Geometry of the object: shape (block | disc | chain | hemisphere | file).
    """
    file: str
    shape: str
    @property
    def length(self) -> float:
        ...
    @length.setter
    def length(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mesh(self) -> Mesh | None:
        """
        A Mesh given in code (a copy); setting it sets shape = 'mesh'. Used for plant and model alike.
        """
    @mesh.setter
    def mesh(self, arg1: Mesh | None) -> None:
        ...
    @property
    def radius(self) -> float:
        ...
    @radius.setter
    def radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def size(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @size.setter
    def size(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class MsmConfig:
    """
    One MSM of the object: node count, parameters, error factors.
    """
    params: ModelParams
    @property
    def damping_factor(self) -> float:
        ...
    @damping_factor.setter
    def damping_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def file(self) -> str:
        """
        model.file: the model's own mesh (TetGen stem), empty: the object's
        """
    @file.setter
    def file(self, arg0: str) -> None:
        ...
    @property
    def nodes(self) -> int:
        ...
    @nodes.setter
    def nodes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stiffness_factor(self) -> float:
        ...
    @stiffness_factor.setter
    def stiffness_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ClockConfig:
    """
    controller.dt (s) and controller.rho: the source of the cell's ControlClock.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def dt(self) -> float:
        ...
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rho(self) -> int:
        ...
    @rho.setter
    def rho(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class RunOptions:
    """
    Stop criteria and logging of a run (s, m).
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def converge_fraction(self) -> float:
        """
        > 0: converged instead when |s - s*| is under this fraction of its first measured value, held converge_hold (shape features: 0.05 as the thesis) (>= 0 and <= 1)
        """
    @converge_fraction.setter
    def converge_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def converge_hold(self) -> float:
        """
        ... for this long (s, >= 0)
        """
    @converge_hold.setter
    def converge_hold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def converge_threshold(self) -> float:
        """
        converged when every feature point's measured error is under this... (m, > 0)
        """
    @converge_threshold.setter
    def converge_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def diverge_error(self) -> float:
        """
        an error norm above this ends the run as diverged (a target this far from the rest shape is refused) (m, > 0)
        """
    @diverge_error.setter
    def diverge_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration(self) -> float:
        """
        time limit (s, > 0)
        """
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def log_cloud_points(self) -> int:
        """
        at each node snapshot, up to this many of the depth cameras' points in the log (every k-th valid pixel; msmpy view draws them; 0: none; a marker sensor has none) (in [0, 16777216])
        """
    @log_cloud_points.setter
    def log_cloud_points(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def log_nodes_every(self) -> int:
        """
        plant node positions in the log every N periods, with the rest shape and the last (the frames of msmpy replay; 0: never) (in [0, 1073741824])
        """
    @log_nodes_every.setter
    def log_nodes_every(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_nodes(self) -> int:
        """
        plant.nodes or model.nodes above this are refused before any mesh is built (meshes of millions of nodes take many minutes and gigabytes) (in [4, 5000000])
        """
    @max_nodes.setter
    def max_nodes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_plant_cost(self) -> float:
        """
        a run whose simulated plant is estimated to take longer than this on one core (settling, teaching, identification and run.duration; the estimate is in the refusal) is refused before the plant is built (s, > 0)
        """
    @max_plant_cost.setter
    def max_plant_cost(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def progress_every(self) -> float:
        """
        print progress every this many simulated s (0: 1 s unless quiet) (s, >= 0)
        """
    @progress_every.setter
    def progress_every(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def real_cell(self) -> bool:
        """
        the sensor and the robots are real (hardware, a replayed session, another process): no simulated world or plant is built, the loop is paced on the wall clock, the target is relative to the model's rest shape; sensor and robot types that simulate are refused
        """
    @real_cell.setter
    def real_cell(self, arg0: bool) -> None:
        ...
    @property
    def realtime(self) -> bool:
        """
        pace the loop on the wall clock: each period starts at its time (a period ending after its slot is an overrun: counted, logged, safety.max_overruns in a row stop the run); on with real_cell
        """
    @realtime.setter
    def realtime(self, arg0: bool) -> None:
        ...
    @property
    def stability_check(self) -> bool:
        """
        compute the plant's A and the margin of (3.72) every period (simulation)
        """
    @stability_check.setter
    def stability_check(self, arg0: bool) -> None:
        ...
class ArmConfig:
    """
    One arm of robots.type viper: model (viper850 | viper650), position (m)
    and rotation (theta-u, rad) of its base in the control frame, or base_file (a 4 x 4 cMf); stick (m); tilt (deg, the
    stick's lean toward the base); joints (6 rad, empty: solved).
    """
    base_file: str
    model: str
    def __init__(self) -> None:
        ...
    @property
    def joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @joints.setter
    def joints(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    @property
    def position(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @position.setter
    def position(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def rotation(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @rotation.setter
    def rotation(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def stick(self) -> float:
        ...
    @stick.setter
    def stick(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tilt(self) -> float:
        ...
    @tilt.setter
    def tilt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class TargetConfig:
    """
    mode: offset | positions | teach | file; values (Q, 3) m; settle s; min_displacement m; file.
    """
    file: str
    mode: str
    @property
    def min_displacement(self) -> float:
        """
        target.min_displacement (mode teach): the motions scaled up until a feature moves this far, m
        """
    @min_displacement.setter
    def min_displacement(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def settle(self) -> float:
        ...
    @settle.setter
    def settle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def values(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @values.setter
    def values(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
class CellConfig:
    """
    A cell experiment: the one schema, shared with the YAML files.
    
    Build one with ``CellConfig.defaults()``, ``parse_config(text)`` or
    ``load_config(path)``; change fields in code, or any key by its YAML path
    (``c["features.harmonics"] = 4``); ``to_yaml()`` gives the file. The C++ struct has one
    section per YAML mapping (``c.features.harmonics``); Python keeps its flat names
    (``c.harmonics``, ``c.tools``), each the alias of one key. Point sets (``tools``,
    ``features``, ``target.values``) are (K, 3) arrays in m (copies).
    """
    model: MsmConfig
    object: ObjectConfig
    plant: MsmConfig
    run: RunOptions
    safety: SafetyOptions
    scenario: str
    target: TargetConfig
    @staticmethod
    def defaults() -> CellConfig:
        ...
    @staticmethod
    def keys() -> list[str]:
        """
        Every dotted key of the schema (docs/config.md).
        """
    @staticmethod
    def thesis_default() -> CellConfig:
        ...
    def __getitem__(self, key: str) -> typing.Any:
        """
        The value at a dotted key (e.g. 'controller.gain'), as YAML would give it.
        """
    def __init__(self) -> None:
        ...
    def __setitem__(self, key: str, value: typing.Any) -> None:
        """
        Sets a dotted key from a Python value, validated as in a file (ValueError names the key).
        """
    def to_yaml(self) -> str:
        ...
    @property
    def arms(self) -> list[ArmConfig]:
        """
        robots.arms (a list of ArmConfig; assign the whole list)
        """
    @arms.setter
    def arms(self, arg1: collections.abc.Sequence[ArmConfig]) -> None:
        ...
    @property
    def clock(self) -> ClockConfig:
        """
        controller.dt and controller.rho
        """
    @clock.setter
    def clock(self, arg1: ClockConfig) -> None:
        ...
    @property
    def controller(self) -> str:
        """
        controller.type
        """
    @controller.setter
    def controller(self, arg1: str) -> None:
        ...
    @property
    def correction(self) -> MarkerCorrection:
        """
        perception.gain, max_force, projection and max_shift
        """
    @correction.setter
    def correction(self, arg1: MarkerCorrection) -> None:
        ...
    @property
    def estimator(self) -> EstimatorOptions:
        """
        controller.* of the estimators
        """
    @estimator.setter
    def estimator(self, arg1: EstimatorOptions) -> None:
        ...
    @property
    def feature(self) -> str:
        """
        features.type
        """
    @feature.setter
    def feature(self, arg1: str) -> None:
        ...
    @property
    def feature_count(self) -> int:
        """
        features.count (select surface; 0: all)
        """
    @feature_count.setter
    def feature_count(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def feature_select(self) -> str:
        """
        features.select: points | surface
        """
    @feature_select.setter
    def feature_select(self, arg1: str) -> None:
        ...
    @property
    def features(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        features.points (a copy)
        """
    @features.setter
    def features(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def fixed_box(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        fixed.box: (2, 3) min and max corners (m) of the box of nodes that never move; empty: none (a copy).
        """
    @fixed_box.setter
    def fixed_box(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def fixed_boxes(self) -> list[numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]]:
        """
        fixed.boxes: more boxes, each (2, 3) min and max corners, m (copies)
        """
    @fixed_boxes.setter
    def fixed_boxes(self, arg1: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64]]) -> None:
        ...
    @property
    def fixed_points(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        fixed.points: (K, 3) points whose nearest node never moves, m (a copy)
        """
    @fixed_points.setter
    def fixed_points(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def grasp_radius(self) -> float:
        """
        tools.grasp_radius, m
        """
    @grasp_radius.setter
    def grasp_radius(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def harmonics(self) -> int:
        """
        features.harmonics
        """
    @harmonics.setter
    def harmonics(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def harmonics_phi(self) -> int:
        """
        features.harmonics_phi
        """
    @harmonics_phi.setter
    def harmonics_phi(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_joint_speed(self) -> float:
        """
        robots.max_joint_speed, rad/s
        """
    @max_joint_speed.setter
    def max_joint_speed(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pa(self) -> PAOptions:
        """
        controller.* of the PA
        """
    @pa.setter
    def pa(self, arg1: PAOptions) -> None:
        ...
    @property
    def perception(self) -> str:
        """
        perception.type
        """
    @perception.setter
    def perception(self, arg1: str) -> None:
        ...
    @property
    def pid(self) -> PidOptions:
        """
        controller.kp, ki, kd
        """
    @pid.setter
    def pid(self, arg1: PidOptions) -> None:
        ...
    @property
    def polar_margin(self) -> float:
        """
        features.polar_margin, deg
        """
    @polar_margin.setter
    def polar_margin(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def robot(self) -> str:
        """
        robots.type
        """
    @robot.setter
    def robot(self, arg1: str) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def sensor(self) -> SensorOptions:
        """
        sensor.noise, amplitude, dropout, latency and seed (SensorOptions)
        """
    @sensor.setter
    def sensor(self, arg1: SensorOptions) -> None:
        ...
    @property
    def sensor_type(self) -> str:
        """
        sensor.type
        """
    @sensor_type.setter
    def sensor_type(self, arg1: str) -> None:
        ...
    @property
    def tools(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        tools.points (a copy)
        """
    @tools.setter
    def tools(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
class Plant:
    """
    Base class of a plant written in Python.
    
    Implement num_tools(), num_features(), reset(), features() -> (Q, 3) m and
    step(u, duration) -> (Q, 3) m, where u is (M, 3) in m/s held for ``duration`` s.
    """
    def __init__(self) -> None:
        ...
    def features(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    def num_features(self) -> int:
        ...
    def num_tools(self) -> int:
        ...
    def reset(self) -> None:
        ...
    def step(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration: typing.SupportsFloat | typing.SupportsIndex) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
class SimWorld:
    """
    The simulated world around a plant: its kinematic
    tools and markers. SimWorld(plant, clock, tool_points (M, 3)); advance() makes one period
    under the commanded tool velocities.
    """
    def __init__(self, plant: Plant, clock: ControlClock, tool_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, n]"]) -> None:
        ...
    def advance(self) -> None:
        ...
    def command(self, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    def reset(self) -> None:
        ...
    @property
    def markers(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        """
        true marker positions (Q, 3)
        """
    @property
    def time(self) -> float:
        ...
    @property
    def tool_points(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
class KinematicTools(Robot):
    """
    The simulated world's tools as a Robot.
    """
    def __init__(self, world: SimWorld) -> None:
        ...
class MarkerCamera(Sensor):
    """
    Simulated marker tracker of a SimWorld.
    """
    def __init__(self, world: SimWorld, options: SensorOptions = ...) -> None:
        ...
class Stages:
    """
    The stages of one loop (sensor, perception, twin, feature, controller, safety, robot).
    """
    controller: Controller
    feature: Feature
    identifier: OnlineIdentifier
    perception: Perception
    robot: Robot
    safety: SafetyFilter
    sensor: Sensor
    twin: ModelTwin
    def __init__(self, **kwargs) -> None:
        ...
class Cell:
    """
    A simulated cell built from a config: clock, world, stages, target (Q, 3).
    """
    stages: Stages
    @property
    def clock(self) -> ControlClock:
        ...
    @property
    def model_features(self) -> list[int]:
        ...
    @property
    def model_tools(self) -> list[int]:
        ...
    @property
    def target(self) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
        ...
    @property
    def world(self) -> SimWorld:
        ...
class ArmDriver:
    """
    One arm's joint-velocity interface (ViSP's
    ARTICULAR_FRAME velocity control): subclass it for a real arm behind its own SDK and override joints() (the measured
    joints, rad), joint_velocity(qdot) (rad/s, held until the next call) and stop() (velocity control off, brakes on).
    """
    def __init__(self) -> None:
        ...
    def joint_velocity(self, qdot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> None:
        ...
    def joints(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    def stop(self) -> None:
        ...
class KinematicArmDriver(ArmDriver):
    """
    A simulated arm: each joint_velocity() moves the joints by period times it.
    """
    def __init__(self, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], period: typing.SupportsFloat | typing.SupportsIndex, qmin: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ..., qmax: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"] = ...) -> None:
        ...
    @property
    def commands(self) -> int:
        ...
    @property
    def stops(self) -> int:
        ...
class DotTarget:
    """
    The calibration target on an effector: a white square plate
    facing +z of its frame, four dots of `colour` `spacing` apart, the first larger to fix their order.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def colour(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        the dots' colour, 0-255 (RGB)
        """
    @colour.setter
    def colour(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def dot_radius(self) -> float:
        """
        the dots' radius (m, > 0)
        """
    @dot_radius.setter
    def dot_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def first_radius(self) -> float:
        """
        the first dot's radius (larger: the order) (m, > 0)
        """
    @first_radius.setter
    def first_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def side(self) -> float:
        """
        the plate's side (m, > 0)
        """
    @side.setter
    def side(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def spacing(self) -> float:
        """
        between neighbouring dots' centres (m, > 0)
        """
    @spacing.setter
    def spacing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class TagTarget:
    """
    The calibration target as an AprilTag (tag36h11): its black square of
    side `size` centred on a white plate of side `side` facing +z of its frame; found by its code (ViSP's vpDetectorAprilTag),
    not by colour. Needs a build with AprilTag (have_apriltag()).
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def id(self) -> int:
        """
        its id in tag36h11 (in [0, 586])
        """
    @id.setter
    def id(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def side(self) -> float:
        """
        the white plate's side (m, > 0)
        """
    @side.setter
    def side(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def size(self) -> float:
        """
        the black square's side (ViSP's tagSize) (m, > 0)
        """
    @size.setter
    def size(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CaptureOptions:
    """
    How capture_calibration moves an arm to each pose and when it looks.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def camera(self) -> int:
        """
        the sensor's frame that sees the target (in [0, 1000])
        """
    @camera.setter
    def camera(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def gain(self) -> float:
        """
        joint velocity per joint error (1/s, > 0)
        """
    @gain.setter
    def gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_joint_speed(self) -> float:
        """
        the fastest joint (rad/s, > 0)
        """
    @max_joint_speed.setter
    def max_joint_speed(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        """
        between joint-velocity commands (s, > 0)
        """
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def settle(self) -> float:
        """
        still at a pose before its frame (s, >= 0)
        """
    @settle.setter
    def settle(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def timeout(self) -> float:
        """
        per pose, then the session fails (s, > 0)
        """
    @timeout.setter
    def timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tolerance(self) -> float:
        """
        a pose is reached within this (rad, > 0)
        """
    @tolerance.setter
    def tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class CalibrationCapture:
    """
    A captured session: the pairs fMe, cMo (lists of 4 x 4), kept, skipped, seconds.
    """
    @property
    def cMo(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
        ...
    @property
    def fMe(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
        ...
    @property
    def kept(self) -> list[int]:
        ...
    @property
    def seconds(self) -> float:
        ...
    @property
    def skipped(self) -> list[str]:
        ...
class EyeToHandResult:
    """
    An eye-to-hand fit: cMf (the arm's base in the camera
    frame), eMo (the target on the effector), every pair's position (m) and rotation (rad) residual, their rms over the pairs
    kept, and the outliers left out.
    """
    @property
    def cMf(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def eMo(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def outliers(self) -> list[int]:
        ...
    @property
    def position_residuals(self) -> list[float]:
        ...
    @property
    def rms_position(self) -> float:
        ...
    @property
    def rms_rotation(self) -> float:
        ...
    @property
    def rotation_residuals(self) -> list[float]:
        ...
class RigCaptureOptions:
    """
    How capture_rig collects the target's poses seen by two cameras at once.
    """
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def camera_a(self) -> int:
        """
        the reference camera's frame (in [0, 1000])
        """
    @camera_a.setter
    def camera_a(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def camera_b(self) -> int:
        """
        the other camera's frame (in [0, 1000])
        """
    @camera_b.setter
    def camera_b(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_motion(self) -> float:
        """
        a new pose moved this far ... (m, >= 0)
        """
    @min_motion.setter
    def min_motion(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_turn(self) -> float:
        """
        ... or turned this much (rad, >= 0)
        """
    @min_turn.setter
    def min_turn(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def period(self) -> float:
        """
        between frames (s, > 0)
        """
    @period.setter
    def period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def poses(self) -> int:
        """
        pairs to collect (in [3, 100000])
        """
    @poses.setter
    def poses(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def timeout(self) -> float:
        """
        then the capture fails (s, > 0)
        """
    @timeout.setter
    def timeout(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class RigCapture:
    """
    A captured rig session: the target's poses aMo, bMo in each camera's
    frame at the same instants, frames taken, seen_a / seen_b (frames each camera saw it in), seconds.
    """
    @property
    def aMo(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
        ...
    @property
    def bMo(self) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
        ...
    @property
    def frames(self) -> int:
        ...
    @property
    def seconds(self) -> float:
        ...
    @property
    def seen_a(self) -> int:
        ...
    @property
    def seen_b(self) -> int:
        ...
class ExtrinsicsResult:
    """
    A rig's extrinsics: aMb (camera b in camera a's frame), residuals per pair, their rms.
    """
    @property
    def aMb(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
        ...
    @property
    def position_residuals(self) -> list[float]:
        ...
    @property
    def rms_position(self) -> float:
        ...
    @property
    def rms_rotation(self) -> float:
        ...
    @property
    def rotation_residuals(self) -> list[float]:
        ...
def _stages() -> dict:
    """
    stage -> the names its bind_<stage> added (msmpy's submodules)
    """
def _time_controller_calls(controller: Controller, s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], s_star: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], twin: ModelTwin, n: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Benchmark helper (bench/bench_stages.py): seconds per update() called from C++, as the loop calls it.
    """
def advance(model: Model, data: Data, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], n: typing.SupportsInt | typing.SupportsIndex) -> None:
    """
    ``n`` steps with u (M, 3) m/s held constant; releases the GIL.
    """
def analyse_stability(mesh: Mesh, params: ModelParams) -> StabilityReport:
    ...
def build_cell(config: CellConfig, plant: Plant = None) -> Cell:
    """
    Builds the simulated cell of a config (stages through the registries).
    """
def build_info() -> str:
    """
    Version and optional components of the C++ library.
    """
def calibrate_eye_to_hand(fMe: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], cMo: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], min_pairs: typing.SupportsInt | typing.SupportsIndex = 4, min_rotation: typing.SupportsFloat | typing.SupportsIndex = 0.35) -> EyeToHandResult:
    """
    cMf and eMo from pairs (fMe_i, cMo_i) by ViSP's vpHandEyeCalibration, outliers left out.
    """
def calibration_joint_poses(model: str, q0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], poses: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex = 1) -> list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]]:
    """
    The joints of a calibration motion about q0, within the model's limits.
    """
def camera_extrinsics(aMo: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], bMo: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], min_pairs: typing.SupportsInt | typing.SupportsIndex = 3) -> ExtrinsicsResult:
    """
    Camera b's pose in camera a's frame from the target's poses both saw at the same instants.
    """
def camera_looking_at(eye: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], at: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], up: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"] = ...) -> PinholeCamera:
    ...
def capture_calibration(arm: ArmDriver, flange: collections.abc.Callable[[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]], typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], poses: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]], sensor: Sensor, target: DotTarget | TagTarget = ..., options: CaptureOptions = ..., wait: collections.abc.Callable[[float], None] | None = None) -> CalibrationCapture:
    """
    An eye-to-hand calibration session on an arm: driven through `poses` (joints) by joint velocities, held
    still, its flange flange(q) read and the target's pose measured in the sensor's colour frame at each. Poses not seen are
    left out (skipped says why); the arm is stopped on every way out. wait(seconds): the clock (None: real time).
    """
def capture_rig(sensor: Sensor, target: DotTarget | TagTarget = ..., options: RigCaptureOptions = ..., wait: collections.abc.Callable[[float], None] | None = None) -> RigCapture:
    """
    A camera rig's calibration captured: frames taken every period while the target is moved before the
    cameras; each frame both see it in, moved or turned enough from the poses kept, gives a pair (aMo, bMo).
    """
def config_reference() -> str:
    """
    The reference of every config key as Markdown (docs/config.md).
    """
def contour_fourier_thesis_jacobian(feature: ContourFourierFeature, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    the thesis's closed form C_c^+ D of (5.14): (2 p + 3, 2 K)
    """
def contour_nodes(mesh: Mesh, count: typing.SupportsInt | typing.SupportsIndex = 0, exclude: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> list[int]:
    """
    a planar mesh's contour nodes in order (counter-clockwise), count spread by arc length (0: all)
    """
def critical_damping(mass: typing.SupportsFloat | typing.SupportsIndex, k_max: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Damping rule (4.4): 2 sqrt(m k_max).
    """
def diagnose(A: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], rel_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> JacobianDiagnostics:
    """
    Rank = number of singular values above rel_tol * the largest.
    """
def elastic_energy(model: Model, data: Data) -> float:
    """
    J (exact for isotropic springs)
    """
def exit_code(converged: bool, end_reason: str) -> int:
    """
    The exit status of a run: 0 converged, 1 not converged, 3 a fault, 130 / 143 interrupted (2: bad input).
    """
def hausdorff_distance(a: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
    """
    symmetric Hausdorff distance between two point sets (K, 3) and (L, 3), m
    """
def have_apriltag() -> bool:
    """
    Whether this build finds AprilTags (TagTarget).
    """
def hop_distances(mesh: Mesh, sources: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> list[int]:
    """
    Springs between each node and the nearest source node (list of N ints; -1 if unreachable).
    """
def jacobian_finite_difference(model: Model, data: Data, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], options: JacobianOptions = ...) -> DeformationJacobian:
    """
    A by central differences of the nonlinear rollout, b by the free rollout; releases the GIL.
    """
def jacobian_quasi_static(model: Model, data: Data, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], psd: bool = True, contact: TableContact = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    A's limit over a long prediction: the quasi-static response of the nodes to the tools (no b); releases the GIL.
    """
def jacobian_tangent(model: Model, data: Data, nodes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], options: JacobianOptions = ...) -> DeformationJacobian:
    """
    A and b by the tangent rollout (the fast default); releases the GIL.
    """
def kinetic_energy(model: Model, data: Data) -> float:
    """
    J
    """
def load_config(path: str) -> CellConfig:
    ...
def make_block(size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], approx_nodes: typing.SupportsInt | typing.SupportsIndex) -> Mesh:
    """
    Tetrahedral block [0, sx] x [0, sy] x [0, sz] (m), regular grid with 6 tetrahedra per cell, about ``approx_nodes`` nodes (the thesis's: (0.125, 0.125, 0.0625) with 1542 or 7710).
    """
def make_block_grid(size: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"], nx: typing.SupportsInt | typing.SupportsIndex, ny: typing.SupportsInt | typing.SupportsIndex, nz: typing.SupportsInt | typing.SupportsIndex) -> Mesh:
    """
    Block with nx x ny x nz grid nodes.
    """
def make_chain(num_nodes: typing.SupportsInt | typing.SupportsIndex, length: typing.SupportsFloat | typing.SupportsIndex) -> Mesh:
    """
    1D chain of ``num_nodes`` nodes on the x axis from 0 to ``length`` (m).
    """
def make_clock(config: CellConfig, model_mesh: Mesh, plant_mesh: Mesh) -> ControlClock:
    ...
def make_disc(radius: typing.SupportsFloat | typing.SupportsIndex, approx_nodes: typing.SupportsInt | typing.SupportsIndex) -> Mesh:
    """
    Planar disc of ``radius`` (m) at the origin, about ``approx_nodes`` nodes on rings (the thesis's: 0.1, 256).
    """
def make_hemisphere(radius: typing.SupportsFloat | typing.SupportsIndex, approx_nodes: typing.SupportsInt | typing.SupportsIndex) -> Mesh:
    """
    Solid hemisphere of ``radius`` (m), flat face on z = 0, meshed by TetGen.
    """
def max_stable_time_step(mesh: Mesh, params: ModelParams) -> float:
    ...
def max_stretch_ratio(model: Model, data: Data) -> float:
    """
    largest L / l0
    """
def measure_target_pose(colour: typing.Any, camera: PinholeCamera, target: DotTarget | TagTarget = ...) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    The target's pose in the camera's frame (cMo) measured in an (H, W, 3) colour image.
    """
def mesh_from_tetrahedra(nodes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tetrahedra: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]) -> Mesh:
    """
    Volumetric mesh from nodes (N, 3) in m and tetrahedra (T, 4) node indices; validated. Either consistent
    orientation is accepted (all negatively oriented tetrahedra are flipped); mixed ones are an error.
    """
def mesh_from_triangles(nodes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], triangles: numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]) -> Mesh:
    """
    Planar mesh from nodes (N, 2) or (N, 3) with z = 0, and triangles (F, 3).
    """
def nearest_node(mesh: Mesh, point: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> int:
    """
    Index of the rest node nearest to ``point`` (m).
    """
def params_from_material(mesh: Mesh, young: typing.SupportsFloat | typing.SupportsIndex, density: typing.SupportsFloat | typing.SupportsIndex) -> ModelParams:
    """
    Coarse MSM parameters from a material (Pa, kg/m^3): k = E V / sum l^2, m = rho V / N, D = 2 sqrt(m k).
    """
def parse_config(yaml: str, source: str = '<string>') -> CellConfig:
    """
    Parses and validates YAML; ValueError names the key path.
    """
def pseudo_inverse(A: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"], mu: typing.SupportsFloat | typing.SupportsIndex = 0.0, rel_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-06) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    (damped) pseudo-inverse by SVD
    """
def qp_status_name(status: typing.SupportsInt | typing.SupportsIndex) -> str:
    """
    the name of a QpReport.status value
    """
def reaction_forces(model: Model, data: Data) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Force of the object on each tool, (M, 3) N.
    """
def read_calibration_pairs(path: str) -> tuple[list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]], list[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]]:
    """
    (fMe, cMo) as msm_calibrate reads them.
    """
def read_points(path: str) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Points (K, 3) m from a text file (x y z per line; spaces, commas or tabs; '#' comments) or a TetGen .node
    file; errors name the file and line. A desired shape for target.mode file.
    """
def read_tetgen(stem: str) -> Mesh:
    """
    Reads TetGen ``<stem>.node`` and ``<stem>.ele``.
    """
def register_controller(type: str, factory: collections.abc.Callable) -> None:
    """
    Registers controller.type `type`: factory(config, twin, feature) -> Controller (a Python subclass or a built-in).
    """
def register_feature(type: str, factory: collections.abc.Callable) -> None:
    """
    Registers features.type `type`: factory(config, nodes) -> Feature (a Python subclass), `nodes` the twin's nodes of the feature points (Feature.nodes() must return them).
    """
def register_perception(type: str, factory: collections.abc.Callable) -> None:
    """
    Registers perception.type `type`: factory(config, twin, nodes) -> Perception (a Python subclass), `nodes` the twin's nodes of the feature points.
    """
def register_robot(type: str, factory: collections.abc.Callable) -> None:
    """
    Registers robots.type `type`: factory(config, tools) -> Robot (a Python subclass), `tools` the simulated cell's kinematic tools it may drive (what moves the object in simulation; None on a real cell).
    """
def registered_types(stage: str) -> list[str]:
    """
    The types a config section can name (controller.type, features.type, ...).
    """
def render_target(camera: PinholeCamera, wMo: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], target: DotTarget | TagTarget = ...) -> typing.Any:
    """
    What the camera sees of the target alone at pose wMo: an (H, W, 3) uint8 image.
    """
def resting_on_table(model: Model, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], rule: TableContact = ...) -> list[bool]:
    """
    One flag per node of positions x (N, 3): the free nodes the quasi-static response holds on the table (empty without a table).
    """
def run_experiment(config: CellConfig, out_dir: str, quiet: bool = False, plant: Plant = None, sensor: Sensor = None, overwrite: bool = False) -> str:
    """
    Runs a config; writes out_dir/log.h5, summary.json, config.yaml; returns the summary as JSON text.
    """
def run_loop(stages: Stages, target: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], clock: ControlClock, options: RunOptions = ..., world: SimWorld = None, scenario: str = '') -> str:
    """
    Runs the C++ loop on these stages (any may be a Python subclass); returns the summary as JSON text.
    """
def spherical_fourier_thesis_jacobian(feature: SphericalFourierFeature, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    the thesis's closed form C_o^+ D of (5.9): (dim s, 3 K)
    """
def spring_forces(model: Model, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    Spring forces (3.2) at positions x (N, 3) m: (N, 3) N.
    """
def stable_substeps(mesh: Mesh, params: ModelParams, dt: typing.SupportsFloat | typing.SupportsIndex) -> int:
    """
    Sub-steps n >= 1 making dt / n stable (use ControlClock(dt, rho, n) and params.dt = dt / n).
    """
def step(model: Model, data: Data, u: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
    """
    One step of (3.3). u: (M, 3) tool velocities in m/s. Raises DivergenceError (state kept) on blow-up.
    """
def surface_nodes(mesh: Mesh, count: typing.SupportsInt | typing.SupportsIndex = 0, exclude: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [], polar_margin: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> list[int]:
    """
    a 3D mesh's surface nodes (2D: the contour in order), count by farthest-point sampling (0: all), none
    within polar_margin (rad) of the polar axis through their centroid
    """
def validate(mesh: Mesh) -> None:
    """
    Raises ValueError naming the first bad element, if any.
    """
def velocities(model: Model, data: Data) -> numpy.ndarray[typing.Any, numpy.dtype[typing.Any]]:
    """
    (x - x_prev) / dt, (N, 3) m/s.
    """
def viper_flange_pose(model: str, q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    fMe (4 x 4) of a Viper (viper850 | viper650) at joints q (6, rad).
    """
def weighted_damped_inverse(A: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"], mu: typing.SupportsFloat | typing.SupportsIndex, W: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    (A^T A + mu^2 W)^-1 A^T, W symmetric positive definite: the minimiser of |A u - r|^2 + mu^2 u^T W u
    """
def write_calibration_pairs(path: str, fMe: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], cMo: collections.abc.Sequence[typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"]], comment: str) -> None:
    """
    Writes pairs as msm_calibrate reads them.
    """
def write_points(points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], path: str) -> None:
    """
    Writes points (K, 3) m as a text file that read_points and target.file read.
    """
def write_tetgen(mesh: Mesh, stem: str) -> None:
    """
    Writes TetGen ``<stem>.node/.ele``.
    """
def write_transform(M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[4, 4]"], path: str, comment: str) -> None:
    """
    Writes a 4 x 4 matrix as robots.arms[].base_file reads it.
    """
