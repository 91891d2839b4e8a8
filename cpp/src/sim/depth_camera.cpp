#include "msm/sim/depth_camera.hpp"

#include <algorithm>
#include <cmath>

#include "msm/core/check.hpp"

namespace msm {

void check_depth_options(const DepthCameraOptions& o) {
  MSM_CHECK_ARG(std::isfinite(o.noise) && o.noise >= 0, "sensor.depth_noise must be >= 0 1/m, got ", o.noise);
  MSM_CHECK_ARG(std::isfinite(o.min_range) && o.min_range > 0 && o.max_range > o.min_range && std::isfinite(o.max_range),
                "sensor.min_range and sensor.max_range must satisfy 0 < min < max, got ", o.min_range, " and ",
                o.max_range);
  MSM_CHECK_ARG(o.block_dropout >= 0 && o.block_dropout < 1, "sensor.block_dropout must be in [0, 1), got ",
                o.block_dropout);
  MSM_CHECK_ARG(o.block_size >= 1, "sensor.block_size must be >= 1 pixel, got ", o.block_size);
  MSM_CHECK_ARG(o.flying_pixels >= 0 && o.flying_pixels <= 1, "sensor.flying_pixels must be in [0, 1], got ",
                o.flying_pixels);
  MSM_CHECK_ARG(std::isfinite(o.tool_radius) && o.tool_radius >= 0, "sensor.tool_radius must be >= 0 m, got ",
                o.tool_radius);
  for (size_t i = 0; i < o.cameras.size(); ++i)
    check_camera(o.cameras[i], ("sensor.cameras[" + std::to_string(i) + "]").c_str());
}

DepthCamera::DepthCamera(std::shared_ptr<const SimWorld> world, DepthCameraOptions options)
    : world_(detail::not_null(std::move(world), "sensor.type depth: the simulated camera needs the simulated world")),
      options_(std::move(options)),
      rng_(options_.seed) {
  check_depth_options(options_);
  MSM_CHECK_ARG(world_->surface().cols() > 0, "sensor.type depth: the plant has no surface triangles to render "
                "(a volumetric object is needed)");
  if (options_.cameras.empty()) {  // 0.6 m above the top of the object at rest, looking down
    const Eigen::Matrix3Xd x = world_->plant().nodes();
    MSM_CHECK_ARG(x.cols() > 0, "sensor.type depth: the plant gives no node positions to render");
    const Eigen::Vector3d lo = x.rowwise().minCoeff(), hi = x.rowwise().maxCoeff();
    const Eigen::Vector3d top(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), hi.z());
    options_.cameras.push_back(camera_looking_down(top, 0.6));
  }
}

Measurement DepthCamera::acquire(double t) {
  Measurement m;
  m.stamp = t;
  m.valid = true;
  const Eigen::Matrix3Xd nodes = world_->plant().nodes();
  MSM_CHECK_ARG(world_->surface().size() == 0 || nodes.cols() > world_->surface().maxCoeff(),
                "sensor.type depth: the plant gives ", nodes.cols(), " node positions, its surface needs ",
                world_->surface().maxCoeff() + 1);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (const PinholeCamera& cam : options_.cameras) {
    DepthFrame f{cam, render_depth(cam, nodes, world_->surface(), world_->table(), world_->tool_points(),
                                   options_.tool_radius, options_.min_range, options_.max_range)};
    DepthImage& d = f.depth;
    if (options_.flying_pixels > 0) {  // at a depth edge, a pixel between the two surfaces
      const DepthImage clean = d;
      for (int v = 1; v + 1 < cam.height; ++v)
        for (int u = 1; u + 1 < cam.width; ++u) {
          const float z = clean(v, u);
          float far = z;
          for (const auto& [dv, du] : {std::pair{0, 1}, {0, -1}, {1, 0}, {-1, 0}}) far = std::max(far, clean(v + dv, u + du));
          if (z > 0 && far - z > 0.02f && uniform(rng_) < options_.flying_pixels)
            d(v, u) = static_cast<float>(z + uniform(rng_) * (far - z));
        }
    }
    if (options_.noise > 0)
      for (Eigen::Index i = 0; i < d.size(); ++i) {
        float& z = d.data()[i];
        if (z > 0) z = std::max(0.0f, static_cast<float>(z + options_.noise * z * z * gauss(rng_)));
      }
    if (options_.block_dropout > 0) {
      const int B = options_.block_size;
      for (int v0 = 0; v0 < cam.height; v0 += B)
        for (int u0 = 0; u0 < cam.width; u0 += B)
          if (uniform(rng_) < options_.block_dropout)
            d.block(v0, u0, std::min(B, cam.height - v0), std::min(B, cam.width - u0)).setZero();
    }
    m.frames.push_back(std::move(f));
  }
  return m;
}

}  // namespace msm
