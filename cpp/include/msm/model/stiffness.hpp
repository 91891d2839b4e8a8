#pragma once
/// @file The stiffness matrix of the mass-spring model: the Hessian of its elastic energy.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <limits>
#include <memory>
#include <vector>

#include "msm/model/model.hpp"

namespace msm {

/// K = d^2 E / dx^2 (3N x 3N, N/m, node-major: row 3 n + axis) of elastic_energy() at
/// positions x (3 x N): each spring (i, j) of mean stiffness k adds H = k (a I + b d d^T)
/// (d = x_j - x_i, a and b of (3.32)) to the blocks ii and jj and -H to ij and ji, so that
/// K = -df/dx for isotropic springs. With `psd`, a compressed spring's a is taken as 0 (its
/// axial part only), which makes K positive semi-definite at any state. Damping is not in K.
Eigen::SparseMatrix<double> stiffness_matrix(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                             bool psd = false);

/// The 3 x 3 block H of spring s at positions x (N/m): its contribution to K's blocks ii and
/// jj (and -H to ij, ji). `psd`: a compressed spring's lateral term left out. The one copy
/// of the formula, used by stiffness_matrix() and QuasiStaticSolver's assembly.
Eigen::Matrix3d spring_stiffness_block(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x, int s,
                                       bool psd);

/// The model's quasi-static response to displacing some nodes: with the `driven` nodes moved
/// by dx_d and every other non-free node (tools, fixed) still, the free nodes at the minimum
/// of the elastic energy move by dx_f = G dx_d with
///   K_ff G = -K_fd,   and the driven nodes then feel the force -S dx_d, S = K_dd + K_df G,
/// K the stiffness_matrix at x (3 rows and columns per node; positive semi-definite with
/// `psd`, the default, which keeps the response bounded at any state; without it, the
/// exact linearisation, which needs K_ff positive definite: a stable equilibrium). A
/// free node flagged `on_plane` (a table contact) keeps its z (its z row of G is 0) and
/// slides freely along the plane: the static limit of the twin's table, whose friction is
/// viscous (it slows sliding, it holds no force). A tiny diagonal, 1e-9 of K's largest,
/// keeps a part that no held node reaches (or a 2-D model's z) where it is.
///
/// G is also the limit of the deformation Jacobian A over a long prediction: with the tools
/// moving at constant velocities u, the damped model's free nodes settle to velocities G u
/// (every force that depends on velocity is then constant and drops out of K v = 0).
struct QuasiStaticResponse {
  std::vector<int> free_nodes;  ///< the free nodes (free kind, not driven), the row blocks of G
  std::vector<int> free_index;  ///< node -> its index in free_nodes, -1 for a driven or held node
  Eigen::MatrixXd influence;    ///< G, 3F x 3D (dimensionless)
  Eigen::MatrixXd schur;        ///< S, 3D x 3D, N/m
};

/// `driven`: distinct nodes of any kind; `on_plane`: empty or one flag per node. `who` names
/// the caller in errors (a config key). Throws std::invalid_argument for bad nodes and
/// std::runtime_error when K_ff cannot be factorised or G is not finite.
/// One-shot: a QuasiStaticSolver of its own (see there).
QuasiStaticResponse quasi_static_response(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                          const std::vector<int>& driven,
                                          const std::vector<unsigned char>& on_plane = {},
                                          const char* who = "quasi_static_response", bool psd = true);

/// Which free nodes the quasi-static response holds on the model's table (its `on_plane`):
/// the free nodes within `band` above the table (0: touching it, within 1e-9 m) whose spring
/// forces and weight at x press them into the table by at least `load` times their weight
/// (-inf: no load asked). touching() is the default. The twin's bottom hovers: the projection
/// on noisy markers lifts it by tenths of a millimetre and gravity puts it back within the
/// period, so the nodes touching the table changed by up to 200 from one period to the next
/// in examples/default.yaml, and the A with them (a factorisation every period).
/// bearing() counts the hovering nodes that carry load and frees those the tools peel off
/// the table (their springs pull them up by more than their weight): a third of the
/// factorisations there, and the zoo's trade-off in docs/comparison.md (2026-12-24).
struct TableContact {
  double band = 0;                                         ///< m above the table
  double load = -std::numeric_limits<double>::infinity();  ///< times the node's weight
  static TableContact touching() { return {}; }
  static TableContact bearing() { return {5e-4, 3.0}; }
};

/// One flag per node at positions x (empty without a table): the free nodes that bear on the
/// table by `rule`, the nodes whose z jacobian_quasi_static() holds.
std::vector<unsigned char> resting_on_table(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                            const TableContact& rule = {});

/// How QuasiStaticSolver factorises K_ff.
enum class QuasiStaticBackend {
  kCholmod,    ///< CHOLMOD's supernodal Cholesky (SuiteSparse), fill-reducing ordering, symbolic analysis kept
  kEigenLDLT,  ///< Eigen's SimplicialLDLT, analysed and factorised at every call (the reference path)
};

struct QuasiStaticOptions {
  /// kCholmod where msm was built with SuiteSparse (msm::core's MSM_HAVE_CHOLMOD), else kEigenLDLT.
  QuasiStaticBackend backend = default_backend();
  /// Between factorisations, a new state's system is solved by conjugate gradients on its
  /// own K_ff preconditioned by the last factor, warm-started from the last solution; when
  /// they have not converged within this many iterations, K_ff is factorised anew (0: factorise
  /// at every new state).
  int max_cg_iterations = 8;
  /// CG stops when every column's residual is below this fraction of its right-hand side.
  double cg_tolerance = 1e-6;
  /// tool_influence between factorisations: the rows of G to first order in the change of
  /// K_ff and K_ft since the last factorised state, G ~ -(E^T X0 + Y0^T (F - K X0)) with X0 =
  /// K0^-1 F0 and Y0 = K0^-1 E (no solve: two sparse products), while the last solution's
  /// relative residual on the new state, |F - K X0| / |F|, is at most this (the error is of
  /// its square: at 10 %, G within 2 % of the exact one along a 2 cm/s pull, tested). On the
  /// robustness zoo 5 % and 10 % gave the same worlds, 20 % one more (84 of 86) at half the
  /// factorisations of 10 % at 7710 nodes, 30 % one fewer (docs/benchmarks.md, 2026-12-25);
  /// above it, a new factorisation (0: exact every call, by CG or a factor). Nodes that came onto
  /// or left the plane since then are part of that change: X0 and Y0 are first set on the
  /// new pins (a pinned coordinate's equation solved exactly), the rest is in the residual.
  double linearisation_tolerance = 0.20;
  /// A tiny diagonal, this fraction of K's largest, keeps a part that no held node reaches.
  double regularisation = 1e-9;
  static QuasiStaticBackend default_backend();
};

/// Counts since construction (what the benchmark and the tests read).
struct QuasiStaticStats {
  long analyses = 0;        ///< symbolic analyses (pattern and ordering): once per mesh and held set
  long factorisations = 0;  ///< numeric factorisations
  long solves = 0;          ///< calls that solved a system (direct or CG)
  long cg_solves = 0;       ///< of which by factor-preconditioned CG, without a new factorisation
  long cg_iterations = 0;   ///< CG iterations in all
  long linearised = 0;      ///< tool_influence calls answered to first order, without a solve
};

/// The one owner of the model's quasi-static response (issue "Robust by default, in real
/// time"): K_ff of every free coordinate of the model (the free nodes; tools and fixed nodes
/// held), assembled into a pattern analysed once per mesh, factorised by CHOLMOD, refreshed
/// between factorisations by factor-preconditioned CG. Nodes flagged on the plane keep their
/// z: their z rows and columns are replaced by the diagonal in place (the pattern does not
/// change). Free nodes that are driven are constrained through their reaction forces (one
/// solve per driven coordinate), so that the same factor serves the controller's A (the tools
/// driven) and the twin's projection on the markers (marker nodes driven). The results are
/// those of quasi_static_response's definition to the CG tolerance; a stale factor only
/// slows CG, it never changes a result. Not thread-safe; a model of another mesh or other
/// held nodes is analysed anew.
class QuasiStaticSolver {
 public:
  explicit QuasiStaticSolver(QuasiStaticOptions options = {});
  ~QuasiStaticSolver();
  QuasiStaticSolver(QuasiStaticSolver&&) noexcept;
  QuasiStaticSolver& operator=(QuasiStaticSolver&&) noexcept;

  /// dx_nodes = G dx_tools for the rows of `nodes` (3 per node, x y z) and the model's tools
  /// (3 columns per tool, model.manipulated() order): (3 |nodes|) x (3 M). A node that is a
  /// tool moves with it, a fixed one not at all. Solves with min(3 |free nodes asked|, 3 M)
  /// right-hand sides (the adjoint when fewer rows are asked than tools drive).
  Eigen::MatrixXd tool_influence(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                 const std::vector<int>& nodes, const std::vector<unsigned char>& on_plane = {},
                                 const char* who = "quasi_static", bool psd = true);

  /// S of the model's tools (3 M x 3 M, N/m, model.manipulated() order, symmetric): the force
  /// the tools feel for a displacement of the tools, every free node at the energy's minimum,
  ///   S = K_tt - K_tf K_ff^-1 K_ft     (the Schur complement of response() for the tools),
  /// so that u^T S u / 2 is the elastic energy a tool displacement u stores. On the state and
  /// the pins tool_influence() was last called with, its last solution X0 = K_ff^-1 K_ft serves
  /// (to second order, K_tf K^-1 K_ft ~ 2 K_tf X0 - X0^T K X0, while tool_influence's residual
  /// bound holds), else a solve. Same arguments as tool_influence().
  Eigen::MatrixXd tool_stiffness(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                 const std::vector<unsigned char>& on_plane = {}, const char* who = "quasi_static",
                                 bool psd = true);

  /// The whole response of quasi_static_response() (G for every free node, S).
  QuasiStaticResponse response(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                               const std::vector<int>& driven, const std::vector<unsigned char>& on_plane = {},
                               const char* who = "quasi_static_response", bool psd = true);

  const QuasiStaticOptions& options() const { return options_; }
  /// The first order's residual bound from now on (QuasiStaticOptions::linearisation_tolerance,
  /// in [0, 1]; the PA's controller.quasi_static_tolerance).
  void set_linearisation_tolerance(double tolerance);
  const QuasiStaticStats& stats() const { return stats_; }

  struct Impl;  ///< the pattern, the values and the factor (stiffness.cpp)

 private:
  /// tool_influence's rows `rows` to first order about the last linearisation point, into
  /// Gf; false when it has none for them or the residual is beyond its tolerance.
  bool first_order(const Eigen::MatrixXd& Kft, const std::vector<int>& rows, Eigen::MatrixXd& Gf);

  QuasiStaticOptions options_;
  QuasiStaticStats stats_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace msm
