#pragma once
/// @file Eye-to-hand calibration of an arm (thesis 4.2.1): the camera c is fixed, a marker o
/// is carried by the arm's effector e. From N recorded pairs (the arm's fMe_i, the camera's
/// cMo_i of the marker) it finds cMf, the arm's base in the camera frame (the base_file of
/// robots.arms), and eMo, the marker on the effector, with ViSP's vpHandEyeCalibration:
///   fMe_i eMo oMc_i = fMc for every i,
/// which is ViSP's eye-in-hand relation rMe_i eMc cMo_i = rMo with the roles renamed (the
/// "camera" is the marker, the "object" the camera). Free of ViSP's headers.
#include <Eigen/Core>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "msm/core/keys.hpp"
#include "msm/sensor/depth.hpp"
#include "msm/sensor/sensor.hpp"
#include "msm/visp/driver.hpp"

namespace msm {

struct EyeToHandResult {
  Eigen::Matrix4d cMf = Eigen::Matrix4d::Identity();  ///< the arm's base in the camera frame
  Eigen::Matrix4d eMo = Eigen::Matrix4d::Identity();  ///< the marker on the effector
  /// Per pair (every pair given, the outliers too): the distance between the marker's
  /// position measured (cMo_i) and predicted (cMf fMe_i eMo), m, and the angle between the
  /// orientations, rad.
  std::vector<double> position_residuals, rotation_residuals;
  double rms_position = 0, rms_rotation = 0;  ///< m, rad, over the pairs kept
  /// The pairs left out of the fit (indices, ascending): each beyond 4 times the median
  /// residual and beyond 3 mm or 1 degree, the worst first, up to a quarter of the pairs (a
  /// pose measured wrong: a planar target's pose flipped), or one without which ViSP's fit
  /// succeeds where it failed with all.
  std::vector<int> outliers;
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
  double side = 0.12;                                ///< m
  double spacing = 0.09;                             ///< between neighbouring dots' centres, m
  double dot_radius = 0.008;                         ///< m
  double first_radius = 0.012;                       ///< the first dot's, m
  Eigen::Vector3d colour = default_marker_colour();  ///< RGB, 0-255
  /// The dots' centres in the target frame (3 x 4), in their order.
  Eigen::Matrix<double, 3, 4> dots() const;

  template <typename V>
  static void keys(V& v) {
    v.number("side", &DotTarget::side, kPositive, "m", "the plate's side");
    v.number("spacing", &DotTarget::spacing, kPositive, "m", "between neighbouring dots' centres");
    v.number("dot_radius", &DotTarget::dot_radius, kPositive, "m", "the dots' radius");
    v.number("first_radius", &DotTarget::first_radius, kPositive, "m", "the first dot's radius (larger: the order)");
    v.vec3("colour", &DotTarget::colour, "RGB", "the dots' colour, 0-255");
  }
};

/// The calibration target as an AprilTag (tag36h11, the family ViSP recommends): the tag's
/// black square of side `size` centred in the xy plane of its frame o, facing +z, on a white
/// plate of side `side`. The tag fixes its own orientation and identity: no colour to
/// segment (a real cell's lighting and clutter), no flipped order. Its image is the AprilTag
/// library's own (libapriltag, apriltag_to_image); it is found and its pose measured by
/// ViSP's vpDetectorAprilTag. Needs a build with AprilTag (have_apriltag()).
struct TagTarget {
  int id = 0;          ///< its id in tag36h11
  double size = 0.08;  ///< the black square's side (ViSP's tagSize), m
  double side = 0.12;  ///< the white plate's side, m (at least the tag's white border, 10/8 size)

  template <typename V>
  static void keys(V& v) {
    v.integer("id", &TagTarget::id, 0, 586, "its id in tag36h11");
    v.number("size", &TagTarget::size, kPositive, "m", "the black square's side (ViSP's tagSize)");
    v.number("side", &TagTarget::side, kPositive, "m", "the white plate's side");
  }
};

/// Either calibration target: the four dots or an AprilTag.
using CalibrationTarget = std::variant<DotTarget, TagTarget>;

/// Whether this build finds AprilTags (ViSP's detector and libapriltag's tag images); without,
/// a TagTarget is refused, naming the packages.
bool have_apriltag();

/// What `camera` sees of the target alone at pose wMo (its frame in the control frame): the
/// plate lit as the cell's objects are (msm/sensor/depth.hpp's shade), black around it; the
/// dots (or the tag) are on its face (+z): from behind it is a plain plate.
ColourImage render_target(const PinholeCamera& camera, const Eigen::Matrix4d& wMo, const CalibrationTarget& target);

/// The target's pose in the camera's frame (cMo) measured in a colour image: the blobs of
/// the target's colour (ViSP's connected components of the marker-ness image, each refined by
/// vpDot2 to its centre of gravity), the largest as the first dot, the others in the cyclic
/// order for which the plate faces the camera, and the pose of the four points by ViSP's
/// vpPose (Dementhon's, refined by virtual visual servoing). `reprojection` (if given): the
/// rms distance of the dots' centres to their projections at that pose, pixels. Throws
/// std::runtime_error naming what it found when there are not exactly four blobs.
/// A TagTarget: the tag of its id among those ViSP's vpDetectorAprilTag finds in the image's
/// grey levels, the pose of its four corners by the same vpPose; `reprojection` of the corners.
/// Throws std::runtime_error naming the ids it found when its id is not among them.
Eigen::Matrix4d measure_target_pose(const ColourImage& image, const PinholeCamera& camera,
                                    const CalibrationTarget& target, double* reprojection = nullptr);

/// How capture_calibration moves an arm to each pose and when it looks.
struct CaptureOptions {
  double period = 0.01;          ///< s between joint-velocity commands
  double gain = 2.0;             ///< 1/s: qdot = gain (q* - q), scaled down to max_joint_speed
  double max_joint_speed = 0.2;  ///< rad/s, the fastest joint
  double tolerance = 1e-4;       ///< rad: a pose is reached when every joint is this near it
  double timeout = 30;           ///< s per pose: beyond it the arm stops and the session fails, naming the pose
  double settle = 0.5;           ///< s held still at a pose before its frame (the arm's and the target's sway)
  int camera = 0;                ///< which of the sensor's frames sees the target

  template <typename V>
  static void keys(V& v) {
    v.number("period", &CaptureOptions::period, kPositive, "s", "between joint-velocity commands");
    v.number("gain", &CaptureOptions::gain, kPositive, "1/s", "joint velocity per joint error");
    v.number("max_joint_speed", &CaptureOptions::max_joint_speed, kPositive, "rad/s", "the fastest joint");
    v.number("tolerance", &CaptureOptions::tolerance, kPositive, "rad", "a pose is reached within this");
    v.number("timeout", &CaptureOptions::timeout, kPositive, "s", "per pose, then the session fails");
    v.number("settle", &CaptureOptions::settle, kNonNegative, "s", "still at a pose before its frame");
    v.integer("camera", &CaptureOptions::camera, 0, 1000, "the sensor's frame that sees the target");
  }
};

/// A calibration session's record: the pairs calibrate_eye_to_hand reads (fMe at the
/// measured joints, cMo measured in the image and expressed in the control frame through the
/// frame's camera pose), which poses gave them, and each pose left out and why.
struct CalibrationCapture {
  std::vector<Eigen::Matrix4d> fMe, cMo;
  std::vector<int> kept;
  std::vector<std::string> skipped;
  double seconds = 0;  ///< the session's time on its clock (moving and settling)
};

/// The flange's pose fMe at joints q (e.g. viper_flange_pose of the arm's model, arms.hpp).
using FlangePose = std::function<Eigen::Matrix4d(const Eigen::VectorXd& q)>;
/// Waits `seconds` (the real clock by default; a test's fake advances its own).
using CaptureWait = std::function<void(double seconds)>;

/// An eye-to-hand calibration session captured, not typed: the arm is driven through
/// `poses` (joints, rad; calibration_joint_poses) by joint velocities towards each, held
/// still `settle` s there, its joints read (fMe = flange(q)) and one frame of the sensor taken,
/// in which the target's pose is measured (measure_target_pose on the frame's colour image and
/// camera). A pose whose frame is lost, has no colour, or does not show the target is left
/// out and said in `skipped`. The arm is stopped at the end and on every way out: a pose not
/// reached within `timeout` (std::runtime_error naming the pose and the farthest joint), a
/// stop request (Interrupted, msm/core/stop.hpp), an error of the driver or the sensor.
/// Refuses (std::invalid_argument) bad options (naming the key) and poses of the wrong size.
CalibrationCapture capture_calibration(ArmDriver& arm, const FlangePose& flange,
                                       const std::vector<Eigen::VectorXd>& poses, Sensor& sensor,
                                       const CalibrationTarget& target, const CaptureOptions& options = {},
                                       const CaptureWait& wait = {});

/// How capture_rig collects the target's poses seen by two cameras at once.
struct RigCaptureOptions {
  int poses = 20;                  ///< pairs to collect
  double min_motion = 0.02;        ///< m: a pair is kept when the target moved this far from every kept one ...
  double min_turn = 0.1;           ///< rad: ... or turned this much
  double period = 0.1;             ///< s between frames
  double timeout = 300;            ///< s: beyond it the capture fails, saying how far it got
  int camera_a = 0, camera_b = 1;  ///< which of the sensor's frames

  template <typename V>
  static void keys(V& v) {
    v.integer("poses", &RigCaptureOptions::poses, 3, 100000, "pairs to collect");
    v.number("min_motion", &RigCaptureOptions::min_motion, kNonNegative, "m", "a new pose moved this far ...");
    v.number("min_turn", &RigCaptureOptions::min_turn, kNonNegative, "rad", "... or turned this much");
    v.number("period", &RigCaptureOptions::period, kPositive, "s", "between frames");
    v.number("timeout", &RigCaptureOptions::timeout, kPositive, "s", "then the capture fails");
    v.integer("camera_a", &RigCaptureOptions::camera_a, 0, 1000, "the reference camera's frame");
    v.integer("camera_b", &RigCaptureOptions::camera_b, 0, 1000, "the other camera's frame");
  }
};

/// What capture_rig collected: the target's pose in each camera's frame at the same instants
/// (camera_extrinsics reads them), and how many frames it took.
struct RigCapture {
  std::vector<Eigen::Matrix4d> aMo, bMo;
  int frames = 0;              ///< frames acquired
  int seen_a = 0, seen_b = 0;  ///< frames in which each camera saw the target
  double seconds = 0;
};

/// A camera rig's calibration captured, not typed: frames are taken every `period` while the
/// target is moved before the cameras (by hand, or by an arm); a frame in which both cameras
/// see it, with the target moved or turned enough from every pose kept so far, gives a pair.
/// Throws std::runtime_error after `timeout` saying how many pairs it has and how often each
/// camera saw the target; Interrupted on a stop request; bad options named.
RigCapture capture_rig(Sensor& sensor, const CalibrationTarget& target, const RigCaptureOptions& options = {},
                       const CaptureWait& wait = {});

/// A simulated camera (or several) that sees the calibration target alone (render_target) at
/// the pose `wMo()` gives when it acquires (the simulated arm's flange times eMo, or a target
/// placed by hand): the sensor of msm_calibrate --simulate --images and --cameras, and of the
/// tests. One frame per camera, colour only.
class TargetCamera : public Sensor {
 public:
  TargetCamera(std::vector<PinholeCamera> cameras, CalibrationTarget target, std::function<Eigen::Matrix4d()> wMo)
      : cameras_(std::move(cameras)), target_(std::move(target)), wMo_(std::move(wMo)) {}
  TargetCamera(PinholeCamera camera, CalibrationTarget target, std::function<Eigen::Matrix4d()> wMo)
      : TargetCamera(std::vector<PinholeCamera>{std::move(camera)}, std::move(target), std::move(wMo)) {}
  std::string name() const override { return "target_camera"; }
  Measurement acquire(double t) override;

 private:
  std::vector<PinholeCamera> cameras_;
  CalibrationTarget target_;
  std::function<Eigen::Matrix4d()> wMo_;
};

/// Writes calibration pairs as read_calibration_pairs reads them, after a `comment` line.
void write_calibration_pairs(const std::string& path, const std::vector<Eigen::Matrix4d>& fMe,
                             const std::vector<Eigen::Matrix4d>& cMo, const std::string& comment);

/// Writes a 4 x 4 matrix as robots.arms[].base_file reads it, with a comment line.
void write_transform(const Eigen::Matrix4d& M, const std::string& path, const std::string& comment);

}  // namespace msm
