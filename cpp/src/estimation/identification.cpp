#include "msm/estimation/identification.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <unsupported/Eigen/NonLinearOptimization>

#include <cmath>
#include <limits>

#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"

namespace msm {

ModelParams params_from_material(const Mesh& mesh, double young, double density) {
  MSM_CHECK_ARG(std::isfinite(young) && young > 0, "params_from_material: E must be > 0 Pa, got ", young);
  MSM_CHECK_ARG(std::isfinite(density) && density > 0, "params_from_material: density must be > 0 kg/m^3, got ",
                density);
  MSM_CHECK_ARG(mesh.dim == 3 && mesh.tetrahedra.cols() > 0,
                "params_from_material: needs a volumetric mesh (tetrahedra), got a ", mesh.dim, "D one");
  double volume = 0;
  for (Eigen::Index e = 0; e < mesh.tetrahedra.cols(); ++e) {
    Eigen::Matrix3d d;
    for (int c = 0; c < 3; ++c)
      d.col(c) = mesh.nodes.col(mesh.tetrahedra(c + 1, e)) - mesh.nodes.col(mesh.tetrahedra(0, e));
    volume += std::abs(d.determinant()) / 6;
  }
  double sum_l2 = 0;
  for (int s = 0; s < mesh.num_springs(); ++s)
    sum_l2 += (mesh.nodes.col(mesh.springs(1, s)) - mesh.nodes.col(mesh.springs(0, s))).squaredNorm();
  ModelParams p;
  p.stiffness.setConstant(young * volume / sum_l2);
  p.mass = density * volume / mesh.num_nodes();
  p.damping = critical_damping(p.mass, p.stiffness.maxCoeff());
  p.spring_damping = 0;
  return p;
}

std::vector<Eigen::Matrix3Xd> excitation_commands(int num_tools, double speed, int periods, int settle_periods,
                                                  double period, int dim) {
  MSM_CHECK_ARG(num_tools >= 1, "excitation: no tool");
  MSM_CHECK_ARG(std::isfinite(speed) && speed > 0, "identify.speed must be > 0 m/s, got ", speed);
  MSM_CHECK_ARG(periods >= 1 && settle_periods >= 0, "identify.periods must be >= 1 and identify.settle >= 0");
  MSM_CHECK_ARG(period > 0, "excitation: period must be > 0 s");
  constexpr double kTwoPi = 6.283185307179586;
  const double T = periods * period;
  std::vector<Eigen::Matrix3Xd> u;
  for (int k = 0; k < periods; ++k) {
    Eigen::Matrix3Xd c = Eigen::Matrix3Xd::Zero(3, num_tools);
    // The mean velocity over period k (the displacement's exact difference / period), so the
    // tools end exactly where they started.
    const double t0 = k * period, t1 = t0 + period;
    for (int l = 0; l < num_tools; ++l)
      for (int a = 0; a < dim; ++a) {
        const double w = kTwoPi * (dim * l + a + 1) / T;
        c(a, l) = speed * (std::cos(w * t0) - std::cos(w * t1)) / (w * period);
      }
    u.push_back(c);
  }
  for (int k = 0; k < settle_periods; ++k) u.push_back(Eigen::Matrix3Xd::Zero(3, num_tools));
  return u;
}

double spring_damping_reference(const ModelParams& start) {
  return start.spring_damping > 0 ? start.spring_damping : 0.1 * std::max(start.damping, 1e-6);
}

ModelParams params_at_log_factors(const ModelParams& start, const IdentifyOptions& fit,
                                  const Eigen::VectorXd& theta_in) {
  const int n = fit.fit_stiffness + fit.fit_damping + fit.fit_spring_damping;
  MSM_CHECK_SIZE("identify: log-factors", theta_in.size(), 1, n, 1);
  const Eigen::VectorXd theta = theta_in.cwiseMax(-kMaxLogFactor).cwiseMin(kMaxLogFactor);
  ModelParams p = start;
  int i = 0;
  if (fit.fit_stiffness) {
    p.stiffness *= std::exp(theta[i]);
    p.spring_stiffness *= std::exp(theta[i]);
    ++i;
  }
  if (fit.fit_damping) p.damping = start.damping * std::exp(theta[i++]);
  if (fit.fit_spring_damping) p.spring_damping = spring_damping_reference(start) * std::exp(theta[i++]);
  return p;
}

namespace {

struct Problem {
  const Mesh& mesh;
  const ModelParams& start;
  const std::vector<int>& tools;
  const std::vector<int>& fixed;
  const std::vector<int>& features;
  double period;
  int steps;
  const std::vector<Eigen::Matrix3Xd>& commands;
  const std::vector<Eigen::Matrix3Xd>& measured;
  const IdentifyOptions& options;
  int evaluations = 0;

  ModelParams params(const Eigen::VectorXd& theta) const { return params_at_log_factors(start, options, theta); }

  /// The model's feature positions per period (empty if it diverged).
  std::vector<Eigen::Matrix3Xd> rollout(ModelParams p) {
    ++evaluations;
    const double dt = period / steps;
    p.dt = dt;
    std::vector<Eigen::Matrix3Xd> out;
    const int extra = stable_substeps(mesh, p, dt);
    if (extra > 4) return out;  // a model that stiff is not worth its cost: no trajectory
    p.dt = dt / extra;
    try {
      const Model model(mesh, p, tools, fixed);
      Data d(model);
      const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(tools.size()));
      for (int left = static_cast<int>(std::lround(options.settle / p.dt)); left > 0; left -= steps * extra) {
        throw_if_stopped("identification");
        advance(model, d, still, std::min(left, steps * extra));
      }
      const auto record = [&] {
        Eigen::Matrix3Xd f(3, features.size());
        for (size_t q = 0; q < features.size(); ++q) f.col(q) = d.x.col(features[q]);
        out.push_back(f);
      };
      record();
      for (const Eigen::Matrix3Xd& u : commands) {
        throw_if_stopped("identification");
        advance(model, d, u, steps * extra);
        record();
      }
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception&) {  // diverged or refused: no trajectory
      out.clear();
    }
    return out;
  }

  int num_residuals() const { return static_cast<int>(2 * 3 * features.size() * commands.size()); }

  Eigen::VectorXd residuals(const std::vector<Eigen::Matrix3Xd>& m) const {
    Eigen::VectorXd r(num_residuals());
    if (m.empty()) return Eigen::VectorXd::Constant(num_residuals(), 0.1);  // 10 cm: far worse than any fit
    const double w = std::sqrt(options.one_period_weight);
    const int Q3 = static_cast<int>(3 * features.size());
    for (size_t k = 1; k < m.size(); ++k) {
      const Eigen::Matrix3Xd traj = (m[k] - m[0]) - (measured[k] - measured[0]);
      const Eigen::Matrix3Xd step = (m[k] - m[k - 1]) - (measured[k] - measured[k - 1]);
      r.segment((k - 1) * 2 * Q3, Q3) = Eigen::Map<const Eigen::VectorXd>(traj.data(), Q3);
      r.segment((k - 1) * 2 * Q3 + Q3, Q3) = w * Eigen::Map<const Eigen::VectorXd>(step.data(), Q3);
    }
    return r;
  }

  /// RMS per point of the trajectory and one-period errors of a rollout.
  std::pair<double, double> errors(const std::vector<Eigen::Matrix3Xd>& m) const {
    if (m.empty()) return {INFINITY, INFINITY};
    double traj = 0, step = 0;
    for (size_t k = 1; k < m.size(); ++k) {
      traj += ((m[k] - m[0]) - (measured[k] - measured[0])).colwise().squaredNorm().sum();
      step += ((m[k] - m[k - 1]) - (measured[k] - measured[k - 1])).colwise().squaredNorm().sum();
    }
    const double n = static_cast<double>((m.size() - 1) * features.size());
    return {std::sqrt(traj / n), std::sqrt(step / n)};
  }
};

/// Eigen's Levenberg-Marquardt functor: residuals of the rollout at theta, and their
/// Jacobian by forward differences of 0.05 in the log-parameters (the rollout is not smooth
/// at the scale of round-off: table contacts switch).
struct Functor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  Problem& p;
  int n;
  int inputs() const { return n; }
  int values() const { return p.num_residuals(); }
  int operator()(const Eigen::VectorXd& theta, Eigen::VectorXd& r) const {
    r = p.residuals(p.rollout(p.params(theta)));
    return 0;
  }
  int df(const Eigen::VectorXd& theta, Eigen::MatrixXd& J) const {
    const Eigen::VectorXd r0 = p.residuals(p.rollout(p.params(theta)));
    J.resize(r0.size(), n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd t = theta;
      t[i] += 0.05;
      J.col(i) = (p.residuals(p.rollout(p.params(t))) - r0) / 0.05;
    }
    return 0;
  }
};

}  // namespace

IdentificationResult identify_dynamics(const Mesh& mesh, const ModelParams& start, const std::vector<int>& tools,
                                       const std::vector<int>& fixed, const std::vector<int>& features, double period,
                                       int steps_per_period, const std::vector<Eigen::Matrix3Xd>& commands,
                                       const std::vector<Eigen::Matrix3Xd>& measured, const IdentifyOptions& options) {
  MSM_CHECK_ARG(!commands.empty(), "identify: no excitation command");
  MSM_CHECK_ARG(measured.size() == commands.size() + 1, "identify: ", measured.size(), " measurements for ",
                commands.size(), " commands (one before the first command and one after each are needed)");
  MSM_CHECK_ARG(period > 0 && steps_per_period >= 1, "identify: period must be > 0 s and steps >= 1");
  for (size_t k = 0; k < measured.size(); ++k) {
    MSM_CHECK_SIZE("identify: measurement", measured[k].rows(), measured[k].cols(), 3,
                   static_cast<Eigen::Index>(features.size()));
    MSM_CHECK_ARG(measured[k].allFinite(), "identify: measurement ", k, " is not finite");
  }
  for (size_t k = 0; k < commands.size(); ++k)
    MSM_CHECK_SIZE("identify: command", commands[k].rows(), commands[k].cols(), 3,
                   static_cast<Eigen::Index>(tools.size()));
  Problem problem{mesh, start, tools, fixed, features, period, steps_per_period, commands, measured, options};
  IdentificationResult result;
  const auto before = problem.errors(problem.rollout(start));
  result.trajectory_before = before.first;
  result.one_period_before = before.second;
  const int n = options.fit_stiffness + options.fit_damping + options.fit_spring_damping;
  result.params = start;
  if (n > 0) {
    Functor f{problem, n};
    Eigen::LevenbergMarquardt<Functor> lm(f);
    // Eigen counts the trial steps (functor calls) against maxfev; each iteration also takes
    // one Jacobian (n + 1 rollouts): the budget is about max_iterations (n + 2) rollouts.
    lm.parameters.maxfev = options.max_iterations;
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(n);
    lm.minimize(theta);
    const ModelParams fitted = problem.params(theta);
    const auto after = problem.errors(problem.rollout(fitted));
    // Keep the start if the fit did not improve the objective (noise, a flat direction).
    const auto objective = [&](const std::pair<double, double>& e) {
      return e.first * e.first + options.one_period_weight * e.second * e.second;
    };
    Eigen::MatrixXd J;
    f.df(theta, J);
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
    result.condition = sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1) : std::numeric_limits<double>::infinity();
    if (objective(after) < objective(before)) {
      result.params = fitted;
      result.trajectory_after = after.first;
      result.one_period_after = after.second;
    } else {
      result.trajectory_after = before.first;
      result.one_period_after = before.second;
    }
  } else {
    result.trajectory_after = before.first;
    result.one_period_after = before.second;
  }
  result.params.dt = start.dt;
  result.evaluations = problem.evaluations;
  return result;
}

OnlineIdentifier::OnlineIdentifier(std::shared_ptr<const Model> model, std::vector<int> nodes, int steps_per_period,
                                   OnlineIdentifyOptions options)
    : model_(std::move(model)),
      nodes_(std::move(nodes)),
      steps_(steps_per_period),
      options_(options),
      window_error_(std::numeric_limits<double>::quiet_NaN()),
      window_error_start_(std::numeric_limits<double>::quiet_NaN()) {
  MSM_CHECK_ARG(model_ != nullptr, "OnlineIdentifier: no model");
  MSM_CHECK_ARG(!nodes_.empty(), "OnlineIdentifier: no measured node");
  for (int n : nodes_)
    MSM_CHECK_ARG(n >= 0 && n < model_->num_nodes(), "OnlineIdentifier: node ", n, " is not a node of the model (",
                  model_->num_nodes(), " nodes)");
  MSM_CHECK_ARG(steps_ >= 1, "OnlineIdentifier: steps per period must be >= 1, got ", steps_);
  // Log-factor 0 must be the start model itself: a model without spring damping has no
  // log-factor of its c (0), so c is refined only when the start has some.
  if (model_->params().spring_damping <= 0) options_.fit.fit_spring_damping = false;
  const OnlineIdentifyOptions& o = options_;
  const int n = o.fit.fit_stiffness + o.fit.fit_damping + o.fit.fit_spring_damping;
  MSM_CHECK_ARG(n >= 1,
                "identify.online: no parameter to fit (identify.fit_stiffness and fit_damping are false, "
                "and fit_spring_damping needs a model with spring damping)");
  check_keys(o, "OnlineIdentifyOptions");  // each key in its declared range (identify.online_* in a config)
  MSM_CHECK_ARG(o.fd_step > 0 && o.fd_step < 1, "OnlineIdentifyOptions: fd_step must be in (0, 1), got ", o.fd_step);
  start_model_ = model_;
  theta_ = Eigen::VectorXd::Zero(n);
  H_ = Eigen::MatrixXd::Zero(n, n);
  g_ = Eigen::VectorXd::Zero(n);
  rebuild_perturbations();
}

std::shared_ptr<const Model> OnlineIdentifier::build(const Eigen::VectorXd& theta) const {
  try {  // the Model refuses a time step it cannot step stably
    return std::make_shared<const Model>(model_->mesh(), params_at_log_factors(start(), options_.fit, theta),
                                         model_->manipulated(), model_->fixed());
  } catch (const std::invalid_argument&) {
    return nullptr;
  }
}

void OnlineIdentifier::rebuild_perturbations() {
  const Eigen::Index n = theta_.size();
  perturbed_.assign(n, nullptr);
  delta_ = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (const double d : {options_.fd_step, -options_.fd_step}) {  // down if up is unstable
      Eigen::VectorXd t = theta_;
      t[i] += d;
      if (std::abs(t[i]) > kMaxLogFactor) continue;  // outside the clamp: no sensitivity that way
      if ((perturbed_[i] = build(t))) {
        delta_[i] = d;
        break;
      }
    }
}

Eigen::Matrix3Xd OnlineIdentifier::rollout(const Model& m, const Data& state, const Eigen::Matrix3Xd& u) const {
  Data d(m);
  d.set_state(state.x, state.x_prev);
  d.set_external_force(state.external_force());
  d.time = state.time;
  advance(m, d, u, steps_);
  Eigen::Matrix3Xd p(3, nodes_.size());
  for (size_t q = 0; q < nodes_.size(); ++q) p.col(q) = d.x.col(nodes_[q]);
  return p;
}

void OnlineIdentifier::begin_period(const Data& state, const Eigen::Ref<const Eigen::Matrix3Xd>& u,
                                    const Eigen::Ref<const Eigen::Matrix3Xd>& measured) {
  model_->check(state, "OnlineIdentifier.begin_period");
  MSM_CHECK_SIZE("OnlineIdentifier.begin_period u", u.rows(), u.cols(), 3, model_->num_manipulated());
  MSM_CHECK_SIZE("OnlineIdentifier.begin_period measured", measured.rows(), measured.cols(), 3,
                 static_cast<Eigen::Index>(nodes_.size()));
  pending_ = false;
  if (!measured.allFinite() || !u.allFinite()) return;
  const Eigen::Matrix3Xd command = u;
  Eigen::Matrix3Xd start(3, nodes_.size());
  for (size_t q = 0; q < nodes_.size(); ++q) start.col(q) = state.x.col(nodes_[q]);
  try {
    predicted_ = rollout(*model_, state, command) - start;
    predicted_start_ = start_model_ == model_ ? predicted_ : rollout(*start_model_, state, command) - start;
    const Eigen::Index n = theta_.size(), Q3 = 3 * static_cast<Eigen::Index>(nodes_.size());
    sensitivity_ = Eigen::MatrixXd::Zero(Q3, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!perturbed_[i]) continue;
      const Eigen::Matrix3Xd dp = (rollout(*perturbed_[i], state, command) - start - predicted_) / delta_[i];
      sensitivity_.col(i) = Eigen::Map<const Eigen::VectorXd>(dp.data(), Q3);
    }
  } catch (const std::exception&) {  // a rollout diverged: this period tells nothing
    return;
  }
  if (!predicted_.allFinite() || !predicted_start_.allFinite() || !sensitivity_.allFinite()) return;
  measured_before_ = measured;
  pending_ = true;
}

std::shared_ptr<const Model> OnlineIdentifier::end_period(const Eigen::Ref<const Eigen::Matrix3Xd>& measured) {
  if (!pending_) return nullptr;
  pending_ = false;
  MSM_CHECK_SIZE("OnlineIdentifier.end_period measured", measured.rows(), measured.cols(), 3,
                 static_cast<Eigen::Index>(nodes_.size()));
  if (!measured.allFinite()) return nullptr;
  const Eigen::Matrix3Xd residual = (measured - measured_before_) - predicted_;
  const Eigen::Map<const Eigen::VectorXd> r(residual.data(), residual.size());
  const double f = options_.forgetting;
  H_ = f * H_ + sensitivity_.transpose() * sensitivity_;
  g_ = f * g_ + sensitivity_.transpose() * r;
  ++observed_;
  const double Q = static_cast<double>(nodes_.size());
  window_sum_ += residual.colwise().squaredNorm().sum() / Q;
  window_sum_start_ += ((measured - measured_before_) - predicted_start_).colwise().squaredNorm().sum() / Q;
  if (++window_count_ == options_.every) {
    window_error_ = std::sqrt(window_sum_ / window_count_);
    window_error_start_ = std::sqrt(window_sum_start_ / window_count_);
    window_sum_ = window_sum_start_ = 0;
    window_count_ = 0;
  }
  if (observed_ % options_.every != 0) return nullptr;
  // Regularised Gauss-Newton: the prior keeps a parameter the data do not see where it is.
  const double w = (options_.noise / options_.prior) * (options_.noise / options_.prior);
  const Eigen::MatrixXd A = H_ + w * Eigen::MatrixXd::Identity(H_.rows(), H_.cols());
  Eigen::VectorXd step = A.ldlt().solve(g_);
  if (!step.allFinite()) return nullptr;
  const double largest = step.cwiseAbs().maxCoeff();
  if (largest > options_.max_step) step *= options_.max_step / largest;  // keeps the direction
  for (int tries = 0; tries < 4; ++tries, step *= 0.5) {
    const Eigen::VectorXd theta = (theta_ + step).cwiseMax(-kMaxLogFactor).cwiseMin(kMaxLogFactor);
    if ((theta - theta_).cwiseAbs().maxCoeff() < 1e-3) return nullptr;  // nothing worth a new model
    std::shared_ptr<const Model> m = build(theta);
    if (!m) continue;             // unstable at the twin's time step: a shorter step
    g_ -= H_ * (theta - theta_);  // the residuals relinearised at the new parameters
    theta_ = theta;
    model_ = std::move(m);
    rebuild_perturbations();
    ++updates_;
    return model_;
  }
  return nullptr;
}

}  // namespace msm
