#pragma once
/// @file The calibration targets' checks and the AprilTag target's image and measurement
/// (internal to msm::visp; free of ViSP's and AprilTag's headers).
#include <array>

#include "msm/visp/calibration.hpp"

namespace msm::detail {

/// Refuses (std::invalid_argument, naming the key) a target of bad geometry, and a TagTarget
/// in a build without AprilTag.
void check_calibration_target(const CalibrationTarget& target);
void check_tag(const TagTarget& tag);

/// The pose cMo of four coplanar points `dots` (their frame's, z = 0) seen at `uv` (pixels,
/// pixel centres at integers, in the points' order), by ViSP's vpPose: Dementhon's and
/// Lagrange's starts, each refined by virtual visual servoing, the one in front of the camera
/// with the smaller reprojection error kept (`rms`, pixels); false if ViSP fails.
bool planar_pose(const Eigen::Matrix<double, 3, 4>& dots, const std::array<Eigen::Vector2d, 4>& uv,
                 const PinholeCamera& camera, Eigen::Matrix4d& cMo, double& rms);

/// Whether the face (+z) of a target at pose wMo is toward the camera.
bool faces(const PinholeCamera& camera, const Eigen::Matrix4d& wMo);

/// Darkens the tag's black cells on its plate in `image` (the plate rendered at wMo), each
/// pixel by the fraction of it the cells cover (8 x 8 samples).
void paint_tag(const PinholeCamera& camera, const Eigen::Matrix4d& wMo, const TagTarget& tag, ColourImage& image);

/// measure_target_pose for a TagTarget.
Eigen::Matrix4d measure_tag_pose(const ColourImage& image, const PinholeCamera& camera, const TagTarget& tag,
                                 double* reprojection);

}  // namespace msm::detail
