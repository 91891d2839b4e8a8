#pragma once
/// @file Depth frames: what an RGB-D camera gives (its depth image, intrinsics and pose), and
/// the organised point cloud of a frame. Eigen only: PCL reads these in msm/pcl.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

namespace msm {

struct TablePlane;  // msm/model/model.hpp (which a caller of render_depth includes)

/// A pinhole camera without distortion: ViSP's vpCameraParameters (px, py, u0, v0) and the
/// image size, and where it is: cMw's inverse, the camera frame in the control frame.
/// Pixel (u, v) (column, row) sees the ray ((u - u0) / px, (v - v0) / py, 1) of the camera
/// frame (z forward, x right, y down).
struct PinholeCamera {
  int width = 640, height = 480;
  double px = 600, py = 600;     ///< focal lengths, pixels
  double u0 = 319.5, v0 = 239.5; ///< principal point, pixels
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< wMc: camera frame in the control frame
  /// The camera's optical centre in the control frame, m.
  Eigen::Vector3d centre() const { return pose.translation(); }
  /// The point at depth z (m, along the optical axis) seen at pixel (u, v), in the camera
  /// frame: the one back-projection of the library (z = 1: the pixel's ray).
  Eigen::Vector3d point(double u, double v, double z) const { return {z * (u - u0) / px, z * (v - v0) / py, z}; }
  /// The pixel (u, v) where point q of the camera frame (q.z() > 0) is seen: point()'s inverse.
  Eigen::Vector2d project(const Eigen::Vector3d& q) const { return {u0 + px * q.x() / q.z(), v0 + py * q.y() / q.z()}; }
};

/// Checks a camera's intrinsics and pose (the message names `key`, e.g. "sensor.cameras[1]").
void check_camera(const PinholeCamera& camera, const char* key);

/// A camera looking straight down (-z of the control frame) from `height` m above `point`,
/// its image x along +x.
PinholeCamera camera_looking_down(const Eigen::Vector3d& point, double height);
/// A camera at `eye` looking at `at`, its image y as close to -`up` as the view allows.
PinholeCamera camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& at,
                                const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// Row-major depth image (height x width), m along the optical axis; 0 where invalid (as
/// ViSP's RealSense grabber writes it).
using DepthImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// One camera's frame.
struct DepthFrame {
  PinholeCamera camera;
  DepthImage depth;
};

/// The organised point cloud of a frame in the control frame: 3 x (width height), pixel
/// (u, v) at column v width + u; NaN where the depth is invalid (0, negative or not finite).
Eigen::Matrix3Xf organised_points(const DepthFrame& frame);

/// The z-buffer: the depth (m) seen at each pixel of `camera` of the triangles (3 x F
/// indices into `nodes`, 3 x N, control frame), the table plane z = table->height (if any)
/// and spheres of `sphere_radius` at `spheres` (3 x K); 0 where nothing is within
/// [min_range, max_range]. Noise-free.
DepthImage render_depth(const PinholeCamera& camera, const Eigen::Matrix3Xd& nodes, const Eigen::Matrix3Xi& triangles,
                        const std::optional<TablePlane>& table, const Eigen::Matrix3Xd& spheres, double sphere_radius,
                        double min_range, double max_range);

}  // namespace msm
