#include "msm/sensor/depth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "msm/core/check.hpp"
#include "msm/model/model.hpp"

namespace msm {

void check_camera(const PinholeCamera& c, const char* key) {
  MSM_CHECK_ARG(c.width >= 1 && c.height >= 1 && c.width <= 10000 && c.height <= 10000, key,
                ": image size must be in [1, 10000] pixels, got ", c.width, " x ", c.height);
  MSM_CHECK_ARG(std::isfinite(c.px) && std::isfinite(c.py) && c.px > 0 && c.py > 0, key,
                ": px and py must be > 0 pixels, got ", c.px, ", ", c.py);
  MSM_CHECK_ARG(std::isfinite(c.u0) && std::isfinite(c.v0), key, ": u0 and v0 must be finite");
  MSM_CHECK_ARG(c.pose.matrix().allFinite(), key, ": the pose has a non-finite value");
  const Eigen::Matrix3d R = c.pose.linear();
  MSM_CHECK_ARG((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0, key,
                ": the pose's rotation is not a rotation");
}

PinholeCamera camera_looking_down(const Eigen::Vector3d& point, double height) {
  return camera_looking_at(point + Eigen::Vector3d(0, 0, height), point, -Eigen::Vector3d::UnitY());
}

PinholeCamera camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& at, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (at - eye).normalized();
  Eigen::Vector3d x = z.cross(up);  // image x right of the view, y down
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  PinholeCamera c;
  Eigen::Matrix3d R;
  R << x, y, z;
  c.pose.linear() = R;
  c.pose.translation() = eye;
  return c;
}

Eigen::Matrix3Xf organised_points(const DepthFrame& f) {
  const PinholeCamera& c = f.camera;
  MSM_CHECK_ARG(f.depth.rows() == c.height && f.depth.cols() == c.width, "depth frame: the image is ", f.depth.cols(),
                " x ", f.depth.rows(), ", its camera ", c.width, " x ", c.height);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Eigen::Matrix3Xf p(3, static_cast<Eigen::Index>(c.width) * c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const float z = f.depth(v, u);
      const Eigen::Index i = static_cast<Eigen::Index>(v) * c.width + u;
      if (!(z > 0) || !std::isfinite(z)) {
        p.col(i).setConstant(nan);
        continue;
      }
      p.col(i) = (c.pose * c.point(u, v, z)).cast<float>();
    }
  return p;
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
      const Eigen::Vector2d uv = cam.project(p);
      uu[k] = uv.x(), vv[k] = uv.y();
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
      const Eigen::Vector2d uvc = cam.project(c);
      const double uc = uvc.x(), vc = uvc.y();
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

}  // namespace msm
