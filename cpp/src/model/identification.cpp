#include "msm/model/identification.hpp"

#include <Eigen/LU>
#include <unsupported/Eigen/NonLinearOptimization>

#include <cmath>

#include "msm/core/check.hpp"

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
    for (int c = 0; c < 3; ++c) d.col(c) = mesh.nodes.col(mesh.tetrahedra(c + 1, e)) - mesh.nodes.col(mesh.tetrahedra(0, e));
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
  double c_ref;
  int evaluations = 0;

  /// The parameters of log-factors theta over the enabled ones, each within a factor e^3
  /// (20) of its start: beyond, the fit is chasing noise along a flat direction.
  ModelParams params(const Eigen::VectorXd& theta_in) const {
    const Eigen::VectorXd theta = theta_in.cwiseMax(-3.0).cwiseMin(3.0);
    ModelParams p = start;
    int i = 0;
    if (options.fit_stiffness) {
      p.stiffness *= std::exp(theta[i]);
      p.spring_stiffness *= std::exp(theta[i]);
      ++i;
    }
    if (options.fit_damping) p.damping = start.damping * std::exp(theta[i++]);
    if (options.fit_spring_damping) p.spring_damping = c_ref * std::exp(theta[i++]);
    return p;
  }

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
      advance(model, d, still, static_cast<int>(std::lround(options.settle / p.dt)));
      const auto record = [&] {
        Eigen::Matrix3Xd f(3, features.size());
        for (size_t q = 0; q < features.size(); ++q) f.col(q) = d.x.col(features[q]);
        out.push_back(f);
      };
      record();
      for (const Eigen::Matrix3Xd& u : commands) {
        advance(model, d, u, steps * extra);
        record();
      }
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
  const double c_ref = start.spring_damping > 0 ? start.spring_damping : 0.1 * std::max(start.damping, 1e-6);
  Problem problem{mesh, start, tools, fixed, features, period, steps_per_period, commands, measured, options, c_ref};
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

}  // namespace msm
