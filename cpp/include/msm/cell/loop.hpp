#pragma once
/// @file The closed loop of a cell as a chain of stages, one control period at a time:
///
///   sensor.acquire(t) -> perception.update(measurement, twin) -> s = feature.measure(percept)
///   -> u = controller.update(s, s*, twin, t) -> safety.filter(u) -> robot.send(u_safe)
///   -> twin.advance(u_safe), controller.applied(u_safe) -> [simulated world: advance]
///   -> logger.record(period)
///
/// with stop criteria, fault handling and logging. Each stage is an interface of its own
/// folder; the loop only wires them.
#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "msm/controller/controller.hpp"
#include "msm/core/clock.hpp"
#include "msm/core/keys.hpp"
#include "msm/estimation/identification.hpp"
#include "msm/features/feature.hpp"
#include "msm/log/run_log.hpp"
#include "msm/model/twin.hpp"
#include "msm/perception/perception.hpp"
#include "msm/robots/robot.hpp"
#include "msm/safety/safety_filter.hpp"
#include "msm/sensor/sensor.hpp"
#include "msm/sim/world.hpp"

namespace msm {

struct RunOptions {
  double duration = 20.0;            ///< time limit, s
  double converge_threshold = 1e-3;  ///< every feature point's measured error under this, m...
  double converge_hold = 0.5;        ///< ...for this long, s
  /// > 0: converged instead when |s - s*| (measured) is under this fraction of its first
  /// measured value, held converge_hold (chapter 5's shape features: 0.05).
  double converge_fraction = 0.0;
  double diverge_error = 0.5;    ///< error norm above this stops the run as diverged, m
  int log_nodes_every = 0;       ///< plant node positions every N periods (0: never)
  int log_cloud_points = 2000;   ///< at each node snapshot, up to this many depth points (0: none)
  bool stability_check = false;  ///< compute the plant's A and the margin of (3.72) (simulation)
  double progress_every = 0.0;   ///< print progress every this many simulated s (0: quiet)
  /// Pace the loop on the wall clock: period h starts at h T after the loop's start (the
  /// loop sleeps out what is left of each period); a period that ends after its slot is an
  /// overrun. Off: as fast as the computation goes (simulation).
  bool realtime = false;
  /// The sensor and the robots are real: build_cell builds no simulated world (realtime on).
  bool real_cell = false;
  /// Refused before any mesh is built: plant.nodes or model.nodes above this (a mesh of
  /// millions of nodes takes many minutes and gigabytes to build).
  int max_nodes = 100000;
  /// Refused before the plant is built: its estimated wall time over the whole run (settling,
  /// teaching, the identification's excitation, run.duration) above this, s (an explicit
  /// plant's sub-steps grow with sqrt(E) and towards poisson 0.5).
  double max_plant_cost = 600;

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("duration", &RunOptions::duration, kPositive, "s", "time limit");
    v.number("converge_threshold", &RunOptions::converge_threshold, kPositive, "m",
             "converged when every feature point's measured error is under this...");
    v.number("converge_hold", &RunOptions::converge_hold, kNonNegative, "s", "... for this long");
    v.number("converge_fraction", &RunOptions::converge_fraction, {0, 1, false}, "",
             "> 0: converged instead when |s - s*| is under this fraction of its first measured value, held "
             "converge_hold (shape features: 0.05 as the thesis)");
    v.number("diverge_error", &RunOptions::diverge_error, kPositive, "m",
             "an error norm above this ends the run as diverged (a target this far from the rest shape is refused)");
    v.integer("max_nodes", &RunOptions::max_nodes, 4, 5000000,
              "plant.nodes or model.nodes above this are refused before any mesh is built (meshes of millions "
              "of nodes take many minutes and gigabytes)");
    v.number("max_plant_cost", &RunOptions::max_plant_cost, kPositive, "s",
             "a run whose simulated plant is estimated to take longer than this on one core (settling, teaching, "
             "identification and run.duration; the estimate is in the refusal) is refused before the plant is "
             "built");
    v.integer("log_nodes_every", &RunOptions::log_nodes_every, 0, 1 << 30,
              "plant node positions in the log every N periods, with the rest shape and the last (the frames of "
              "msmpy replay; 0: never)");
    v.integer("log_cloud_points", &RunOptions::log_cloud_points, 0, 1 << 24,
              "at each node snapshot, up to this many of the depth cameras' points in the log (every k-th valid "
              "pixel; msmpy view draws them; 0: none; a marker sensor has none)");
    v.boolean("stability_check", &RunOptions::stability_check,
              "compute the plant's A and the margin of (3.72) every period (simulation)");
    v.number("progress_every", &RunOptions::progress_every, kNonNegative, "s",
             "print progress every this many simulated s (0: 1 s unless quiet)");
    v.boolean("realtime", &RunOptions::realtime,
              "pace the loop on the wall clock: each period starts at its time (a period ending after its slot "
              "is an overrun: counted, logged, safety.max_overruns in a row stop the run); on with real_cell");
    v.boolean("real_cell", &RunOptions::real_cell,
              "the sensor and the robots are real (hardware, a replayed session, another process): no simulated "
              "world or plant is built, the loop is paced on the wall clock, the target is relative to the "
              "model's rest shape; sensor and robot types that simulate are refused");
  }
};

/// The stages of one loop. All are required but the identifier; the twin is shared with the
/// controller (read) and perception (corrected).
struct Stages {
  std::shared_ptr<Sensor> sensor;
  std::shared_ptr<Perception> perception;
  std::shared_ptr<ModelTwin> twin;
  std::shared_ptr<Feature> feature;  ///< non-const: target() and track() may set its reference
  std::shared_ptr<Controller> controller;
  std::shared_ptr<SafetyFilter> safety;
  std::shared_ptr<Robot> robot;
  /// Optional (identify.online): refines the twin's model from every period's measured
  /// motion of the feature's nodes; the twin takes each new model, the controller follows.
  std::shared_ptr<OnlineIdentifier> identifier;
};

/// Checks that the stages fit together (tools, feature dimension, points); the message names
/// both stages.
void check_stages(const Stages& stages, const Eigen::Matrix3Xd& target);

/// Monotonic wall clock in s; replaceable in tests (overruns are never judged on the real
/// clock in a test).
using WallClock = std::function<double()>;
/// The default WallClock: std::chrono::steady_clock in s (also the phases' wall times).
double steady_seconds();
/// Sleeps for a wall-clock duration in s (RunOptions::realtime); replaceable in tests with a
/// fake that advances a fake WallClock.
using WallSleep = std::function<void(double)>;

/// What the robot adds to the log (its arms' link chains, its events' names).
RobotLogLayout robot_log_layout(const Robot& robot);

/// Runs the loop until converged, diverged, stopped by the safety layer, interrupted
/// (`stop` set), a fault, an error, or the time limit. `target`: 3 x Q target points (m);
/// s* = feature.target(target). `world`: the simulated world (nullptr on a real cell),
/// advanced after every send and read only for the log's evaluation fields (truth, true
/// error, reaction, stretch, the plant's A). Every exception is caught: the tools get a
/// zero twist, the logger keeps every finished period and the summary says why
/// (end_reason "error: <message>"). On every way out (the end, a break, an exception) the
/// robot is stopped (Robot::stop), every arm at once. `phases`: the wall times of what ran
/// before the loop (Cell::phase_wall_s), reported beside the loop's own ("servo"). With
/// options.realtime each period waits for its slot on `wall_clock` (`sleep`: the default
/// sleeps the thread).
RunSummary run_loop(Stages& stages, const Eigen::Matrix3Xd& target, const ControlClock& clock,
                    const RunOptions& options, SimWorld* world = nullptr, RunLogger* logger = nullptr,
                    const std::string& scenario = "", const std::atomic<bool>* stop = nullptr,
                    WallClock wall_clock = {}, const std::map<std::string, double>& phases = {}, WallSleep sleep = {});

}  // namespace msm
