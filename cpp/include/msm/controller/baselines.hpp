#pragma once
/// @file Baselines from the literature behind the same Controller interface (thesis 2.1.2,
/// 2.5.1, 3.2.4, 4.2.2.1). No public code exists for most of them; each is written from its
/// paper's equations as the thesis summarises them, with every parameter named here.
///
/// Model-free estimators share one structure: a deformation Jacobian estimate J (dim Q x
/// dim M) relating feature displacements ds to tool displacements dq = u T over a period,
/// initialised from small exploratory motions (one period per tool axis at
/// `explore_speed`, then `explore_settle` periods still, so the column is the quasi-static
/// response these methods assume), then updated from each period's (ds, dq); the command is the
/// classical u = -lambda J^+ (x_f - x_f*) (no feed-forward term).
#include <deque>

#include "msm/controller/controller.hpp"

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
  double explore_speed = 0.01;  ///< m/s of each exploratory motion (one period per tool axis)
  int explore_settle = 10;      ///< periods held still after each exploratory motion
  double alpha = 0.1;           ///< Broyden update speed
  int window = 20;              ///< LS / WLS: number of recent (ds, dq) pairs
  double forgetting = 0.9;      ///< WLS: weight of a pair k periods old = forgetting^k
  double confidence = 3e-4;     ///< WLS: a row is updated only if the RMS of its ds over the window exceeds this, m
  double min_motion = 1e-7;     ///< pairs with |dq| below this (m) carry no information and are skipped
  double pinv_damping = 0.0;    ///< damped pseudo-inverse mu
};

class EstimatedJacobianController : public Controller {
 public:
  EstimatedJacobianController(int num_tools, int num_features, EstimatorOptions options);
  std::string name() const override;
  int num_tools() const override { return M_; }
  int num_features() const override { return Q_; }
  void set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) override;
  Eigen::Matrix3Xd update(const Measurement& measurement) override;
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override;
  ControllerDiagnostics diagnostics() const override { return diag_; }
  const Eigen::MatrixXd& jacobian() const { return J_; }

 private:
  void learn(const Eigen::VectorXd& ds, const Eigen::VectorXd& dq);
  Eigen::VectorXd flat_features(const Eigen::Matrix3Xd& x) const;
  Eigen::Matrix3Xd tools_from(const Eigen::VectorXd& v) const;

  int M_, Q_;
  EstimatorOptions o_;
  Eigen::MatrixXd J_;
  Eigen::Matrix3Xd target_;
  bool has_target_ = false, has_prev_ = false;
  Eigen::VectorXd s_prev_, dq_last_;
  int explore_step_ = 0;          ///< periods of exploration done
  Eigen::VectorXd s_explore_;      ///< features at the start of the current exploratory motion
  std::deque<std::pair<Eigen::VectorXd, Eigen::VectorXd>> window_;
  ControllerDiagnostics diag_;
};

/// The PID of Wada et al. 2001 / Shibata & Hirai 2006, (4.8): u = -Gp e + Gd e' + Gi int e,
/// with tool l driven by the error of feature l (needs M = Q), e' by finite difference of
/// the measured error over the period. The thesis's sign convention is kept: Gd multiplies
/// +e', so a positive Gd opposes the error's rate only if chosen negative; we follow the
/// usual damping form u = -(Gp e + Gd e' + Gi int e) and say so in the docs.
struct PidOptions {
  double kp = 0.9, ki = 0.0, kd = 0.0;  ///< 1/s, 1/s^2, dimensionless
  double period = 0.03;
  int dim = 3;
};

class PidController : public Controller {
 public:
  PidController(int num_tools, int num_features, PidOptions options);
  std::string name() const override { return "pid"; }
  int num_tools() const override { return M_; }
  int num_features() const override { return Q_; }
  void set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) override;
  Eigen::Matrix3Xd update(const Measurement& measurement) override;
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>&) override {}

 private:
  int M_, Q_;
  PidOptions o_;
  Eigen::Matrix3Xd target_, integral_, e_prev_;
  bool has_target_ = false, has_prev_ = false;
};

}  // namespace msm
