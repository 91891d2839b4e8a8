#include "msm/cell/cell.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "msm/core/check.hpp"

namespace msm {

namespace {
double error_norm(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& target) { return (x - target).norm(); }
double max_feature_error(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& target) {
  return (x - target).colwise().norm().maxCoeff();
}
}  // namespace

RunSummary run_loop(Plant& plant, Sensor& sensor, Controller& controller, const Eigen::Matrix3Xd& target,
                    const RunOptions& o, RunLogger* logger, const std::string& scenario) {
  MSM_CHECK_ARG(o.period > 0, "run.period must be > 0 s, got ", o.period);
  MSM_CHECK_ARG(o.duration > 0, "run.duration must be > 0 s, got ", o.duration);
  MSM_CHECK_ARG(o.max_tool_speed > 0, "tools.max_speed must be > 0 m/s, got ", o.max_tool_speed);
  MSM_CHECK_ARG(plant.num_tools() == controller.num_tools(), "the plant has ", plant.num_tools(),
                " tools but the controller ", controller.num_tools());
  MSM_CHECK_ARG(plant.num_features() == controller.num_features(), "the plant has ", plant.num_features(),
                " features but the controller ", controller.num_features());
  MSM_CHECK_SIZE("target", target.rows(), target.cols(), 3, plant.num_features());
  controller.set_target(target);
  const auto wall0 = std::chrono::steady_clock::now();
  RunSummary s;
  s.scenario = scenario;
  s.controller = controller.name();
  s.end_reason = "time_limit";
  const int M = plant.num_tools(), Q = plant.num_features();
  const int periods = static_cast<int>(std::lround(o.duration / o.period));
  double converged_since = -1;
  double next_progress = 0;
  Eigen::Matrix3Xd truth = plant.features();
  s.initial_error_m = error_norm(truth, target);
  for (int h = 0; h < periods; ++h) {
    PeriodRecord r;
    r.period = h;
    r.time = h * o.period;
    r.truth = truth;
    r.target = target;
    r.error = error_norm(truth, target);
    r.command = Eigen::Matrix3Xd::Zero(3, M);
    std::string fault;
    const std::optional<Eigen::Matrix3Xd> meas = sensor.measure(truth, r.time);
    r.measured = meas.has_value() && meas->allFinite() && meas->cols() == Q;
    if (r.measured) {
      r.measurement = *meas;
      r.error_measured = error_norm(*meas, target);
      try {
        Eigen::Matrix3Xd u = controller.update(Measurement{r.time, *meas});
        if (!u.allFinite()) {
          fault = "fault: the controller produced a non-finite command (not sent)";
        } else {
          for (int l = 0; l < M; ++l) {
            const double speed = u.col(l).norm();
            if (speed > o.max_tool_speed) {
              u.col(l) *= o.max_tool_speed / speed;
              r.saturated = true;
            }
          }
          r.command = u;
        }
      } catch (const DivergenceError& e) {
        fault = std::string("fault: the controller's model diverged: ") + e.what();
      }
      const ControllerDiagnostics d = controller.diagnostics();
      r.rank = d.rank;
      r.sigma_min = d.sigma_min;
      if (o.stability_check && d.A_pinv.size()) {
        const Eigen::MatrixXd A_true = plant.true_jacobian(o.period);
        if (A_true.size() && A_true.rows() == d.A_pinv.cols() && A_true.cols() == d.A_pinv.rows())
          r.stability_margin = stability_margin(A_true, d.A_pinv);
      }
    } else {
      r.measurement = Eigen::Matrix3Xd::Constant(3, Q, std::numeric_limits<double>::quiet_NaN());
      ++s.lost_measurements;  // tools held still this period
    }
    if (fault.empty()) {
      try {
        controller.applied(r.command);
        truth = plant.step(r.command, o.period);
      } catch (const DivergenceError& e) {
        fault = std::string("fault: diverged: ") + e.what();
      }
    } else {
      controller.applied(Eigen::Matrix3Xd::Zero(3, M));  // nothing moves; the model stays consistent
    }
    if (fault.empty()) {  // a diverged plant has no meaningful metrics
      const PlantMetrics pm = plant.metrics();
      r.reaction = pm.reaction_forces;
      r.max_stretch = pm.max_stretch;
    }
    s.max_tool_speed_mps = std::max(s.max_tool_speed_mps, r.command.colwise().norm().maxCoeff());
    if (r.reaction.size()) s.max_reaction_force_N = std::max(s.max_reaction_force_N, r.reaction.colwise().norm().maxCoeff());
    if (std::isfinite(r.max_stretch)) s.max_stretch_ratio = std::max(s.max_stretch_ratio, r.max_stretch);
    s.saturated_periods += r.saturated;
    if (logger) {
      logger->record(r);
      if (o.log_nodes_every > 0 && h % o.log_nodes_every == 0) logger->nodes(r.time, plant.nodes());
    }
    s.periods = h + 1;
    s.final_stretch_ratio = r.max_stretch;
    s.final_error_m = fault.empty() ? error_norm(truth, target) : r.error;
    if (o.progress_every > 0 && r.time >= next_progress) {
      std::printf("  t = %6.2f s  period %5d  error %8.3f mm%s\n", r.time, h, 1e3 * r.error,
                  r.measured ? "" : "  (measurement lost)");
      std::fflush(stdout);
      next_progress += o.progress_every;
    }
    if (!fault.empty()) {
      s.end_reason = fault;
      break;
    }
    // Stop criteria on what the cell knows: the measured error.
    if (r.measured) {
      if (max_feature_error(r.measurement, target) < o.converge_threshold) {
        if (converged_since < 0) converged_since = r.time;
        if (r.time - converged_since + o.period >= o.converge_hold) {
          s.converged = true;
          s.time_to_converge_s = converged_since;
          s.end_reason = "converged";
          break;
        }
      } else {
        converged_since = -1;
      }
      if (r.error_measured > o.diverge_error) {
        s.end_reason = "diverged: error " + std::to_string(r.error_measured) + " m > run.diverge_error";
        break;
      }
    }
  }
  s.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  s.realtime_factor = s.wall_time_s > 0 ? s.periods * o.period / s.wall_time_s : 0;
  if (logger) logger->finish(s);
  return s;
}

Eigen::Matrix3Xd teach_by_showing(Plant& plant, const std::vector<ToolMotion>& motions, double settle, double period) {
  MSM_CHECK_ARG(settle >= 0, "target.teach.settle must be >= 0 s, got ", settle);
  plant.reset();
  for (size_t k = 0; k < motions.size(); ++k) {
    MSM_CHECK_SIZE("target.teach.motions[" + std::to_string(k) + "].velocities", motions[k].velocities.rows(),
                   motions[k].velocities.cols(), 3, plant.num_tools());
    const int n = static_cast<int>(std::lround(motions[k].duration / period));
    for (int i = 0; i < n; ++i) plant.step(motions[k].velocities, period);
  }
  const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, plant.num_tools());
  for (int i = 0; i < static_cast<int>(std::lround(settle / period)); ++i) plant.step(still, period);
  const Eigen::Matrix3Xd taught = plant.features();
  plant.reset();
  return taught;
}

}  // namespace msm
