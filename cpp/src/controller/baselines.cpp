#include "msm/controller/baselines.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "msm/core/check.hpp"

namespace msm {

EstimatedJacobianController::EstimatedJacobianController(int num_tools, int num_features, EstimatorOptions options)
    : M_(num_tools), Q_(num_features), o_(options) {
  MSM_CHECK_ARG(M_ >= 1 && Q_ >= 1, "estimator: needs tools and features, got M = ", M_, ", Q = ", Q_);
  MSM_CHECK_ARG(o_.dim == 2 || o_.dim == 3, "estimator: dim must be 2 or 3, got ", o_.dim);
  MSM_CHECK_ARG(o_.gain > 0, "controller.gain must be > 0, got ", o_.gain);
  MSM_CHECK_ARG(o_.period > 0, "estimator: period must be > 0 s");
  MSM_CHECK_ARG(o_.explore_speed > 0, "controller.explore_speed must be > 0 m/s, got ", o_.explore_speed);
  MSM_CHECK_ARG(o_.explore_settle >= 0, "controller.explore_settle must be >= 0 periods, got ", o_.explore_settle);
  MSM_CHECK_ARG(o_.alpha > 0 && o_.alpha <= 1, "controller.alpha must be in (0, 1], got ", o_.alpha);
  MSM_CHECK_ARG(o_.window >= 1, "controller.window must be >= 1, got ", o_.window);
  MSM_CHECK_ARG(o_.forgetting > 0 && o_.forgetting <= 1, "controller.forgetting must be in (0, 1], got ", o_.forgetting);
  J_ = Eigen::MatrixXd::Zero(o_.dim * Q_, o_.dim * M_);
}

std::string EstimatedJacobianController::name() const {
  switch (o_.kind) {
    case EstimatorKind::kBroyden: return "broyden";
    case EstimatorKind::kLocalLS: return "local_ls";
    default: return "wls";
  }
}

void EstimatedJacobianController::set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) {
  MSM_CHECK_SIZE("target", target.rows(), target.cols(), 3, Q_);
  target_ = target;
  has_target_ = true;
}

Eigen::VectorXd EstimatedJacobianController::flat_features(const Eigen::Matrix3Xd& x) const {
  Eigen::VectorXd s(o_.dim * Q_);
  for (int q = 0; q < Q_; ++q) s.segment(o_.dim * q, o_.dim) = x.col(q).head(o_.dim);
  return s;
}

Eigen::Matrix3Xd EstimatedJacobianController::tools_from(const Eigen::VectorXd& v) const {
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, M_);
  for (int l = 0; l < M_; ++l) u.col(l).head(o_.dim) = v.segment(o_.dim * l, o_.dim);
  return u;
}

void EstimatedJacobianController::learn(const Eigen::VectorXd& ds, const Eigen::VectorXd& dq) {
  const double n2 = dq.squaredNorm();
  if (n2 < o_.min_motion * o_.min_motion) return;
  if (o_.kind == EstimatorKind::kBroyden) {
    J_ += o_.alpha * (ds - J_ * dq) * dq.transpose() / n2;
    return;
  }
  window_.emplace_back(ds, dq);
  while (static_cast<int>(window_.size()) > o_.window) window_.pop_front();
  const int n = static_cast<int>(window_.size()), cols = o_.dim * M_, rows = o_.dim * Q_;
  Eigen::MatrixXd S(rows, n), D(cols, n);
  Eigen::VectorXd w(n);
  for (int k = 0; k < n; ++k) {
    S.col(k) = window_[k].first;
    D.col(k) = window_[k].second;
    w[k] = o_.kind == EstimatorKind::kWLS ? std::pow(o_.forgetting, n - 1 - k) : 1.0;
  }
  // Least squares J = S W D^T (D W D^T)^-1, regularised by the current estimate along
  // directions the window does not excite (a tiny ridge towards J).
  const Eigen::MatrixXd DW = D * w.asDiagonal();
  const double ridge = 1e-6 * std::max(1e-12, (DW * D.transpose()).trace() / cols);
  const Eigen::MatrixXd G = DW * D.transpose() + ridge * Eigen::MatrixXd::Identity(cols, cols);
  const Eigen::MatrixXd Jls = (S * w.asDiagonal() * D.transpose() + ridge * J_) * G.inverse();
  if (o_.kind == EstimatorKind::kLocalLS) {
    J_ = Jls;
    return;
  }
  // WLS confidence criterion: the window must excite every tool direction (smallest
  // eigenvalue of D W D^T against the exploration's), and a row is replaced only where the
  // observed deformation stands above the noise (RMS of its ds above `confidence`).
  const double excite = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(DW * D.transpose(), Eigen::EigenvaluesOnly)
                            .eigenvalues()
                            .minCoeff();
  const double needed = 0.1 * std::pow(o_.explore_speed * o_.period, 2);
  if (excite < needed) return;
  for (int r = 0; r < rows; ++r) {
    const double rms = std::sqrt((S.row(r).array().square() * w.transpose().array()).sum() / w.sum());
    if (rms > o_.confidence) J_.row(r) = Jls.row(r);
  }
}

Eigen::Matrix3Xd EstimatedJacobianController::update(const Measurement& m) {
  MSM_CHECK_ARG(has_target_, "estimator: no target set");
  MSM_CHECK_SIZE("measurement.features", m.features.rows(), m.features.cols(), 3, Q_);
  const Eigen::VectorXd s = flat_features(m.features);
  const int cols = o_.dim * M_, per_axis = 1 + o_.explore_settle, exploring = cols * per_axis;
  if (has_prev_ && explore_step_ > exploring) learn(s - s_prev_, dq_last_);
  s_prev_ = s;
  has_prev_ = true;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(cols);
  if (explore_step_ < exploring) {
    // Exploration: tool axis c moves for one period, then everything settles; column c of J
    // is the settled feature displacement over the tool displacement.
    const int c = explore_step_ / per_axis, phase = explore_step_ % per_axis;
    if (phase == 0) {
      if (c > 0) J_.col(c - 1) = (s - s_explore_) / (o_.explore_speed * o_.period);
      s_explore_ = s;
      v[c] = o_.explore_speed;
    }
  } else {
    if (explore_step_ == exploring) J_.col(cols - 1) = (s - s_explore_) / (o_.explore_speed * o_.period);
    const Eigen::MatrixXd Jp = pseudo_inverse(J_, o_.pinv_damping);
    v = -o_.gain * Jp * (s - flat_features(target_));
    diag_.A_pinv = Jp;
    const JacobianDiagnostics d = diagnose(J_);
    diag_.rank = d.rank;
    diag_.sigma_min = d.singular_values.size() ? d.singular_values[d.singular_values.size() - 1] : 0.0;
  }
  ++explore_step_;
  return tools_from(v);
}

void EstimatedJacobianController::applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  dq_last_.resize(o_.dim * M_);
  for (int l = 0; l < M_; ++l) dq_last_.segment(o_.dim * l, o_.dim) = u.col(l).head(o_.dim) * o_.period;
}

PidController::PidController(int num_tools, int num_features, PidOptions options)
    : M_(num_tools), Q_(num_features), o_(options) {
  MSM_CHECK_ARG(M_ == Q_, "controller.type pid drives tool l with feature l: needs M = Q, got M = ", M_, ", Q = ", Q_);
  MSM_CHECK_ARG(o_.period > 0, "pid: period must be > 0 s");
  integral_ = Eigen::Matrix3Xd::Zero(3, Q_);
}

void PidController::set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) {
  MSM_CHECK_SIZE("target", target.rows(), target.cols(), 3, Q_);
  target_ = target;
  has_target_ = true;
}

Eigen::Matrix3Xd PidController::update(const Measurement& m) {
  MSM_CHECK_ARG(has_target_, "pid: no target set");
  Eigen::Matrix3Xd e = m.features - target_;
  if (o_.dim == 2) e.row(2).setZero();
  const Eigen::Matrix3Xd de = has_prev_ ? Eigen::Matrix3Xd((e - e_prev_) / o_.period) : Eigen::Matrix3Xd::Zero(3, Q_);
  integral_ += e * o_.period;
  e_prev_ = e;
  has_prev_ = true;
  return -(o_.kp * e + o_.kd * de + o_.ki * integral_);
}

}  // namespace msm
