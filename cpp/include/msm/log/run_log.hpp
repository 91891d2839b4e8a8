#pragma once
/// @file What a run records every control period, its summary, and where records go.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace msm {

/// How a run ended: the class of RunSummary::end_reason (its text starts with the name,
/// end_reason_name), shared by the summary, the log and the exit status.
enum class EndReason : unsigned char {
  kTimeLimit,    ///< "time_limit": run.duration passed, not converged
  kConverged,    ///< "converged"
  kDiverged,     ///< "diverged: ...": the measured error passed run.diverge_error or grew run.diverge_growth x
  kInterrupted,  ///< "interrupted": SIGINT / SIGTERM (RunSummary::end_phase says in which phase)
  kFault,        ///< "fault: ...": the twin, the controller's model or the plant failed (in any phase)
  kSafety,       ///< "safety: ...": the safety layer stopped the run
  kError,        ///< "error: ...": an exception in a stage, a log that cannot be written
};
/// "time_limit", "converged", "diverged", "interrupted", "fault", "safety", "error".
const char* end_reason_name(EndReason r);
/// The class of an end_reason text (its leading name); std::invalid_argument for other text.
EndReason parse_end_reason(const std::string& text);

/// Everything recorded about one control period (h, starting at time t).
struct PeriodRecord {
  int period = 0;
  double time = 0;               ///< s
  Eigen::Matrix3Xd command;      ///< 3 x M velocities sent for this period, m/s
  bool measured = false;         ///< false: the measurement was lost (tools held still)
  Eigen::Matrix3Xd measurement;  ///< 3 x Q (NaN when lost; with a marker lost, NaN at that marker only), m
  Eigen::Matrix3Xd truth;        ///< 3 x Q true feature positions at t, m
  Eigen::Matrix3Xd target;       ///< 3 x Q, m
  double error = 0;              ///< |x_f - x_f*| with the true positions, m
  double error_measured = std::numeric_limits<double>::quiet_NaN();  ///< with the measured ones, m
  int rank = -1;
  double sigma_min = std::numeric_limits<double>::quiet_NaN();
  double gain = std::numeric_limits<double>::quiet_NaN();  ///< the PA's lambda (NaN: other controllers), 1/s
  double stability_margin = std::numeric_limits<double>::quiet_NaN();  ///< min eig sym(A_true A^+)
  Eigen::Matrix3Xd reaction;                                           ///< 3 x M, N (empty if unknown)
  double max_stretch = std::numeric_limits<double>::quiet_NaN();
  long plant_inversions = 0;  ///< the simulated plant's recovered element inversions so far (PlantMetrics)
  bool saturated = false;     ///< a command was scaled down to max_tool_speed
  /// What the safety filter did, a bit each (SafetyBits); 0: the command passed unchanged.
  unsigned char safety = 0;
  double slowdown = 1;                                           ///< object-protection factor applied (1: none)
  double twin_error = std::numeric_limits<double>::quiet_NaN();  ///< twin to measured markers, max, m
  /// The last period's feature motion as measured (|s_h - s_(h-1)|) and the error of the
  /// twin's prediction of it under the command sent (|measured - predicted|), m or feature
  /// units; NaN when either measurement was lost.
  double measured_motion = std::numeric_limits<double>::quiet_NaN();
  double prediction_error = std::numeric_limits<double>::quiet_NaN();
  /// |s - s*| of the measured feature (feature units; NaN when lost) and the Hausdorff
  /// distance between the measured and the target points, m (chapter 5's two errors).
  double feature_error = std::numeric_limits<double>::quiet_NaN();
  double hausdorff = std::numeric_limits<double>::quiet_NaN();
  double feature_condition = std::numeric_limits<double>::quiet_NaN();  ///< Feature::condition, measured
  /// Where the tools were at the period's start (Robot::tool_poses, 3 x M, m).
  Eigen::Matrix3Xd tools;
  /// Robots with arms: every arm's link chain at the period's start (ArmStatus::chain), the
  /// arms side by side (3 x A L, m); empty without arms.
  Eigen::Matrix3Xd arm_links;
  /// The robot's events of this period, a bit each in the order of Robot::events()'s keys
  /// (the arms: joint_limited 1, joint_speed_limited 2).
  unsigned char robot_events = 0;
  /// The perception's outcome (PerceptionStatus, 0 ok) and, tracking point clouds, the
  /// object's points, the correspondences, ICP's RMS and the cloud-to-twin distances (m).
  unsigned char perception_status = 0;
  /// Per feature point, its MarkerState when the perception reports one (image_markers;
  /// empty otherwise: the log writes 255).
  std::vector<unsigned char> point_states;
  int cloud_points = -1, correspondences = -1;
  int texture_points = -1;  ///< texture tracks pulling the twin (perception.texture_points; -1: off)
  double icp_rms = std::numeric_limits<double>::quiet_NaN();
  double cloud_distance_mean = std::numeric_limits<double>::quiet_NaN();
  double cloud_distance_max = std::numeric_limits<double>::quiet_NaN();
  /// A controller that solves a QP every period (controller.type mpc; -1 / NaN otherwise):
  /// its status (QpReport::status, names qp_status_name), iterations, active inequality
  /// rows, time (prediction + solve, s) and the soft constraints' slack (stretch m, force N,
  /// workspace m: kQpSlackNames).
  int qp_status = -1, qp_iterations = -1, qp_active = -1;
  double qp_time = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 3> qp_slack{std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::quiet_NaN()};
};

/// Bits of PeriodRecord::safety.
enum SafetyBits : unsigned char {
  kSafetyHeld = 1,       ///< no usable command: zero twist
  kSafetyNonFinite = 2,  ///< non-finite command or measurement
  kSafetySaturated = 4,  ///< speed limit
  kSafetyAccel = 8,      ///< acceleration limit
  kSafetyHalted = 16,    ///< watchdog halt
  kSafetyResumed = 32,   ///< first period after a halt
  kSafetySlowed = 64,    ///< object protection
  kSafetyOverrun = 128,  ///< the period's computation ended late
};

struct RunSummary {
  std::string scenario, controller;
  /// How the run ended (end) and the same in words: end_reason_name(end), then ": " and the
  /// detail when there is one ("fault: plant: element 12 inverted"). Set both by set_end.
  EndReason end = EndReason::kTimeLimit;
  std::string end_reason = "time_limit";
  /// The phase the run ended in: "servo" (the loop) or a phase before it ("settle",
  /// "teach", "identification", "model settle"): where a fault or a stop came from.
  std::string end_phase = "servo";
  bool converged = false;
  double time_to_converge_s = std::numeric_limits<double>::quiet_NaN();
  /// NaN (null in summary.json) until known: a run of no period measured nothing.
  double initial_error_m = std::numeric_limits<double>::quiet_NaN(),
         final_error_m = std::numeric_limits<double>::quiet_NaN();
  double max_tool_speed_mps = 0;
  double max_reaction_force_N = std::numeric_limits<double>::quiet_NaN(),
         max_stretch_ratio = std::numeric_limits<double>::quiet_NaN();
  double final_stretch_ratio = std::numeric_limits<double>::quiet_NaN();  ///< at the end of the run
  int periods = 0, lost_measurements = 0, saturated_periods = 0;
  int held_periods = 0, halted_periods = 0, non_finite_periods = 0, overruns = 0;  ///< safety counters
  int ill_conditioned_periods = 0;  ///< held by safety.min_feature_condition (counted in held_periods too)
  /// The PA's gain guard held lambda at controller.gain where controller.gain_near would have
  /// raised it (its first controller.gain_trust_periods periods included; the log's run/gain).
  int gain_held_periods = 0;
  double max_twin_error_m = std::numeric_limits<double>::quiet_NaN();  ///< largest twin-to-markers distance
  double final_twin_error_m = std::numeric_limits<double>::quiet_NaN();
  double mean_prediction_error_m = std::numeric_limits<double>::quiet_NaN();  ///< of the one-period prediction
  /// |s - s*| and the Hausdorff distance to the target points at the first and the last
  /// measured period (feature units; m).
  std::string feature;
  int feature_dimension = 0;
  double initial_feature_error = std::numeric_limits<double>::quiet_NaN();
  double final_feature_error = std::numeric_limits<double>::quiet_NaN();
  double initial_hausdorff_m = std::numeric_limits<double>::quiet_NaN();
  double final_hausdorff_m = std::numeric_limits<double>::quiet_NaN();
  double min_feature_condition = std::numeric_limits<double>::quiet_NaN();  ///< over the measured periods
  /// The rank of the controller's A_s (= rank of A_s A_s^+) over the measured periods (-1:
  /// not reported), and the tools' degrees of freedom (dim x M). feature_dimension > max_rank:
  /// under-actuated, the part of s - s* outside A_s's range cannot be driven to zero (the
  /// PA stops at a local minimum of |s - s*|, thesis 5.1).
  int min_rank = -1, max_rank = -1, tool_dof = 0;
  std::map<std::string, int> robot_events;  ///< Robot::events() at the end of the run
  /// Periods whose perception gave something else than ok, by status name (status_name).
  std::map<std::string, int> perception_statuses;
  /// A QP-solving controller (mpc): periods per QP status other than solved, periods where
  /// a soft constraint gave way (any slack > 0) by constraint name, the longest QP period, s.
  std::map<std::string, int> qp_statuses;
  std::map<std::string, int> qp_slack_periods;
  double max_qp_time_s = std::numeric_limits<double>::quiet_NaN();
  /// Element steps of a FEM plant that inverted and were recovered in the servo loop
  /// (plant.inversion recover; in summary.json when above 0): the object was crushed locally.
  long plant_inversions = 0;
  double wall_time_s = 0, realtime_factor = 0;  ///< the servo loop's (periods x period / its wall time)
  /// In the servo loop: factorisations of the twin's stiffness (QuasiStaticSolver, for the
  /// quasi-static A and the projection) and quasi-static A's taken to first order about the
  /// last one instead (docs/benchmarks.md); 0 without the quasi-static A.
  long quasi_static_factorisations = 0, quasi_static_linearised = 0;
  /// Wall time of each phase of the run, s: build (meshes, the plant's and the twin's
  /// settling, the stages), teach (the target shown to the plant), identify_excitation and
  /// identify_fit (identify.enabled), servo (the loop, = wall_time_s); only those that ran.
  std::map<std::string, double> phase_wall_s;
  /// Wall time of each stage of the servo loop's periods, summed over the run, s: sense (the
  /// sensor's acquisition), perceive (perception: the twin set on the markers), control (the
  /// controller's update: A and the law), safety (the filter), act (the command sent to the
  /// robot), twin (the twin advanced with it), world (the simulated world advanced: the
  /// plant; not a real cell's work), log (the period recorded). The rest of wall_time_s is
  /// the loop's bookkeeping and, paced, its sleep.
  std::map<std::string, double> stage_wall_s;
  /// identify.enabled: the simulated (or, on a real cell, real) time the tools spent on the
  /// excitation and its settling before servoing, s: the user's wait beside phase_wall_s.
  double identify_excitation_s = 0;
  /// identify.enabled: the fit before the run (RMS per feature point; the parameters found).
  bool identified = false;
  double identify_one_period_before_m = 0, identify_one_period_after_m = 0;
  double identify_trajectory_before_m = 0, identify_trajectory_after_m = 0;
  double identified_stiffness = 0, identified_damping = 0, identified_spring_damping = 0;  ///< N/m, N s/m, N s/m
  /// IdentificationResult::condition: above ~1e3 some combination of the fitted parameters
  /// is barely determined by the excitation (the run warns).
  double identify_condition = std::numeric_limits<double>::quiet_NaN();
  /// identify.online: updates of the model during the run, its parameters at the end, and
  /// the RMS per point of the one-period prediction error over the last identify.online_every
  /// periods observed, of the model in use and of the start model on the same periods.
  bool online_identified = false;
  int online_updates = 0;
  double online_stiffness = 0, online_damping = 0, online_spring_damping = 0;  ///< N/m, N s/m, N s/m
  double online_window_error_m = std::numeric_limits<double>::quiet_NaN();
  double online_window_error_start_m = std::numeric_limits<double>::quiet_NaN();
};

/// Sets how `s` ended: s.end, s.end_reason (the name, then ": " `detail` if any), s.converged.
void set_end(RunSummary& s, EndReason reason, const std::string& detail = "");

/// What a robot adds to the log: its arms (A arms of L chain points each) and the names of
/// its events (Robot::events()'s keys, in order: PeriodRecord::robot_events's bits).
struct RobotLogLayout {
  int arms = 0, chain_points = 0;
  std::vector<std::string> events;
};

/// Where the periods go (the HDF5 log, memory, Python).
class RunLogger {
 public:
  virtual ~RunLogger() = default;
  virtual void record(const PeriodRecord& r) = 0;
  virtual void nodes(double /*time*/, const Eigen::Matrix3Xd& /*positions*/) {}
  /// The twin's nodes at the same instants as nodes() (and in a real cell, alone).
  virtual void twin_nodes(double /*time*/, const Eigen::Matrix3Xd& /*positions*/) {}
  /// A sample of the depth cameras' points at a node snapshot (3 x K, m, control frame;
  /// run.log_cloud_points), for a viewer; K varies from one to the next.
  virtual void cloud(double /*time*/, const Eigen::Matrix3Xf& /*points*/) {}
  virtual void finish(const RunSummary& /*summary*/) {}
};

}  // namespace msm
