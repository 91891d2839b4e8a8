#include "msm/sim/depth_camera.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "msm/core/check.hpp"

namespace msm {

PinholeCamera default_camera(const Eigen::Matrix3Xd& nodes) {
  MSM_CHECK_ARG(nodes.cols() > 0, "default_camera: no nodes");
  const Eigen::Vector3d lo = nodes.rowwise().minCoeff(), hi = nodes.rowwise().maxCoeff();
  const Eigen::Vector3d top(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), hi.z());
  return camera_looking_down(top, 0.6);
}

void check_depth_options(const DepthCameraOptions& o) {
  check_keys(o, "DepthCameraOptions");  // each key in its declared range (sensor.* in a config)
  MSM_CHECK_ARG(o.max_range > o.min_range, "DepthCameraOptions: max_range must be above min_range, got ", o.min_range,
                " and ", o.max_range);
  // The markers' look, perception.image_markers' in a config (sensor_section).
  MSM_CHECK_ARG(std::isfinite(o.marker_radius) && o.marker_radius > 0,
                "DepthCameraOptions: marker_radius must be > 0 m, got ", o.marker_radius);
  MSM_CHECK_ARG(
      o.marker_colour.allFinite() && (o.marker_colour.array() >= 0).all() && (o.marker_colour.array() <= 255).all(),
      "DepthCameraOptions: marker_colour must be RGB in [0, 255], got [", o.marker_colour.transpose(), "]");
  for (size_t i = 0; i < o.cameras.size(); ++i)
    check_camera(o.cameras[i], ("sensor.cameras[" + std::to_string(i) + "]").c_str());
}

DepthCamera::DepthCamera(std::shared_ptr<const SimWorld> world, DepthCameraOptions options)
    : world_(detail::not_null(std::move(world), "sensor.type depth: the simulated camera needs the simulated world")),
      options_(std::move(options)),
      rng_(options_.seed) {
  check_depth_options(options_);
  MSM_CHECK_ARG(world_->surface().cols() > 0,
                "sensor.type depth: the plant has no surface triangles to render "
                "(a volumetric object is needed)");
  if (options_.cameras.empty()) {
    const Eigen::Matrix3Xd x = world_->plant().nodes();
    MSM_CHECK_ARG(x.cols() > 0, "sensor.type depth: the plant gives no node positions to render");
    options_.cameras.push_back(default_camera(x));
  }
  if (options_.colour) {  // the material coordinates: the plant as it is now (at rest)
    look_.rest = world_->plant().nodes();
    const std::vector<int>& markers = world_->marker_nodes();
    MSM_CHECK_ARG(!markers.empty(), "sensor.type rgbd: the world names no marker nodes to paint (SimWorld::set_scene)");
    std::vector<char> on_surface(static_cast<size_t>(look_.rest.cols()), 0);
    for (Eigen::Index i = 0; i < world_->surface().size(); ++i) on_surface[world_->surface().data()[i]] = 1;
    look_.markers.resize(3, static_cast<Eigen::Index>(markers.size()));
    for (size_t q = 0; q < markers.size(); ++q) {
      const int n = markers[q];
      MSM_CHECK_ARG(n >= 0 && n < look_.rest.cols(), "sensor.type rgbd: marker ", q, " on node ", n, ", out of the ",
                    look_.rest.cols(), " nodes");
      MSM_CHECK_ARG(on_surface[n], "sensor.type rgbd: feature point ", q, " (plant node ", n, " at [",
                    look_.rest.col(n).transpose(), "]) is inside the object: a marker is stuck on its surface");
      look_.markers.col(static_cast<Eigen::Index>(q)) = look_.rest.col(n);
    }
    look_.marker_radius = options_.marker_radius;
    look_.marker_colour = options_.marker_colour;
    look_.texture = options_.texture;
  }
}

namespace {

/// A separable Gaussian blur of sigma `s` pixels of each channel, the border clamped.
void blur_colour(ColourImage& img, double s) {
  const int R = static_cast<int>(std::ceil(3 * s));
  std::vector<float> w(2 * R + 1);
  float sum = 0;
  for (int i = -R; i <= R; ++i) sum += w[i + R] = static_cast<float>(std::exp(-0.5 * i * i / (s * s)));
  for (float& x : w) x /= sum;
  const int W = img.width, H = img.height;
  std::vector<float> tmp(img.rgb.size());
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      for (int c = 0; c < 3; ++c) {
        float a = 0;
        for (int i = -R; i <= R; ++i) a += w[i + R] * img.pixel(std::clamp(u + i, 0, W - 1), v)[c];
        tmp[3 * (static_cast<size_t>(v) * W + u) + c] = a;
      }
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      for (int c = 0; c < 3; ++c) {
        float a = 0;
        for (int i = -R; i <= R; ++i)
          a += w[i + R] * tmp[3 * (static_cast<size_t>(std::clamp(v + i, 0, H - 1)) * W + u) + c];
        img.pixel(u, v)[c] = static_cast<std::uint8_t>(std::min(255.0f, a + 0.5f));
      }
}

}  // namespace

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
    RenderedView view = render_view(cam, nodes, world_->surface(), world_->table(), world_->tool_points(),
                                    options_.tool_radius, options_.min_range, options_.max_range);
    DepthFrame f{cam, std::move(view.depth), {}};
    if (options_.colour) {
      view.depth = f.depth;  // noise-free, for the shading's tool normals
      f.colour = shade(cam, view, nodes, world_->surface(), world_->tool_points(), look_);
      if (options_.blur > 0) blur_colour(f.colour, options_.blur);
      if (options_.colour_noise > 0)
        for (size_t i = 0; i < f.colour.rgb.size(); i += 3) {
          const double n = options_.colour_noise * gauss(rng_);
          for (size_t c = i; c < i + 3; ++c)
            f.colour.rgb[c] = static_cast<std::uint8_t>(std::clamp(f.colour.rgb[c] + n + 0.5, 0.0, 255.0));
        }
    }
    DepthImage& d = f.depth;
    if (options_.flying_pixels > 0) {  // at a depth edge, a pixel between the two surfaces
      const DepthImage clean = d;
      for (int v = 1; v + 1 < cam.height; ++v)
        for (int u = 1; u + 1 < cam.width; ++u) {
          const float z = clean(v, u);
          float far = z;
          for (const auto& [dv, du] : {std::pair{0, 1}, {0, -1}, {1, 0}, {-1, 0}})
            far = std::max(far, clean(v + dv, u + du));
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
