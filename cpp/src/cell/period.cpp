// The stages of one period in order (period.hpp): sense, perceive, measure the feature,
// control, filter, act, advance the twin and the simulated world.
#include "period.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "msm/core/check.hpp"

namespace msm {
namespace detail {

/// Sense, perceive, measure the feature, control, filter, act: period h into `r`. A fault
/// ends the run after this period is recorded; an exception ends it before (not recorded).
Fault Loop::step(long h, double wall0, PeriodRecord& r) {
  const double t_start = wall_clock_();
  r.tools = st_.robot->tool_poses();
  Measurement meas = [&] {
    const StageTimer t(wall_clock_, stage("sense"));
    return st_.sensor->acquire(r.time);
  }();
  const PerceptionStatus status = [&] {
    const StageTimer t(wall_clock_, stage("perceive"));
    return st_.perception->update(meas, *st_.twin);
  }();
  const Percept& p = st_.perception->percept();
  perceived(status, p, r);
  Eigen::Matrix3Xd u;
  Fault fault;
  bool have_command = false;
  if (r.measured) {
    measure(p, r);
    const StageTimer t(wall_clock_, stage("control"));
    have_command = control(r, u, fault);
  } else {
    lost(status, p, r);
  }
  carry_.predicted.resize(0);
  carry_.predicted_points.resize(3, 0);
  bool overrun = false;
  const SafetyOutcome out = [&] {
    const StageTimer t(wall_clock_, stage("safety"));
    return filter(have_command ? &u : nullptr, status, p, h, wall0, t_start, r, overrun);
  }();
  acc_.safety(out, overrun);
  for (Eigen::Index l = 0; !fault.any() && l < r.tools.cols(); ++l)
    if (!r.tools.col(l).allFinite())  // where the arms are is unknown: nothing is sent to them
      fault.detail = detail::concat("robot: tool ", l, "'s pose is not finite (", st_.robot->name(), ")");
  if (!fault.any()) {
    act(r, p, fault);
  } else {
    halt_.now(r.time);  // nothing moves
  }
  if (!fault.any() && !out.stop.empty()) {
    fault.reason = EndReason::kSafety;
    fault.detail = out.stop.rfind("safety: ", 0) == 0 ? out.stop.substr(8) : out.stop;
  }
  if (world_ && !fault.plant_failed) {  // no metrics of a failed plant
    const PlantMetrics pm = world_->plant().metrics();
    r.reaction = pm.reaction_forces;
    r.max_stretch = pm.max_stretch;
    r.plant_inversions = pm.inversions;
  }
  frames_ = std::move(meas.frames);
  return fault;
}

/// The stop criteria on what the cell knows (the measured error): true when the run ends.
bool Loop::judge(const PeriodRecord& r) {
  if (!r.measured) return false;
  const bool within = o_.converge_fraction > 0
                          ? r.feature_error <= o_.converge_fraction * s_.initial_feature_error
                          : (r.measurement - target_).colwise().norm().maxCoeff() < o_.converge_threshold;
  if (within) {
    if (converged_since_ < 0) converged_since_ = r.time;
    if (r.time - converged_since_ + clock_.period() >= o_.converge_hold) {
      s_.time_to_converge_s = converged_since_;
      set_end(s_, EndReason::kConverged);
      return true;
    }
  } else {
    converged_since_ = -1;
  }
  if (r.error_measured > o_.diverge_error) {
    set_end(s_, EndReason::kDiverged, "error " + std::to_string(r.error_measured) + " m > run.diverge_error");
    return true;
  }
  return false;
}

void Loop::perceived(PerceptionStatus status, const Percept& p, PeriodRecord& r) {
  r.measured = status == PerceptionStatus::kOk;
  r.perception_status = static_cast<unsigned char>(status);
  r.point_states = p.point_states;
  acc_.perception(status);
  copy_cloud_figures(p, r);
}

/// The feature of a measured period, the last period's prediction judged, the online
/// identifier fed.
void Loop::measure(const Percept& p, PeriodRecord& r) {
  st_.feature->track(p.points);
  s_now_ = st_.feature->measure(p);
  r.feature_error = (s_now_ - s_star_).norm();
  r.hausdorff = hausdorff_distance(p.points, target_);
  r.feature_condition = st_.feature->condition(p.points);
  Carry& c = carry_;
  if (c.previous_s.size() && c.predicted.size()) {  // the last period's prediction against what was measured
    r.measured_motion = (s_now_ - c.previous_s).norm();
    r.prediction_error = (s_now_ - c.previous_s - c.predicted).norm();
    acc_.prediction(r.prediction_error);
  }
  c.previous_s = s_now_;
  c.measured_motion.resize(0);
  c.predicted_motion.resize(0);
  if (c.previous_points.size() && c.predicted_points.size() && c.previous_points.cols() == p.points.cols()) {
    const Eigen::Matrix3Xd d = p.points - c.previous_points;
    c.measured_motion = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
    c.predicted_motion = Eigen::Map<const Eigen::VectorXd>(c.predicted_points.data(), c.predicted_points.size());
  }
  c.previous_points = p.points;
  if (st_.identifier) {  // the last period's motion refines the model; the twin takes a new one
    if (std::shared_ptr<const Model> m = st_.identifier->end_period(p.points)) st_.twin->set_model(std::move(m));
  }
  r.measurement = p.points;
  r.twin_error = p.twin_error;
  r.error_measured = (p.points - target_).norm();
  acc_.measured(r);
}

/// The controller's command into `u` (false, with `fault`, when its model diverged).
bool Loop::control(PeriodRecord& r, Eigen::Matrix3Xd& u, Fault& fault) {
  bool have = false;
  try {
    u = st_.controller->update(s_now_, s_star_, *st_.twin, r.time);
    MSM_CHECK_SIZE("controller '" + st_.controller->name() + "'.update() result", u.rows(), u.cols(), 3, M_);
    have = true;
  } catch (const DivergenceError& e) {
    fault.detail = std::string("the controller's model diverged: ") + e.what();
  }
  const ControllerDiagnostics d = st_.controller->diagnostics();
  acc_.controller(d, r);
  if (world_ && o_.stability_check && d.A_pinv.size()) {
    const Eigen::MatrixXd A_true = world_->plant().true_jacobian(clock_.period());
    if (A_true.size() && A_true.rows() == d.A_pinv.cols() && A_true.cols() == d.A_pinv.rows())
      r.stability_margin = stability_margin(A_true, d.A_pinv);
  }
  return have;
}

/// A lost measurement: the others as found when one marker was lost (the log says which).
void Loop::lost(PerceptionStatus status, const Percept& p, PeriodRecord& r) {
  r.measurement = status == PerceptionStatus::kMarkerLost && p.points.cols() == Q_
                      ? p.points
                      : Eigen::Matrix3Xd::Constant(3, Q_, std::numeric_limits<double>::quiet_NaN());
  ++s_.lost_measurements;  // tools held still this period
  carry_.lost();
  if (st_.identifier) st_.identifier->discard();
}

/// The command sent; the twin, the controller's history and the world advanced with it.
void Loop::act(PeriodRecord& r, const Percept& p, Fault& fault) {
  try {
    {
      const StageTimer t(wall_clock_, stage("act"));
      const std::map<std::string, int> events_before = st_.robot->events();
      halt_.moved();
      st_.robot->send(r.command, r.time);
      r.robot_events = new_events(events_before, st_.robot->events());
    }
    {
      const StageTimer t(wall_clock_, stage("twin"));
      const Eigen::Matrix3Xd x_before = st_.twin->positions(st_.feature->nodes());
      const Eigen::VectorXd s_before = st_.feature->value(x_before);
      if (st_.identifier && r.measured) st_.identifier->begin_period(st_.twin->data(), r.command, p.points);
      st_.twin->advance(r.command);
      const Eigen::Matrix3Xd x_after = st_.twin->positions(st_.feature->nodes());
      carry_.predicted = st_.feature->value(x_after) - s_before;
      carry_.predicted_points = x_after - x_before;
      st_.controller->applied(r.command);
    }
    if (world_) {
      const StageTimer t(wall_clock_, stage("world"));
      world_->advance();
    }
  } catch (const DivergenceError& e) {
    fault = {EndReason::kFault, std::string("diverged: ") + e.what(), true};
  } catch (const PlantFault& e) {
    halt_.now(r.time);
    fault = {EndReason::kFault, std::string("plant: ") + e.what(), true};
  }
}

}  // namespace detail
}  // namespace msm
