#pragma once
// The run's summary as the loop builds it (internal to cpp/src/cell): its fixed part before
// the first period, its running figures fed one period at a time, its closing part.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

#include "msm/cell/loop.hpp"

namespace msm {
namespace detail {

/// The summary's fixed part: what ran, before the first period.
RunSummary start_summary(const Stages& st, const std::string& scenario);

/// The summary's closing part: the online identifier's figures, the robot's events, times.
void close_summary(RunSummary& s, const Stages& st, const QuasiStaticStats& qs_start, double wall_time, double period,
                   const std::map<std::string, double>& phases);

/// The summary's running figures, fed one period at a time.
class SummaryAccumulator {
 public:
  explicit SummaryAccumulator(RunSummary& s) : s_(s) {}

  void perception(PerceptionStatus status) {
    if (status != PerceptionStatus::kOk) ++s_.perception_statuses[status_name(status)];
  }
  void measured(const PeriodRecord& r) {
    if (!(s_.min_feature_condition <= r.feature_condition)) s_.min_feature_condition = r.feature_condition;
    if (!std::isfinite(s_.initial_feature_error)) {
      s_.initial_feature_error = r.feature_error;
      s_.initial_hausdorff_m = r.hausdorff;
    }
    s_.final_feature_error = r.feature_error;
    s_.final_hausdorff_m = r.hausdorff;
    if (std::isfinite(r.twin_error)) {
      s_.max_twin_error_m =
          std::isfinite(s_.max_twin_error_m) ? std::max(s_.max_twin_error_m, r.twin_error) : r.twin_error;
      s_.final_twin_error_m = r.twin_error;
    }
    if (!std::isfinite(initial_measured_)) initial_measured_ = r.error_measured;
    final_measured_ = r.error_measured;
    ++measured_periods_;
  }
  void prediction(double error) {
    prediction_sum_ += error;
    ++prediction_count_;
  }
  void controller(const ControllerDiagnostics& d, PeriodRecord& r) {
    r.rank = d.rank;
    if (d.rank >= 0) {
      s_.min_rank = s_.min_rank < 0 ? d.rank : std::min(s_.min_rank, d.rank);
      s_.max_rank = std::max(s_.max_rank, d.rank);
    }
    r.sigma_min = d.sigma_min;
    r.gain = d.gain;
    s_.gain_held_periods += d.gain_held;
    if (!d.qp) return;
    r.qp_status = d.qp->status;
    r.qp_iterations = d.qp->iterations;
    r.qp_active = d.qp->active;
    r.qp_time = d.qp->predict_time_s + d.qp->solve_time_s;
    r.qp_slack = d.qp->slack;
    if (d.qp->status != 0) ++s_.qp_statuses[qp_status_name(d.qp->status)];
    static const char* const slack_names[] = {"stretch", "force", "workspace"};
    for (int f = 0; f < 3; ++f)
      if (d.qp->slack[f] > 1e-9) ++s_.qp_slack_periods[slack_names[f]];
    if (!(s_.max_qp_time_s >= r.qp_time)) s_.max_qp_time_s = r.qp_time;
  }
  void safety(const SafetyOutcome& out, bool overrun) {
    s_.held_periods += out.held;
    s_.ill_conditioned_periods += out.ill_conditioned;
    s_.halted_periods += out.halted;
    s_.non_finite_periods += out.non_finite;
    s_.overruns += overrun;
  }
  /// A finished period (recorded or not by the logger).
  void period(const PeriodRecord& r) {
    s_.max_tool_speed_mps = std::max(s_.max_tool_speed_mps, r.command.colwise().norm().maxCoeff());
    if (r.reaction.size()) raise(s_.max_reaction_force_N, r.reaction.colwise().norm().maxCoeff());
    if (std::isfinite(r.max_stretch)) raise(s_.max_stretch_ratio, r.max_stretch);
    s_.saturated_periods += r.saturated;
  }
  /// The run is over: the means and, ending at the time limit, what happened in words.
  void finish(double period) {
    if (prediction_count_) s_.mean_prediction_error_m = prediction_sum_ / prediction_count_;
    if (s_.end != EndReason::kTimeLimit || s_.periods == 0) return;
    if (measured_periods_ == 0) {
      set_end(
          s_, EndReason::kTimeLimit,
          "nothing was measured in " + std::to_string(s_.periods) + " periods (" + format(s_.periods * period) + " s)");
    } else if (final_measured_ > kGrew * initial_measured_ && initial_measured_ > 0) {
      set_end(s_, EndReason::kTimeLimit,
              "the measured error grew " + format(final_measured_ / initial_measured_) + "x, " +
                  format(1e3 * initial_measured_) + " -> " + format(1e3 * final_measured_) + " mm");
    }
  }
  double initial_measured() const { return initial_measured_; }

 private:
  static constexpr double kGrew = 1.1;  ///< a final error this many times the first is reported as grown
  static void raise(double& max, double v) {
    if (!(max >= v)) max = v;
  }
  static std::string format(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return b;
  }
  RunSummary& s_;
  double prediction_sum_ = 0;
  int prediction_count_ = 0, measured_periods_ = 0;
  double initial_measured_ = std::numeric_limits<double>::quiet_NaN(), final_measured_ = initial_measured_;
};

}  // namespace detail
}  // namespace msm
