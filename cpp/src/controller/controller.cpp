#include "msm/controller/controller.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <vector>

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

Eigen::MatrixXd weighted_damped_inverse(const Eigen::Ref<const Eigen::MatrixXd>& A, double mu,
                                        const Eigen::Ref<const Eigen::MatrixXd>& W) {
  MSM_CHECK_ARG(mu > 0 && std::isfinite(mu), "weighted_damped_inverse: mu must be > 0, got ", mu);
  MSM_CHECK_SIZE("weighted_damped_inverse W", W.rows(), W.cols(), A.cols(), A.cols());
  const Eigen::LDLT<Eigen::MatrixXd> H(A.transpose() * A + mu * mu * W);
  MSM_CHECK_ARG(H.info() == Eigen::Success && H.isPositive(), "weighted_damped_inverse: W is not positive definite");
  return H.solve(A.transpose());
}

double stability_margin(const Eigen::Ref<const Eigen::MatrixXd>& A_true,
                        const Eigen::Ref<const Eigen::MatrixXd>& A_pinv) {
  // Fully/over-actuated: A A^+ (dim Q square); under-actuated: A^+ A (dim M square).
  const Eigen::MatrixXd P =
      A_true.rows() <= A_true.cols() ? Eigen::MatrixXd(A_true * A_pinv) : Eigen::MatrixXd(A_pinv * A_true);
  const Eigen::MatrixXd sym = 0.5 * (P + P.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sym, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
}

double scheduled_gain(double far, double near, double scale, const Eigen::Ref<const Eigen::VectorXd>& e) {
  if (!(near > far) || e.size() == 0) return far;
  return far + (near - far) * std::exp(-e.lpNorm<Eigen::Infinity>() / scale);
}

GainGuard::GainGuard(const PAOptions& o, double period)
    : far_(o.gain),
      near_(o.gain_near),
      scale_(o.gain_scale),
      ratio_(o.gain_trust_ratio),
      period_(period),
      periods_(o.gain_trust_periods) {}

double GainGuard::gain(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& e) {
  held_ = false;
  if (!(near_ > far_)) return far_;
  if (last_s_.size() == s.size() && predicted_.size() == s.size()) {
    misses_.push_back(((s - last_s_) - predicted_).lpNorm<Eigen::Infinity>());
    if (misses_.size() > 1024) misses_.pop_front();
  }
  last_s_ = s;
  predicted_.setZero(s.size());
  const double scheduled = scheduled_gain(far_, near_, scale_, e);
  const int n = static_cast<int>(misses_.size());
  held_ = scheduled > far_;  // until the A is trusted
  if (n < periods_) return far_;
  if (periods_ > 0) {
    std::vector<double> sorted(misses_.begin(), misses_.end());
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double bound = ratio_ * sorted[n / 2];
    for (int k = n - periods_; k < n; ++k)
      if (misses_[k] > bound) return far_;
  }
  held_ = false;
  return scheduled;
}

void GainGuard::applied(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (!(near_ > far_) || predicted_.size() != A.rows() || A.cols() != v.size()) return;
  predicted_ += A * v * period_;
}

JacobianOptions prediction_options(const PAOptions& o, const ControlClock& clock) {
  check_keys(o, "PAOptions");
  MSM_CHECK_ARG(o.fd_velocity > 0, "PAOptions: fd_velocity must be > 0 m/s, got ", o.fd_velocity);
  JacobianOptions j;
  j.rho = clock.model_steps() * o.prediction_periods;
  j.locality = o.locality;
  j.num_threads = o.threads;
  j.fd_velocity = o.fd_velocity;
  return j;
}

namespace {
std::shared_ptr<const Feature> checked(std::shared_ptr<const Feature> f, const Model& model) {
  MSM_CHECK_ARG(f != nullptr, "ProposedController: no feature");
  MSM_CHECK_ARG(f->coords() == model.dim(), "ProposedController: the feature '", f->name(), "' reads ", f->coords(),
                "-D points but the model is ", model.dim(), "-D");
  for (int n : f->nodes())
    MSM_CHECK_ARG(n >= 0 && n < model.num_nodes(), "ProposedController: feature node ", n,
                  " is not a node of the model (", model.num_nodes(), " nodes)");
  return f;
}
}  // namespace

ProposedController::ProposedController(std::shared_ptr<const Model> model, std::shared_ptr<const Feature> feature,
                                       const ControlClock& clock, PAOptions options)
    : model_(detail::not_null(std::move(model), "ProposedController: no model")),
      feature_(checked(std::move(feature), *model_)),
      options_(options),
      gain_(options, clock.period()) {
  jacobian_.emplace(*model_, feature_->nodes(), prediction_options(options_, clock));  // checks the options
}

Eigen::MatrixXd tool_energy_metric(const ModelTwin& twin, const std::vector<unsigned char>& on_plane,
                                   double energy_weight, const char* who) {
  const Model& model = twin.model();
  const int dim = model.dim(), M = model.num_manipulated();
  const Eigen::MatrixXd S = twin.quasi_static().tool_stiffness(model, twin.data().x, on_plane, who);
  Eigen::MatrixXd W = Eigen::MatrixXd::Identity(dim * M, dim * M);
  const double mean = S.trace() / S.rows();
  if (!(mean > 0)) return W;
  for (int a = 0; a < M; ++a)
    for (int b = 0; b < M; ++b)
      W.block(dim * a, dim * b, dim, dim) += energy_weight / mean * S.block(3 * a, 3 * b, dim, dim);
  return W;
}

Eigen::Matrix3Xd ProposedController::update(const Eigen::Ref<const Eigen::VectorXd>& s,
                                            const Eigen::Ref<const Eigen::VectorXd>& s_star, const ModelTwin& twin,
                                            double /*t*/) {
  if (&twin.model() != model_.get()) {  // the twin took a model of other parameters: follow it
    MSM_CHECK_ARG(
        twin.model().num_nodes() == model_->num_nodes() && twin.model().manipulated() == model_->manipulated(),
        "ProposedController.update: the twin's model (", twin.model().num_nodes(), " nodes, ",
        twin.model().num_manipulated(), " tools) is not of the mesh and tools this controller was built for (",
        model_->num_nodes(), ", ", num_tools(), ")");
    const JacobianOptions o = jacobian_->options();
    model_ = twin.model_ptr();
    jacobian_.emplace(*model_, feature_->nodes(), o);
    quasi_static_age_ = -1;
  }
  MSM_CHECK_SIZE("ProposedController.update s", s.size(), 1, dimension(), 1);
  MSM_CHECK_SIZE("ProposedController.update s_star", s_star.size(), 1, dimension(), 1);
  const int dim = model_->dim(), M = num_tools();
  // The one-period A and b (the tangent rollout): the law needs b only with the feed-forward
  // term, and A only without the quasi-static one; neither: not computed (b_s is then 0).
  const bool one_period = options_.feedforward || !options_.quasi_static;
  DeformationJacobian J;
  if (options_.finite_difference)
    J = jacobian_finite_difference(*model_, twin.data(), feature_->nodes(), jacobian_->options());
  else if (one_period)
    J = jacobian_->compute(twin.data());
  const FeatureJacobian Jx = feature_->jacobian(twin.positions(feature_->nodes()));
  if (options_.quasi_static) {
    if (quasi_static_age_ < 0 || ++quasi_static_age_ >= options_.quasi_static_refresh) {
      // The table's contacts once, for the A and the tool stiffness at this state.
      const std::vector<unsigned char> on_plane = resting_on_table(*model_, twin.data().x, options_.table_contact);
      twin.quasi_static().set_linearisation_tolerance(options_.quasi_static_tolerance);
      quasi_static_A_ =
          jacobian_quasi_static(*model_, twin.data(), feature_->nodes(), on_plane, true, &twin.quasi_static());
      quasi_static_age_ = 0;
      if (options_.energy_weight > 0 && options_.pinv_damping > 0)
        tool_weight_ = tool_energy_metric(twin, on_plane, options_.energy_weight, "ProposedController energy_weight");
    }
    Js_.A = Jx * quasi_static_A_;
  } else
    Js_.A = Jx * J.A;  // (5.9): exact for feature points (ds/dx = I)
  Js_.b = J.b.size() ? Eigen::VectorXd(Jx * J.b) : Eigen::VectorXd::Zero(Jx.rows());
  const Eigen::VectorXd e = s - s_star;
  diag_.A_pinv = options_.quasi_static && tool_weight_.size()
                     ? weighted_damped_inverse(Js_.A, options_.pinv_damping, tool_weight_)
                     : pseudo_inverse(Js_.A, options_.pinv_damping, options_.pinv_rel_tol);
  const JacobianDiagnostics d = diagnose(Js_.A);
  diag_.rank = d.rank;
  diag_.sigma_min = d.singular_values.size() ? d.singular_values[d.singular_values.size() - 1] : 0.0;
  diag_.condition = d.condition_number;
  const double gain = diag_.gain = gain_.gain(s, e);
  diag_.gain_held = gain_.held();
  Eigen::VectorXd v = -gain * (diag_.A_pinv * e);  // (3.70)
  if (options_.feedforward) v -= diag_.A_pinv * Js_.b;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, M);
  for (int l = 0; l < M; ++l) u.col(l).head(dim) = v.segment(dim * l, dim);
  return u;
}

void ProposedController::applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  const int dim = model_->dim(), M = num_tools();
  MSM_CHECK_SIZE("ProposedController.applied u", u.rows(), u.cols(), 3, M);
  Eigen::VectorXd v(dim * M);
  for (int l = 0; l < M; ++l) v.segment(dim * l, dim) = u.col(l).head(dim);
  gain_.applied(Js_.A, v);
}

}  // namespace msm
