#pragma once
/// @file The closed loop of a cell: measure -> control -> saturate -> act, every period,
/// with stop criteria, fault handling and logging.
#include <Eigen/Core>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "msm/cell/plant.hpp"
#include "msm/controller/controller.hpp"
#include "msm/log/run_log.hpp"

namespace msm {

struct RunOptions {
  double duration = 20.0;            ///< time limit, s
  double period = 0.03;              ///< control period, s (rho * controller dt)
  double converge_threshold = 1e-3;  ///< every feature's measured error under this, m...
  double converge_hold = 0.5;        ///< ...for this long, s
  double diverge_error = 0.5;        ///< error norm above this stops the run as diverged, m
  double max_tool_speed = 0.05;      ///< per-tool speed limit, m/s (commands are scaled down to it)
  int log_nodes_every = 0;           ///< plant node positions every N periods (0: never)
  bool stability_check = false;      ///< compute the plant's A and the margin of (3.72) (simulation)
  double progress_every = 0.0;       ///< print progress every this many simulated s (0: quiet)
};

/// Runs the loop until converged, diverged, a fault, or the time limit. Faults are handled:
/// a lost measurement holds the tools still (counted); a non-finite command is never sent
/// and ends the run; a diverging plant or controller model ends the run. In every case the
/// logger has every period recorded before the end and the summary says why it ended.
RunSummary run_loop(Plant& plant, Sensor& sensor, Controller& controller, const Eigen::Matrix3Xd& target,
                    const RunOptions& options, RunLogger* logger = nullptr, const std::string& scenario = "");

/// A scripted tool motion: velocities (3 x M, m/s) held for `duration` s.
struct ToolMotion {
  double duration = 1.0;
  Eigen::Matrix3Xd velocities;
};

/// Teaching by showing (3.2.3.1): apply the motions to the plant, let it settle for
/// `settle` s with the tools still, record the feature positions, reset the plant.
Eigen::Matrix3Xd teach_by_showing(Plant& plant, const std::vector<ToolMotion>& motions, double settle, double period);

}  // namespace msm
