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

DepthImage render_depth(const PinholeCamera& cam, const Eigen::Matrix3Xd& nodes, const Eigen::Matrix3Xi& triangles,
                        const std::optional<TablePlane>& table, const Eigen::Matrix3Xd& spheres, double radius,
                        double min_range, double max_range) {
  const int W = cam.width, H = cam.height;
  // The z-buffer holds 1/z (0: nothing), linear in the image for a planar triangle.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> inv = decltype(inv)::Zero(H, W);
  const Eigen::Isometry3d cMw = cam.pose.inverse();
  const double zmin_inv = 1 / max_range, zmax_inv = 1 / min_range;
  const auto write = [&](int v, int u, double iz) {
    if (iz >= zmin_inv && iz <= zmax_inv && iz > inv(v, u)) inv(v, u) = iz;
  };
  if (table) {  // the plane z = h: n_c . x_c = h - t_z along each pixel's ray
    const Eigen::Vector3d n_c = cam.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
    const double d = table->height - cam.pose.translation().z();
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const double nd = n_c.dot(cam.point(u, v, 1));
        if (nd == 0) continue;
        const double z = d / nd;
        if (z > 0) write(v, u, 1 / z);
      }
  }
  // Triangles: projected vertices, barycentric coordinates at pixel centres.
  const Eigen::Matrix3Xd xc = cMw * nodes;
  for (Eigen::Index f = 0; f < triangles.cols(); ++f) {
    double uu[3], vv[3], iz[3];
    bool behind = false;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = xc.col(triangles(k, f));
      if (p.z() < min_range) behind = true;
      iz[k] = 1 / p.z();
      uu[k] = cam.u0 + cam.px * p.x() * iz[k];
      vv[k] = cam.v0 + cam.py * p.y() * iz[k];
    }
    if (behind) continue;  // a triangle through the near plane: not drawn (objects are far)
    const double area = (uu[1] - uu[0]) * (vv[2] - vv[0]) - (uu[2] - uu[0]) * (vv[1] - vv[0]);
    if (std::abs(area) < 1e-12) continue;
    const int u_lo = std::max(0, static_cast<int>(std::ceil(std::min({uu[0], uu[1], uu[2]}))));
    const int u_hi = std::min(W - 1, static_cast<int>(std::floor(std::max({uu[0], uu[1], uu[2]}))));
    const int v_lo = std::max(0, static_cast<int>(std::ceil(std::min({vv[0], vv[1], vv[2]}))));
    const int v_hi = std::min(H - 1, static_cast<int>(std::floor(std::max({vv[0], vv[1], vv[2]}))));
    for (int v = v_lo; v <= v_hi; ++v)
      for (int u = u_lo; u <= u_hi; ++u) {
        const double w0 = ((uu[1] - u) * (vv[2] - v) - (uu[2] - u) * (vv[1] - v)) / area;
        const double w1 = ((uu[2] - u) * (vv[0] - v) - (uu[0] - u) * (vv[2] - v)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        write(v, u, w0 * iz[0] + w1 * iz[1] + w2 * iz[2]);
      }
  }
  // Spheres: the nearer root of |z d - c|^2 = r^2 along the ray d = (x, y, 1).
  if (radius > 0) {
    const Eigen::Matrix3Xd sc = cMw * spheres;
    for (Eigen::Index k = 0; k < sc.cols(); ++k) {
      const Eigen::Vector3d c = sc.col(k);
      if (c.z() <= radius) continue;
      const double reach = radius / (c.z() - radius) * 1.5;
      const double uc = cam.u0 + cam.px * c.x() / c.z(), vc = cam.v0 + cam.py * c.y() / c.z();
      const int du = static_cast<int>(std::ceil(reach * cam.px)) + 1, dv = static_cast<int>(std::ceil(reach * cam.py)) + 1;
      for (int v = std::max(0, static_cast<int>(vc) - dv); v <= std::min(H - 1, static_cast<int>(vc) + dv); ++v)
        for (int u = std::max(0, static_cast<int>(uc) - du); u <= std::min(W - 1, static_cast<int>(uc) + du); ++u) {
          const Eigen::Vector3d d = cam.point(u, v, 1);
          const double a = d.squaredNorm(), b = d.dot(c), disc = b * b - a * (c.squaredNorm() - radius * radius);
          if (disc < 0) continue;
          const double z = (b - std::sqrt(disc)) / a;
          if (z > 0) write(v, u, 1 / z);
        }
    }
  }
  DepthImage depth(H, W);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) depth(v, u) = inv(v, u) > 0 ? static_cast<float>(1 / inv(v, u)) : 0.0f;
  return depth;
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
