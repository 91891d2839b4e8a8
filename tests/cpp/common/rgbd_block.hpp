#pragma once
// The RGB-D fake of the image tests: a 300-node block's mesh on a table at z = 0, textured on
// its material, seen by two oblique cameras; frames rendered and shaded from its nodes
// displaced anyhow (the object), without noise.
#include <Eigen/Core>
#include <vector>

#include "common/helpers.hpp"
#include "msm/sensor/depth.hpp"
#include "msm/sensor/sensor.hpp"

namespace msm::test {

struct RgbdBlock {
  Mesh mesh = small_block(300);
  SurfaceLook look;  ///< markers: none (a user paints some)
  std::vector<PinholeCamera> cameras = {camera_looking_at({0.0625, -0.3, 0.5}, {0.0625, 0.0625, 0.03}),
                                        camera_looking_at({0.45, 0.0625, 0.45}, {0.0625, 0.0625, 0.03})};
  RgbdBlock() {
    look.rest = mesh.nodes;
    look.markers.resize(3, 0);
  }
  /// RGB-D frames of the object with its nodes at `x`, the tools drawn as spheres of radius
  /// 8 mm at `tools`.
  Measurement frames_of(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& tools = Eigen::Matrix3Xd(3, 0)) const {
    Measurement m{0, true, {}, {}};
    for (const PinholeCamera& c : cameras) {
      RenderedView v = render_view(c, x, mesh.triangles, TablePlane{0.0, 0.5}, tools, 0.008, 0.1, 3);
      ColourImage colour = shade(c, v, x, mesh.triangles, tools, look);
      m.frames.push_back({c, std::move(v.depth), std::move(colour)});
    }
    return m;
  }
  /// The rest shape moved by `d`.
  Eigen::Matrix3Xd shifted(const Eigen::Vector3d& d) const {
    Eigen::Matrix3Xd x = mesh.nodes;
    x.colwise() += d;
    return x;
  }
};

}  // namespace msm::test
