#pragma once
// One period of the servo loop (internal to cpp/src/cell): the Loop that runs the stages of a
// period in order (period.cpp) and what it carries from one period to the next; run_loop
// (loop.cpp) drives it, logs and judges each period.
#include <Eigen/Core>
#include <string>

#include "msm/cell/loop.hpp"
#include "msm/sensor/depth.hpp"
#include "summary.hpp"

namespace msm {
namespace detail {
inline double error_norm(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& target) { return (x - target).norm(); }
inline unsigned char safety_bits(const SafetyOutcome& o, bool overrun) {
  return static_cast<unsigned char>((o.held ? kSafetyHeld : 0) | (o.non_finite ? kSafetyNonFinite : 0) |
                                    (o.saturated ? kSafetySaturated : 0) | (o.accel_limited ? kSafetyAccel : 0) |
                                    (o.halted ? kSafetyHalted : 0) | (o.resumed ? kSafetyResumed : 0) |
                                    (o.slowdown < 1 ? kSafetySlowed : 0) | (overrun ? kSafetyOverrun : 0));
}
/// The arms' link chains side by side (3 x A L); empty without arms.
inline Eigen::Matrix3Xd arm_links(const std::vector<ArmStatus>& arms) {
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
inline unsigned char new_events(const std::map<std::string, int>& before, const std::map<std::string, int>& after) {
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
  double time = 0;  ///< of the period being run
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
      : st_(st),
        target_(target),
        clock_(clock),
        o_(o),
        world_(world),
        wall_clock_(std::move(wall_clock)),
        s_(s),
        acc_(s),
        halt_{*st.robot},
        s_star_(st.feature->target(target)),
        M_(st.robot->num_tools()),
        Q_(static_cast<int>(target.cols())),
        paced_(o.realtime || o.real_cell) {}

  /// Sense, perceive, measure the feature, control, filter, act: period h into `r`. A fault
  /// ends the run after this period is recorded; an exception ends it before (not recorded).
  Fault step(long h, double wall0, PeriodRecord& r);

  /// The stop criteria on what the cell knows (the measured error): true when the run ends.
  bool judge(const PeriodRecord& r);

  SummaryAccumulator& summary() { return acc_; }
  bool paced() const { return paced_; }
  /// The summary's wall-time total of one stage of the period (stage_wall_s), s.
  double& stage(const char* name) { return s_.stage_wall_s[name]; }
  const WallClock& wall_clock() const { return wall_clock_; }
  RobotStop& halt() { return halt_; }
  /// The depth frames of the last period's measurement (empty for a marker sensor).
  const std::vector<DepthFrame>& frames() const { return frames_; }

 private:
  void perceived(PerceptionStatus status, const Percept& p, PeriodRecord& r);

  /// The feature of a measured period, the last period's prediction judged, the online
  /// identifier fed.
  void measure(const Percept& p, PeriodRecord& r);

  /// The controller's command into `u` (false, with `fault`, when its model diverged).
  bool control(PeriodRecord& r, Eigen::Matrix3Xd& u, Fault& fault);

  /// A lost measurement: the others as found when one marker was lost (the log says which).
  void lost(PerceptionStatus status, const Percept& p, PeriodRecord& r);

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
  void act(PeriodRecord& r, const Percept& p, Fault& fault);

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
  std::vector<DepthFrame> frames_;  ///< the last measurement's
};

}  // namespace detail
}  // namespace msm
