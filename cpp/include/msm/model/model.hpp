#pragma once
/// @file The mass-spring model (MSM) of thesis ch. 3: immutable Model, mutable Data.
///
/// Dynamics (3.1)-(3.4) with the constraint/external forces of (4.5)-(4.6):
///   free node:         x[k+1] = x[k] + (1 - dt D/m)(x[k] - x[k-1]) + dt^2/m (f_s(x[k]) + f_d + f_e + m g)
///   manipulated node:  x[k+1] = x[k] + dt u          (kinematic, driven by the tool velocity)
///   fixed node:        x[k+1] = x[k]
/// Spring force (3.2) on node i from spring (i, j): f = K_ij (1 - l0/L) d, d = x_j - x_i,
/// L = |d|, K_ij = diag(kx, ky, kz). Spring damping (beside the thesis's absolute D, issue
/// "An honest simulated world"; the thesis's future work 6.2.1.1): on node i from spring
/// (i, j), f_d = c_ij (v_j - v_i) with v = (x[k] - x[k-1]) / dt, on the whole relative
/// velocity (linear in the state, so the tangent and the recursion carry it exactly; it also
/// resists rigid rotations, a little, unlike a dashpot along the spring).
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "msm/core/keys.hpp"
#include "msm/model/mesh.hpp"

namespace msm {

namespace detail {
/// Per-spring scalars at given positions, shared by the force (3.2) and its derivative
/// (3.32). With d = x_j - x_i: a = 1 - l0/L and b = l0 / L^3, so that f_i = K a d and
/// df_i/dx_j w = K (a w + b d (d . w)). For an isotropic model (K = k I) a and b already
/// include k.
struct SpringGeometry {
  std::vector<double> a, b;
  void resize(int num_springs) {
    a.assign(static_cast<size_t>(num_springs), 0.0);
    b.assign(static_cast<size_t>(num_springs), 0.0);
  }
};

/// The springs in kernel order: grouped in rows, row r holding the springs whose
/// lower-ranked end is node row_node[r] (that end is spring_i). The force pass accumulates
/// the row node in registers. A Model ranks nodes by index; a Jacobian by distance to its
/// nodes of interest, so that what a sub-step needs is a prefix of rows.
struct SpringSet {
  std::vector<int> si, sj;      ///< ends of each spring, node indices
  std::vector<double> l0;       ///< rest lengths, m
  Eigen::Matrix3Xd k;           ///< (kx, ky, kz) per spring, N/m
  std::vector<double> c;        ///< spring damping per spring, N s/m
  bool damped = false;          ///< some spring has c > 0 (else the damping pass is skipped)
  std::vector<int> mesh_index;  ///< index of each spring in mesh().springs
  std::vector<int> row_node;    ///< node of each row (all nodes, in rank order)
  std::vector<int> row_start;   ///< springs of row r: [row_start[r], row_start[r + 1])
  bool isotropic = true;        ///< kx == ky == kz for every spring

  /// Springs of `mesh` with stiffness `k_mesh` (3 x S) and damping `c_mesh` (S), mesh order,
  /// nodes ranked by `rank`.
  static SpringSet build(const Mesh& mesh, const Eigen::Matrix3Xd& k_mesh, const Eigen::VectorXd& c_mesh,
                         const std::vector<int>& rank);
};
}  // namespace detail

/// A horizontal table z = height that free nodes cannot penetrate. A node pushed below it
/// is put back on it, and its tangential displacement in that step is scaled by
/// (1 - friction): 0 is frictionless, 1 sticks.
struct TablePlane {
  double height = 0.0;    ///< m
  double friction = 0.5;  ///< in [0, 1]
};

/// Physical and numerical parameters. Defaults: the thesis's sparse 3D block (sec. 3.2.1.1).
struct ModelParams {
  double dt = 1.5e-3;                                           ///< time step, s
  double mass = 0.35e-3;                                        ///< per-node mass, kg (when `masses` is empty)
  Eigen::VectorXd masses;                                       ///< optional per-node masses (N), kg
  Eigen::Vector3d stiffness = Eigen::Vector3d::Constant(13.0);  ///< (kx, ky, kz) of every spring, N/m
  Eigen::Matrix3Xd spring_stiffness;                            ///< optional per-spring (kx, ky, kz), 3 x S, N/m
  double damping = 0.13;                                        ///< D_v, N s/m (absolute)
  double spring_damping = 0.0;                                  ///< c of every spring (relative velocity), N s/m
  Eigen::VectorXd spring_dampings;                              ///< optional per-spring c (S, mesh order), N s/m
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();            ///< m/s^2, world frame
  std::optional<TablePlane> table;                              ///< optional support plane
  double max_stretch = 10.0;  ///< divergence guard: a spring longer than max_stretch * l0 raises

  /// Sparse 3D block of the thesis (1542 nodes): m = 0.35 g, k = 13 N/m, D = 0.13 N s/m.
  static ModelParams thesis_sparse();
  /// Dense 3D block of the thesis (7710 nodes): m = 0.07 g, k = 8 N/m, D = 0.05 N s/m.
  /// Unstable at dt = 1.5 ms on a tetrahedral block (see analyse_stability); pick dt with
  /// max_stable_time_step and sub-step.
  static ModelParams thesis_dense();

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("mass", &ModelParams::mass, kPositive, "kg", "mass of each node");
    v.custom("stiffness", "number or [kx, ky, kz]", "N/m", "> 0", "spring stiffness (isotropic, or per axis)");
    v.number("damping", &ModelParams::damping, kNonNegative, "N s/m", "absolute damping D_v of (3.1)");
    v.number("spring_damping", &ModelParams::spring_damping, kNonNegative, "N s/m",
             "damping of every spring on its ends' relative velocity, c (v_j - v_i)");
    v.vec3("gravity", &ModelParams::gravity, "m/s^2", "gravity, world frame");
    v.custom(
        "table", "{height, friction}", "m, -", "friction >= 0 (msm: <= 1)",
        "a table z = height that free nodes cannot penetrate; msm: tangential motion scaled by (1 - friction); fem: "
        "Coulomb friction of coefficient `friction`");
    v.number("max_stretch", &ModelParams::max_stretch, {1, kInf, true}, "",
             "divergence guard: a spring longer than this x its rest length stops the run");
  }
};

/// Damping rule (4.4): D = 2 sqrt(m k_max), N s/m.
double critical_damping(double mass, double k_max);

/// The explicit scheme's linear stability at the rest state. With c = 1 - dt q and
/// h = dt^2 lambda_max(M^-1 K), the recurrence is stable iff |c| < 1 and h < 2 (1 + c); q is
/// the largest damping rate, bounded by Gershgorin: max over nodes (D + 2 sum of its springs'
/// c) / m (D / m_min without spring damping).
struct StabilityReport {
  double lambda_max = 0;     ///< largest eigenvalue of M^-1 K at rest, 1/s^2
  double h = 0;              ///< dt^2 lambda_max (worst node)
  double h_limit = 0;        ///< 2 (1 + c) for the worst node
  double damping_ratio = 0;  ///< dt q, q the largest damping rate (must be < 2)
  double max_stable_dt = 0;  ///< largest dt meeting both conditions with a 10 % margin, s
  bool stable = false;
};
StabilityReport analyse_stability(const Mesh& mesh, const ModelParams& params);

/// Largest stable time step for these parameters (10 % margin), s.
double max_stable_time_step(const Mesh& mesh, const ModelParams& params);

/// Sub-steps n >= 1 such that dt / n is stable for these parameters on this mesh (what a
/// cell does for an unstable model or plant: n steps of dt / n per controller step; with
/// ControlClock(dt, rho, n) the twin then takes rho n steps per period).
int stable_substeps(const Mesh& mesh, const ModelParams& params, double dt);

enum class NodeKind : unsigned char { kFree = 0, kManipulated = 1, kFixed = 2 };

/// Immutable description: mesh, topology, rest lengths, parameters, which nodes are driven.
/// Construction validates everything and throws std::invalid_argument naming the problem,
/// including an unstable dt (naming dt, k, m and the largest stable dt).
class Model {
 public:
  Model(Mesh mesh, ModelParams params, std::vector<int> manipulated = {}, std::vector<int> fixed = {});

  const Mesh& mesh() const { return mesh_; }
  const ModelParams& params() const { return params_; }
  int dim() const { return mesh_.dim; }
  int num_nodes() const { return mesh_.num_nodes(); }
  int num_springs() const { return mesh_.num_springs(); }
  int num_manipulated() const { return static_cast<int>(manipulated_.size()); }
  double dt() const { return params_.dt; }
  const std::vector<int>& manipulated() const { return manipulated_; }
  const std::vector<int>& fixed() const { return fixed_; }
  const StabilityReport& stability() const { return stability_; }

  // Flattened data for the kernels. Springs are stored sorted by (i, j) with i < j, which
  // may differ from mesh().springs order: spring_mesh_index() maps back.
  const detail::SpringSet& springs() const { return springs_; }
  const std::vector<int>& spring_i() const { return springs_.si; }
  const std::vector<int>& spring_j() const { return springs_.sj; }
  const std::vector<double>& rest_length() const { return springs_.l0; }
  const Eigen::Matrix3Xd& spring_stiffness() const { return springs_.k; }  ///< 3 x S, N/m
  const std::vector<int>& spring_mesh_index() const { return springs_.mesh_index; }
  /// Per-spring stiffness in mesh().springs order, 3 x S, N/m.
  Eigen::Matrix3Xd mesh_spring_stiffness() const;
  /// Per-spring damping in mesh().springs order, S, N s/m.
  Eigen::VectorXd mesh_spring_damping() const;
  /// True when every spring has kx == ky == kz (the kernels' fast path).
  bool isotropic() const { return springs_.isotropic; }
  const Eigen::VectorXd& mass() const { return mass_; }          ///< N, kg
  const Eigen::VectorXd& h2m() const { return h2m_; }            ///< dt^2 / m, s^2/kg
  const Eigen::VectorXd& velocity_factor() const { return c_; }  ///< 1 - dt D / m
  const std::vector<NodeKind>& kind() const { return kind_; }
  /// Index l of the manipulated node n (its column block in u and A), -1 if not manipulated.
  int manipulated_index(int node) const { return manip_index_[node]; }
  /// Springs at manipulated node l: indices into springs() of [tool_spring_start(l),
  /// tool_spring_start(l + 1)) in tool_springs().
  const std::vector<int>& tool_springs() const { return tool_springs_; }
  int tool_spring_start(int l) const { return tool_spring_start_[l]; }
  /// Throws std::invalid_argument (naming `where`) unless `data` was made for a model of this
  /// size: a Data of another model would read and write out of bounds.
  void check(const class Data& data, const char* where) const;

 private:
  Mesh mesh_;
  ModelParams params_;
  std::vector<int> manipulated_, fixed_;
  std::vector<int> manip_index_;
  detail::SpringSet springs_;
  Eigen::VectorXd mass_, h2m_, c_;
  std::vector<NodeKind> kind_;
  std::vector<int> tool_springs_, tool_spring_start_;
  StabilityReport stability_;
};

/// Mutable state and workspace of one simulation of a Model. Sized once; stepping
/// allocates nothing.
class Data {
 public:
  explicit Data(const Model& model);

  Eigen::Matrix3Xd x;       ///< positions at the current step, m
  Eigen::Matrix3Xd x_prev;  ///< positions one step earlier, m (velocity by (3.4))
  double time = 0;          ///< s since construction or reset
  long steps = 0;           ///< steps taken

  /// External forces, N, one column per node, held constant until replaced: the constraint
  /// forces f_c of (4.6) and any known load. Throws on a wrong size or a non-finite value.
  void set_external_force(const Eigen::Ref<const Eigen::Matrix3Xd>& f);
  const Eigen::Matrix3Xd& external_force() const { return f_ext_; }
  /// Sets positions and previous positions (a state with velocity (x - x_prev)/dt); checked.
  void set_state(const Eigen::Ref<const Eigen::Matrix3Xd>& x, const Eigen::Ref<const Eigen::Matrix3Xd>& x_prev);
  /// Back to the rest shape, at rest, time 0, no external force.
  void reset(const Model& model);

  // Workspace (for the kernels).
  Eigen::Matrix3Xd force;              ///< spring forces at the last evaluated state, N
  detail::SpringGeometry geometry;     ///< spring geometry at the last evaluated state
  std::vector<unsigned char> contact;  ///< 1 where a node touched the table in the last step

 private:
  Eigen::Matrix3Xd f_ext_;
};

/// One step of (3.3)/(4.6). `u`: 3 x M tool velocities (m/s), in the order of
/// model.manipulated(). Throws DivergenceError (state left as before the step) when a spring
/// exceeds params.max_stretch or a position is not finite.
void step(const Model& model, Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u);
/// `n` steps with `u` held constant.
void advance(const Model& model, Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u, int n);

/// Spring forces (3.2) at positions x (3 x N), N.
Eigen::Matrix3Xd spring_forces(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x);
/// Node velocities (x - x_prev)/dt, m/s.
Eigen::Matrix3Xd velocities(const Model& model, const Data& data);
/// Kinetic energy sum 1/2 m |v|^2, J.
double kinetic_energy(const Model& model, const Data& data);
/// Elastic energy sum 1/2 k_mean (L - l0)^2, J (k_mean: mean of kx, ky, kz of each spring;
/// exact for isotropic springs).
double elastic_energy(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x);
/// Largest L / l0 over springs.
double max_stretch_ratio(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x);
/// Force the object exerts on each tool, 3 x M, N: the sum of the spring forces (and spring
/// dampers) on each manipulated node (what a force sensor between tool and object reads, in world axes).
Eigen::Matrix3Xd reaction_forces(const Model& model, const Data& data);

}  // namespace msm
