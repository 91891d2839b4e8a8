#pragma once
/// @file The robots of a cell as one velocity interface over all tools (ViSP's vpRobot: a
/// velocity interface with frames and a state). Tools hold points of the object (the
/// thesis's manipulated points), so a tool's twist is its point's linear velocity, in the
/// control (camera) frame.
#include <Eigen/Core>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "msm/robots/arm_status.hpp"

namespace msm {

struct RobotLimits {
  double max_speed = std::numeric_limits<double>::infinity();         ///< per tool, m/s
  double max_acceleration = std::numeric_limits<double>::infinity();  ///< per tool, m/s^2
};

class Robot {
 public:
  virtual ~Robot() = default;
  virtual std::string name() const { return "robot"; }
  virtual int num_tools() const = 0;
  /// Commands the tools' velocities (3 x M, m/s, control frame) from time t (s) until the
  /// next send.
  virtual void send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double t) = 0;
  /// Tool points (3 x M, m, control frame), as the robots report them.
  virtual Eigen::Matrix3Xd tool_poses() const = 0;
  /// Force of the object on each tool (3 x M, N) where a sensor gives it; empty otherwise.
  virtual Eigen::Matrix3Xd tool_forces() const { return {}; }
  virtual RobotLimits limits() const { return {}; }
  /// What the robots' own limits did over the run, by name (counts of periods; e.g. an arm's
  /// joint limits), copied into the run's summary (robot_events). Empty: nothing to report.
  virtual std::map<std::string, int> events() const { return {}; }
  /// The arms' state for the arm-side safety checks (empty: no arms, e.g. kinematic tools).
  virtual std::vector<ArmStatus> arm_status() const { return {}; }
  /// Zero twist to every tool.
  virtual void stop(double t) { send(Eigen::Matrix3Xd::Zero(3, num_tools()), t); }
  virtual void reset() {}
};

}  // namespace msm
