#pragma once
/// @file Eye-to-hand calibration of an arm (thesis 4.2.1): the camera c is fixed, a marker o
/// is carried by the arm's effector e. From N recorded pairs (the arm's fMe_i, the camera's
/// cMo_i of the marker) it finds cMf, the arm's base in the camera frame (the base_file of
/// robots.arms), and eMo, the marker on the effector, with ViSP's vpHandEyeCalibration:
///   fMe_i eMo oMc_i = fMc for every i,
/// which is ViSP's eye-in-hand relation rMe_i eMc cMo_i = rMo with the roles renamed (the
/// "camera" is the marker, the "object" the camera). Free of ViSP's headers.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace msm {

struct EyeToHandResult {
  Eigen::Matrix4d cMf = Eigen::Matrix4d::Identity();  ///< the arm's base in the camera frame
  Eigen::Matrix4d eMo = Eigen::Matrix4d::Identity();  ///< the marker on the effector
  /// Per pair: the distance between the marker's position measured (cMo_i) and predicted
  /// (cMf fMe_i eMo), m, and the angle between the orientations, rad.
  std::vector<double> position_residuals, rotation_residuals;
  double rms_position = 0, rms_rotation = 0;  ///< m, rad
};

/// Refuses (std::invalid_argument, saying which) fewer than `min_pairs` (>= 3) pairs, pairs
/// of different counts, a non-rigid transform (naming the pair), or too little rotation
/// between the arm's poses (the largest relative rotation below `min_rotation` rad: the
/// translation part is then not determined).
EyeToHandResult calibrate_eye_to_hand(const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo,
                                      int min_pairs = 4, double min_rotation = 0.35);

/// Reads pairs from a text file: per pair, the 16 numbers of fMe then the 16 of cMo (rows,
/// '#' comments); errors name the file and the pair.
void read_calibration_pairs(const std::string& path, std::vector<Eigen::Matrix4d>& fMe,
                            std::vector<Eigen::Matrix4d>& cMo);
/// Writes a 4 x 4 matrix as robots.arms[].base_file reads it, with a comment line.
void write_transform(const Eigen::Matrix4d& M, const std::string& path, const std::string& comment);

}  // namespace msm
