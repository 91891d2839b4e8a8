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

#include "msm/core/keys.hpp"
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

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("noise", &DepthCameraOptions::noise, kNonNegative, "1/m",
             "type depth: c of the depth noise sigma = c z^2 (0.003: 1 mm at 0.6 m)");
    v.number("min_range", &DepthCameraOptions::min_range, kPositive, "m", "type depth: nearer is invalid (depth 0)");
    v.number("max_range", &DepthCameraOptions::max_range, kPositive, "m", "type depth: farther is invalid (depth 0)");
    v.number("block_dropout", &DepthCameraOptions::block_dropout, {0, 0.999, false}, "",
             "type depth: probability per frame that a pixel block is lost (depth 0)");
    v.integer("block_size", &DepthCameraOptions::block_size, 1, 10000, "type depth: side of a dropout block, pixels");
    v.number("flying_pixels", &DepthCameraOptions::flying_pixels, {0, 1, false}, "",
             "type depth: probability that a silhouette-edge pixel takes a depth between the two "
             "surfaces");
    v.number("tool_radius", &DepthCameraOptions::tool_radius, kNonNegative, "m",
             "type depth: the tools drawn as spheres of this radius (0: not drawn)");
    v.number("texture", &DepthCameraOptions::texture, kNonNegative, "m",
             "type rgbd: wavelength of the object's texture, painted on its material (0: plain)");
    v.number("colour_noise", &DepthCameraOptions::colour_noise, {0, 255, false}, "grey levels",
             "type rgbd: sigma of each pixel's brightness noise");
    v.number("blur", &DepthCameraOptions::blur, {0, 20, false}, "pixels",
             "type rgbd: sigma of the colour image's Gaussian blur (0: none)");
  }
};

/// The camera of a config that names none: 0.6 m above the top of the object at rest
/// (`nodes`, control frame), looking down.
PinholeCamera default_camera(const Eigen::Matrix3Xd& nodes);

/// Checks the options against their keys' ranges (messages name the struct and the field).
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
