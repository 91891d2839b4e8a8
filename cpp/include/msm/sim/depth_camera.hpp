#pragma once
/// @file The simulated RGB-D camera (thesis 4.1): the plant's surface, the table and the
/// tools rendered into depth images with a z-buffer, with the noise of a structured-light /
/// stereo sensor. The only perception input of a cell closed on point clouds.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "msm/sensor/depth.hpp"
#include "msm/sensor/sensor.hpp"
#include "msm/sim/world.hpp"

namespace msm {

struct DepthCameraOptions {
  /// The cameras (several allowed); empty: one looking down from 0.6 m above the object.
  std::vector<PinholeCamera> cameras;
  double noise = 0.003;                     ///< c of the depth noise sigma = c z^2, 1/m (about 1 mm at 0.6 m)
  double min_range = 0.1, max_range = 3.0;  ///< nearer or farther: invalid (0), m
  double block_dropout = 0.0;               ///< probability per frame and block that a pixel block is lost
  int block_size = 16;                      ///< pixels, the side of a dropout block
  /// Probability that a pixel at a silhouette edge (a neighbour more than 2 cm away in depth)
  /// takes a depth between the two (a flying pixel); 0: none.
  double flying_pixels = 0.0;
  double tool_radius = 0.005;  ///< the tools (stick tips) drawn as spheres of this radius, m (0: not drawn)
  std::uint64_t seed = 1;
  // An RGB-D camera (sensor.type rgbd): the colour image too, registered with the depth.
  bool colour = false;
  double marker_radius = 0.005;  ///< the markers: discs of this radius on the surface at the feature nodes, m
  Eigen::Vector3d marker_colour = default_marker_colour();  ///< RGB, 0-255
  double texture = 0.012;                                   ///< wavelength of the object's texture, m (0: plain)
  double colour_noise = 2.0;                                ///< sigma of each pixel's brightness noise, grey levels
  double blur = 0.0;  ///< sigma of the colour image's Gaussian blur, pixels (0: none)
};

/// Checks the options (messages name the sensor.* key).
void check_depth_options(const DepthCameraOptions& o);

/// The simulated depth cameras of a SimWorld: every acquisition renders the plant's nodes
/// now (SimWorld::set_scene gives its surface and table) and the tools, then adds the depth
/// noise, the block dropouts and the flying pixels. No marker reaches the measurement. With
/// `colour` (an RGB-D camera) each frame has its colour image too: the object textured on
/// its material coordinates (the plant's nodes when the camera is built), its markers
/// painted as discs around the marker nodes (SimWorld::marker_nodes), lit, with brightness
/// noise and blur; a pixel keeps its colour where its depth is lost (a dropout, a flying
/// pixel), as the colour sensor sees on.
class DepthCamera : public Sensor {
 public:
  DepthCamera(std::shared_ptr<const SimWorld> world, DepthCameraOptions options);
  std::string name() const override { return options_.colour ? "rgbd" : "depth"; }
  void reset() override { rng_.seed(options_.seed); }
  Measurement acquire(double t) override;
  const DepthCameraOptions& options() const { return options_; }

 private:
  std::shared_ptr<const SimWorld> world_;
  DepthCameraOptions options_;
  SurfaceLook look_;  ///< colour: how the scene looks
  std::mt19937_64 rng_;
};

}  // namespace msm
