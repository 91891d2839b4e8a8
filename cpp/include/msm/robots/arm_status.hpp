#pragma once
/// @file The state of an arm as its robot reports it (Robot::arm_status): joint margins,
/// singularity, link chain; the safety layer (msm/safety) checks it.
#include <Eigen/Core>
#include <limits>

namespace msm {

/// What the safety layer checks of an arm, for robots that have arms (one per tool).
struct ArmStatus {
  /// The smallest distance of a joint to its nearest limit, rad.
  double joint_margin = std::numeric_limits<double>::infinity();
  double condition = 1;  ///< condition number of the arm's Jacobian at its joints
  /// The tool's directions (unit, control frame) along which its motion shrinks the joint
  /// margin and grows the condition number; zero when unknown. The safety layer slows only a
  /// command with a component along them (moving away from a limit is never slowed).
  Eigen::Vector3d toward_joint_limit = Eigen::Vector3d::Zero();
  Eigen::Vector3d toward_singularity = Eigen::Vector3d::Zero();
  /// The arm's link chain from its base, control frame (3 x L, m): its links are the
  /// capsules between consecutive points, for the clearance between arms.
  Eigen::Matrix3Xd chain;
};

}  // namespace msm
