#pragma once
/// @file Identification of the model's dynamic parameters from the object's measured response
/// (issue "An honest simulated world"; thesis 4.1.2 estimates the stiffness only, 6.2.1.1
/// names the damping as future work).
///
/// A short excitation of the tools (every tool axis a sine of its own whole number of
/// cycles over the excitation, so that every tool is back where it started, then a still
/// settling phase) is applied to the object and its feature points are measured every
/// period. The model, started from its own rest, is driven by the same commands; its
/// stiffness (a factor on every spring's k), its absolute damping D and its spring damping c
/// are fitted (Levenberg-Marquardt on log-parameters, Eigen's) so that its feature
/// trajectory, displacement from the start, matches the measured one, with the one-period
/// motions weighted in too. Reported: the one-period and the trajectory RMS errors before
/// and after.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <vector>

#include "msm/core/keys.hpp"
#include "msm/model/model.hpp"

namespace msm {

/// Coarse starting values from the material (documented in docs/numerics.md): the springs
/// store the material's energy under a uniform strain, k = E V / sum_s l_s^2 (V the mesh's
/// volume or area times 1 m, l_s the rest lengths); m = rho V / N per node; D = 2 sqrt(m k)
/// by (4.4); no spring damping. Throws std::invalid_argument on E, rho <= 0.
ModelParams params_from_material(const Mesh& mesh, double young, double density);

/// The excitation: tool l, axis a (index i = 3 l + a) moves at speed sin(2 pi (i + 1) t / T)
/// for t in [0, T) (T = `periods` control periods), so every tool returns to its start;
/// then `settle_periods` still periods. One 3 x M command per period.
std::vector<Eigen::Matrix3Xd> excitation_commands(int num_tools, double speed, int periods, int settle_periods,
                                                  double period, int dim = 3);

struct IdentifyOptions {
  bool fit_stiffness = true;
  bool fit_damping = true;
  bool fit_spring_damping = true;
  double one_period_weight = 3.0;  ///< weight of the one-period motion residuals beside the trajectory's
  int max_iterations = 12;         ///< Levenberg-Marquardt trial steps (each iteration adds a Jacobian)
  double settle = 0.0;             ///< s the model settles (under its gravity) before the excitation

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.boolean("fit_stiffness", &IdentifyOptions::fit_stiffness, "fit a factor on the model's stiffness");
    v.boolean("fit_damping", &IdentifyOptions::fit_damping, "fit the absolute damping D");
    v.boolean("fit_spring_damping", &IdentifyOptions::fit_spring_damping, "fit the spring damping c");
    v.integer("max_iterations", &IdentifyOptions::max_iterations, 1, 1000, "Levenberg-Marquardt iterations");
    v.number("one_period_weight", &IdentifyOptions::one_period_weight, kNonNegative, "",
             "weight of the one-period motion residuals beside the trajectory's");
  }
};

struct IdentificationResult {
  ModelParams params;                                  ///< the fitted parameters (dt as given)
  double one_period_before = 0, one_period_after = 0;  ///< RMS one-period motion error per point, m
  double trajectory_before = 0, trajectory_after = 0;  ///< RMS displacement error per point, m
  int evaluations = 0;                                 ///< model rollouts
  /// The fit's sensitivity at the result: the condition number of the residuals' Jacobian in
  /// the fitted log-factors (sigma_max / sigma_min; 1 for one parameter, NaN when nothing was
  /// fitted). Large (> 1e3): a combination of the parameters is barely seen by the data.
  double condition = std::numeric_limits<double>::quiet_NaN();
};

/// Bound of every log-factor: beyond a factor e^3 (20) of its start a fit is chasing noise
/// along a flat direction.
inline constexpr double kMaxLogFactor = 3.0;

/// The parameters at log-factors `theta` over the enabled ones of `fit` (stiffness, D, c in
/// that order), each clamped to within a factor e^kMaxLogFactor of its start: every spring's k
/// scaled by e^theta_k, D = start.damping e^theta_D, c = spring_damping_reference(start)
/// e^theta_c. The one map from a fit's unknowns to a model, offline and online.
ModelParams params_at_log_factors(const ModelParams& start, const IdentifyOptions& fit, const Eigen::VectorXd& theta);
/// The spring damping that log-factor 0 stands for: start's, or a tenth of its D when it has
/// none (so that a model without spring damping can be given some).
double spring_damping_reference(const ModelParams& start);

/// Fits `start`'s stiffness / damping / spring damping (those enabled) so that the model on
/// `mesh` (tools and fixed nodes as given, features at `features`) driven by `commands`
/// (one 3 x M per period of `period` s, each period `substeps_for(params)` model steps of
/// period / that) reproduces `measured` (3 x Q per period, the first taken before the first
/// command: commands.size() + 1 of them). A candidate the scheme cannot step stably at the
/// sub-step of `start` is sub-stepped further. Throws std::invalid_argument on bad sizes.
IdentificationResult identify_dynamics(const Mesh& mesh, const ModelParams& start, const std::vector<int>& tools,
                                       const std::vector<int>& fixed, const std::vector<int>& features, double period,
                                       int steps_per_period, const std::vector<Eigen::Matrix3Xd>& commands,
                                       const std::vector<Eigen::Matrix3Xd>& measured, const IdentifyOptions& options);

/// Options of the online identification (identify.online): the parameters enabled in `fit`
/// are refined during servoing from each period's measured motion.
struct OnlineIdentifyOptions {
  IdentifyOptions fit;       ///< which parameters (fit_stiffness, fit_damping, fit_spring_damping)
  int every = 10;            ///< periods between parameter updates
  double forgetting = 0.98;  ///< weight per period of what was observed before (1: no forgetting)
  double noise = 3e-4;       ///< m: std of one coordinate of a measured one-period motion
  double prior = 0.5;        ///< std of a log-parameter's change per update the prior allows
  double max_step = 0.3;     ///< largest change of a log-parameter per update
  double fd_step = 0.1;      ///< log-parameter step of the sensitivities

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.integer("every", &OnlineIdentifyOptions::every, 1, 100000, "periods between the online updates of the model");
    v.number("forgetting", &OnlineIdentifyOptions::forgetting, {0, 1, true}, "",
             "weight per period of the periods observed before (1: none forgotten)");
    v.number("noise", &OnlineIdentifyOptions::noise, kPositive, "m",
             "std of one coordinate of a measured one-period motion (the prior's weight)");
    v.number("prior", &OnlineIdentifyOptions::prior, kPositive, "",
             "std of a log-parameter's change per update allowed by the prior");
    v.number("max_step", &OnlineIdentifyOptions::max_step, kPositive, "",
             "largest change of a log-parameter per update");
  }
};

/// Online identification (issue "An honest simulated world"): while the loop servoes, the
/// model's stiffness factor, D and c (those enabled) are refined so that its one-period
/// prediction of the measured nodes' motion matches the measured motion. Every period, from
/// the twin's state and the command sent, the model and one perturbation per parameter are
/// rolled out over the period (the sensitivities by forward differences in the
/// log-parameters); with the measured motion they add to normal equations that forget at
/// `forgetting` per period; every `every` periods a regularised Gauss-Newton step (the prior
/// weight (noise / prior)^2, each log-parameter moved by at most max_step, the model kept
/// stable at its time step) gives the new model, which the twin and the controller take. The
/// cost is (n + 2) model periods per period for n parameters (the start model's prediction
/// is kept for the report). The spring damping is refined only when the start model has some
/// (log-factor 0 is the start model; a c of 0 has no log-factor); a candidate the twin cannot
/// step stably at its time step is not taken (the step halved, up to 4 times).
class OnlineIdentifier {
 public:
  /// `model`: the twin's model at the start (its parameters are log-factor 0; its dt, tools
  /// and fixed nodes kept); `nodes`: the twin's node of each measured point;
  /// `steps_per_period`: the twin's steps per period. Throws std::invalid_argument naming
  /// the option on bad options.
  OnlineIdentifier(std::shared_ptr<const Model> model, std::vector<int> nodes, int steps_per_period,
                   OnlineIdentifyOptions options = {});

  /// The coming period: the twin's state `state` (of model()), the command `u` (3 x M, m/s)
  /// and the points measured now (3 x Q, m). Rolls out the model and its perturbations.
  void begin_period(const Data& state, const Eigen::Ref<const Eigen::Matrix3Xd>& u,
                    const Eigen::Ref<const Eigen::Matrix3Xd>& measured);
  /// The points measured at the end of the period begun last (3 x Q): adds it to the fit.
  /// Returns the new model when this period's update changed it (nullptr otherwise). A
  /// non-finite measurement, or no period begun, adds nothing.
  std::shared_ptr<const Model> end_period(const Eigen::Ref<const Eigen::Matrix3Xd>& measured);
  /// Drops the period begun (its end was not measured).
  void discard() { pending_ = false; }

  const Model& model() const { return *model_; }
  std::shared_ptr<const Model> model_ptr() const { return model_; }
  int num_points() const { return static_cast<int>(nodes_.size()); }
  const std::vector<int>& nodes() const { return nodes_; }
  const ModelParams& start() const { return start_model_->params(); }
  /// The current log-factors (stiffness, D, c: the enabled ones).
  const Eigen::VectorXd& log_factors() const { return theta_; }
  int updates() const { return updates_; }        ///< updates that changed the model
  int observations() const { return observed_; }  ///< periods added to the fit
  /// RMS per point of the one-period prediction error over the last `every` periods
  /// observed, of the model then in use and of the start model on the same periods: the
  /// identification's before and after (NaN until `every` periods were observed).
  double window_error() const { return window_error_; }
  double window_error_start() const { return window_error_start_; }
  const OnlineIdentifyOptions& options() const { return options_; }

 private:
  std::shared_ptr<const Model> build(const Eigen::VectorXd& theta) const;  ///< nullptr: unstable or refused
  void rebuild_perturbations();
  Eigen::Matrix3Xd rollout(const Model& m, const Data& state, const Eigen::Matrix3Xd& u) const;

  std::shared_ptr<const Model> model_;
  std::vector<int> nodes_;
  int steps_;
  OnlineIdentifyOptions options_;
  std::shared_ptr<const Model> start_model_;  ///< log-factor 0
  Eigen::VectorXd theta_;
  std::vector<std::shared_ptr<const Model>> perturbed_;  ///< one per parameter (nullptr: none stable)
  Eigen::VectorXd delta_;                                ///< the step each perturbation took
  Eigen::MatrixXd H_;                                    ///< J^T J, forgetting
  Eigen::VectorXd g_;                                    ///< J^T r, forgetting
  bool pending_ = false;
  Eigen::Matrix3Xd measured_before_, predicted_, predicted_start_;  ///< 3 x Q
  Eigen::MatrixXd sensitivity_;                                     ///< 3Q x n
  int observed_ = 0, updates_ = 0;
  double window_sum_ = 0, window_sum_start_ = 0;
  int window_count_ = 0;
  double window_error_, window_error_start_;
};

}  // namespace msm
