#pragma once
/// @file Depth frames: what an RGB-D camera gives (its depth image, intrinsics and pose), and
/// the organised point cloud of a frame. Eigen only: PCL reads these in msm/pcl.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

namespace msm {

struct TablePlane;  // msm/model/model.hpp (which a caller of render_depth includes)

/// A pinhole camera without distortion: ViSP's vpCameraParameters (px, py, u0, v0) and the
/// image size, and where it is: cMw's inverse, the camera frame in the control frame.
/// Pixel (u, v) (column, row) sees the ray ((u - u0) / px, (v - v0) / py, 1) of the camera
/// frame (z forward, x right, y down).
struct PinholeCamera {
  int width = 640, height = 480;
  double px = 600, py = 600;                               ///< focal lengths, pixels
  double u0 = 319.5, v0 = 239.5;                           ///< principal point, pixels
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
/// its image x along -x and its image y along +y of the control frame.
PinholeCamera camera_looking_down(const Eigen::Vector3d& point, double height);
/// A camera at `eye` looking at `at`, its image y as close to -`up` as the view allows.
PinholeCamera camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& at,
                                const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

/// Row-major depth image (height x width), m along the optical axis; 0 where invalid (as
/// ViSP's RealSense grabber writes it).
using DepthImage = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// An 8-bit RGB image, row-major, 3 bytes a pixel (vpImage<vpRGBa> and rerun read it
/// without a copy of layout); empty for a camera without colour.
struct ColourImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 width height bytes, pixel (u, v) at 3 (v width + u)
  bool empty() const { return rgb.empty(); }
  const std::uint8_t* pixel(int u, int v) const { return &rgb[3 * (static_cast<size_t>(v) * width + u)]; }
  std::uint8_t* pixel(int u, int v) { return &rgb[3 * (static_cast<size_t>(v) * width + u)]; }
};

/// The markers' colour when a config gives none (RGB, 0-255): a saturated red that neither
/// the object's texture, the table nor the tools take.
inline Eigen::Vector3d default_marker_colour() { return {220, 35, 30}; }

/// One camera's frame: its depth and, from an RGB-D camera, its colour registered with it
/// (pixel (u, v) of both sees the same ray, as librealsense's align-to-depth gives them).
struct DepthFrame {
  DepthFrame() = default;
  DepthFrame(PinholeCamera c, DepthImage d, ColourImage rgb = {})
      : camera(std::move(c)), depth(std::move(d)), colour(std::move(rgb)) {}
  PinholeCamera camera;
  DepthImage depth;
  ColourImage colour;
};

/// The organised point cloud of a frame in the control frame: 3 x (width height), pixel
/// (u, v) at column v width + u; NaN where the depth is invalid (0, negative or not finite).
Eigen::Matrix3Xf organised_points(const DepthFrame& frame);

/// At most `max_points` of the frames' valid points (control frame, m): every k-th valid
/// pixel of all frames in order, k the smallest that fits (0 or no valid pixel: none). What
/// the run log keeps of the clouds for a viewer.
Eigen::Matrix3Xf sampled_points(const std::vector<DepthFrame>& frames, int max_points);

/// What each pixel of a rendering sees: its depth (m, 0: nothing), which surface (kNothing,
/// kTable, kTool - k for tool k, or the triangle's column f >= 0) and, on a triangle, the
/// barycentric weights of its first two vertices (the third's: 1 - w0 - w1).
struct RenderedView {
  static constexpr int kNothing = -1, kTable = -2, kTool = -3;
  DepthImage depth;
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> id;
  DepthImage w0, w1;
};

/// The z-buffer: the depth (m) seen at each pixel of `camera` of the triangles (3 x F
/// indices into `nodes`, 3 x N, control frame), the table plane z = table->height (if any)
/// and spheres of `sphere_radius` at `spheres` (3 x K); 0 where nothing is within
/// [min_range, max_range]. Noise-free.
DepthImage render_depth(const PinholeCamera& camera, const Eigen::Matrix3Xd& nodes, const Eigen::Matrix3Xi& triangles,
                        const std::optional<TablePlane>& table, const Eigen::Matrix3Xd& spheres, double sphere_radius,
                        double min_range, double max_range);
/// render_depth with what each pixel sees (for shading).
RenderedView render_view(const PinholeCamera& camera, const Eigen::Matrix3Xd& nodes, const Eigen::Matrix3Xi& triangles,
                         const std::optional<TablePlane>& table, const Eigen::Matrix3Xd& spheres, double sphere_radius,
                         double min_range, double max_range);

/// How the object, its markers, the table and the tools look to a colour camera.
struct SurfaceLook {
  /// Each node's material coordinates (3 x N, m: the object at rest): the texture and the
  /// markers are painted on the material, so they move with the surface as it deforms and
  /// slides.
  Eigen::Matrix3Xd rest;
  Eigen::Matrix3Xd markers;          ///< the marker discs' centres in material coordinates (3 x K, m)
  double marker_radius = 0.005;      ///< m
  std::vector<double> marker_radii;  ///< one per marker where they differ (empty: marker_radius for all), m
  Eigen::Vector3d marker_colour = default_marker_colour();
  Eigen::Vector3d object_colour{70, 150, 200}, table_colour{150, 150, 145}, tool_colour{55, 55, 60};
  double texture = 0.012;                 ///< wavelength of the object's texture, m (0: plain)
  Eigen::Vector3d light{0.3, -0.4, 1.0};  ///< toward the (directional) light, control frame
  double ambient = 0.35;                  ///< the light every surface gets, whatever its normal, in [0, 1]
};

/// The colour image of a rendering (registered with view.depth): each surface's colour
/// (the object's textured, its markers' discs), lit by a directional light (Lambert) plus
/// an ambient part; black where nothing is seen. `nodes` and `triangles` are the
/// rendering's, `spheres` its tools. Noise-free.
ColourImage shade(const PinholeCamera& camera, const RenderedView& view, const Eigen::Matrix3Xd& nodes,
                  const Eigen::Matrix3Xi& triangles, const Eigen::Matrix3Xd& spheres, const SurfaceLook& look);

}  // namespace msm
