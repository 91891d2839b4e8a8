#pragma once
/// @file Baselines from the literature behind the same Controller interface (thesis 2.1.2,
/// 2.5.1, 3.2.4, 4.2.2.1). No public code exists for most of them; each is written from its
/// paper's equations as the thesis summarises them, with every parameter named here.
///
/// Model-free estimators share one structure: a deformation Jacobian estimate J (dim Q x
/// dim M) relating feature displacements ds to tool displacements dq = u T over a period,
/// initialised from small exploratory motions (each tool axis in turn moves at
/// `explore_speed` for `explore_periods` periods between still blocks of `explore_settle`
/// periods, so the column is the quasi-static response these methods assume, from a
/// displacement well above the measurement noise, averaged over half of each still block),
/// then updated from each period's (ds, dq); the command is the
/// classical u = -lambda J^+ (x_f - x_f*) (no feed-forward term).
#include <deque>

#include "msm/controller/controller.hpp"
#include "msm/core/keys.hpp"

namespace msm {

enum class EstimatorKind {
  kBroyden,  ///< Navarro-Alarcon et al. 2013: J += alpha (ds - J dq) dq^T / (dq^T dq)
  kLocalLS,  ///< Zhu et al. 2018: J = argmin sum_window |ds_k - J dq_k|^2 (local deformation model)
  kWLS,      ///< Lagneau et al. 2020: weighted LS over the window, a row updated only when confident
};

struct EstimatorOptions {
  EstimatorKind kind = EstimatorKind::kBroyden;
  int dim = 3;                  ///< coordinates per point (2 for planar objects)
  double gain = 0.9;            ///< lambda, 1/s
  double period = 0.03;         ///< control period T, s
  double explore_speed = 0.02;  ///< m/s of each exploratory motion
  int explore_periods = 8;      ///< periods each exploratory motion lasts (default: 4.8 mm of motion)
  int explore_settle = 10;      ///< periods held still before and after each exploratory motion (>= 1)
  double alpha = 0.1;           ///< Broyden update speed
  int window = 20;              ///< LS / WLS: number of recent (ds, dq) pairs
  /// Periods h each (ds, dq) pair spans: ds = s_k - s_{k-h}, dq = q_k - q_{k-h}, one pair
  /// per period. 1 is the per-period difference of Broyden's update; a longer span lets a
  /// quasi-static fit see the settled response of a damped object instead of its lagged
  /// first period. 0: the method's default (broyden 1, local_ls and wls 10).
  int horizon = 0;
  /// LS / WLS: the fit updates J only along tool-motion directions whose excitation (an
  /// eigenvalue of D W D^T) exceeds this fraction of the largest; elsewhere J is kept.
  double excitation = 1e-2;
  double forgetting = 0.9;  ///< WLS: weight of a pair k periods old = forgetting^k
  /// WLS: a row is updated only if the RMS of its ds over the window exceeds this, m. The
  /// default is three standard deviations of the difference of two measurements with the
  /// thesis's 0.4 mm uniform noise (sqrt(2) x 0.4 / sqrt(3) = 0.33 mm), so noise alone does
  /// not pass.
  double confidence = 1e-3;
  /// Pairs whose tool motion |dq| is below this (m) carry no information and are skipped.
  /// 0: the method's default: broyden 1e-7 (every motion, as Navarro-Alarcon's update),
  /// local_ls and wls 1 mm over their horizon (about 3x the noise of a difference of two
  /// 0.4 mm measurements, divided by a typical |J| of 1): near convergence the tools barely
  /// move and a fit to such pairs learns the noise.
  double min_motion = 0.0;
  double pinv_damping = 0.0;  ///< damped pseudo-inverse mu

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("alpha", &EstimatorOptions::alpha, {0, 1, true}, "", "broyden: update speed");
    v.integer("window", &EstimatorOptions::window, 1, 100000, "local_ls, wls: pairs in the fit");
    v.integer("horizon", &EstimatorOptions::horizon, 0, 100000,
              "periods each (ds, dq) pair spans (0: the method's default)");
    v.number("min_motion", &EstimatorOptions::min_motion, kNonNegative, "m",
             "pairs with less tool motion are skipped (0: the method's default)");
    v.number("excitation", &EstimatorOptions::excitation, {0, 1, true}, "",
             "local_ls, wls: fit only along directions excited above this fraction");
    v.number("forgetting", &EstimatorOptions::forgetting, {0, 1, true}, "",
             "wls: weight of a pair k periods old = forgetting^k");
    v.number("confidence", &EstimatorOptions::confidence, kNonNegative, "m",
             "wls: a row is updated only above this RMS of ds");
    v.number("explore_speed", &EstimatorOptions::explore_speed, kPositive, "m/s",
             "estimators: speed of the exploratory motions");
    v.integer("explore_periods", &EstimatorOptions::explore_periods, 1, 100000,
              "estimators: periods of each exploratory motion");
    v.integer("explore_settle", &EstimatorOptions::explore_settle, 1, 100000,
              "estimators: still periods around each exploratory motion");
  }
};

class EstimatedJacobianController : public Controller {
 public:
  EstimatedJacobianController(int num_tools, int num_features, EstimatorOptions options);
  std::string name() const override;
  int num_tools() const override { return M_; }
  int dimension() const override { return o_.dim * Q_; }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override;
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override;
  ControllerDiagnostics diagnostics() const override { return diag_; }
  const Eigen::MatrixXd& jacobian() const { return J_; }
  /// Periods of the initial exploration: dim M axes x (explore_settle + explore_periods),
  /// then a last explore_settle still periods.
  int exploration_periods() const { return o_.dim * M_ * (o_.explore_periods + o_.explore_settle) + o_.explore_settle; }

 private:
  void learn(const Eigen::VectorXd& ds, const Eigen::VectorXd& dq);
  Eigen::Matrix3Xd tools_from(const Eigen::VectorXd& v) const;

  int M_, Q_;
  EstimatorOptions o_;
  Eigen::MatrixXd J_;
  Eigen::VectorXd q_;  ///< tool displacement accumulated since the start, dim M
  std::deque<std::pair<Eigen::VectorXd, Eigen::VectorXd>> history_;  ///< last horizon + 1 (s, q) samples
  int explore_step_ = 0;                                             ///< periods of exploration done
  Eigen::VectorXd s_explore_;                                        ///< mean features of the last still block
  Eigen::VectorXd s_explore_sum_;  ///< running sum over the current still block's second half
  std::deque<std::pair<Eigen::VectorXd, Eigen::VectorXd>> window_;
  ControllerDiagnostics diag_;
};

/// The PID of Wada et al. 2001 / Shibata & Hirai 2006, (4.8): u = -Gp e + Gd e' + Gi int e,
/// with tool l driven by the error of feature point l (needs M = Q), e' by finite difference of
/// the measured error over the period. The thesis's sign convention is kept: Gd multiplies
/// +e', so a positive Gd opposes the error's rate only if chosen negative; we follow the
/// usual damping form u = -(Gp e + Gd e' + Gi int e) and say so in the docs.
struct PidOptions {
  double kp = 0.9, ki = 0.0, kd = 0.0;  ///< 1/s, 1/s^2, dimensionless
  double period = 0.03;
  int dim = 3;

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("kp", &PidOptions::kp, kNonNegative, "1/s", "pid, nearest_p");
    v.number("ki", &PidOptions::ki, kNonNegative, "1/s^2", "pid");
    v.number("kd", &PidOptions::kd, kNonNegative, "", "pid");
  }
};

class PidController : public Controller {
 public:
  /// `feature_of_tool`: the feature point whose error drives each tool (M entries); empty:
  /// tool l by feature l (needs M = Q).
  PidController(int num_tools, int num_features, PidOptions options, std::vector<int> feature_of_tool = {});
  std::string name() const override { return name_; }
  int num_tools() const override { return M_; }
  int dimension() const override { return o_.dim * Q_; }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override;
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>&) override {}

 private:
  int M_, Q_;
  PidOptions o_;
  std::vector<int> feature_of_tool_;
  std::string name_;
  Eigen::Matrix3Xd integral_, e_prev_;
  bool has_prev_ = false;
};

/// For each tool, the feature point nearest to it (3 x M tool points, 3 x Q feature points):
/// the naive law's assignment ("nearest_p": each tool moves along its nearest feature's error).
std::vector<int> nearest_features(const Eigen::Matrix3Xd& tools, const Eigen::Matrix3Xd& features);

}  // namespace msm
