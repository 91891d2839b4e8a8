#pragma once
/// @file A receding-horizon controller over the model twin (the thesis's next step, 6.2.1.3).
///
/// Every period, from the twin's state, the features over the next H periods are predicted
/// as a linear function of the tools' future velocities u_0 .. u_(H-1) (each held for one
/// period): the twin's step response, recorded by one tangent rollout of H periods
/// (TangentJacobian with snapshots; refreshed every `refresh` periods), gives
///   s(k) ~ s + Jx f(k) + sum_(j<k) Jx P_(k-j) u_j,   P_i = S_i - S_(i-1),
/// with Jx the feature's Jacobian at the twin, S_i the nodes' position sensitivity after i
/// periods of constant u, and f(k) the motion the nodes make with the tools still: with
/// `feedforward` the twin's free response at the refresh (shifted by its age), plus, for the
/// commands sent since the refresh (without feedforward: the last H commands), what their
/// pulse responses have still to do (past H periods, the last pulse response held). With
/// `quasi_static` the step response is the twin's quasi-static one instead (P_i = G T, the
/// PA's A: the nodes follow the tools at once; no rollout, f = 0), and the motion cost is
/// weighted by the tools' energy metric W (tool_energy_metric; over one period with no rate
/// cost the QP is then the PA's energy-weighted law, tested). Then a
/// quadratic program, solved by proxsuite's dense ProxQP (warm-started from the shifted
/// last solution):
///   min sum_k w_k |s(k) - r(k)|^2 + motion_weight sum_k |T u_k|^2 (W: (T u_k)^T W (T u_k))
///           + rate_weight sum_k |T (u_k - u_(k-1))|^2 + slack_weight sum_f ((sigma_f / scale_f)^2 + sigma_f / scale_f)
///   r(k) = s* + exp(-gain k T) (s - s*)  (the exponential of (3.70); s* with reference off),
///   w_k = 1 for k < H, terminal_weight at k = H,
/// subject to, on every tool and period,
///   |u_k,a| <= max_speed / sqrt(dim)                    (hard: the per-tool speed limit)
///   |u_k,a - u_(k-1),a| <= max_acceleration T / sqrt(dim) (hard, when set)
///   the tool in the workspace box                        (soft, slack sigma_workspace)
///   the tools' springs' length <= max_stretch x rest     (soft, linearised, slack sigma_stretch)
///   |reaction at each tool, per axis| <= max_force       (soft, linearised, slack sigma_force)
/// The hard constraints can always hold together (u = the last command decayed to zero is
/// feasible); the soft ones give way through their slack, which is reported (never a
/// silent clip). The first period's velocities are applied.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "msm/controller/controller.hpp"
#include "msm/core/keys.hpp"

namespace msm {

struct MpcOptions {
  int horizon = 10;             ///< H, control periods predicted
  int refresh = 1;              ///< the step response is recomputed every this many periods
  double gain = 0.9;            ///< the reference's exponential rate, 1/s (0: a step to s*)
  bool reference = true;        ///< track the exponential reference (false: s* at every k)
  bool feedforward = false;     ///< predict the twin's free response (the b of (3.69) over H)
  double terminal_weight = 10;  ///< w_H
  /// On |T u_k|^2 (tool displacement per period, mm^2, against the feature error's mm^2):
  /// 0.1 since 2026-12-24 (1e-4 before): the zoo's 67 worlds 55 -> 65 converged with the
  /// quasi-static prediction, Fig. 3.23 at 4.4 cm unchanged (docs/comparison.md).
  double motion_weight = 0.1;
  double rate_weight = 1e-3;    ///< on |T (u_k - u_(k-1))|^2
  double slack_weight = 1e4;    ///< on (sigma / scale)^2 + sigma / scale, scales 1 mm, 1 N, 1 mm
  double max_speed = 0.05;      ///< per tool, m/s (the cell: tools.max_speed)
  double max_acceleration = 0;  ///< per tool, m/s^2 (0: none; the cell: safety.max_acceleration)
  double max_stretch = 0;       ///< spring length / rest length at the tools (0: none)
  double max_force = 0;         ///< |reaction| per axis at each tool, N (0: none)
  /// The tools' box, control frame, 3 x 2 (min, max corners; empty: none).
  Eigen::Matrix<double, 3, Eigen::Dynamic> workspace;
  bool locality = true;  ///< tangent rollout: skip nodes the influence cannot reach (exact)
  /// Predict from the twin's quasi-static response instead of its step response (the cell:
  /// controller.quasi_static): the nodes follow the tools at once, s(k) = s + Jx G sum_(j<k)
  /// u_j T, G of jacobian_quasi_static at the twin's state (the PA's A, refreshed every
  /// `refresh` periods, by the twin's solver); no rollout, no free response (feedforward
  /// must be off), the commands already sent have nothing left to do.
  bool quasi_static = false;
  TableContact table_contact;  ///< quasi_static: the twin's nodes G holds on the table (controller.table_contacts)
  /// quasi_static: the motion cost motion_weight |T u_k|^2 becomes motion_weight (T u_k)^T W
  /// (T u_k), W = tool_energy_metric (controller.energy_weight, as the PA's damped inverse):
  /// of the plans that track alike, the one that strains the object least. 0: W = I.
  double energy_weight = 0;
  int max_iterations = 200;  ///< the QP solver's
  double tolerance = 1e-9;   ///< the QP solver's absolute tolerance (in the QP's scaled units)

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.integer("horizon", &MpcOptions::horizon, 1, 200, "mpc: control periods predicted (H)");
    v.integer("refresh", &MpcOptions::refresh, 1, 100000,
              "mpc: the twin's step response is recomputed every this many periods");
    v.boolean("reference", &MpcOptions::reference,
              "mpc: track the exponential of (3.70) at rate controller.gain (false: the target at every period)");
    v.number("terminal_weight", &MpcOptions::terminal_weight, kPositive, "",
             "mpc: weight of the last period's feature error (the others: 1)");
    v.number("motion_weight", &MpcOptions::motion_weight, kNonNegative, "",
             "mpc: weight of the tools' displacement per period (quasi_static: in the energy metric)");
    v.number("rate_weight", &MpcOptions::rate_weight, kNonNegative, "",
             "mpc: weight of its change from period to period");
    v.number("slack_weight", &MpcOptions::slack_weight, kPositive, "",
             "mpc: weight of a soft constraint's violation (per mm, N, mm)");
    v.number("max_stretch", &MpcOptions::max_stretch, kNonNegative, "",
             "mpc: bound on the tools' springs' length / rest length (soft; 0: safety.stretch_soft, "
             "when that is set)");
    v.number("max_force", &MpcOptions::max_force, kNonNegative, "N",
             "mpc: bound on each axis of the twin's reaction at each tool (soft; 0: safety.force_soft, "
             "when that is set)");
    v.integer("max_iterations", &MpcOptions::max_iterations, 1, 100000, "mpc: the QP solver's iteration limit");
    v.number("tolerance", &MpcOptions::tolerance, kPositive, "",
             "mpc: the QP solver's absolute tolerance (mm-scaled units)");
  }
};

class MpcController : public Controller {
 public:
  /// `model`: the twin's model (tools as its manipulated nodes); `feature`: what is servoed;
  /// `clock`: the period and its model steps. Options are validated here (errors name the
  /// controller.mpc_* key).
  MpcController(std::shared_ptr<const Model> model, std::shared_ptr<const Feature> feature, const ControlClock& clock,
                MpcOptions options = {});
  ~MpcController() override;

  std::string name() const override { return "mpc"; }
  int num_tools() const override;
  int dimension() const override;
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override;
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override;
  ControllerDiagnostics diagnostics() const override;
  const MpcOptions& options() const { return options_; }
  /// The last QP's report.
  const QpReport& report() const { return report_; }
  /// The last solution: H periods of tool velocities, (dim M) x H, m/s.
  const Eigen::MatrixXd& plan() const { return plan_; }
  /// The last prediction of the feature under the plan, dimension() x H (s(1) .. s(H)).
  const Eigen::MatrixXd& predicted() const { return predicted_; }
  /// The last period's QP as solved: min 1/2 z^T H z + g^T z, l <= C z <= u, lbox <= z <=
  /// ubox, z = (tool displacements per period in mm, H periods; the slacks). For comparing
  /// solvers on the controller's own problems (bench/bench_qp_solvers.py).
  struct Problem {
    Eigen::MatrixXd H, C;
    Eigen::VectorXd g, l, u, lbox, ubox;
  };
  const Problem& last_problem() const { return problem_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  MpcOptions options_;
  QpReport report_;
  Eigen::MatrixXd plan_, predicted_;
  Problem problem_;
};

/// Checks MpcOptions; errors name the config key (controller.mpc_*).
void validate(const MpcOptions& options);

}  // namespace msm
