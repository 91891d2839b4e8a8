#pragma once
/// @file Deformation Jacobian A and feed-forward term b of (3.69), three ways.
///
/// Over one control period the model makes rho sub-steps with the tool velocities u held
/// constant. For the nodes of interest (feature points, or all surface nodes):
///   x_f'(end of period) = A u + b                                               (3.69)
/// A (3.67) is the sensitivity of the end-of-period node velocities to u; b (3.68) is the
/// velocity they would have with the tools held still (the effect of past commands).
/// Rows: `dim` per node of interest in the order given (x, y[, z]); columns: `dim` per
/// manipulated node in model.manipulated() order. A is dimensionless, b in m/s.
///
/// Methods:
/// - TangentJacobian (default, fast): forward-mode propagation of T = dx/du along the free
///   response, T[k+1] = T[k] + c (T[k] - T[k-1]) + dt^2/m K(x[k]) T[k], A = (T[rho] -
///   T[rho-1]) / dt, b = free-response velocity. With `locality`, a node is updated at
///   sub-step k only if it is within k springs of a tool and rho-1-k springs of a node of
///   interest (the propagation delay of 3.1.3.1); the result is unchanged.
/// - jacobian_finite_difference: central differences of the nonlinear rollout.
/// - PropagationRecursion: the thesis's literal recursion (3.45)-(3.49), (3.64)-(3.68).
#include <Eigen/Core>
#include <vector>

#include "msm/model/model.hpp"
#include "msm/model/stiffness.hpp"

namespace msm {

struct JacobianOptions {
  int rho = 20;               ///< model sub-steps per control period
  bool locality = true;       ///< tangent: skip nodes the influence cannot reach (exact)
  double fd_velocity = 1e-5;  ///< finite differences: tool-velocity perturbation, m/s
  int num_threads = 1;        ///< tangent: threads, each propagating a share of the columns
  /// tangent: also record, every this many sub-steps, the position sensitivity dx/du and the
  /// free-response positions of the nodes of interest (TangentJacobian::snapshots(); 0: none).
  /// rho must be a multiple of it. The receding-horizon controller's step response.
  int snapshot_every = 0;
};

/// The tangent rollout's record at sub-steps snapshot_every, 2 snapshot_every, ..., rho:
/// with the tools moving at constant u from the state of compute(), the nodes of interest
/// are at x(k) ~ free[k] + S[k] u to first order (the step response). Rows: dim per node of
/// interest; S[k] in s (dx/du), free[k] in m.
struct TangentSnapshots {
  std::vector<Eigen::MatrixXd> S;  ///< (dim Q) x (dim M) each
  Eigen::MatrixXd free;            ///< (dim Q) x snapshots
};

/// A and b for one control period (see the file comment for shapes and units).
struct DeformationJacobian {
  Eigen::MatrixXd A;  ///< (dim Q) x (dim M), dimensionless
  Eigen::VectorXd b;  ///< dim Q, m/s
};

/// Rank and conditioning of A: singular values (descending), rank = number of singular
/// values above rel_tol * the largest.
struct JacobianDiagnostics {
  Eigen::VectorXd singular_values;
  int rank = 0;
  double condition_number = 0;  ///< largest / smallest singular value (inf if rank-deficient)
};
JacobianDiagnostics diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A, double rel_tol = 1e-9);

/// Tangent-rollout Jacobian with preallocated buffers: compute() allocates nothing.
/// Holds a reference to `model`, which must outlive it.
class TangentJacobian {
 public:
  TangentJacobian(const Model& model, std::vector<int> nodes, JacobianOptions options = {});

  /// A and b at the state `data` (unchanged). The result lives in this object.
  const DeformationJacobian& compute(const Data& data);

  const std::vector<int>& nodes() const { return nodes_; }
  const JacobianOptions& options() const { return options_; }
  /// Fraction of node updates the locality pruning keeps (1 without locality).
  double work_fraction() const { return work_fraction_; }
  /// With options.snapshot_every > 0: the step response recorded by the last compute().
  const TangentSnapshots& snapshots() const { return snapshots_; }

 private:
  struct Columns {  ///< a thread's share of the tangent columns, with its own buffers
    int c0 = 0, c1 = 0;
    std::vector<double> t0, t1;  ///< T[k] and T[k-1], rows (node, axis), (c1 - c0) columns
    std::vector<double> damp;    ///< spring damping's part of T[k+1] (only with spring damping)
  };
  void nominal_step(int k, const double* fext);
  void tangent_step(int k, Columns& cols, double* cur, double* prev);
  // tangent_step's four parts, in order (deformation_jacobian.cpp).
  void gather_spring_damping(int k, int C, const double* cur, const double* prev, double* damp) const;
  void step_nodes(int k, const Columns& cols, const double* cur, double* prev, const double* damp) const;
  void add_spring_forces(int k, int C, const double* cur, double* prev) const;
  void put_on_table(int k, int C, const double* cur, double* prev) const;
  bool active(int n, int k) const;
  void record_free(int k);                                           ///< after nominal_step(k)
  void record_tangent(int k, const Columns& cols, const double* t);  ///< t = T[k+1]

  const Model& model_;
  std::vector<int> nodes_;
  JacobianOptions options_;
  int dim_, cols_;
  std::vector<int> dist_m_, dist_f_;
  // Springs with nodes ranked by distance to the nodes of interest: sub-step k of the free
  // rollout needs only the first rows_[k] rows (nodes within rho-1-k springs of them).
  detail::SpringSet set_;
  std::vector<int> rows_;
  // Per sub-step k: nodes, and springs (indices into set_), of the tangent update.
  std::vector<std::vector<int>> tan_nodes_, tan_springs_;
  std::vector<int> touched_;  ///< nodes whose tangent is ever written
  std::vector<Columns> columns_;
  Eigen::Matrix3Xd x_, xp_, f_, zero_u_;
  std::vector<unsigned char> contact_;
  detail::SpringGeometry geom_;
  DeformationJacobian result_;
  TangentSnapshots snapshots_;
  double work_fraction_ = 1;
};

/// One-shot tangent Jacobian.
DeformationJacobian jacobian_tangent(const Model& model, const Data& data, const std::vector<int>& nodes,
                                     const JacobianOptions& options = {});

/// Central finite differences of the nonlinear rollout: column c of A is
/// (v(+eps e_c) - v(-eps e_c)) / (2 eps) with eps = options.fd_velocity; b = v(0).
/// 2 dim M + 1 rollouts of rho steps. Truncation error O(eps^2), round-off ~1e-16 |x| / (dt eps).
DeformationJacobian jacobian_finite_difference(const Model& model, const Data& data, const std::vector<int>& nodes,
                                               const JacobianOptions& options = {});

/// The quasi-static deformation Jacobian: the limit of A over a long prediction (what
/// TangentJacobian approaches as rho grows on a damped model): with the tools moving at
/// constant u, the free nodes settle to velocities G u, G of quasi_static_response() with
/// the manipulated nodes driven, the fixed ones held and the free nodes on the model's table
/// (resting_on_table() by `contact`) sliding along it. Rows and columns as A's; a node of interest
/// that is a tool's moves with it, a fixed one not at all. One sparse factorisation of the
/// stiffness at `data.x`; no b (the free response has no quasi-static part to add).
/// `psd`: the compressed springs' lateral stiffness left out (bounded anywhere, the
/// controller's choice); false: the exact limit at a stable equilibrium. `solver`: the owner
/// of the factorisation kept between calls (the twin's, ModelTwin::quasi_static()); null: a
/// one-shot solver.
Eigen::MatrixXd jacobian_quasi_static(const Model& model, const Data& data, const std::vector<int>& nodes,
                                      bool psd = true, QuasiStaticSolver* solver = nullptr,
                                      const TableContact& contact = {});
/// The same with the table's contacts given (one flag per node, resting_on_table()'s; empty:
/// none), for a caller that needs them for the solver's other queries at this state too.
Eigen::MatrixXd jacobian_quasi_static(const Model& model, const Data& data, const std::vector<int>& nodes,
                                      const std::vector<unsigned char>& on_plane, bool psd, QuasiStaticSolver* solver);

/// The thesis's propagation-coefficient recursion, literally: for every past tool
/// displacement Delta_l(q) (tool l, sub-step q) it keeps gamma^(q)_{n l}(t) = dx_n(t) /
/// dDelta_l(q), a 3 x 3 block per node, propagated by (3.47)-(3.49) with the spring
/// derivative (3.32) evaluated on the model's trajectory (the thesis's x-tilde, i.e. the
/// positions along the path; they differ from it by one displacement, which vanishes in the
/// linearisation). Then
///   A = sum over the coming period's displacements of delta^(q)(end)         (3.67)
///   b = sum over past displacements of delta^(q)(end) x_m'(q)                 (3.68)
/// where "end" is the end of the coming period, reached along the free response.
///
/// History window: b sums the displacements of the last `history_periods` control periods
/// (-1: all since construction, the thesis's definition). The recursion's reference is the
/// state at construction, which must be at rest: b does not include the free motion of an
/// initial velocity. This is the validation method, not the real-time one: its cost grows
/// with the history (rho M entries per period of N 3x3 blocks).
class PropagationRecursion {
 public:
  PropagationRecursion(const Model& model, const Data& data, std::vector<int> nodes, int rho, int history_periods = -1);

  /// One control period: rho sub-steps of `data` with tool velocities u (3 x M, m/s),
  /// propagating every coefficient.
  void advance(Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u);

  /// A and b for the coming period from the state `data` (unchanged).
  DeformationJacobian compute(const Data& data) const;

  /// gamma^(q)_{node, tool} now, 3 x 3 (zero if that displacement is outside the window).
  Eigen::Matrix3d gamma(int node, int tool, long q) const;
  long steps() const { return steps_; }

 private:
  struct Entry {
    long q;
    int tool;
    Eigen::Vector3d velocity;           ///< x_m'(q), m/s
    std::vector<Eigen::Matrix3d> cur;   ///< gamma at the current step, per node
    std::vector<Eigen::Matrix3d> prev;  ///< gamma one step earlier
  };
  void propagate(std::vector<Entry>& entries, const Eigen::Matrix3Xd& x) const;
  Entry new_entry(long q, int tool, const Eigen::Vector3d& velocity) const;

  const Model& model_;
  std::vector<int> nodes_;
  int rho_, history_periods_;
  Adjacency adj_;
  std::vector<int> adj_spring_;  ///< spring index of each adjacency entry
  std::vector<Entry> entries_;
  long steps_ = 0;
};

}  // namespace msm
