#include "msm/controller/baselines.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "msm/core/check.hpp"

namespace msm {

EstimatedJacobianController::EstimatedJacobianController(int num_tools, int num_features, EstimatorOptions options)
    : M_(num_tools), Q_(num_features), o_(options) {
  MSM_CHECK_ARG(M_ >= 1 && Q_ >= 1, "estimator: needs tools and features, got M = ", M_, ", Q = ", Q_);
  MSM_CHECK_ARG(o_.dim == 2 || o_.dim == 3, "estimator: dim must be 2 or 3, got ", o_.dim);
  MSM_CHECK_ARG(o_.gain > 0 && std::isfinite(o_.gain), "EstimatorOptions: gain must be > 0, got ", o_.gain);
  MSM_CHECK_ARG(o_.period > 0, "estimator: period must be > 0 s");
  check_keys(o_, "EstimatorOptions");
  const bool broyden = o_.kind == EstimatorKind::kBroyden;
  if (o_.horizon == 0) o_.horizon = broyden ? 1 : 10;
  if (o_.min_motion == 0) o_.min_motion = broyden ? 1e-7 : 1e-3;
  J_ = Eigen::MatrixXd::Zero(o_.dim * Q_, o_.dim * M_);
  q_ = Eigen::VectorXd::Zero(o_.dim * M_);
  s_explore_sum_ = Eigen::VectorXd::Zero(o_.dim * Q_);
}

std::string EstimatedJacobianController::name() const {
  switch (o_.kind) {
    case EstimatorKind::kBroyden:
      return "broyden";
    case EstimatorKind::kLocalLS:
      return "local_ls";
    default:
      return "wls";
  }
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
  // Least squares J = S W D^T (D W D^T)^-1 in the subspace of tool motions the window
  // excites, the current estimate kept in the rest: with G = D W D^T = V L V^T and V_e the
  // eigenvectors whose eigenvalue exceeds `excitation` x the largest,
  //   J <- J + (S W D^T - J G) V_e L_e^-1 V_e^T,
  // the smallest change of J that fits the window along V_e (Broyden's rule is the case of
  // one pair). In closed loop the tool motions are nearly collinear; fitting the other
  // directions from what little they move would amplify lag and noise without bound.
  const Eigen::MatrixXd DW = D * w.asDiagonal();
  const Eigen::MatrixXd G = DW * D.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(G);
  const Eigen::VectorXd& L = eig.eigenvalues();  // ascending
  const double keep_above =
      std::max(o_.excitation * L[cols - 1], static_cast<double>(n) * o_.min_motion * o_.min_motion);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(cols, cols);  // V_e L_e^-1 V_e^T
  for (int i = 0; i < cols; ++i)
    if (L[i] > keep_above) P.noalias() += eig.eigenvectors().col(i) * eig.eigenvectors().col(i).transpose() / L[i];
  const Eigen::MatrixXd Jls = J_ + (S * DW.transpose() - J_ * G) * P;
  if (o_.kind == EstimatorKind::kLocalLS) {
    J_ = Jls;
    return;
  }
  // WLS confidence criterion: a row is replaced only where the observed deformation stands
  // above the noise (weighted RMS of its ds above `confidence`). Directions of tool motion
  // the window does not excite keep their estimate through the subspace fit above.
  for (int r = 0; r < rows; ++r) {
    const double rms = std::sqrt((S.row(r).array().square() * w.transpose().array()).sum() / w.sum());
    if (rms > o_.confidence) J_.row(r) = Jls.row(r);
  }
}

Eigen::Matrix3Xd EstimatedJacobianController::update(const Eigen::Ref<const Eigen::VectorXd>& s_in,
                                                     const Eigen::Ref<const Eigen::VectorXd>& s_star,
                                                     const ModelTwin& /*twin*/, double /*t*/) {
  MSM_CHECK_SIZE("estimator: s", s_in.size(), 1, dimension(), 1);
  MSM_CHECK_SIZE("estimator: s_star", s_star.size(), 1, dimension(), 1);
  const Eigen::VectorXd s = s_in;
  const int cols = o_.dim * M_, per_axis = o_.explore_periods + o_.explore_settle, exploring = exploration_periods();
  const double explore_motion = o_.explore_speed * o_.explore_periods * o_.period;
  if (explore_step_ >= exploring) {
    // Learning from the end of the exploration on: one pair per period over the last
    // `horizon` periods.
    history_.emplace_back(s, q_);
    if (static_cast<int>(history_.size()) > o_.horizon + 1) history_.pop_front();
    if (static_cast<int>(history_.size()) == o_.horizon + 1)
      learn(s - history_.front().first, q_ - history_.front().second);
  }
  Eigen::VectorXd v = Eigen::VectorXd::Zero(cols);
  if (explore_step_ < exploring) {
    // Exploration: blocks of explore_settle still periods then explore_periods periods of
    // tool axis c moving, closed by a last still block. Column c of J is the difference of
    // the mean features over the second half of the still blocks after and before the
    // motion, over the tool displacement (the mean lowers the measurement noise).
    const int c = explore_step_ / per_axis, phase = explore_step_ % per_axis;
    const int averaged = (o_.explore_settle + 1) / 2;
    if (phase < o_.explore_settle) {
      if (phase >= o_.explore_settle - averaged) s_explore_sum_ += s;
      if (phase == o_.explore_settle - 1) {
        const Eigen::VectorXd mean = s_explore_sum_ / averaged;
        if (c > 0) J_.col(c - 1) = (mean - s_explore_) / explore_motion;
        s_explore_ = mean;
        s_explore_sum_.setZero();
      }
    } else {
      v[c] = o_.explore_speed;
    }
  } else {
    const Eigen::MatrixXd Jp = pseudo_inverse(J_, o_.pinv_damping);
    v = -o_.gain * Jp * (s - s_star);
    diag_.A_pinv = Jp;
    const JacobianDiagnostics d = diagnose(J_);
    diag_.rank = d.rank;
    diag_.sigma_min = d.singular_values.size() ? d.singular_values[d.singular_values.size() - 1] : 0.0;
  }
  ++explore_step_;
  return tools_from(v);
}

void EstimatedJacobianController::applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  for (int l = 0; l < M_; ++l) q_.segment(o_.dim * l, o_.dim) += u.col(l).head(o_.dim) * o_.period;
}

PidController::PidController(int num_tools, int num_features, PidOptions options, std::vector<int> feature_of_tool)
    : M_(num_tools),
      Q_(num_features),
      o_(options),
      feature_of_tool_(std::move(feature_of_tool)),
      name_(feature_of_tool_.empty() ? "pid" : "nearest_p") {
  if (feature_of_tool_.empty()) {
    MSM_CHECK_ARG(M_ == Q_, "controller.type pid drives tool l with feature l: needs M = Q, got M = ", M_,
                  ", Q = ", Q_);
    for (int l = 0; l < M_; ++l) feature_of_tool_.push_back(l);
  }
  MSM_CHECK_ARG(static_cast<int>(feature_of_tool_.size()) == M_, "pid: ", feature_of_tool_.size(),
                " feature assignments for ", M_, " tools");
  for (int q : feature_of_tool_) MSM_CHECK_ARG(q >= 0 && q < Q_, "pid: feature ", q, " out of range [0, ", Q_, ")");
  MSM_CHECK_ARG(o_.period > 0, "pid: period must be > 0 s");
  MSM_CHECK_ARG(o_.dim == 2 || o_.dim == 3, "pid: dim must be 2 or 3, got ", o_.dim);
  integral_ = Eigen::Matrix3Xd::Zero(3, Q_);
}

std::vector<int> nearest_features(const Eigen::Matrix3Xd& tools, const Eigen::Matrix3Xd& features) {
  MSM_CHECK_ARG(features.cols() > 0, "nearest_features: no feature point");
  std::vector<int> out;
  for (Eigen::Index l = 0; l < tools.cols(); ++l) {
    Eigen::Index q;
    (features.colwise() - tools.col(l)).colwise().squaredNorm().minCoeff(&q);
    out.push_back(static_cast<int>(q));
  }
  return out;
}

Eigen::Matrix3Xd PidController::update(const Eigen::Ref<const Eigen::VectorXd>& s,
                                       const Eigen::Ref<const Eigen::VectorXd>& s_star, const ModelTwin& /*twin*/,
                                       double /*t*/) {
  MSM_CHECK_SIZE("pid: s", s.size(), 1, dimension(), 1);
  MSM_CHECK_SIZE("pid: s_star", s_star.size(), 1, dimension(), 1);
  const Eigen::Matrix3Xd e = unstack_points(s - s_star, o_.dim);
  const Eigen::Matrix3Xd de = has_prev_ ? Eigen::Matrix3Xd((e - e_prev_) / o_.period) : Eigen::Matrix3Xd::Zero(3, Q_);
  integral_ += e * o_.period;
  e_prev_ = e;
  has_prev_ = true;
  const Eigen::Matrix3Xd per_feature = -(o_.kp * e + o_.kd * de + o_.ki * integral_);
  Eigen::Matrix3Xd u(3, M_);
  for (int l = 0; l < M_; ++l) u.col(l) = per_feature.col(feature_of_tool_[l]);
  return u;
}

}  // namespace msm
