#include "msm/sensor/depth.hpp"

#include <cmath>
#include <limits>

#include "msm/core/check.hpp"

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

}  // namespace msm
