#pragma once
/// @file Perception: turns a measurement into what the features read (the percept) and into
/// corrections of the model twin (constraint forces f_c of (4.6)-(4.7)).
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "msm/core/keys.hpp"
#include "msm/core/registry.hpp"
#include "msm/model/twin.hpp"
#include "msm/sensor/sensor.hpp"

namespace msm {

/// What became of one marker in the last update of a perception that finds markers in images
/// (perception.type image_markers; the log's `point_state`, names in its attribute).
enum class MarkerState : unsigned char {
  kSeen,       ///< found and lifted (in at least one camera)
  kOutOfView,  ///< its predicted pixel is outside every image
  kHidden,     ///< a surface in front of it (the object itself, a tool) in every camera that could see it
  kNotFound,   ///< no blob of its colour near its predicted pixel, or too small a one (occluded)
  kNoDepth,    ///< found, but too few valid depth pixels on it to lift it
  kAmbiguous,  ///< its blob is another marker's, the cameras disagree, or it lifted far from the twin's prediction
};
const char* marker_state_name(MarkerState s);

/// Number of MarkerState values (the log's state names, in order).
constexpr int kNumMarkerStates = 6;

/// What the features read: observed points of the object in the control frame.
struct Percept {
  double stamp = std::numeric_limits<double>::quiet_NaN();  ///< time of the measurement, s
  bool valid = false;                                       ///< false: nothing usable this period
  Eigen::Matrix3Xd points;                                  ///< 3 x Q observed feature points, m (NaN where unseen)
  /// Largest distance between an observed point and the twin's node for it, before this
  /// update's correction, m (NaN: not known): how far the twin has drifted from the object.
  double twin_error = std::numeric_limits<double>::quiet_NaN();
  /// Point-cloud tracking (NaN / -1 otherwise): the object's points after segmentation, the
  /// correspondences (cloud to model and model to cloud), the RMS distance of ICP's
  /// correspondences after it (m), and the mean and max cloud-to-model distance before this
  /// update's correction (m).
  int cloud_points = -1, correspondences = -1;
  int texture_points = -1;  ///< texture tracks pulling the twin this update (perception.texture_points; -1: off)
  double icp_rms = std::numeric_limits<double>::quiet_NaN();
  double cloud_distance_mean = std::numeric_limits<double>::quiet_NaN();
  double cloud_distance_max = std::numeric_limits<double>::quiet_NaN();
  /// Per feature point, a MarkerState of a perception that reports them (image_markers);
  /// empty otherwise.
  std::vector<unsigned char> point_states;
};

/// The point-cloud tracking's figures of `from` (points, correspondences, texture points,
/// ICP's RMS, the cloud's distances) into `to`, a Percept or a PeriodRecord: the one list.
template <typename To>
void copy_cloud_figures(const Percept& from, To& to) {
  to.cloud_points = from.cloud_points;
  to.correspondences = from.correspondences;
  to.texture_points = from.texture_points;
  to.icp_rms = from.icp_rms;
  to.cloud_distance_mean = from.cloud_distance_mean;
  to.cloud_distance_max = from.cloud_distance_max;
}

/// Outcome of one update.
enum class PerceptionStatus {
  kOk,         ///< a fresh, finite percept
  kNoData,     ///< the measurement was missing (not valid)
  kNonFinite,  ///< the measurement held a non-finite value (not used)
  // Point clouds: each keeps the twin's last correction and holds the tools this period.
  kEmptyCloud,       ///< no valid depth in any frame
  kDegenerateCloud,  ///< too few points, or all on a line
  kObjectLost,       ///< valid depth, but nothing of the object where the twin is (out of view)
  kIcpFailed,        ///< the rigid alignment did not converge
  kDriftTooLarge,    ///< the cloud is farther from the twin than perception.max_distance
  /// Markers found in images: at least one marker was not found (out of view, occluded,
  /// without depth, ambiguous); the percept's points are NaN at those (the log's
  /// measurement says which) and the tools hold this period.
  kMarkerLost,
};
/// Number of PerceptionStatus values (the log's status names, in order).
constexpr int kNumPerceptionStatus = 9;
const char* status_name(PerceptionStatus s);

class Perception {
 public:
  virtual ~Perception() = default;
  virtual std::string name() const { return "perception"; }
  virtual void reset() {}
  /// Reads `measurement`; may write constraint forces into `twin`. The percept of the last
  /// update is percept().
  virtual PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) = 0;
  virtual const Percept& percept() const = 0;
};

/// Two perceptions of one measurement, as the thesis's real cell had them (4.2): the features
/// read `seen`'s percept (e.g. markers found in the images) and the twin is corrected by
/// `corrector` alone (e.g. tracked on the clouds); `seen` must not correct the twin itself
/// (the cell builds it with its correction off). The status is `seen`'s: a frame the
/// corrector refuses keeps its last correction and is counted by the log's cloud fields;
/// the percept carries the corrector's tracking figures (cloud points, ICP, distances).
class SplitPerception : public Perception {
 public:
  SplitPerception(std::shared_ptr<Perception> seen, std::shared_ptr<Perception> corrector);
  std::string name() const override { return seen_->name() + "+" + corrector_->name(); }
  void reset() override {
    seen_->reset();
    corrector_->reset();
    percept_ = Percept{};
  }
  PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) override;
  const Percept& percept() const override { return percept_; }
  /// The corrector's status in the last update.
  PerceptionStatus corrector_status() const { return corrector_status_; }

 private:
  std::shared_ptr<Perception> seen_, corrector_;
  Percept percept_;
  PerceptionStatus corrector_status_ = PerceptionStatus::kNoData;
};

/// Options of the marker perception's twin correction, (4.7): f_c = K (p_hat - x) at each
/// marker's twin node, held until the next measurement (the thesis's 30 Hz camera against a
/// 600 Hz model).
struct MarkerCorrection {
  double gain = 0.0;       ///< K of (4.7), N/m (0: no correction, the twin runs open loop)
  double max_force = 0.0;  ///< saturation of |f_c| per node, N (0: none)
  /// Fraction in [0, 1] of each marker's gap closed at each measurement by moving the twin's
  /// state (0: off; 1: its marker nodes put on the measured markers). The other free nodes
  /// follow by the quasi-static displacement of the springs (the stiffness K at the twin's
  /// state of the first measurement, the tools' and fixed nodes held), the velocities kept;
  /// and the force that holds the moved nodes there (the Schur complement of K times the
  /// shift) is added to a constraint force held from then on, so that the twin does not
  /// spring back where its statics differ from the object's. Not bounded by the twin's
  /// damping as `gain` is: the state is set, not pulled over a period.
  double projection = 0.0;
  double max_shift = 0.0;  ///< saturation of each marker's shift per measurement, m (0: none)

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("gain", &MarkerCorrection::gain, kNonNegative, "N/m",
             "markers, cloud: K of the constraint forces (4.7) pulling the twin's marker nodes to the measured "
             "markers, or its surface nodes to the cloud (0: the twin runs open loop)");
    v.number("max_force", &MarkerCorrection::max_force, kNonNegative, "N",
             "markers, cloud: saturation of each constraint force (0: none)");
    v.number("projection", &MarkerCorrection::projection, {0, 1, false}, "",
             "markers: fraction of each marker's gap closed at each measurement by moving the twin's state, the "
             "other free nodes following quasi-statically (0: off; 1: marker nodes put on the markers; "
             "image_markers: as markers; other perception types: 0)");
    v.number("max_shift", &MarkerCorrection::max_shift, kNonNegative, "m",
             "markers: saturation of each marker's shift per measurement (0: none)");
  }
};

/// Options of the point-cloud tracking (perception.type cloud, thesis 4.1.3; the stage is
/// msm/pcl/cloud_tracking.hpp, built with PCL).
struct CloudTrackingOptions {
  double gain = 0.0;       ///< K of (4.7) on every corresponded surface node, N/m
  double max_force = 0.0;  ///< saturation of |f_c| per node, N (0: none)
  /// K_I: each frame adds K_I times a corresponded node's gap to a force held from then on
  /// (an integral; reset when the node is not corresponded), N/m per frame (0: none).
  double integral = 0.0;
  double voxel = 0.003;              ///< voxel grid leaf, m (0: no downsampling)
  double crop_margin = 0.02;         ///< the object is what lies within this of the twin's bounding box, m
  double table_margin = 0.003;       ///< points this near the twin's table plane are the table's, m
  double tool_clearance = 0.012;     ///< points this near a tool are the tool's (removed; the tool point added), m
  double max_correspondence = 0.01;  ///< farther pairs are not corresponded, m
  bool icp = true;                   ///< align the twin's visible surface rigidly on the cloud first (ICP)
  int icp_iterations = 20;
  int icp_points = 200;  ///< ICP aligns at most this many of the visible nodes (evenly spread)
  /// A mean cloud-to-twin distance (each point's counted at most 2 max_distance) above this
  /// refuses the frame, m.
  double max_distance = 0.02;
  int min_points = 30;            ///< fewer object points: the frame is refused
  double line_tolerance = 0.002;  ///< object points within this of a line (second principal spread) are degenerate, m
  /// A twin triangle facing a camera is hidden when its centre lies farther than this behind
  /// the twin's nearest surface at its pixel (the twin's own z-buffer), m.
  double occlusion_tolerance = 0.005;
  /// Texture (an RGB-D sensor's colour images): up to this many points of the object's
  /// surface followed per camera by KLT (SurfaceTracker, msm::visp), each anchored on the
  /// twin's surface where it is first seen and then pulled toward where the images say it
  /// went, tangential motion included (what depth alone does not see); 0: none.
  int texture_points = 0;
  /// A texture point counts as this many cloud pairs in its nodes' gap.
  double texture_weight = 30.0;
  /// A texture track this near a tool ends, and none is sought there, m (smaller than
  /// tool_clearance: what lifts onto the tool's sphere is the tool's, what lies beside it
  /// moves with the object the tool holds).
  double texture_clearance = 0.007;
  /// The features read the twin's point moved by the mean gap of the texture tracks anchored
  /// within this of it (Gaussian weights of sigma texture_radius / 2): what the images say
  /// the surface did there, which the twin follows only as fast as its correction pulls; m
  /// (0: the twin's point alone).
  double texture_radius = 0.015;

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("integral", &CloudTrackingOptions::integral, kNonNegative, "N/m",
             "cloud: K_I, each frame adds K_I times a seen node's gap to a force held from then on (0: none)");
    v.number("voxel", &CloudTrackingOptions::voxel, kNonNegative, "m", "cloud: voxel grid leaf (0: no downsampling)");
    v.number("crop_margin", &CloudTrackingOptions::crop_margin, kNonNegative, "m",
             "cloud: the object is what lies within this of the twin's bounding box");
    v.number("table_margin", &CloudTrackingOptions::table_margin, kNonNegative, "m",
             "cloud: points this near the twin's table plane are the table's");
    v.number("tool_clearance", &CloudTrackingOptions::tool_clearance, kNonNegative, "m",
             "cloud: points this near a tool are the tool's (removed; the tool point added as known)");
    v.number("max_correspondence", &CloudTrackingOptions::max_correspondence, kPositive, "m",
             "cloud: farther cloud-twin pairs are not corresponded");
    v.boolean("icp", &CloudTrackingOptions::icp,
              "cloud: align the twin's visible surface rigidly on the cloud (ICP) before the correspondences");
    v.integer("icp_iterations", &CloudTrackingOptions::icp_iterations, 1, 1000,
              "cloud: ICP's iterations (not converged within them: the frame is refused)");
    v.integer("icp_points", &CloudTrackingOptions::icp_points, 3, 1 << 30,
              "cloud: ICP aligns at most this many of the twin's visible nodes (evenly spread)");
    v.number("max_distance", &CloudTrackingOptions::max_distance, kPositive, "m",
             "cloud: a mean cloud-to-twin distance (each point's counted at most twice this) above this refuses the "
             "frame");
    v.integer("min_points", &CloudTrackingOptions::min_points, 3, 1 << 30,
              "cloud: fewer object points refuse the frame");
    v.number("line_tolerance", &CloudTrackingOptions::line_tolerance, kNonNegative, "m",
             "cloud: object points spread less than this off a line are degenerate");
    v.number("occlusion_tolerance", &CloudTrackingOptions::occlusion_tolerance, kNonNegative, "m",
             "cloud: a twin triangle facing a camera is hidden when its centre lies farther than this "
             "behind the twin's nearest surface at its pixel");
    v.integer("texture_points", &CloudTrackingOptions::texture_points, 0, 10000,
              "cloud: points of the object's texture followed per camera in the colour images (KLT, sensor.type "
              "rgbd), anchored on the twin's surface and pulling it tangentially too (0: none)");
    v.number("texture_weight", &CloudTrackingOptions::texture_weight, kNonNegative, "",
             "cloud: a texture point counts as this many cloud pairs in its nodes' gap");
    v.number("texture_clearance", &CloudTrackingOptions::texture_clearance, kNonNegative, "m",
             "cloud: a texture track this near a tool ends, and none is sought there");
    v.number("texture_radius", &CloudTrackingOptions::texture_radius, kNonNegative, "m",
             "cloud: the features read the twin's point moved by the mean gap of the texture tracks anchored within "
             "this of it, and a new track is anchored less the gap of the tracks within this of it (0: neither)");
  }
};

/// A point of the object's surface followed in the colour images: an id kept while it is
/// followed (never reused), and where its depth puts it now (control frame, m).
struct SurfaceTrack {
  long id = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// Follows points of the object's texture from frame to frame in RGB-D frames' colour images
/// and lifts them to 3D by their depth (perception.texture_points of the cloud tracking,
/// which anchors each track on the twin's surface when it first appears). Implemented by
/// msm::visp (KLT); registered in surface_tracker_registry().
class SurfaceTracker {
 public:
  virtual ~SurfaceTracker() = default;
  virtual void reset() = 0;
  /// The tracks of this measurement's frames: those followed from the last frame, and new
  /// ones sought where a frame's depth lies inside the box [lo, hi] (the object's crop box)
  /// and farther than `clearance` from every tool (3 x L). A track whose pixel leaves its
  /// image, loses its depth or comes within `clearance` of a tool ends.
  virtual std::vector<SurfaceTrack> update(const std::vector<DepthFrame>& frames, const Eigen::Vector3d& lo,
                                           const Eigen::Vector3d& hi, const Eigen::Matrix3Xd& tools,
                                           double clearance) = 0;
  /// Ends a track (its user found it off the object).
  virtual void drop(long id) = 0;
};

/// The texture trackers (key: "klt", msm::visp's), built from the cloud tracking's options.
using SurfaceTrackerRegistry = Registry<SurfaceTracker, const CloudTrackingOptions&>;
SurfaceTrackerRegistry& surface_tracker_registry();

/// Options of the marker detection in colour images (perception.type image_markers, thesis
/// 4.2: coloured markers on the object, found in the RGB image and lifted to 3D by the
/// depth; the stage is msm/visp/image_markers.hpp, built with ViSP).
struct ImageMarkerOptions {
  Eigen::Vector3d colour = default_marker_colour();  ///< the markers' colour, RGB 0-255
  /// Largest distance in chromaticity (r, g) = (R, G) / (R + G + B) of a marker's pixel to
  /// `colour`'s: brightness (shading) does not change a colour's chromaticity.
  double colour_tolerance = 0.1;
  double min_brightness = 30;    ///< darker pixels ((R + G + B) / 3) are no marker's
  double marker_radius = 0.005;  ///< the markers' radius, m (their expected image area)
  /// A blob of less than this fraction of a facing marker's image area (pi r^2 px py / z^2)
  /// is occluded (a tool in front, the marker's edge of view).
  double min_area = 0.25;
  int search = 30;  ///< a marker not tracked is searched this many pixels around its predicted pixel
  /// A marker lifted farther than this from the twin's prediction of it is refused (another
  /// marker's blob), m; so is one whose predicted pixel shows a surface nearer than this in
  /// front of it (hidden).
  double max_gap = 0.02;
  double fuse_tolerance = 0.006;  ///< two cameras' liftings of a marker farther apart: ambiguous, m
  int min_depth_pixels = 4;       ///< fewer valid depth pixels on a blob: the marker is not lifted

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.vec3("colour", &ImageMarkerOptions::colour, "RGB 0-255",
           "the markers' colour: what image_markers looks for, what sensor.type rgbd paints");
    v.number("marker_radius", &ImageMarkerOptions::marker_radius, kPositive, "m",
             "the markers' radius: what image_markers expects, what sensor.type rgbd paints");
    v.number("colour_tolerance", &ImageMarkerOptions::colour_tolerance, {0, 1, true}, "",
             "image_markers: largest chromaticity distance of a marker's pixel to marker_colour");
    v.number("min_brightness", &ImageMarkerOptions::min_brightness, {0, 255, false}, "grey levels",
             "image_markers: darker pixels are no marker's");
    v.number("min_area", &ImageMarkerOptions::min_area, {0, 1, false}, "",
             "image_markers: a blob of less than this fraction of a facing marker's image area is occluded");
    v.integer("search", &ImageMarkerOptions::search, 1, 1000,
              "image_markers: pixels around its predicted pixel where a marker not tracked is searched");
    v.number("max_gap", &ImageMarkerOptions::max_gap, kPositive, "m",
             "image_markers: a marker lifted farther than this from the twin's prediction, or hidden by a surface "
             "this much in front of it, is not used");
    v.number("fuse_tolerance", &ImageMarkerOptions::fuse_tolerance, kPositive, "m",
             "image_markers: cameras whose liftings of a marker are farther apart make it ambiguous");
    v.integer("min_depth_pixels", &ImageMarkerOptions::min_depth_pixels, 1, 1 << 20,
              "image_markers: fewer valid depth pixels on a blob: the marker is not lifted");
  }
};

/// Markers are the feature points: marker q is feature point q, seen at twin node
/// `nodes[q]`. With a correction gain the twin is pulled toward the measured markers by
/// the constraint forces (4.7); with a projection its state is set on them (see
/// MarkerCorrection::projection); without either, it runs open loop beside the object (the
/// thesis's simulations, 3.2).
class MarkerPerception : public Perception {
 public:
  /// `nodes`: the twin's node of each marker (may be empty without correction: then
  /// twin_error is not computed).
  explicit MarkerPerception(int num_points, std::vector<int> nodes = {}, MarkerCorrection correction = {});
  std::string name() const override { return "markers"; }
  void reset() override {
    percept_ = Percept{};
    projection_built_ = false;  // rebuilt from the twin's state at the next measurement, no force held
  }
  PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) override;
  const Percept& percept() const override { return percept_; }
  const MarkerCorrection& correction() const { return correction_; }

 private:
  int Q_;
  std::vector<int> nodes_;
  MarkerCorrection correction_;
  Percept percept_;
  Eigen::Matrix3Xd f_;  ///< constraint forces written into the twin (3 x N)

  // The projection (built at its first use from the twin then).
  void build_projection(const ModelTwin& twin);
  void project(const Eigen::Matrix3Xd& gap, ModelTwin& twin);
  bool projection_built_ = false;
  std::vector<int> shift_nodes_;                 ///< twin nodes moved onto markers (not held)
  std::vector<std::vector<int>> shift_markers_;  ///< the markers seen at each of them
  std::vector<int> free_nodes_;                  ///< nodes that follow
  Eigen::MatrixXd influence_;                    ///< 3F x 3C: free nodes' shift per marker-node shift
  Eigen::MatrixXd schur_;                        ///< 3C x 3C: the stiffness felt at the shifted nodes
  Eigen::Matrix3Xd hold_;                        ///< the force that holds each shifted node where put, N
};

}  // namespace msm
