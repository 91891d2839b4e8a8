#pragma once
/// @file The controller interface shared by the proposed approach, the baselines and the
/// shape controllers, and the proposed approach (PA) itself, (3.70).
#include <Eigen/Core>
#include <array>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "msm/core/keys.hpp"
#include "msm/features/feature.hpp"
#include "msm/jacobian/deformation_jacobian.hpp"
#include "msm/model/twin.hpp"

namespace msm {

/// One period's QP, reported (ControllerDiagnostics::qp; the receding-horizon controller, msm/controller/mpc.hpp).
struct QpReport {
  /// solved | max_iter | primal_infeasible | closest_feasible | dual_infeasible | not_run
  int status = -1;
  int iterations = 0;
  int active = 0;             ///< inequality constraints with a non-zero multiplier
  double solve_time_s = 0;    ///< the solver's, s (the prediction not included)
  double predict_time_s = 0;  ///< building the prediction and the QP, s
  /// The soft constraints' slack: stretch (m), force (N), workspace (m); 0 when they hold.
  std::array<double, 3> slack{0, 0, 0};
  double predicted_error = 0;  ///< |s(H) - s*| the QP's solution predicts (feature units)
};
/// The names of QpReport::status values, in order.
const char* qp_status_name(int status);
constexpr const char* kQpSlackNames = "stretch,force,workspace";

/// Per-period diagnostics of a controller (NaN / -1 when not applicable).
struct ControllerDiagnostics {
  int rank = -1;                                                ///< rank of A_s
  double sigma_min = std::numeric_limits<double>::quiet_NaN();  ///< smallest singular value of A_s
  double condition = std::numeric_limits<double>::quiet_NaN();  ///< condition number of A_s
  double gain = std::numeric_limits<double>::quiet_NaN();       ///< the PA's lambda this period, 1/s
  bool gain_held = false;      ///< the PA's gain guard held lambda at controller.gain where its schedule rose
  Eigen::MatrixXd A_pinv;      ///< the (damped) pseudo-inverse used, (dim M) x (dim s); empty if none
  std::optional<QpReport> qp;  ///< a controller that solves a QP every period: its report
};

/// A controller turns the measured feature s into tool velocities, one period at a time:
///   u = update(s, s_star, twin, t) -> 3 x M tool velocities (m/s) for the coming period
///   applied(u_sent)                -> what the robots really received (after the safety
///                                     filter; zero on a hold), once every period
/// It reads the model twin (const) and never the object's state. s and s_star have
/// dimension() values (for feature points: dim per point, stacked).
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  virtual int num_tools() const = 0;
  /// Size of s.
  virtual int dimension() const = 0;
  virtual Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s,
                                  const Eigen::Ref<const Eigen::VectorXd>& s_star, const ModelTwin& twin, double t) = 0;
  virtual void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& /*u*/) {}
  virtual ControllerDiagnostics diagnostics() const { return {}; }
};

/// The gain of (3.70) scheduled on the error, as ViSP's vpAdaptiveGain: lambda(e) = far +
/// (near - far) exp(-|e|_inf / scale), `far` away from the target rising to `near` at it, so
/// that the last millimetres, where a constant gain's command fades with the error, take as
/// long as the first ones. near <= far: the constant `far`.
double scheduled_gain(double far, double near, double scale, const Eigen::Ref<const Eigen::VectorXd>& e);

struct PAOptions {
  double gain = 0.9;          ///< lambda of (3.70), 1/s (far from the target, with gain_near)
  double gain_near = 0.0;     ///< lambda at zero error, 1/s (scheduled_gain; 0: the constant gain)
  double gain_scale = 0.006;  ///< the error |e|_inf at which the gain's rise has fallen to 1/e, m
  /// gain_near is trusted while none of the last gain_trust_periods periods' feature motion
  /// missed the motion the A predicted for the command applied by more than gain_trust_ratio
  /// times the run's median miss (GainGuard); else the gain is `gain` (0 periods: always trusted).
  int gain_trust_periods = 10;
  double gain_trust_ratio = 2.0;   ///< see gain_trust_periods
  bool feedforward = true;         ///< include -A^+ b (off: the ablation of Fig. 3.24)
  double pinv_damping = 0.0;       ///< mu of the damped pseudo-inverse A^T (A A^T + mu^2 I)^-1 (0: Moore-Penrose)
  double pinv_rel_tol = 1e-6;      ///< singular values below rel_tol * sigma_max are dropped (mu = 0)
  bool locality = true;            ///< tangent Jacobian: skip nodes the influence cannot reach (exact)
  int threads = 1;                 ///< tangent Jacobian: threads over the columns
  double fd_velocity = 1e-5;       ///< finite_difference: tool-velocity perturbation, m/s
  bool finite_difference = false;  ///< A and b by finite differences of the model (ablation "pa_fd")
  /// A and b predict over this many control periods (rho x prediction_periods model steps)
  /// while the command is still recomputed every period. 1 is the thesis's (3.70); more is
  /// our extension for tools far from the features, where the one-period response is too
  /// small to invert (docs/comparison.md).
  int prediction_periods = 1;
  /// A is the twin's quasi-static response (jacobian_quasi_static: the limit of
  /// prediction_periods -> infinity, one sparse factorisation) instead of its response over
  /// the prediction; b stays the free response over the prediction. Our extension for
  /// objects that carry motion across themselves within a period while the MSM diffuses it
  /// (docs/comparison.md, the FEM hemisphere).
  bool quasi_static = false;
  /// With quasi_static: the quasi-static A is recomputed every this many updates and reused
  /// in between (1: every period; its factorisation costs about 16 tangent periods on the
  /// 1542-node block, docs/benchmarks.md).
  int quasi_static_refresh = 1;
  /// With quasi_static: the twin's solver answers the A to first order about its last
  /// factorised state while that state's solution leaves a relative residual of at most this
  /// on the current one (QuasiStaticOptions::linearisation_tolerance; 0: exact every time).
  double quasi_static_tolerance = QuasiStaticOptions{}.linearisation_tolerance;
  /// With quasi_static: which twin nodes the A holds on the table (TableContact::touching(),
  /// the default, or bearing(): a third of the factorisations in examples/default.yaml, one
  /// world of the zoo lost, docs/comparison.md).
  TableContact table_contact;
  /// With quasi_static and pinv_damping > 0: the damped inverse's regulariser mu^2 W with
  /// W = I + energy_weight S / (tr S / 3M), S the twin's tool stiffness (QuasiStaticSolver::
  /// tool_stiffness): among the commands that move the features alike, the one that stores
  /// the least elastic energy in the object (0: W = I, the plain damped inverse).
  double energy_weight = 0.0;

  /// The law that won the robustness zoo (docs/comparison.md), the cell's default
  /// (CellConfig::defaults()): the quasi-static A, recomputed every 2nd period, a damped
  /// inverse (mu = 0.05) weighted by the energy each command stores in the twin (5), no
  /// feed-forward term, the gain rising to 6/s near the target while the features move as
  /// the A predicts. The struct's own defaults are the thesis's law (3.70).
  static PAOptions robust() {
    PAOptions o;
    o.gain_near = 6.0;
    o.feedforward = false;
    o.quasi_static = true;
    o.quasi_static_refresh = 2;
    o.pinv_damping = 0.05;
    o.energy_weight = 5.0;
    return o;
  }

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("gain", &PAOptions::gain, kPositive, "1/s", "lambda of (3.70) (and of the estimators)");
    v.number("gain_near", &PAOptions::gain_near, kNonNegative, "1/s",
             "lambda at zero error: the gain rises from controller.gain far from the target to this at it, "
             "gain + (gain_near - gain) exp(-|e|_inf / gain_scale) (ViSP's vpAdaptiveGain; at most gain: "
             "constant); pa");
    v.number("gain_scale", &PAOptions::gain_scale, kPositive, "m",
             "gain_near: the feature error |e|_inf at which the gain's rise has fallen to 1/e");
    v.integer("gain_trust_periods", &PAOptions::gain_trust_periods, 0, 1000,
              "gain_near: the rise holds only while none of this many last periods' measured feature motion "
              "missed the A's prediction for the command applied by more than gain_trust_ratio x the run's "
              "median miss (else: the constant gain; 0: always)");
    v.number("gain_trust_ratio", &PAOptions::gain_trust_ratio, {1, kInf, false}, "", "see gain_trust_periods");
    v.boolean("feedforward", &PAOptions::feedforward, "include -A^+ b (pa_no_b: always off)");
    v.number("pinv_damping", &PAOptions::pinv_damping, kNonNegative, "",
             "mu of the damped pseudo-inverse (0: Moore-Penrose)");
    v.integer("prediction_periods", &PAOptions::prediction_periods, 1, 1000,
              "A and b predict over this many periods (1: the thesis's (3.70))");
    v.boolean("quasi_static", &PAOptions::quasi_static,
              "A = the twin's quasi-static response (the limit of prediction_periods -> inf); mpc: its "
              "prediction, instead of the step response");
    v.integer("quasi_static_refresh", &PAOptions::quasi_static_refresh, 1, 100000,
              "quasi_static: recompute A every this many periods (1: every period)");
    v.number("quasi_static_tolerance", &PAOptions::quasi_static_tolerance, {0, 1, false}, "",
             "quasi_static: the A to first order between factorisations while the last solution's relative "
             "residual is at most this (0: exact every time; docs/benchmarks.md)");
    v.custom("table_contacts", "string", "", "touching | bearing",
             "quasi_static: the twin's nodes its A holds on the table: touching it (the default), or "
             "within 0.5 mm and pressed by 3 times their weight (faster, docs/comparison.md)");
    v.number("energy_weight", &PAOptions::energy_weight, kNonNegative, "",
             "quasi_static, pinv_damping > 0: the damped inverse's regulariser mu^2 (I + energy_weight S / (tr S / "
             "3M)), S the twin's tool stiffness: the command that strains the object least (0: mu^2 I); "
             "mpc: the same metric on its motion cost");
    v.boolean("locality", &PAOptions::locality, "tangent Jacobian: skip nodes the influence cannot reach (exact)");
    v.integer("threads", &PAOptions::threads, 1, 64, "tangent Jacobian threads");
  }
};

/// The PA's scheduled gain and what keeps it honest. Near the target a higher gain ends the
/// slow tail of a constant one, but it also turns measurement noise and model error into
/// faster tool motion, which can ring an undamped object: so the rise is granted only while
/// the features moved as the A said. Each period's miss is |ds - A u T|_inf, ds the measured
/// feature motion since the last update and A u T the motion the A predicted for the
/// commands applied since (after the safety filter); the rise holds while none of the last
/// `trust_periods` misses exceeds `trust_ratio` times the median miss of the run so far (of
/// its last 1024 periods), the median standing for the noise and model error the run lives
/// with. Before `trust_periods` misses are known, and when one exceeds it: the far gain.
class GainGuard {
 public:
  explicit GainGuard(const PAOptions& options, double period);
  /// The gain for the feature s with error e (s - s*), the A of this update given.
  double gain(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& e);
  /// A command applied for one period through the feature Jacobian A (dim s x dim M).
  void applied(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& v);
  /// Misses recorded so far (the last 1024).
  const std::deque<double>& misses() const { return misses_; }
  /// The last gain() was the far gain where the schedule would have risen above it: fewer
  /// than trust_periods misses known yet, or one of the last of them above the bound.
  bool held() const { return held_; }

 private:
  double far_, near_, scale_, ratio_, period_;
  int periods_;
  Eigen::VectorXd last_s_, predicted_;  ///< s at the last update; the A's motion since
  std::deque<double> misses_;
  bool held_ = false;
};

/// The proposed approach (3.70) on a feature s (5.10): u = -lambda A_s^+ (s - s*) - A_s^+ b_s,
/// with A_s = (ds/dx) A and b_s = (ds/dx) b, A and b of the twin's MSM over the coming period
/// (tangent rollout; the clock gives the steps). For feature points ds/dx = I and this is
/// (3.70) itself.
class ProposedController : public Controller {
 public:
  /// `model`: the twin's model (tools as its manipulated nodes); `feature`: what is servoed.
  /// When the twin's model is replaced (ModelTwin::set_model: the online identification),
  /// update() follows it.
  ProposedController(std::shared_ptr<const Model> model, std::shared_ptr<const Feature> feature,
                     const ControlClock& clock, PAOptions options = {});

  std::string name() const override {
    const std::string qs = options_.quasi_static ? "_qs" : "";
    return options_.finite_difference ? "pa_fd" + qs : options_.feedforward ? "pa" + qs : "pa" + qs + "_no_b";
  }
  int num_tools() const override { return model_->num_manipulated(); }
  int dimension() const override { return feature_->dimension(); }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override;
  ControllerDiagnostics diagnostics() const override { return diag_; }
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override;
  const PAOptions& options() const { return options_; }
  /// A_s and b_s of the last update.
  const DeformationJacobian& feature_jacobian() const { return Js_; }

 private:
  std::shared_ptr<const Model> model_;
  std::shared_ptr<const Feature> feature_;
  PAOptions options_;
  std::optional<TangentJacobian> jacobian_;  ///< rebuilt when the twin's model changes
  DeformationJacobian Js_;
  ControllerDiagnostics diag_;
  Eigen::MatrixXd quasi_static_A_;  ///< the last quasi-static A (feature points' rows)
  Eigen::MatrixXd tool_weight_;     ///< energy_weight > 0: the damped inverse's weight W, with the A
  int quasi_static_age_ = -1;       ///< updates since it was computed (-1: never)
  GainGuard gain_;                  ///< the gain of (3.70), scheduled and guarded
};

/// The tools' energy metric W = I + energy_weight S / (tr S / 3M) (dim M square, the model's
/// dim coordinates of each tool), S the twin's tool stiffness at its state and the table
/// contacts `on_plane` (QuasiStaticSolver::tool_stiffness, by the twin's solver): u^T W u is
/// |u|^2 plus energy_weight times the elastic energy u stores, in units of the mean tool
/// stiffness. The PA's damped inverse is regularised by mu^2 W, the MPC's motion cost
/// weighted by it. I where S has no stiffness. `who` names the caller in errors.
Eigen::MatrixXd tool_energy_metric(const ModelTwin& twin, const std::vector<unsigned char>& on_plane,
                                   double energy_weight, const char* who);

/// Jacobian options of the PA's prediction: clock.model_steps() x prediction_periods steps.
JacobianOptions prediction_options(const PAOptions& options, const ControlClock& clock);

/// (Damped) pseudo-inverse of A by SVD: sigma / (sigma^2 + mu^2) on each singular value,
/// singular values below rel_tol * sigma_max treated as zero when mu == 0.
Eigen::MatrixXd pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& A, double mu = 0.0, double rel_tol = 1e-6);

/// The weighted damped inverse (A^T A + mu^2 W)^-1 A^T, W symmetric positive definite (its
/// size A's columns): the minimiser of |A u - r|^2 + mu^2 u^T W u is this times r.
Eigen::MatrixXd weighted_damped_inverse(const Eigen::Ref<const Eigen::MatrixXd>& A, double mu,
                                        const Eigen::Ref<const Eigen::MatrixXd>& W);

/// Smallest eigenvalue of the symmetric part of A_true A^+: the sufficient stability
/// condition (3.72) holds when it is > 0 (A^+ A_true for an under-actuated system).
double stability_margin(const Eigen::Ref<const Eigen::MatrixXd>& A_true,
                        const Eigen::Ref<const Eigen::MatrixXd>& A_pinv);

}  // namespace msm
