#pragma once
/// @file The safety layer between the controller and the robots. Every period it takes the
/// controller's command (or none) and what the cell knows (the measurement's stamp, the
/// twin, the tool forces, whether the period was computed late) and returns the command the
/// robots may receive, with what it did.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "msm/core/clock.hpp"
#include "msm/core/keys.hpp"
#include "msm/model/twin.hpp"
#include "msm/robots/arm_status.hpp"

namespace msm {

struct SafetyOptions {
  /// ISO 10218-1's reduced speed: no config may raise a tool's speed limit above it, m/s.
  static constexpr double kHardSpeedCap = 0.25;
  double max_speed = 0.05;  ///< per-tool speed limit (tools.max_speed), m/s, <= kHardSpeedCap
  /// true: a command over the limit is scaled by one factor for every tool, so its
  /// direction is kept; false: each tool clipped on its own (changes the direction).
  bool keep_direction = true;
  double max_acceleration = 0;  ///< limit on |u_k - u_(k-1)| / period per tool, m/s^2 (0: off)
  int watchdog_periods = 3;     ///< no fresh measurement (by stamp) for this many periods: halt
  double stretch_soft = 0;      ///< twin spring stretch L / l0 above which tools slow down (0: off)
  double stretch_hard = 0;      ///< ... at which they stop and the run ends (0: off)
  double force_soft = 0;        ///< reaction force at a tool above which tools slow down, N (0: off)
  double force_hard = 0;        ///< ... at which they stop and the run ends, N (0: off)
  int max_overruns = 0;         ///< late periods in a row that halt the run (0: count only)
  int max_faults = 10;          ///< non-finite commands or measurements in a row that end the run
  /// The feature's condition (Feature::condition, in [0, 1]) below which the tools are held
  /// still: its Jacobian, so the command, is not to be trusted (0: off).
  double min_feature_condition = 0;
  /// Arm-side checks (robots with arms, Robot::arm_status; each pair: slow down past the
  /// soft limit, stop and end the run at the hard one; 0 turns a limit off):
  double joint_margin_soft = 0.1;   ///< a joint this near its limit slows the tools, rad
  double joint_margin_hard = 0.02;  ///< ... this near stops them, rad
  double condition_soft = 17;       ///< arm Jacobian condition number that slows (MoveIt Servo's)
  double condition_hard = 30;       ///< ... that stops
  double clearance_soft = 0.10;     ///< distance between two arms' link capsules that slows, m
  double clearance_hard = 0.03;     ///< ... that stops, m
  double link_radius = 0.06;        ///< the arms' link capsules' radius, m
  /// A box every tool point must stay in, control frame (min and max corners, 3 x 2; empty:
  /// none): the tools slow within workspace_margin of its faces and stop outside it.
  Eigen::Matrix<double, 3, Eigen::Dynamic> workspace;
  double workspace_margin = 0.02;  ///< m
  /// Model watchdog (issue "Robust by default"): the cell notices a model that drives the
  /// object the wrong way, holds the tools and ends the run with the reason. 0 turns a check off.
  /// Error growth: the measured error norm above error_growth x its first measured value
  /// and above error_growth_min.
  double error_growth = 2.0;
  double error_growth_min = 0.01;  ///< m
  /// Opposite motion: over the last opposite_periods measured periods the feature points'
  /// measured displacement points against the twin's predicted one (negative dot product),
  /// both longer than opposite_min_motion (well above the noise of two measurements). Off by
  /// default: with the twin set on the markers (perception.projection) its one-period motion
  /// includes its relaxation after each shift and is no prediction of the object's (a run
  /// whose error fell from 15 to 12 mm was stopped, robustness zoo world 0).
  int opposite_periods = 0;
  double opposite_min_motion = 0.002;  ///< m

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.boolean("keep_direction", &SafetyOptions::keep_direction,
              "saturate with one factor for all tools (the command's direction kept); false: each "
              "tool clipped on its own");
    v.number("max_acceleration", &SafetyOptions::max_acceleration, kNonNegative, "m/s^2",
             "limit on the change of a tool's velocity (0: off)");
    v.integer("watchdog_periods", &SafetyOptions::watchdog_periods, 1, 100000,
              "no fresh measurement (by stamp) for this many periods: halt");
    v.number("stretch_soft", &SafetyOptions::stretch_soft, kNonNegative, "",
             "twin spring stretch L/l0 above which the tools slow down (0: off)");
    v.number("stretch_hard", &SafetyOptions::stretch_hard, kNonNegative, "",
             "... at which they stop and the run ends (0: off)");
    v.number("force_soft", &SafetyOptions::force_soft, kNonNegative, "N",
             "reaction force at a tool above which the tools slow down (0: off)");
    v.number("force_hard", &SafetyOptions::force_hard, kNonNegative, "N",
             "... at which they stop and the run ends (0: off)");
    v.integer("max_overruns", &SafetyOptions::max_overruns, 0, 100000,
              "late periods in a row that end the run (0: count only)");
    v.integer("max_faults", &SafetyOptions::max_faults, 1, 100000,
              "non-finite commands or measurements in a row that end the run");
    v.number("min_feature_condition", &SafetyOptions::min_feature_condition, {0, 1, false}, "",
             "the measured feature's condition (logged as feature_condition) below "
             "which the tools are held still, its interaction matrix not trusted (0: off)");
    v.number("error_growth", &SafetyOptions::error_growth, kNonNegative, "",
             "model watchdog: the measured error above this x its first value (and above "
             "error_growth_min) holds the tools and ends the run (0: off)");
    v.number("error_growth_min", &SafetyOptions::error_growth_min, kNonNegative, "m", "... and above this");
    v.integer("opposite_periods", &SafetyOptions::opposite_periods, 0, 100000,
              "model watchdog: the features' measured displacement over this many periods "
              "against the twin's predicted one (both above opposite_min_motion) ends the run (0: off; off by default: "
              "the twin's motion after a projection on the markers is no prediction)");
    v.number("opposite_min_motion", &SafetyOptions::opposite_min_motion, kNonNegative, "m",
             "... both displacements longer than this");
    v.number("joint_margin_soft", &SafetyOptions::joint_margin_soft, kNonNegative, "rad",
             "arms: a joint this near its limit slows the tools (0: off)");
    v.number("joint_margin_hard", &SafetyOptions::joint_margin_hard, kNonNegative, "rad",
             "... this near stops them and ends the run");
    v.number("condition_soft", &SafetyOptions::condition_soft, kNonNegative, "",
             "arms: the condition number of an arm's Jacobian above which the tools slow (MoveIt Servo's 17; 0: off)");
    v.number("condition_hard", &SafetyOptions::condition_hard, kNonNegative, "",
             "... at which they stop (MoveIt Servo's 30)");
    v.number("clearance_soft", &SafetyOptions::clearance_soft, kNonNegative, "m",
             "arms: the distance between two arms' link capsules below which the tools slow (0: off)");
    v.number("clearance_hard", &SafetyOptions::clearance_hard, kNonNegative, "m", "... at which they stop");
    v.number("link_radius", &SafetyOptions::link_radius, kNonNegative, "m", "arms: the radius of their link capsules");
    v.custom("workspace", "[[min x, y, z], [max x, y, z]]", "m", "min < max",
             "a box every tool point must stay in (control frame): the tools slow within workspace_margin of its "
             "faces and stop outside it (any robots)");
    v.number("workspace_margin", &SafetyOptions::workspace_margin, kNonNegative, "m",
             "the slow-down band inside safety.workspace");
  }
};

/// What the cell knows this period, besides the command.
struct SafetyInput {
  double time = 0;                  ///< start of the period, s
  bool measured = false;            ///< a valid, finite percept this period
  bool non_finite = false;          ///< the measurement held a non-finite value
  double stamp = 0;                 ///< its stamp, s (when measured)
  const ModelTwin* twin = nullptr;  ///< for the stretch limit (may be null)
  Eigen::Matrix3Xd tool_forces;     ///< 3 x M reaction forces at the tools, N (empty: unknown)
  bool overrun = false;             ///< the previous period's computation ended late
  /// How well the measured feature is determined (Feature::condition; NaN: not known).
  double feature_condition = std::numeric_limits<double>::quiet_NaN();
  std::vector<ArmStatus> arms;   ///< the arms' state (empty: no arms)
  Eigen::Matrix3Xd tool_points;  ///< 3 x M, for the workspace box (empty: not checked)
  /// Model watchdog: the measured error norm (m; NaN: not measured this period), and over
  /// the last period the feature points' measured motion and the twin's prediction of it
  /// under the command sent (3Q each, m; empty: not known, e.g. after a lost measurement).
  double error_m = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd measured_motion, predicted_motion;
};

/// What the filter did (each flag true when it acted this period).
struct SafetyOutcome {
  Eigen::Matrix3Xd command;      ///< 3 x M, m/s: what the robots may receive
  bool held = false;             ///< no usable command (lost or non-finite): zero twist
  bool non_finite = false;       ///< the command or the measurement was non-finite
  bool saturated = false;        ///< scaled down to the speed limit
  bool accel_limited = false;    ///< changed by the acceleration limit
  bool halted = false;           ///< watchdog: no fresh measurement, zero twist
  bool resumed = false;          ///< first period after a halt: zero twist, then ramps from zero
  bool ill_conditioned = false;  ///< the feature's condition is below the limit: held (zero twist)
  bool model_watchdog = false;   ///< the model watchdog stopped the run (out.stop says why)
  double slowdown = 1;           ///< factor from the object-protection soft limits (1: none)
  std::string stop;              ///< non-empty: the run must end (hard limit, faults, overruns)
};

struct SafetyCounters {
  int held = 0, non_finite = 0, saturated = 0, accel_limited = 0, halted = 0, slowed = 0, overruns = 0;
  int ill_conditioned = 0;
};

class SafetyFilter {
 public:
  /// Checks the options (messages name the safety.* / tools.* key).
  SafetyFilter(SafetyOptions options, const ControlClock& clock, int num_tools);
  /// `command`: the controller's output (3 x M) or nullptr when there is none this period.
  SafetyOutcome filter(const Eigen::Matrix3Xd* command, const SafetyInput& in);
  void reset();
  const SafetyOptions& options() const { return o_; }
  const SafetyCounters& counters() const { return n_; }
  /// The last command let through (zero at start and after a halt).
  const Eigen::Matrix3Xd& last_command() const { return last_; }

 private:
  SafetyOptions o_;
  ControlClock clock_;
  int M_;
  Eigen::Matrix3Xd last_;
  double last_fresh_stamp_;
  double last_fresh_time_;
  bool halted_ = false;
  int faults_in_row_ = 0, overruns_in_row_ = 0;
  SafetyCounters n_;
  // filter()'s steps, in its order (the numbers of the file comment's checks).
  void count_overrun(bool overrun, SafetyOutcome& out);  // 6
  bool watch_measurement(const SafetyInput& in);         // 4: true when starved
  bool check_finite(const Eigen::Matrix3Xd* command, const SafetyInput& in, SafetyOutcome& out);  // 1: command finite
  bool hold(const Eigen::Matrix3Xd* command, bool finite, bool starved, const SafetyInput& in, SafetyOutcome& out);
  double object_slowdown(const SafetyInput& in, SafetyOutcome& out) const;                          // 5
  double arm_slowdown(const Eigen::Matrix3Xd& u, const SafetyInput& in, SafetyOutcome& out) const;  // 8
  void limit_speed(Eigen::Matrix3Xd& u, SafetyOutcome& out);                                        // 2
  void limit_acceleration(Eigen::Matrix3Xd& u, SafetyOutcome& out);                                 // 3
  // Model watchdog: the first measured error, and the last opposite_periods motion pairs.
  std::string model_watchdog(const SafetyInput& in);
  double first_error_ = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::pair<Eigen::VectorXd, Eigen::VectorXd>> motions_;  ///< (measured, predicted), oldest first
};

/// The protection factor of a soft / hard limit pair at `value`: 1 below soft, falling
/// linearly to 0 at hard (0 = off for either gives 1).
double protection_factor(double value, double soft, double hard);
/// The same for a distance that must stay large (a margin, a clearance): 1 above soft,
/// falling linearly to 0 at hard.
double clearance_factor(double distance, double soft, double hard);
/// The smallest distance between two polylines' segments (3 x L each), m.
double polyline_distance(const Eigen::Ref<const Eigen::Matrix3Xd>& a, const Eigen::Ref<const Eigen::Matrix3Xd>& b);

}  // namespace msm
