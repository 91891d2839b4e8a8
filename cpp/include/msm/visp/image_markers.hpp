#pragma once
/// @file Markers found in the colour images of RGB-D cameras and lifted to 3D by their depth
/// (thesis 4.2), with ViSP's blob tracker vpDot2. ViSP's headers stay in the .cpp.
#include <memory>
#include <string>
#include <vector>

#include "msm/perception/perception.hpp"

namespace msm {

/// Per camera and marker: a vpDot2 tracking the marker's blob in a "marker-ness" image (the
/// pixels' chromaticity distance to the markers' colour), seeded at the marker's pixel
/// predicted by the twin (its node now, projected) when it is not tracked; the blob's
/// centre of gravity lifted to 3D at the median depth of the blob's pixels (holes skipped),
/// checked against the prediction, and averaged over the cameras that see it. With every
/// marker found, the markers are handed to a MarkerPerception (the twin's correction:
/// perception.gain, projection); else the status is kMarkerLost, the percept's points NaN
/// at the lost markers, the twin not corrected.
class ImageMarkers : public Perception {
 public:
  /// `nodes`: the twin's node of each marker (the prediction, and the correction's).
  ImageMarkers(std::vector<int> nodes, ImageMarkerOptions options, MarkerCorrection correction = {});
  ~ImageMarkers() override;
  std::string name() const override { return "image_markers"; }
  void reset() override;
  PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) override;
  const Percept& percept() const override { return percept_; }
  const ImageMarkerOptions& options() const { return options_; }
  /// Each marker's state in the last update.
  const std::vector<MarkerState>& states() const { return states_; }
  /// Each marker's blob in each camera in the last update (pixels, NaN where not found):
  /// camera k's centres of gravity, 2 x K.
  const std::vector<Eigen::Matrix2Xd>& pixels() const { return pixels_; }

 private:
  std::vector<int> nodes_;
  ImageMarkerOptions options_;
  MarkerPerception markers_;  ///< the twin's correction on the found markers
  Percept percept_;
  std::vector<MarkerState> states_;
  std::vector<Eigen::Matrix2Xd> pixels_;
  struct Trackers;  ///< vpDot2 per camera and marker
  std::unique_ptr<Trackers> trackers_;
};

/// Checks the options against their keys' ranges (messages name the struct and the field).
void check_image_marker_options(const ImageMarkerOptions& o);

}  // namespace msm
