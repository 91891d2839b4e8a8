#pragma once
/// @file Points of the object's texture followed in RGB-D frames' colour images with ViSP's
/// KLT tracker (vpKltOpencv), lifted by their depth: the correspondences that let the cloud
/// tracking see the surface slide along itself. ViSP's and OpenCV's headers stay in the .cpp.
#include <memory>
#include <set>

#include "msm/perception/perception.hpp"

namespace msm {

/// Per camera, a vpKltOpencv following up to `points` corners of the colour image (as grey
/// levels). New corners are sought when fewer than 70 % of `points` are followed, only where
/// the depth lies inside the given box and off the tools, at least 5 pixels inside that
/// region (not on a silhouette) and 8 pixels from a followed one. A corner is lifted at the
/// median of the valid depths of its 5 x 5 pixels, when at least 60 % of them lie within
/// 3 mm of it (not across a depth edge). Each frame a track is tracked back to the last image
/// and ends when it does not come back within 0.5 px (it jumped to a look-alike of the
/// texture); it ends too when it cannot be lifted, leaves its image or the box, or comes near a
/// tool. Ids are unique over all cameras and never reused.
class KltSurfaceTracker : public SurfaceTracker {
 public:
  explicit KltSurfaceTracker(int points);
  ~KltSurfaceTracker() override;
  void reset() override;
  std::vector<SurfaceTrack> update(const std::vector<DepthFrame>& frames, const Eigen::Vector3d& lo,
                                   const Eigen::Vector3d& hi, const Eigen::Matrix3Xd& tools, double clearance) override;
  void drop(long id) override { dropped_.insert(id); }

 private:
  int points_;
  long next_id_ = 0;
  std::set<long> dropped_;  ///< ended by the user; removed from their tracker at the next update
  struct Cameras;           ///< vpKltOpencv per camera
  std::unique_ptr<Cameras> cams_;
};

}  // namespace msm
