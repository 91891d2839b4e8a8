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
double max_point_error(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& target) {
  return (x - target).colwise().norm().maxCoeff();
}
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
  const bool paced = o.realtime || o.real_cell;
  const double T = clock.period();
  const Eigen::VectorXd s_star = st.feature->target(target);
  const double wall0 = wall_clock();
  RunSummary s;
  s.scenario = scenario;
  s.controller = st.controller->name();
  s.feature = st.feature->name();
  s.feature_dimension = st.feature->dimension();
  s.tool_dof = st.twin->model().dim() * st.robot->num_tools();
  s.end_reason = "time_limit";
  const int M = st.robot->num_tools(), Q = static_cast<int>(target.cols());
  const long periods = clock.periods_in(o.duration);
  MSM_CHECK_ARG(periods >= 1, "run.duration = ", o.duration, " s is shorter than one control period (", T,
                " s = controller.rho x controller.dt): nothing would run");
  double converged_since = -1;
  double next_progress = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (world) s.initial_error_m = error_norm(world->markers(), target);
  const Eigen::Matrix3Xd zero = Eigen::Matrix3Xd::Zero(3, M);
  // One-period prediction diagnostic: the twin's feature motion over a period under the
  // command sent against the measured one (known at the next measurement).
  Eigen::VectorXd previous_s, predicted;
  // The same in points (m) for the model watchdog: the last measured points, the twin's
  // predicted motion of the feature nodes over the last period, and this period's pair.
  Eigen::Matrix3Xd previous_points, predicted_points;
  Eigen::VectorXd measured_motion, predicted_motion;
  double prediction_sum = 0;
  int prediction_count = 0;
  RobotStop halt{*st.robot};
  long nodes_logged_at = -1;  // the last period after which the plant's nodes were logged
  long to_run = periods;
  if (logger && world && o.log_nodes_every > 0) {
    try {
      logger->nodes(0.0, world->plant().nodes());  // the rest shape
    } catch (const std::exception& e) {  // a log that cannot be written: nothing moves
      s.end_reason = std::string("error: ") + e.what();
      to_run = 0;
    }
  }
  for (long h = 0; h < to_run; ++h) {
    PeriodRecord r;
    r.period = static_cast<int>(h);
    r.time = clock.time(h);
    r.target = target;
    r.command = zero;
    if (world) {
      r.truth = world->markers();
      r.error = error_norm(r.truth, target);
    } else {
      r.error = nan;
    }
    halt.time = r.time;
    if (stop && stop->load()) {
      halt.now(r.time);
      s.end_reason = "interrupted";
      break;
    }
    std::string fault;
    try {
      const double t_start = wall_clock();
      r.tools = st.robot->tool_poses();
      const Measurement meas = st.sensor->acquire(r.time);
      const PerceptionStatus status = st.perception->update(meas, *st.twin);
      const Percept& p = st.perception->percept();
      r.measured = status == PerceptionStatus::kOk;
      r.perception_status = static_cast<unsigned char>(status);
      r.point_states = p.point_states;
      if (!r.measured) ++s.perception_statuses[status_name(status)];
      r.cloud_points = p.cloud_points;
      r.correspondences = p.correspondences;
      r.icp_rms = p.icp_rms;
      r.cloud_distance_mean = p.cloud_distance_mean;
      r.cloud_distance_max = p.cloud_distance_max;
      Eigen::Matrix3Xd u;
      bool have_command = false;
      if (r.measured) {
        st.feature->track(p.points);
        const Eigen::VectorXd s_now = st.feature->measure(p);
        r.feature_error = (s_now - s_star).norm();
        r.hausdorff = hausdorff_distance(p.points, target);
        r.feature_condition = st.feature->condition(p.points);
        if (!(s.min_feature_condition <= r.feature_condition)) s.min_feature_condition = r.feature_condition;
        if (!std::isfinite(s.initial_feature_error)) {
          s.initial_feature_error = r.feature_error;
          s.initial_hausdorff_m = r.hausdorff;
        }
        s.final_feature_error = r.feature_error;
        s.final_hausdorff_m = r.hausdorff;
        if (previous_s.size() && predicted.size()) {  // the last period's prediction against what was measured
          r.measured_motion = (s_now - previous_s).norm();
          r.prediction_error = (s_now - previous_s - predicted).norm();
          prediction_sum += r.prediction_error;
          ++prediction_count;
        }
        previous_s = s_now;
        measured_motion.resize(0);
        predicted_motion.resize(0);
        if (previous_points.size() && predicted_points.size() && previous_points.cols() == p.points.cols()) {
          const Eigen::Matrix3Xd d = p.points - previous_points;
          measured_motion = Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
          predicted_motion = Eigen::Map<const Eigen::VectorXd>(predicted_points.data(), predicted_points.size());
        }
        previous_points = p.points;
        if (st.identifier) {  // the last period's motion refines the model; the twin takes a new one
          if (std::shared_ptr<const Model> m = st.identifier->end_period(p.points)) st.twin->set_model(std::move(m));
        }
        r.measurement = p.points;
        r.twin_error = p.twin_error;
        if (std::isfinite(p.twin_error)) {
          s.max_twin_error_m = std::isfinite(s.max_twin_error_m) ? std::max(s.max_twin_error_m, p.twin_error) : p.twin_error;
          s.final_twin_error_m = p.twin_error;
        }
        r.error_measured = error_norm(p.points, target);
        const Eigen::VectorXd& sv = s_now;
        try {
          u = st.controller->update(sv, s_star, *st.twin, r.time);
          MSM_CHECK_SIZE("controller '" + st.controller->name() + "'.update() result", u.rows(), u.cols(), 3, M);
          have_command = true;
        } catch (const DivergenceError& e) {
          fault = std::string("fault: the controller's model diverged: ") + e.what();
        }
        const ControllerDiagnostics d = st.controller->diagnostics();
        r.rank = d.rank;
        if (d.rank >= 0) {
          s.min_rank = s.min_rank < 0 ? d.rank : std::min(s.min_rank, d.rank);
          s.max_rank = std::max(s.max_rank, d.rank);
        }
        r.sigma_min = d.sigma_min;
        if (d.qp) {
          r.qp_status = d.qp->status;
          r.qp_iterations = d.qp->iterations;
          r.qp_active = d.qp->active;
          r.qp_time = d.qp->predict_time_s + d.qp->solve_time_s;
          r.qp_slack = d.qp->slack;
          if (d.qp->status != 0) ++s.qp_statuses[qp_status_name(d.qp->status)];
          static const char* const slack_names[] = {"stretch", "force", "workspace"};
          for (int f = 0; f < 3; ++f)
            if (d.qp->slack[f] > 1e-9) ++s.qp_slack_periods[slack_names[f]];
          if (!(s.max_qp_time_s >= r.qp_time)) s.max_qp_time_s = r.qp_time;
        }
        if (world && o.stability_check && d.A_pinv.size()) {
          const Eigen::MatrixXd A_true = world->plant().true_jacobian(T);
          if (A_true.size() && A_true.rows() == d.A_pinv.cols() && A_true.cols() == d.A_pinv.rows())
            r.stability_margin = stability_margin(A_true, d.A_pinv);
        }
      } else {
        // A marker lost: the others as found (the log says which one was not).
        r.measurement = status == PerceptionStatus::kMarkerLost && p.points.cols() == Q ? p.points
                                                                                       : Eigen::Matrix3Xd::Constant(3, Q, nan);
        ++s.lost_measurements;  // tools held still this period
        previous_s.resize(0);   // no motion is known across a lost measurement
        previous_points.resize(3, 0);
        measured_motion.resize(0);
        predicted_motion.resize(0);
        if (st.identifier) st.identifier->discard();
      }
      predicted.resize(0);
      predicted_points.resize(3, 0);
      SafetyInput in;
      in.time = r.time;
      in.measured = r.measured;
      in.non_finite = status == PerceptionStatus::kNonFinite;
      in.stamp = p.stamp;
      in.twin = st.twin.get();
      in.feature_condition = r.feature_condition;
      if (r.measured) in.error_m = r.error_measured;
      in.measured_motion = measured_motion;
      in.predicted_motion = predicted_motion;
      const SafetyOptions& so = st.safety->options();
      in.arms = st.robot->arm_status();
      in.tool_points = r.tools;
      r.arm_links = arm_links(in.arms);
      if (so.force_soft > 0 || so.force_hard > 0) in.tool_forces = st.robot->tool_forces();
      // Late: the computation took more than a period; paced, the period also ended after its
      // slot (a slot that started late because the last one ran over is late too).
      in.overrun = wall_clock() - (paced ? wall0 + static_cast<double>(h) * T : t_start) > T;
      const SafetyOutcome out = st.safety->filter(have_command ? &u : nullptr, in);
      r.command = out.command;
      r.saturated = out.saturated;
      r.safety = safety_bits(out, in.overrun);
      r.slowdown = out.slowdown;
      s.held_periods += out.held;
      s.ill_conditioned_periods += out.ill_conditioned;
      s.halted_periods += out.halted;
      s.non_finite_periods += out.non_finite;
      s.overruns += in.overrun;
      if (fault.empty()) {
        try {
          const std::map<std::string, int> events_before = st.robot->events();
          halt.moved();
          st.robot->send(r.command, r.time);
          r.robot_events = new_events(events_before, st.robot->events());
          const Eigen::Matrix3Xd x_before = st.twin->positions(st.feature->nodes());
          const Eigen::VectorXd s_before = st.feature->value(x_before);
          if (st.identifier && r.measured) st.identifier->begin_period(st.twin->data(), r.command, p.points);
          st.twin->advance(r.command);
          const Eigen::Matrix3Xd x_after = st.twin->positions(st.feature->nodes());
          predicted = st.feature->value(x_after) - s_before;
          predicted_points = x_after - x_before;
          st.controller->applied(r.command);
          if (world) world->advance();
        } catch (const DivergenceError& e) {
          fault = std::string("fault: diverged: ") + e.what();
        } catch (const PlantFault& e) {
          halt.now(r.time);
          fault = std::string("fault: plant: ") + e.what();
        }
      } else {
        halt.now(r.time);  // nothing moves
      }
      if (fault.empty() && !out.stop.empty()) fault = out.stop;
      if (world && fault.rfind("fault: diverged", 0) != 0 && fault.rfind("fault: plant", 0) != 0) {  // no metrics of a failed plant
        const PlantMetrics pm = world->plant().metrics();
        r.reaction = pm.reaction_forces;
        r.max_stretch = pm.max_stretch;
      }
    } catch (const std::exception& e) {
      halt.now(r.time);
      s.end_reason = std::string("error: ") + e.what();
      break;  // this period is not finished: not recorded
    }
    s.max_tool_speed_mps = std::max(s.max_tool_speed_mps, r.command.colwise().norm().maxCoeff());
    if (r.reaction.size()) s.max_reaction_force_N = std::max(s.max_reaction_force_N, r.reaction.colwise().norm().maxCoeff());
    if (std::isfinite(r.max_stretch)) s.max_stretch_ratio = std::max(s.max_stretch_ratio, r.max_stretch);
    s.saturated_periods += r.saturated;
    if (logger) {
      bool recorded = false;
      try {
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
        s.end_reason = std::string("error: ") + e.what();
        break;
      }
    }
    s.periods = static_cast<int>(h + 1);
    s.final_stretch_ratio = r.max_stretch;
    s.final_error_m = world && fault.empty() ? error_norm(world->markers(), target) : r.error;
    if (o.progress_every > 0 && r.time >= next_progress) {
      std::printf("  t = %6.2f s  period %5ld  error %8.3f mm%s\n", r.time, h,
                  1e3 * (world ? r.error : r.error_measured), r.measured ? "" : "  (measurement lost)");
      std::fflush(stdout);
      next_progress += o.progress_every;
    }
    if (!fault.empty()) {
      s.end_reason = fault;
      break;
    }
    // Stop criteria on what the cell knows: the measured error.
    if (r.measured) {
      const bool within = o.converge_fraction > 0 ? r.feature_error <= o.converge_fraction * s.initial_feature_error
                                                  : max_point_error(r.measurement, target) < o.converge_threshold;
      if (within) {
        if (converged_since < 0) converged_since = r.time;
        if (r.time - converged_since + T >= o.converge_hold) {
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
    if (paced) {  // the next period starts at its time
      const double left = wall0 + static_cast<double>(h + 1) * T - wall_clock();
      if (left > 0) sleep(left);
    }
  }
  halt.now(halt.time);  // the run is over: nothing moves from here (converged, time limit, a stop)
  // The last shape, unless just logged or the plant failed (its nodes are not a shape).
  if (logger && world && o.log_nodes_every > 0 && nodes_logged_at != s.periods - 1 &&
      s.end_reason.rfind("fault: diverged", 0) != 0 && s.end_reason.rfind("fault: plant", 0) != 0 &&
      s.end_reason.rfind("error: ", 0) != 0) {
    try {
      logger->nodes(world->time(), world->plant().nodes());
    } catch (const std::exception& e) {
      s.end_reason = std::string("error: ") + e.what();
    }
  }
  if (prediction_count) s.mean_prediction_error_m = prediction_sum / prediction_count;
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
  s.wall_time_s = wall_clock() - wall0;
  s.realtime_factor = s.wall_time_s > 0 ? s.periods * T / s.wall_time_s : 0;
  s.phase_wall_s = phases;
  s.phase_wall_s["servo"] = s.wall_time_s;
  if (logger) {
    try {
      logger->finish(s);
    } catch (const std::exception& e) {
      if (s.end_reason.rfind("error: ", 0) != 0) s.end_reason = std::string("error: ") + e.what();
    }
  }
  return s;
}

}  // namespace msm
