#pragma once
/// @file Tracking and model correction on point clouds (thesis 4.1.3), with PCL. PCL's
/// headers stay in cpp/src/pcl.
#include <memory>
#include <unordered_map>
#include <vector>

#include "msm/perception/perception.hpp"

namespace msm {

/// A texture track's point on the twin's surface: a mesh triangle and barycentric weights.
struct TextureAnchor {
  int triangle = -1;
  Eigen::Vector3d weights = Eigen::Vector3d::Zero();
};

/// Where the last update's time went (wall clock, s): the organised clouds and the
/// segmentation, the voxel grid, ICP, the correspondences both ways, the texture's tracks
/// (KLT and their anchors), the forces.
struct CloudTimings {
  double segment = 0, downsample = 0, icp = 0, correspondences = 0, texture = 0, forces = 0;
  double total() const { return segment + downsample + icp + correspondences + texture + forces; }
};

/// Every depth frame: the organised clouds in the control frame, the object segmented (the
/// twin's bounding box plus a margin, the twin's table plane and the tools removed; the
/// tool points added as known points, 4.1.3.1), voxel downsampling, a rigid ICP of the
/// twin's visible surface onto it, correspondences both ways by nearest neighbours (each
/// cloud point to the nearest point of the visible surface triangles, spread on their nodes
/// by barycentric weights; each visible node to its nearest cloud point), and the
/// constraint forces (4.7) f_c = K (p_hat - x) on the corresponded free surface nodes, held
/// until the next frame; with perception.integral K_I, plus K_I times the sum of the node's
/// gaps over the frames it has been seen in (what K alone cannot pull against the twin's
/// springs: K is bounded by 2 D_v / T). The features read the twin: each feature point at rest
/// is its node of `feature_nodes` plus its `offsets` (3 x Q, m: a marker beside its node), and
/// percept().points are those points as material points of the twin now (in the tetrahedron
/// holding each at rest, by its barycentric weights: the point follows the twin's stretch
/// around it; a mesh without tetrahedra: the node now plus the offset). A frame that cannot
/// be used (PerceptionStatus) leaves the twin's last correction in place.
///
/// With a SurfaceTracker (perception.texture_points), points of the object's texture
/// followed in the colour images are corresponded too: each anchored on the visible surface
/// of the aligned twin where it first appears (a triangle and barycentric weights), then its
/// gap from that surface point of the twin counted texture_weight times in its nodes' gaps:
/// the tangential slide that depth does not see.
class CloudTracking : public Perception {
 public:
  CloudTracking(std::vector<int> feature_nodes, Eigen::Matrix3Xd offsets, CloudTrackingOptions options,
                std::shared_ptr<SurfaceTracker> texture = nullptr);
  ~CloudTracking() override;
  std::string name() const override { return "cloud"; }
  void reset() override;
  PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) override;
  const Percept& percept() const override { return percept_; }
  const CloudTrackingOptions& options() const { return options_; }
  /// The object's points of the last frame after segmentation and downsampling (3 x P, m).
  const Eigen::Matrix3Xd& object_points() const { return object_; }
  /// Each texture track's anchor on the twin's surface (by track id), as of the last update.
  const std::unordered_map<long, TextureAnchor>& texture_anchors() const { return anchors_; }
  /// The last update's timings (benchmarks; never judged in a test).
  const CloudTimings& timings() const { return timings_; }

 private:
  /// (4.7) on the corresponded free surface nodes from their summed gaps and weights: the
  /// forces to hold until the next frame (held_ keeps each node's integral while it is seen).
  Eigen::Matrix3Xd held_forces(const Eigen::Matrix3Xd& gap_sum, const Eigen::VectorXd& weight, const Model& model);
  std::vector<int> nodes_;
  Eigen::Matrix3Xd offsets_;
  /// Each feature point as a material point of the twin (its rest point's tetrahedron and
  /// barycentric weights), found at the first update; empty for a mesh without tetrahedra.
  std::vector<Eigen::Vector4i> material_cells_;
  std::vector<Eigen::Vector4d> material_weights_;
  CloudTrackingOptions options_;
  Percept percept_;
  Eigen::Matrix3Xd object_;
  CloudTimings timings_;
  Eigen::Matrix3Xd held_;  ///< the integral part of each node's force, N
  std::shared_ptr<SurfaceTracker> texture_;
  std::unordered_map<long, TextureAnchor> anchors_;
};

/// Checks the options against their keys' ranges (messages name the struct and the field).
void check_cloud_options(const CloudTrackingOptions& o);

/// Registers perception.type cloud in the cell's registry (once; idempotent).
void register_pcl_stages();

}  // namespace msm
