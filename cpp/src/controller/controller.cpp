#include "msm/controller/controller.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>

#include "msm/core/check.hpp"

namespace msm {

Eigen::MatrixXd pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& A, double mu, double rel_tol) {
  MSM_CHECK_ARG(mu >= 0 && std::isfinite(mu), "pinv_damping must be >= 0, got ", mu);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smax = s.size() ? s[0] : 0.0;
  Eigen::VectorXd inv(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i)
    inv[i] = mu > 0 ? s[i] / (s[i] * s[i] + mu * mu) : (s[i] > rel_tol * smax && s[i] > 0 ? 1.0 / s[i] : 0.0);
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

double stability_margin(const Eigen::Ref<const Eigen::MatrixXd>& A_true, const Eigen::Ref<const Eigen::MatrixXd>& A_pinv) {
  // Fully/over-actuated: A A^+ (dim Q square); under-actuated: A^+ A (dim M square).
  const Eigen::MatrixXd P = A_true.rows() <= A_true.cols() ? Eigen::MatrixXd(A_true * A_pinv)
                                                           : Eigen::MatrixXd(A_pinv * A_true);
  const Eigen::MatrixXd sym = 0.5 * (P + P.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

namespace {
/// The Jacobian options of the prediction: rho x prediction_periods steps.
JacobianOptions prediction(const PAOptions& o) {
  MSM_CHECK_ARG(o.prediction_periods >= 1, "controller.prediction_periods must be >= 1, got ", o.prediction_periods);
  JacobianOptions j = o.jacobian;
  j.rho *= o.prediction_periods;
  return j;
}
}  // namespace

ProposedController::ProposedController(std::shared_ptr<const Model> model, std::vector<int> features, PAOptions options)
    : model_(std::move(model)),
      data_(*model_),
      features_(std::move(features)),
      options_(options),
      jacobian_(*model_, features_, prediction(options_)) {
  MSM_CHECK_ARG(options_.gain > 0 && std::isfinite(options_.gain), "controller.gain must be > 0, got ", options_.gain);
  MSM_CHECK_ARG(options_.pinv_damping >= 0, "controller.pinv_damping must be >= 0, got ", options_.pinv_damping);
}

void ProposedController::set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) {
  MSM_CHECK_SIZE("target", target.rows(), target.cols(), 3, num_features());
  MSM_CHECK_ARG(target.allFinite(), "target: non-finite position");
  target_ = target;
  has_target_ = true;
}

Eigen::Matrix3Xd ProposedController::update(const Measurement& m) {
  MSM_CHECK_ARG(has_target_, "ProposedController: no target set");
  MSM_CHECK_SIZE("measurement.features", m.features.rows(), m.features.cols(), 3, num_features());
  const int dim = model_->dim(), Q = num_features(), M = num_tools();
  DeformationJacobian fd;
  if (options_.finite_difference) fd = jacobian_finite_difference(*model_, data_, features_, jacobian_.options());
  const DeformationJacobian& J = options_.finite_difference ? fd : jacobian_.compute(data_);
  Eigen::VectorXd e(dim * Q);
  for (int q = 0; q < Q; ++q) e.segment(dim * q, dim) = (m.features.col(q) - target_.col(q)).head(dim);
  diag_.A_pinv = pseudo_inverse(J.A, options_.pinv_damping, options_.pinv_rel_tol);
  const JacobianDiagnostics d = diagnose(J.A);
  diag_.rank = d.rank;
  diag_.sigma_min = d.singular_values.size() ? d.singular_values[d.singular_values.size() - 1] : 0.0;
  diag_.condition = d.condition_number;
  Eigen::VectorXd v = -options_.gain * (diag_.A_pinv * e);  // (3.70)
  if (options_.feedforward) v -= diag_.A_pinv * J.b;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, M);
  for (int l = 0; l < M; ++l) u.col(l).head(dim) = v.segment(dim * l, dim);
  return u;
}

void ProposedController::applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  advance(*model_, data_, u, options_.jacobian.rho);
}

}  // namespace msm
