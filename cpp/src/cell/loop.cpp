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
#include "period.hpp"

namespace msm {

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

RobotLogLayout robot_log_layout(const Robot& robot) {
  RobotLogLayout l;
  const std::vector<ArmStatus> arms = robot.arm_status();
  l.arms = static_cast<int>(arms.size());
  l.chain_points = arms.empty() ? 0 : static_cast<int>(arms.front().chain.cols());
  for (const ArmStatus& a : arms)
    MSM_CHECK_ARG(a.chain.cols() == l.chain_points, "robot '", robot.name(),
                  "': its arms' link chains differ in length (", a.chain.cols(), " and ", l.chain_points, " points)");
  for (const auto& kv : robot.events()) l.events.push_back(kv.first);
  return l;
}

void check_stages(const Stages& st, const Eigen::Matrix3Xd& target) {
  MSM_CHECK_ARG(st.sensor && st.perception && st.twin && st.feature && st.controller && st.safety && st.robot,
                "run_loop: a stage is missing (",
                !st.sensor       ? "sensor"
                : !st.perception ? "perception"
                : !st.twin       ? "twin"
                : !st.feature    ? "feature"
                : !st.controller ? "controller"
                : !st.safety     ? "safety"
                                 : "robot",
                ")");
  const int M = st.robot->num_tools();
  MSM_CHECK_ARG(st.controller->num_tools() == M, "the robot '", st.robot->name(), "' has ", M,
                " tools but the controller '", st.controller->name(), "' ", st.controller->num_tools());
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
    MSM_CHECK_ARG(&st.identifier->model() == &st.twin->model(),
                  "run_loop: the online identifier's model is not the "
                  "twin's (build it from twin.model_ptr())");
    MSM_CHECK_ARG(st.identifier->num_points() == target.cols(), "run_loop: the online identifier measures ",
                  st.identifier->num_points(), " points, the percept has ", target.cols());
  }
}

using namespace detail;

namespace {

/// What run_loop refuses before anything moves; the number of periods to run.
long check_run(const Stages& st, const Eigen::Matrix3Xd& target, const ControlClock& clock, const RunOptions& o,
               const SimWorld* world) {
  MSM_CHECK_ARG(o.duration > 0, "run.duration must be > 0 s, got ", o.duration);
  MSM_CHECK_ARG(o.converge_fraction >= 0 && o.converge_fraction < 1, "run.converge_fraction must be in [0, 1), got ",
                o.converge_fraction);
  check_stages(st, target);
  if (world)
    MSM_CHECK_ARG(world->num_tools() == st.robot->num_tools() && world->markers().cols() == target.cols(),
                  "the simulated world has ", world->num_tools(), " tools and ", world->markers().cols(),
                  " markers; the loop ", st.robot->num_tools(), " and ", target.cols());
  const long periods = clock.periods_in(o.duration);
  MSM_CHECK_ARG(periods >= 1, "run.duration = ", o.duration, " s is shorter than one control period (", clock.period(),
                " s = controller.rho x controller.dt): nothing would run");
  return periods;
}

/// The period's record before its stages run: its time, the target, no command yet, and the
/// truth where a simulated world has it.
PeriodRecord new_record(long h, const ControlClock& clock, const Eigen::Matrix3Xd& target, const SimWorld* world,
                        int num_tools) {
  PeriodRecord r;
  r.period = static_cast<int>(h);
  r.time = clock.time(h);
  r.target = target;
  r.command = Eigen::Matrix3Xd::Zero(3, num_tools);
  if (world) {
    r.truth = world->markers();
    r.error = error_norm(r.truth, target);
  } else {
    r.error = std::numeric_limits<double>::quiet_NaN();
  }
  return r;
}

/// What the loop writes of the plant's and the twin's nodes: the first shape, every
/// run.log_nodes_every periods, and the last shape (the twin's alone in a real cell).
struct NodeLog {
  RunLogger* logger;
  SimWorld* world;
  const ModelTwin* twin;
  long every;
  double period;
  const std::vector<DepthFrame>* frames = nullptr;  ///< the last measurement's (run.log_cloud_points)
  int cloud_points = 0;
  long logged_at = -1;  ///< the last period after which the nodes were logged
  bool on() const { return logger && every > 0 && (world || twin); }
  /// Both snapshots at time t (s), and a sample of the last frames' points.
  void snapshot(double t) {
    if (world) logger->nodes(t, world->plant().nodes());
    if (twin) logger->twin_nodes(t, twin->data().x);
    if (frames && !frames->empty() && cloud_points > 0) logger->cloud(t, sampled_points(*frames, cloud_points));
  }
  /// After period h (the world has advanced): at the next period's time, every `every`.
  void after(long h) {
    if (!on() || (h + 1) % every != 0) return;
    snapshot(world ? world->time() : static_cast<double>(h + 1) * period);
    logged_at = h;
  }
};

/// Writes period `r` (and the nodes after it) to the log; a log that cannot keep up (disk
/// full) stops the tools and ends the run naming why, the summary counting the periods the
/// log holds. False when the run must end.
bool log_period(RunLogger& logger, NodeLog& nodes, const PeriodRecord& r, long h, Loop& loop, RobotStop& halt,
                RunSummary& s) {
  bool recorded = false;
  try {
    const StageTimer t(loop.wall_clock(), loop.stage("log"));
    logger.record(r);
    recorded = true;
    nodes.after(h);
    return true;
  } catch (const std::exception& e) {
    halt.now(r.time);
    s.periods = static_cast<int>(h) + (recorded ? 1 : 0);
    set_end(s, EndReason::kError, e.what());
    return false;
  }
}

void print_progress(const PeriodRecord& r, long h, bool truth) {
  std::printf("  t = %6.2f s  period %5ld  error %8.3f mm%s\n", r.time, h, 1e3 * (truth ? r.error : r.error_measured),
              r.measured ? "" : "  (measurement lost)");
  std::fflush(stdout);
}

/// The last shape into the log, unless just logged or the run ended in an error (a plant
/// that failed has no shape to log: the caller skips it).
void last_snapshot(NodeLog& nodes, SimWorld* world, double T, RunSummary& s) {
  if (!nodes.on() || nodes.logged_at == s.periods - 1 || s.end == EndReason::kError) return;
  try {
    nodes.snapshot(world ? world->time() : static_cast<double>(s.periods) * T);
  } catch (const std::exception& e) {
    set_end(s, EndReason::kError, e.what());
  }
}

}  // namespace

RunSummary run_loop(Stages& st, const Eigen::Matrix3Xd& target, const ControlClock& clock, const RunOptions& o,
                    SimWorld* world, RunLogger* logger, const std::string& scenario, const std::atomic<bool>* stop,
                    WallClock wall_clock, const std::map<std::string, double>& phases, WallSleep sleep) {
  const long periods = check_run(st, target, clock, o, world);
  if (!wall_clock) wall_clock = steady_seconds;
  if (!sleep) sleep = [](double seconds) { std::this_thread::sleep_for(std::chrono::duration<double>(seconds)); };
  const double T = clock.period();
  RunSummary s = start_summary(st, scenario);
  const QuasiStaticStats qs_start = st.twin->quasi_static().stats();  // close_summary reports the loop's own
  Loop loop(st, target, clock, o, world, wall_clock, s);
  RobotStop& halt = loop.halt();
  const double wall0 = wall_clock();
  if (world) s.initial_error_m = error_norm(world->markers(), target);
  double next_progress = 0;
  NodeLog nodes{logger, world, st.twin.get(), o.log_nodes_every, T, &loop.frames(), o.log_cloud_points};
  long to_run = periods;
  bool plant_failed = false;
  const long inversions0 = world ? world->plant().metrics().inversions : 0;
  if (nodes.on()) {
    try {
      nodes.snapshot(0.0);               // the first shape
    } catch (const std::exception& e) {  // a log that cannot be written: nothing moves
      set_end(s, EndReason::kError, e.what());
      to_run = 0;
    }
  }
  for (long h = 0; h < to_run; ++h) {
    PeriodRecord r = new_record(h, clock, target, world, st.robot->num_tools());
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
    if (logger && !log_period(*logger, nodes, r, h, loop, halt, s)) break;
    s.periods = static_cast<int>(h + 1);
    s.final_stretch_ratio = r.max_stretch;
    if (world && !plant_failed) s.plant_inversions = r.plant_inversions - inversions0;
    s.final_error_m = world && !fault.any() ? error_norm(world->markers(), target) : r.error;
    if (o.progress_every > 0 && r.time >= next_progress) {
      print_progress(r, h, world != nullptr);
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
  if (!plant_failed) last_snapshot(nodes, world, T, s);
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
