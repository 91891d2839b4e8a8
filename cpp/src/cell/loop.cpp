#include "msm/cell/loop.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "msm/core/check.hpp"

namespace msm {

namespace {
double error_norm(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& target) { return (x - target).norm(); }
unsigned char safety_bits(const SafetyOutcome& o, bool overrun) {
  return static_cast<unsigned char>((o.held ? kSafetyHeld : 0) | (o.non_finite ? kSafetyNonFinite : 0) |
                                    (o.saturated ? kSafetySaturated : 0) | (o.accel_limited ? kSafetyAccel : 0) |
                                    (o.halted ? kSafetyHalted : 0) | (o.resumed ? kSafetyResumed : 0) |
                                    (o.slowdown < 1 ? kSafetySlowed : 0) | (overrun ? kSafetyOverrun : 0));
}
/// The arms' link chains side by side (3 x A L); empty without arms.
Eigen::Matrix3Xd arm_links(const std::vector<ArmStatus>& arms) {
  Eigen::Index n = 0;
  for (const ArmStatus& a : arms) n += a.chain.cols();
  Eigen::Matrix3Xd out(3, n);
  n = 0;
  for (const ArmStatus& a : arms) {
    out.middleCols(n, a.chain.cols()) = a.chain;
    n += a.chain.cols();
  }
  return out;
}

/// A bit for each event (in the keys' order) whose count grew between `before` and `after`.
unsigned char new_events(const std::map<std::string, int>& before, const std::map<std::string, int>& after) {
  unsigned char bits = 0;
  int k = 0;
  for (const auto& [name, count] : after) {
    const auto b = before.find(name);
    if (k < 8 && count > (b == before.end() ? 0 : b->second)) bits |= static_cast<unsigned char>(1u << k);
    ++k;
  }
  return bits;
}

/// The one place that stops the robot (every arm at once): now() where the loop ends a run
/// early, and on every other way out (the end of the run, an exception) when it goes out of
/// scope; never twice in a row. A stop that fails must not hide the loop's own error.
struct RobotStop {
  Robot& robot;
  double time = 0;   ///< of the period being run
  bool stopped = false;
  void moved() { stopped = false; }
  void now(double t) {
    time = t;
    if (stopped) return;
    stopped = true;
    try {
      robot.stop(t);
    } catch (...) {
    }
  }
  ~RobotStop() { now(time); }
};
}  // namespace

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

RobotLogLayout robot_log_layout(const Robot& robot) {
  RobotLogLayout l;
  const std::vector<ArmStatus> arms = robot.arm_status();
  l.arms = static_cast<int>(arms.size());
  l.chain_points = arms.empty() ? 0 : static_cast<int>(arms.front().chain.cols());
  for (const ArmStatus& a : arms)
    MSM_CHECK_ARG(a.chain.cols() == l.chain_points, "robot '", robot.name(), "': its arms' link chains differ in length (",
                  a.chain.cols(), " and ", l.chain_points, " points)");
  for (const auto& kv : robot.events()) l.events.push_back(kv.first);
  return l;
}

void check_stages(const Stages& st, const Eigen::Matrix3Xd& target) {
  MSM_CHECK_ARG(st.sensor && st.perception && st.twin && st.feature && st.controller && st.safety && st.robot,
                "run_loop: a stage is missing (", !st.sensor ? "sensor" : !st.perception ? "perception" : !st.twin ? "twin"
                : !st.feature ? "feature" : !st.controller ? "controller" : !st.safety ? "safety" : "robot", ")");
  const int M = st.robot->num_tools();
  MSM_CHECK_ARG(st.controller->num_tools() == M, "the robot '", st.robot->name(), "' has ", M, " tools but the controller '",
                st.controller->name(), "' ", st.controller->num_tools());
  MSM_CHECK_ARG(st.twin->num_tools() == M, "the robot '", st.robot->name(), "' has ", M, " tools but the twin ",
                st.twin->num_tools());
  MSM_CHECK_ARG(st.controller->dimension() == st.feature->dimension(), "the feature '", st.feature->name(), "' has ",
                st.feature->dimension(), " values but the controller '", st.controller->name(), "' expects ",
                st.controller->dimension());
  MSM_CHECK_ARG(target.rows() == 3 && target.cols() == static_cast<Eigen::Index>(st.feature->nodes().size()),
                "target: wrong size: expected 3 x ", st.feature->nodes().size(), ", got ", target.rows(), " x ",
                target.cols());
  MSM_CHECK_ARG(target.allFinite(), "target: non-finite position");
  if (st.identifier) {
    MSM_CHECK_ARG(&st.identifier->model() == &st.twin->model(), "run_loop: the online identifier's model is not the "
                  "twin's (build it from twin.model_ptr())");
    MSM_CHECK_ARG(st.identifier->num_points() == target.cols(), "run_loop: the online identifier measures ",
                  st.identifier->num_points(), " points, the percept has ", target.cols());
  }
}

namespace {

/// A period that ends the run: how (the summary's EndReason) and why. `plant_failed`: the
/// plant's state is no shape any more (no metrics, no last nodes in the log).
struct Fault {
  EndReason reason = EndReason::kFault;
  std::string detail;
  bool plant_failed = false;
  bool any() const { return !detail.empty(); }
};

/// What the loop carries from one period to the next: the one-period prediction diagnostic
/// (the twin's feature motion over a period under the command sent against the measured
/// one, known at the next measurement) and the same in points (m) for the model watchdog.
struct Carry {
  Eigen::VectorXd previous_s, predicted;
  Eigen::Matrix3Xd previous_points, predicted_points;
  Eigen::VectorXd measured_motion, predicted_motion;
  /// Nothing known across a lost measurement.
  void lost() {
    previous_s.resize(0);
    previous_points.resize(3, 0);
    measured_motion.resize(0);
    predicted_motion.resize(0);
  }
};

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
      s_.max_twin_error_m = std::isfinite(s_.max_twin_error_m) ? std::max(s_.max_twin_error_m, r.twin_error) : r.twin_error;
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
      set_end(s_, EndReason::kTimeLimit, "nothing was measured in " + std::to_string(s_.periods) + " periods (" +
                                             format(s_.periods * period) + " s)");
    } else if (final_measured_ > kGrew * initial_measured_ && initial_measured_ > 0) {
      set_end(s_, EndReason::kTimeLimit, "the measured error grew " + format(final_measured_ / initial_measured_) + "x, " +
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

/// Adds the wall time of its scope to one stage's total in the summary (also when the stage
/// throws: the time was spent).
class StageTimer {
 public:
  StageTimer(const WallClock& clock, double& total) : clock_(clock), total_(total), start_(clock()) {}
  ~StageTimer() { total_ += clock_() - start_; }
  StageTimer(const StageTimer&) = delete;
  StageTimer& operator=(const StageTimer&) = delete;

 private:
  const WallClock& clock_;
  double& total_;
  double start_;
};

/// One run of the loop: its stages and what it carries between periods; step() is one period.
class Loop {
 public:
  Loop(Stages& st, const Eigen::Matrix3Xd& target, const ControlClock& clock, const RunOptions& o, SimWorld* world,
       WallClock wall_clock, RunSummary& s)
      : st_(st), target_(target), clock_(clock), o_(o), world_(world), wall_clock_(std::move(wall_clock)),
        s_(s), acc_(s), halt_{*st.robot}, s_star_(st.feature->target(target)), M_(st.robot->num_tools()),
        Q_(static_cast<int>(target.cols())), paced_(o.realtime || o.real_cell) {}

  /// Sense, perceive, measure the feature, control, filter, act: period h into `r`. A fault
  /// ends the run after this period is recorded; an exception ends it before (not recorded).
  Fault step(long h, double wall0, PeriodRecord& r) {
    const double t_start = wall_clock_();
    r.tools = st_.robot->tool_poses();
    const Measurement meas = [&] {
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
    }
    return fault;
  }

  /// The stop criteria on what the cell knows (the measured error): true when the run ends.
  bool judge(const PeriodRecord& r) {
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

  SummaryAccumulator& summary() { return acc_; }
  bool paced() const { return paced_; }
  /// The summary's wall-time total of one stage of the period (stage_wall_s), s.
  double& stage(const char* name) { return s_.stage_wall_s[name]; }
  const WallClock& wall_clock() const { return wall_clock_; }
  RobotStop& halt() { return halt_; }

 private:
  void perceived(PerceptionStatus status, const Percept& p, PeriodRecord& r) {
    r.measured = status == PerceptionStatus::kOk;
    r.perception_status = static_cast<unsigned char>(status);
    r.point_states = p.point_states;
    acc_.perception(status);
    r.cloud_points = p.cloud_points;
    r.correspondences = p.correspondences;
    r.icp_rms = p.icp_rms;
    r.cloud_distance_mean = p.cloud_distance_mean;
    r.cloud_distance_max = p.cloud_distance_max;
  }

  /// The feature of a measured period, the last period's prediction judged, the online
  /// identifier fed.
  void measure(const Percept& p, PeriodRecord& r) {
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
  bool control(PeriodRecord& r, Eigen::Matrix3Xd& u, Fault& fault) {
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
  void lost(PerceptionStatus status, const Percept& p, PeriodRecord& r) {
    r.measurement = status == PerceptionStatus::kMarkerLost && p.points.cols() == Q_
                        ? p.points
                        : Eigen::Matrix3Xd::Constant(3, Q_, std::numeric_limits<double>::quiet_NaN());
    ++s_.lost_measurements;  // tools held still this period
    carry_.lost();
    if (st_.identifier) st_.identifier->discard();
  }

  SafetyOutcome filter(const Eigen::Matrix3Xd* u, PerceptionStatus status, const Percept& p, long h, double wall0,
                       double t_start, PeriodRecord& r, bool& overrun) {
    SafetyInput in;
    in.time = r.time;
    in.measured = r.measured;
    in.non_finite = status == PerceptionStatus::kNonFinite;
    in.stamp = p.stamp;
    in.twin = st_.twin.get();
    in.feature_condition = r.feature_condition;
    if (r.measured) in.error_m = r.error_measured;
    in.measured_motion = carry_.measured_motion;
    in.predicted_motion = carry_.predicted_motion;
    const SafetyOptions& so = st_.safety->options();
    in.arms = st_.robot->arm_status();
    in.tool_points = r.tools;
    r.arm_links = arm_links(in.arms);
    if (so.force_soft > 0 || so.force_hard > 0) in.tool_forces = st_.robot->tool_forces();
    // Late: the computation took more than a period; paced, the period also ended after its
    // slot (a slot that started late because the last one ran over is late too).
    const double T = clock_.period();
    in.overrun = wall_clock_() - (paced_ ? wall0 + static_cast<double>(h) * T : t_start) > T;
    overrun = in.overrun;
    const SafetyOutcome out = st_.safety->filter(u, in);
    r.command = out.command;
    r.saturated = out.saturated;
    r.safety = safety_bits(out, in.overrun);
    r.slowdown = out.slowdown;
    return out;
  }

  /// The command sent; the twin, the controller's history and the world advanced with it.
  void act(PeriodRecord& r, const Percept& p, Fault& fault) {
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

  Stages& st_;
  const Eigen::Matrix3Xd& target_;
  const ControlClock& clock_;
  const RunOptions& o_;
  SimWorld* world_;
  WallClock wall_clock_;
  RunSummary& s_;
  SummaryAccumulator acc_;
  RobotStop halt_;
  const Eigen::VectorXd s_star_;
  const int M_, Q_;
  const bool paced_;
  Carry carry_;
  Eigen::VectorXd s_now_;
  double converged_since_ = -1;
};

/// The summary's fixed part: what ran, before the first period.
RunSummary start_summary(const Stages& st, const std::string& scenario) {
  RunSummary s;
  s.scenario = scenario;
  s.controller = st.controller->name();
  s.feature = st.feature->name();
  s.feature_dimension = st.feature->dimension();
  s.tool_dof = st.twin->model().dim() * st.robot->num_tools();
  return s;
}

/// The summary's closing part: the online identifier's figures, the robot's events, times.
void close_summary(RunSummary& s, const Stages& st, const QuasiStaticStats& qs_start, double wall_time, double period,
                   const std::map<std::string, double>& phases) {
  if (st.identifier) {
    const OnlineIdentifier& id = *st.identifier;
    s.online_identified = true;
    s.online_updates = id.updates();
    s.online_stiffness = id.model().params().stiffness.maxCoeff();
    s.online_damping = id.model().params().damping;
    s.online_spring_damping = id.model().params().spring_damping;
    s.online_window_error_m = id.window_error();
    s.online_window_error_start_m = id.window_error_start();
  }
  s.robot_events = st.robot->events();
  const QuasiStaticStats& qs = st.twin->quasi_static().stats();
  s.quasi_static_factorisations = qs.factorisations - qs_start.factorisations;
  s.quasi_static_linearised = qs.linearised - qs_start.linearised;
  s.wall_time_s = wall_time;
  s.realtime_factor = wall_time > 0 ? s.periods * period / wall_time : 0;
  s.phase_wall_s = phases;
  s.phase_wall_s["servo"] = wall_time;
}

}  // namespace

RunSummary run_loop(Stages& st, const Eigen::Matrix3Xd& target, const ControlClock& clock, const RunOptions& o,
                    SimWorld* world, RunLogger* logger, const std::string& scenario, const std::atomic<bool>* stop,
                    WallClock wall_clock, const std::map<std::string, double>& phases, WallSleep sleep) {
  MSM_CHECK_ARG(o.duration > 0, "run.duration must be > 0 s, got ", o.duration);
  MSM_CHECK_ARG(o.converge_fraction >= 0 && o.converge_fraction < 1, "run.converge_fraction must be in [0, 1), got ",
                o.converge_fraction);
  check_stages(st, target);
  if (world)
    MSM_CHECK_ARG(world->num_tools() == st.robot->num_tools() && world->markers().cols() == target.cols(),
                  "the simulated world has ", world->num_tools(), " tools and ", world->markers().cols(),
                  " markers; the loop ", st.robot->num_tools(), " and ", target.cols());
  if (!wall_clock) wall_clock = steady_seconds;
  if (!sleep) sleep = [](double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); };
  const double T = clock.period();
  const long periods = clock.periods_in(o.duration);
  MSM_CHECK_ARG(periods >= 1, "run.duration = ", o.duration, " s is shorter than one control period (", T,
                " s = controller.rho x controller.dt): nothing would run");
  RunSummary s = start_summary(st, scenario);
  const QuasiStaticStats qs_start = st.twin->quasi_static().stats();  // close_summary reports the loop's own
  Loop loop(st, target, clock, o, world, wall_clock, s);
  RobotStop& halt = loop.halt();
  const double wall0 = wall_clock();
  if (world) s.initial_error_m = error_norm(world->markers(), target);
  double next_progress = 0;
  long nodes_logged_at = -1;  // the last period after which the plant's nodes were logged
  long to_run = periods;
  bool plant_failed = false;
  if (logger && world && o.log_nodes_every > 0) {
    try {
      logger->nodes(0.0, world->plant().nodes());  // the rest shape
    } catch (const std::exception& e) {  // a log that cannot be written: nothing moves
      set_end(s, EndReason::kError, e.what());
      to_run = 0;
    }
  }
  for (long h = 0; h < to_run; ++h) {
    PeriodRecord r;
    r.period = static_cast<int>(h);
    r.time = clock.time(h);
    r.target = target;
    r.command = Eigen::Matrix3Xd::Zero(3, st.robot->num_tools());
    if (world) {
      r.truth = world->markers();
      r.error = error_norm(r.truth, target);
    } else {
      r.error = std::numeric_limits<double>::quiet_NaN();
    }
    halt.time = r.time;
    if (stop && stop->load()) {
      halt.now(r.time);
      set_end(s, EndReason::kInterrupted);
      break;
    }
    Fault fault;
    try {
      fault = loop.step(h, wall0, r);
    } catch (const std::exception& e) {
      halt.now(r.time);
      set_end(s, EndReason::kError, e.what());
      break;  // this period is not finished: not recorded
    }
    plant_failed = fault.plant_failed;
    loop.summary().period(r);
    if (logger) {
      bool recorded = false;
      try {
        const StageTimer t(loop.wall_clock(), loop.stage("log"));
        logger->record(r);
        recorded = true;
        // The plant after this period (the world has advanced): at the next period's time.
        if (world && o.log_nodes_every > 0 && (h + 1) % o.log_nodes_every == 0) {
          logger->nodes(world->time(), world->plant().nodes());
          nodes_logged_at = h;
        }
      } catch (const std::exception& e) {  // the log cannot keep up (disk full): stop, say why
        halt.now(r.time);
        s.periods = static_cast<int>(h) + (recorded ? 1 : 0);  // the periods the log holds
        set_end(s, EndReason::kError, e.what());
        break;
      }
    }
    s.periods = static_cast<int>(h + 1);
    s.final_stretch_ratio = r.max_stretch;
    s.final_error_m = world && !fault.any() ? error_norm(world->markers(), target) : r.error;
    if (o.progress_every > 0 && r.time >= next_progress) {
      std::printf("  t = %6.2f s  period %5ld  error %8.3f mm%s\n", r.time, h,
                  1e3 * (world ? r.error : r.error_measured), r.measured ? "" : "  (measurement lost)");
      std::fflush(stdout);
      next_progress += o.progress_every;
    }
    if (fault.any()) {
      set_end(s, fault.reason, fault.detail);
      break;
    }
    if (loop.judge(r)) break;
    if (loop.paced()) {  // the next period starts at its time
      const double left = wall0 + static_cast<double>(h + 1) * T - wall_clock();
      if (left > 0) sleep(left);
    }
  }
  halt.now(halt.time);  // the run is over: nothing moves from here (converged, time limit, a stop)
  // The last shape, unless just logged or the plant failed (its nodes are not a shape).
  if (logger && world && o.log_nodes_every > 0 && nodes_logged_at != s.periods - 1 && !plant_failed &&
      s.end != EndReason::kError) {
    try {
      logger->nodes(world->time(), world->plant().nodes());
    } catch (const std::exception& e) {
      set_end(s, EndReason::kError, e.what());
    }
  }
  loop.summary().finish(T);
  close_summary(s, st, qs_start, wall_clock() - wall0, T, phases);
  if (logger) {
    try {
      logger->finish(s);
    } catch (const std::exception& e) {
      if (s.end != EndReason::kError) set_end(s, EndReason::kError, e.what());
    }
  }
  return s;
}

}  // namespace msm
