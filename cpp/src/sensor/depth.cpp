#include "msm/sensor/depth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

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

Eigen::Matrix3Xf sampled_points(const std::vector<DepthFrame>& frames, int max_points) {
  MSM_CHECK_ARG(max_points >= 0, "sampled_points: max_points must be >= 0, got ", max_points);
  std::vector<Eigen::Matrix3Xf> clouds;
  Eigen::Index valid = 0;
  for (const DepthFrame& f : frames) {
    clouds.push_back(organised_points(f));
    valid += (clouds.back().row(0).array() == clouds.back().row(0).array()).count();  // NaN != NaN
  }
  if (max_points == 0 || valid == 0) return Eigen::Matrix3Xf(3, 0);
  const Eigen::Index k = (valid + max_points - 1) / max_points;  // every k-th valid point
  Eigen::Matrix3Xf out(3, (valid + k - 1) / k);
  Eigen::Index seen = 0, n = 0;
  for (const Eigen::Matrix3Xf& c : clouds)
    for (Eigen::Index i = 0; i < c.cols(); ++i)
      if (c(0, i) == c(0, i) && seen++ % k == 0) out.col(n++) = c.col(i);
  return out;
}

DepthImage render_depth(const PinholeCamera& cam, const Eigen::Matrix3Xd& nodes, const Eigen::Matrix3Xi& triangles,
                        const std::optional<TablePlane>& table, const Eigen::Matrix3Xd& spheres, double radius,
                        double min_range, double max_range) {
  return render_view(cam, nodes, triangles, table, spheres, radius, min_range, max_range).depth;
}

namespace {

/// render_view's z-buffer: 1/z per pixel (0: nothing), linear in the image for a planar
/// triangle, with what is seen there and its weights.
struct ZBuffer {
  RenderedView& view;
  double zmin_inv, zmax_inv;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> inv;
  ZBuffer(RenderedView& v, int H, int W, double min_range, double max_range)
      : view(v), zmin_inv(1 / max_range), zmax_inv(1 / min_range), inv(decltype(inv)::Zero(H, W)) {}
  void write(int v, int u, double iz, int id, double w0 = 0, double w1 = 0) {
    if (iz >= zmin_inv && iz <= zmax_inv && iz > inv(v, u)) {
      inv(v, u) = iz;
      view.id(v, u) = id;
      view.w0(v, u) = static_cast<float>(w0);
      view.w1(v, u) = static_cast<float>(w1);
    }
  }
};

/// The plane z = h: n_c . x_c = h - t_z along each pixel's ray.
void draw_table(const PinholeCamera& cam, const TablePlane& table, ZBuffer& zb) {
  const Eigen::Vector3d n_c = cam.pose.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double d = table.height - cam.pose.translation().z();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const double nd = n_c.dot(cam.point(u, v, 1));
      if (nd == 0) continue;
      const double z = d / nd;
      if (z > 0) zb.write(v, u, 1 / z, RenderedView::kTable);
    }
}

/// Triangles: projected vertices, barycentric coordinates at pixel centres.
void draw_triangles(const PinholeCamera& cam, const Eigen::Matrix3Xd& xc, const Eigen::Matrix3Xi& triangles,
                    double min_range, ZBuffer& zb) {
  const int W = cam.width, H = cam.height;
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
        const double iz_p = w0 * iz[0] + w1 * iz[1] + w2 * iz[2];
        // Image-space weights to the surface's (perspective-correct): w_k iz_k / iz.
        zb.write(v, u, iz_p, static_cast<int>(f), w0 * iz[0] / iz_p, w1 * iz[1] / iz_p);
      }
  }
}

/// Spheres: the nearer root of |z d - c|^2 = r^2 along the ray d = (x, y, 1).
void draw_spheres(const PinholeCamera& cam, const Eigen::Matrix3Xd& sc, double radius, ZBuffer& zb) {
  const int W = cam.width, H = cam.height;
  for (Eigen::Index k = 0; k < sc.cols(); ++k) {
    const Eigen::Vector3d c = sc.col(k);
    if (c.z() <= radius) continue;
    const double reach = radius / (c.z() - radius) * 1.5;
    const Eigen::Vector2d uvc = cam.project(c);
    const double uc = uvc.x(), vc = uvc.y();
    const int du = static_cast<int>(std::ceil(reach * cam.px)) + 1,
              dv = static_cast<int>(std::ceil(reach * cam.py)) + 1;
    for (int v = std::max(0, static_cast<int>(vc) - dv); v <= std::min(H - 1, static_cast<int>(vc) + dv); ++v)
      for (int u = std::max(0, static_cast<int>(uc) - du); u <= std::min(W - 1, static_cast<int>(uc) + du); ++u) {
        const Eigen::Vector3d d = cam.point(u, v, 1);
        const double a = d.squaredNorm(), b = d.dot(c), disc = b * b - a * (c.squaredNorm() - radius * radius);
        if (disc < 0) continue;
        const double z = (b - std::sqrt(disc)) / a;
        if (z > 0) zb.write(v, u, 1 / z, RenderedView::kTool - static_cast<int>(k));
      }
  }
}

}  // namespace

RenderedView render_view(const PinholeCamera& cam, const Eigen::Matrix3Xd& nodes, const Eigen::Matrix3Xi& triangles,
                         const std::optional<TablePlane>& table, const Eigen::Matrix3Xd& spheres, double radius,
                         double min_range, double max_range) {
  const int W = cam.width, H = cam.height;
  RenderedView view;
  view.id.setConstant(H, W, RenderedView::kNothing);
  view.w0.setZero(H, W);
  view.w1.setZero(H, W);
  ZBuffer zb(view, H, W, min_range, max_range);
  const Eigen::Isometry3d cMw = cam.pose.inverse();
  if (table) draw_table(cam, *table, zb);
  draw_triangles(cam, cMw * nodes, triangles, min_range, zb);
  if (radius > 0) draw_spheres(cam, cMw * spheres, radius, zb);
  view.depth.resize(H, W);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) view.depth(v, u) = zb.inv(v, u) > 0 ? static_cast<float>(1 / zb.inv(v, u)) : 0.0f;
  return view;
}

namespace {

/// A texture of material coordinates X (m) with wavelength `l` in [0, 1]: a sum of plane
/// waves of incommensurate directions and lengths, so that no shift of the surface along
/// itself looks the same.
double texture_value(const Eigen::Vector3d& X, double l) {
  if (!(l > 0)) return 0.5;
  static const double dirs[5][4] = {{1.0, 0.0, 0.0, 1.0},
                                    {0.0, 1.0, 0.0, 1.37},
                                    {0.0, 0.0, 1.0, 0.81},
                                    {0.7, 0.7, 0.1, 0.53},
                                    {-0.6, 0.5, 0.6, 2.11}};
  double t = 0;
  for (const auto& d : dirs) t += std::sin(2 * M_PI * d[3] * (d[0] * X.x() + d[1] * X.y() + d[2] * X.z()) / l + d[3]);
  return 0.5 + t / 10;
}

}  // namespace

ColourImage shade(const PinholeCamera& cam, const RenderedView& view, const Eigen::Matrix3Xd& nodes,
                  const Eigen::Matrix3Xi& triangles, const Eigen::Matrix3Xd& spheres, const SurfaceLook& look) {
  const int W = cam.width, H = cam.height;
  MSM_CHECK_ARG(view.depth.rows() == H && view.depth.cols() == W, "shade: the rendering is ", view.depth.cols(), " x ",
                view.depth.rows(), ", the camera ", W, " x ", H);
  MSM_CHECK_ARG(triangles.size() == 0 || (look.rest.cols() == nodes.cols()), "shade: ", look.rest.cols(),
                " material coordinates for ", nodes.cols(), " nodes");
  ColourImage img;
  img.width = W, img.height = H;
  img.rgb.assign(3 * static_cast<size_t>(W) * H, 0);
  const Eigen::Vector3d light = look.light.normalized();
  MSM_CHECK_ARG(look.marker_radii.empty() || look.marker_radii.size() == static_cast<size_t>(look.markers.cols()),
                "shade: ", look.marker_radii.size(), " marker radii for ", look.markers.cols(), " markers");
  const auto radius = [&](Eigen::Index k) {
    return look.marker_radii.empty() ? look.marker_radius : look.marker_radii[k];
  };
  double largest = look.marker_radius;
  for (double r : look.marker_radii) largest = std::max(largest, r);
  const auto lit = [&](const Eigen::Vector3d& normal, const Eigen::Vector3d& ray) {
    Eigen::Vector3d n = normal;
    if (n.dot(ray) > 0) n = -n;  // the side facing the camera
    return look.ambient + (1 - look.ambient) * std::max(0.0, n.dot(light));
  };
  // Each triangle's unit normal now (control frame), and the markers that may touch it
  // (their centre within a radius of its material bounding box).
  Eigen::Matrix3Xd normals(3, triangles.cols());
  std::vector<std::vector<int>> near(static_cast<size_t>(triangles.cols()));
  for (Eigen::Index f = 0; f < triangles.cols(); ++f) {
    const Eigen::Vector3d a = nodes.col(triangles(0, f)), b = nodes.col(triangles(1, f)),
                          c = nodes.col(triangles(2, f));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    normals.col(f) = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d ra = look.rest.col(triangles(0, f)), rb = look.rest.col(triangles(1, f)),
                          rc = look.rest.col(triangles(2, f));
    const Eigen::Vector3d lo = ra.cwiseMin(rb).cwiseMin(rc).array() - largest;
    const Eigen::Vector3d hi = ra.cwiseMax(rb).cwiseMax(rc).array() + largest;
    for (Eigen::Index k = 0; k < look.markers.cols(); ++k)
      if ((look.markers.col(k).array() >= lo.array()).all() && (look.markers.col(k).array() <= hi.array()).all())
        near[static_cast<size_t>(f)].push_back(static_cast<int>(k));
  }
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int id = view.id(v, u);
      if (id == RenderedView::kNothing) continue;
      const Eigen::Vector3d ray = cam.pose.linear() * cam.point(u, v, 1);
      Eigen::Vector3d colour;
      if (id == RenderedView::kTable) {
        colour = look.table_colour * lit(Eigen::Vector3d::UnitZ(), ray);
      } else if (id <= RenderedView::kTool) {
        const Eigen::Vector3d p = cam.pose * cam.point(u, v, view.depth(v, u));
        const Eigen::Vector3d n = p - spheres.col(RenderedView::kTool - id);
        colour = look.tool_colour * lit(n.normalized(), ray);
      } else {
        const double w0 = view.w0(v, u), w1 = view.w1(v, u);
        const Eigen::Vector3d X = w0 * look.rest.col(triangles(0, id)) + w1 * look.rest.col(triangles(1, id)) +
                                  (1 - w0 - w1) * look.rest.col(triangles(2, id));
        bool marker = false;
        for (int k : near[static_cast<size_t>(id)])
          marker = marker || (X - look.markers.col(k)).squaredNorm() <= radius(k) * radius(k);
        colour = marker ? look.marker_colour : look.object_colour * (0.55 + 0.9 * texture_value(X, look.texture) * 0.5);
        colour *= lit(normals.col(id), ray);
      }
      std::uint8_t* px = img.pixel(u, v);
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(std::min(255.0, std::max(0.0, colour[c]) + 0.5));
    }
  return img;
}

}  // namespace msm
