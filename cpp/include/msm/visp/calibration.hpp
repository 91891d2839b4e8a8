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

#include "msm/sensor/depth.hpp"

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

/// A camera's pose in another's frame (a multi-camera rig's extrinsics) from a target both
/// see at the same instants: aMb = aMo_i bMo_i^-1 for every i, averaged (the rotations by
/// their chordal mean, as calibrate_eye_to_hand's fMc), with each pair's residual (the
/// target's pose in a predicted from b's view against a's own).
struct ExtrinsicsResult {
  Eigen::Matrix4d aMb = Eigen::Matrix4d::Identity();           ///< camera b in camera a's frame
  std::vector<double> position_residuals, rotation_residuals;  ///< per pair, m and rad
  double rms_position = 0, rms_rotation = 0;                   ///< m, rad
};
/// Refuses (std::invalid_argument, saying which) counts that differ, fewer than `min_pairs`
/// poses, or a pose that is not a rigid transform (naming the pair).
ExtrinsicsResult camera_extrinsics(const std::vector<Eigen::Matrix4d>& aMo, const std::vector<Eigen::Matrix4d>& bMo,
                                   int min_pairs = 3);

/// Reads pairs from a text file: per pair, the 16 numbers of fMe then the 16 of cMo (rows,
/// '#' comments); errors name the file and the pair.
void read_calibration_pairs(const std::string& path, std::vector<Eigen::Matrix4d>& fMe,
                            std::vector<Eigen::Matrix4d>& cMo);
/// The calibration target on an arm's effector (the thesis's marker on the tool; ViSP's
/// four-dot target): a white square plate of side `side` in the xy plane of its frame o,
/// facing +z, with four dots of `colour` at (-a, -a), (a, -a), (a, a), (-a, a), a = spacing / 2,
/// the first larger (`first_radius`): it fixes the dots' order. Four coplanar points fix the
/// plate's tilt weakly (at 0.6 m a 1 degree tilt moves a dot of the 9 cm square by ~0.05
/// pixel), so the target is as large as a tool flange carries.
struct DotTarget {
  double side = 0.12;           ///< m
  double spacing = 0.09;        ///< between neighbouring dots' centres, m
  double dot_radius = 0.008;    ///< m
  double first_radius = 0.012;  ///< the first dot's, m
  Eigen::Vector3d colour = default_marker_colour();
  /// The dots' centres in the target frame (3 x 4), in their order.
  Eigen::Matrix<double, 3, 4> dots() const;
};

/// What `camera` sees of the target alone at pose wMo (its frame in the control frame): the
/// plate lit as the cell's objects are (msm/sensor/depth.hpp's shade), black around it; the
/// dots are on its face (+z): from behind it is a plain plate.
ColourImage render_target(const PinholeCamera& camera, const Eigen::Matrix4d& wMo, const DotTarget& target);

/// The target's pose in the camera's frame (cMo) measured in a colour image: the blobs of
/// the target's colour (ViSP's connected components of the marker-ness image, each refined by
/// vpDot2 to its centre of gravity), the largest as the first dot, the others in the cyclic
/// order for which the plate faces the camera, and the pose of the four points by ViSP's
/// vpPose (Dementhon's, refined by virtual visual servoing). `reprojection` (if given): the
/// rms distance of the dots' centres to their projections at that pose, pixels. Throws
/// std::runtime_error naming what it found when there are not exactly four blobs.
Eigen::Matrix4d measure_target_pose(const ColourImage& image, const PinholeCamera& camera, const DotTarget& target,
                                    double* reprojection = nullptr);

/// Calibration pairs captured in images: for each true pose of the target (wMo, control
/// frame, e.g. ViperArms::calibration_session's cMo without noise), `camera` renders it and
/// the pose is measured, then expressed in the control frame (camera.pose times it), the
/// frame fMe's base is calibrated in. With `skipped`, a pose whose image does not show the
/// four dots (the target turned away, out of view) is left out, said there, and `kept` lists
/// the poses measured; without, it is refused (std::runtime_error naming the pose).
std::vector<Eigen::Matrix4d> capture_target_poses(const std::vector<Eigen::Matrix4d>& wMo, const PinholeCamera& camera,
                                                  const DotTarget& target, std::vector<int>* kept = nullptr,
                                                  std::vector<std::string>* skipped = nullptr);

/// Writes a 4 x 4 matrix as robots.arms[].base_file reads it, with a comment line.
void write_transform(const Eigen::Matrix4d& M, const std::string& path, const std::string& comment);

}  // namespace msm
