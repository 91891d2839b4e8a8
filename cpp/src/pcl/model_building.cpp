#include "msm/pcl/model_building.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <thread>

#include "geometry.hpp"
#include "grid.hpp"
#include "msm/core/check.hpp"
#include "pcl_bridge.hpp"

namespace msm {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

pclb::Points floats(const std::vector<Eigen::Vector3d>& p) {
  pclb::Points f;
  f.reserve(3 * p.size());
  for (const Eigen::Vector3d& q : p) f.insert(f.end(), {float(q.x()), float(q.y()), float(q.z())});
  return f;
}

/// A convex polygon of the plane frame (counter-clockwise, z = 0): inside test and the
/// nearest boundary point.
struct Hull {
  std::vector<Eigen::Vector2d> v;
  double area() const {
    double a = 0;
    for (size_t i = 0; i < v.size(); ++i) {
      const Eigen::Vector2d &p = v[i], &q = v[(i + 1) % v.size()];
      a += p.x() * q.y() - q.x() * p.y();
    }
    return 0.5 * a;
  }
  /// Signed distance to the boundary, m: negative inside.
  /// `arc`: the nearest point's distance along the boundary from v[0].
  double distance(const Eigen::Vector2d& p, Eigen::Vector2d* nearest = nullptr, double* arc = nullptr) const {
    double best = std::numeric_limits<double>::infinity(), length = 0;
    bool inside = true;
    for (size_t i = 0; i < v.size(); ++i) {
      const Eigen::Vector2d &a = v[i], &b = v[(i + 1) % v.size()], e = b - a;
      const double cross = e.x() * (p - a).y() - e.y() * (p - a).x();
      if (cross < 0) inside = false;
      const double s = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
      const Eigen::Vector2d c = a + s * e;
      const double d = (p - c).norm();
      if (d < best) {
        best = d;
        if (nearest) *nearest = c;
        if (arc) *arc = length + s * e.norm();
      }
      length += e.norm();
    }
    return inside ? -best : best;
  }
  double perimeter() const {
    double l = 0;
    for (size_t i = 0; i < v.size(); ++i) l += (v[(i + 1) % v.size()] - v[i]).norm();
    return l;
  }
  /// The boundary point at distance `arc` along it from v[0].
  Eigen::Vector2d at(double arc) const {
    for (size_t i = 0; i < v.size(); ++i) {
      const Eigen::Vector2d &a = v[i], &b = v[(i + 1) % v.size()];
      const double l = (b - a).norm();
      if (arc <= l || i + 1 == v.size()) return a + (b - a) * std::clamp(arc / l, 0.0, 1.0);
      arc -= l;
    }
    return v.front();
  }
};

/// Inside a closed triangle surface (in the plane frame) by the side of its nearest triangle's
/// plane: unlike a ray parity it is not flipped by a small open or spurious piece of the
/// reconstruction; near an edge or a vertex (the nearest point shared by triangles) it can
/// err, which the carving of tetrahedra by their centroids mostly avoids.
class InsideTest {
 public:
  InsideTest(const Eigen::Matrix3Xd& x, const std::vector<Eigen::Vector3i>& tris, double cell) : x_(x), tris_(tris) {
    const Eigen::Index F = Eigen::Index(tris.size());
    Eigen::Matrix3Xd lo(3, F), hi(3, F);
    n_.resize(3, F);
    double volume = 0;
    for (Eigen::Index t = 0; t < F; ++t) {
      const Eigen::Vector3d a = x.col(tris[size_t(t)][0]), b = x.col(tris[size_t(t)][1]), c = x.col(tris[size_t(t)][2]);
      lo.col(t) = a.cwiseMin(b).cwiseMin(c);
      hi.col(t) = a.cwiseMax(b).cwiseMax(c);
      n_.col(t) = (b - a).cross(c - a);
      volume += a.dot(b.cross(c)) / 6;
    }
    if (volume < 0) n_ = -n_;  // the normals outward, whichever way the reconstruction turns them
    grid_ = std::make_unique<detail::Grid>(lo, hi, cell);
    reach_ = 2 * (hi.rowwise().maxCoeff() - lo.rowwise().minCoeff()).norm();
  }
  bool operator()(const Eigen::Vector3d& p) const {
    double best;
    Eigen::Vector3d w, q;
    const int t = grid_->nearest(
        p, reach_,
        [&](int t) {
          return (p - detail::closest_on_triangle(p, x_.col(tris_[size_t(t)][0]), x_.col(tris_[size_t(t)][1]),
                                                  x_.col(tris_[size_t(t)][2]), w))
              .norm();
        },
        best);
    if (t < 0) return false;
    q = detail::closest_on_triangle(p, x_.col(tris_[size_t(t)][0]), x_.col(tris_[size_t(t)][1]),
                                    x_.col(tris_[size_t(t)][2]), w);
    return (p - q).dot(n_.col(t)) < 0;
  }

 private:
  const Eigen::Matrix3Xd& x_;
  const std::vector<Eigen::Vector3i>& tris_;
  Eigen::Matrix3Xd n_;
  std::unique_ptr<detail::Grid> grid_;
  double reach_ = 0;
};

double tet_volume(const Eigen::Matrix3Xd& x, const Eigen::Vector4i& t) {
  return (x.col(t[1]) - x.col(t[0])).dot((x.col(t[2]) - x.col(t[0])).cross(x.col(t[3]) - x.col(t[0]))) / 6;
}

}  // namespace

void check_build_options(const BuildModelOptions& o) {
  MSM_CHECK_ARG(o.nodes >= 20 && o.nodes <= 200000, "build_model: nodes must be in [20, 200000], got ", o.nodes);
  MSM_CHECK_ARG(o.voxel > 0 && o.voxel <= 0.05, "build_model: voxel must be in (0, 0.05] m, got ", o.voxel);
  MSM_CHECK_ARG(o.plane_threshold > 0, "build_model: plane_threshold must be > 0 m, got ", o.plane_threshold);
  MSM_CHECK_ARG(o.min_height > 0 && o.max_height > o.min_height, "build_model: need 0 < min_height < max_height, got ",
                o.min_height, " and ", o.max_height);
  MSM_CHECK_ARG(o.cluster_tolerance > 0, "build_model: cluster_tolerance must be > 0 m, got ", o.cluster_tolerance);
  MSM_CHECK_ARG(o.normal_neighbours >= 3, "build_model: normal_neighbours must be >= 3, got ", o.normal_neighbours);
  MSM_CHECK_ARG(o.poisson_depth >= 4 && o.poisson_depth <= 10, "build_model: poisson_depth must be in [4, 10], got ",
                o.poisson_depth);
  MSM_CHECK_ARG(o.poisson_samples_per_node >= 1 && o.poisson_samples_per_node <= 50,
                "build_model: poisson_samples_per_node must be in [1, 50], got ", o.poisson_samples_per_node);
  MSM_CHECK_ARG(o.min_object_points >= 10, "build_model: min_object_points must be >= 10, got ", o.min_object_points);
  MSM_CHECK_ARG(o.border >= 0, "build_model: border must be >= 0 pixels, got ", o.border);
  MSM_CHECK_ARG(o.threads >= 0, "build_model: threads must be >= 0 (0: every core), got ", o.threads);
}

double mesh_volume(const Mesh& mesh) {
  double v = 0;
  for (Eigen::Index t = 0; t < mesh.tetrahedra.cols(); ++t) v += tet_volume(mesh.nodes, mesh.tetrahedra.col(t));
  return v;
}

double surface_hausdorff(const Mesh& a, const Mesh& b, double spacing) {
  MSM_CHECK_ARG(spacing > 0, "surface_hausdorff: spacing must be > 0 m, got ", spacing);
  MSM_CHECK_ARG(a.triangles.cols() > 0 && b.triangles.cols() > 0, "surface_hausdorff: a mesh has no surface triangle");
  auto one_way = [spacing](const Mesh& from, const Mesh& to) {
    const Eigen::Index F = to.triangles.cols();
    Eigen::Matrix3Xd lo(3, F), hi(3, F);
    for (Eigen::Index t = 0; t < F; ++t) {
      const Eigen::Vector3d p = to.nodes.col(to.triangles(0, t)), q = to.nodes.col(to.triangles(1, t)),
                            r = to.nodes.col(to.triangles(2, t));
      lo.col(t) = p.cwiseMin(q).cwiseMin(r);
      hi.col(t) = p.cwiseMax(q).cwiseMax(r);
    }
    const Eigen::Vector3d box = hi.rowwise().maxCoeff() - lo.rowwise().minCoeff();
    detail::Grid grid(lo, hi, std::max(2 * spacing, box.maxCoeff() / 64));
    const double reach = 2 * (box.norm() + (from.nodes.rowwise().maxCoeff() - from.nodes.rowwise().minCoeff()).norm());
    double worst = 0;
    auto visit = [&](const Eigen::Vector3d& p) {
      double best;
      Eigen::Vector3d w;
      grid.nearest(
          p, reach,
          [&](int t) {
            return (p - detail::closest_on_triangle(p, to.nodes.col(to.triangles(0, t)),
                                                    to.nodes.col(to.triangles(1, t)), to.nodes.col(to.triangles(2, t)),
                                                    w))
                .norm();
          },
          best);
      worst = std::max(worst, best);
    };
    for (Eigen::Index t = 0; t < from.triangles.cols(); ++t) {
      const Eigen::Vector3d p = from.nodes.col(from.triangles(0, t)), q = from.nodes.col(from.triangles(1, t)),
                            r = from.nodes.col(from.triangles(2, t));
      const int n = std::max(1, int(std::ceil(std::max({(q - p).norm(), (r - q).norm(), (p - r).norm()}) / spacing)));
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) visit(p + (q - p) * (double(i) / n) + (r - p) * (double(j) / n));
    }
    return worst;
  };
  return std::max(one_way(a, b), one_way(b, a));
}

namespace {

// The steps of build_model, in its order (thesis 4.1.1).

/// 1. The frames' points (organised, NaN where invalid) and every valid one in one cloud.
std::vector<Eigen::Matrix3Xf> frame_points(const std::vector<DepthFrame>& frames, pclb::Points& all) {
  std::vector<Eigen::Matrix3Xf> pts(frames.size());
  for (size_t f = 0; f < frames.size(); ++f) {
    check_camera(frames[f].camera, "build_model: frame camera");
    MSM_CHECK_ARG(frames[f].depth.rows() == frames[f].camera.height && frames[f].depth.cols() == frames[f].camera.width,
                  "build_model: frame ", f, "'s depth image is ", frames[f].depth.cols(), " x ", frames[f].depth.rows(),
                  ", its camera ", frames[f].camera.width, " x ", frames[f].camera.height);
    pts[f] = organised_points(frames[f]);
    for (Eigen::Index i = 0; i < pts[f].cols(); ++i)
      if (pts[f].col(i).allFinite()) all.insert(all.end(), {pts[f](0, i), pts[f](1, i), pts[f](2, i)});
  }
  return pts;
}

/// 2. The support plane n.p + d = 0 of the voxelised cloud (RANSAC, PCL's fixed seed), its
/// normal toward the cameras.
void support_plane(const pclb::Points& down, const std::vector<DepthFrame>& frames, const BuildModelOptions& o,
                   BuildModelReport& rep, Eigen::Vector3d& n, double& d) {
  const size_t num_down = down.size() / 3;
  double coef[4] = {0, 0, 0, 0};
  const bool found = pclb::ransac_plane(down, o.plane_threshold, 500, coef, rep.plane_inliers);
  MSM_CHECK_ARG(found && rep.plane_inliers >= std::max<int>(50, int(num_down / 20)),
                "build_model: no support plane in the clouds (", rep.plane_inliers, " of ", num_down,
                " voxelised points within plane_threshold ", o.plane_threshold,
                " m of the best plane): the object must rest on a table that the cameras see");
  n = Eigen::Vector3d(coef[0], coef[1], coef[2]);
  d = coef[3] / n.norm();
  n.normalize();
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  for (const DepthFrame& f : frames) eye += f.camera.centre() / double(frames.size());
  if (n.dot(eye) + d < 0) n = -n, d = -d;
  rep.plane = {n.x(), n.y(), n.z(), d};
}

/// 3a. The largest cluster of the voxelised points between min_height and max_height above
/// the plane (world frame).
std::vector<Eigen::Vector3d> object_cluster(const pclb::Points& down, const Eigen::Vector3d& n, double d,
                                            const BuildModelOptions& o) {
  std::vector<Eigen::Vector3d> above;
  for (size_t i = 0; i < down.size() / 3; ++i) {
    const Eigen::Vector3d p(down[3 * i], down[3 * i + 1], down[3 * i + 2]);
    const double h = n.dot(p) + d;
    if (h > o.min_height && h < o.max_height) above.push_back(p);
  }
  MSM_CHECK_ARG(above.size() >= 3, "build_model: nothing on the support plane (", above.size(),
                " points between min_height ", o.min_height, " and max_height ", o.max_height, " m above it)");
  const std::vector<int> largest = pclb::largest_cluster(floats(above), o.cluster_tolerance);
  MSM_CHECK_ARG(!largest.empty(), "build_model: no cluster of points on the support plane");
  std::vector<Eigen::Vector3d> cluster;
  for (int i : largest) cluster.push_back(above[size_t(i)]);
  return cluster;
}

/// 3b. The plane frame wMp: z up along n, origin under the cluster's centroid.
Eigen::Isometry3d plane_frame(const Eigen::Vector3d& n, double d, const std::vector<Eigen::Vector3d>& cluster) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : cluster) centroid += p / double(cluster.size());
  Eigen::Isometry3d wMp = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d ex = (a - a.dot(n) * n).normalized();
  wMp.linear() << ex, n.cross(ex), n;
  wMp.translation() = centroid - (n.dot(centroid) + d) * n;
  return wMp;
}

/// The convex hull of points (plane frame) projected on the plane, counter-clockwise.
Hull hull_of(const std::vector<Eigen::Vector3d>& p) {
  std::vector<Eigen::Vector3d> flat;
  for (const Eigen::Vector3d& q : p) flat.push_back(q), flat.back().z() = 0;
  const pclb::Points poly = pclb::convex_hull_2d(floats(flat));
  Hull h;
  for (size_t i = 0; i + 2 < poly.size(); i += 3) h.v.emplace_back(poly[i], poly[i + 1]);
  if (h.v.size() >= 3 && h.area() < 0) std::reverse(h.v.begin(), h.v.end());
  return h;
}

/// The footprint's hull of `points` (plane frame), refused when degenerate.
Hull footprint(const std::vector<Eigen::Vector3d>& points, const BuildModelOptions& o, BuildModelReport& rep) {
  Hull hull = hull_of(points);
  rep.hull_area = hull.v.size() >= 3 ? hull.area() : 0.0;
  MSM_CHECK_ARG(rep.hull_area > 25 * o.voxel * o.voxel,
                "build_model: the object's footprint on the plane is degenerate (", points.size(),
                " points, hull area ", rep.hull_area, " m^2)");
  return hull;
}

/// The object's points (plane frame), each with the frame that saw it.
struct ObjectPoints {
  std::vector<Eigen::Vector3d> points;
  std::vector<int> seen_by;
};

/// 3c. The prism over the cluster's hull: every frame's points at full resolution (near the
/// hull, whose voxel centroids lie inside the object's edges), each kept with a camera that
/// sees it; an object point at an image border is cut by it.
ObjectPoints prism_points(const std::vector<DepthFrame>& frames, const std::vector<Eigen::Matrix3Xf>& pts,
                          const Eigen::Isometry3d& pMw, const Hull& hull, const BuildModelOptions& o) {
  ObjectPoints out;
  for (size_t f = 0; f < frames.size(); ++f) {
    const PinholeCamera& cam = frames[f].camera;
    for (Eigen::Index i = 0; i < pts[f].cols(); ++i) {
      if (!pts[f].col(i).allFinite()) continue;
      const Eigen::Vector3d q = pMw * pts[f].col(i).cast<double>();
      if (q.z() <= o.min_height || q.z() >= o.max_height || hull.distance(q.head<2>()) > o.cluster_tolerance) continue;
      const int u = int(i % cam.width), v = int(i / cam.width);
      MSM_CHECK_ARG(u >= o.border && v >= o.border && u < cam.width - o.border && v < cam.height - o.border,
                    "build_model: the object leaves the view of frame ", f, " (an object point at pixel (", u, ", ", v,
                    ")): it cannot be closed; every camera must see it whole");
      out.points.push_back(q);
      out.seen_by.push_back(int(f));
    }
  }
  MSM_CHECK_ARG(out.points.size() >= size_t(o.min_object_points), "build_model: only ", out.points.size(),
                " points on the object (min_object_points ", o.min_object_points,
                "): too small or too far for the cameras to give a closed object");
  return out;
}

/// 3d. Voxelised, each voxel keeping its first point's camera.
void voxelise(ObjectPoints& object, double voxel) {
  const pclb::Points kept = pclb::uniform_sampling(floats(object.points), float(voxel));
  std::vector<Eigen::Vector3d> o2;
  std::vector<int> s2;
  // UniformSampling keeps, per voxel, the input point nearest to its centre: map back by a grid.
  Eigen::Matrix3Xd src(3, object.points.size());
  for (size_t i = 0; i < object.points.size(); ++i) src.col(Eigen::Index(i)) = object.points[i];
  detail::Grid g(src, src, voxel);
  for (size_t k = 0; k + 2 < kept.size(); k += 3) {
    const Eigen::Vector3d q(kept[k], kept[k + 1], kept[k + 2]);
    double best;
    const int j = g.nearest(
        q, voxel, [&](int j) { return (src.col(j) - q).norm(); }, best);
    o2.push_back(q);
    s2.push_back(j >= 0 ? object.seen_by[size_t(j)] : 0);
  }
  object.points.swap(o2);
  object.seen_by.swap(s2);
}

/// Oriented points for Poisson: x, y, z, nx, ny, nz per point.
void add_oriented(std::vector<float>& oriented, const Eigen::Vector3d& p, const Eigen::Vector3d& nn) {
  oriented.insert(oriented.end(),
                  {float(p.x()), float(p.y()), float(p.z()), float(nn.x()), float(nn.y()), float(nn.z())});
}

/// 4. Normals (k neighbours), turned toward the camera that saw each point.
std::vector<float> oriented_normals(const ObjectPoints& object, const std::vector<DepthFrame>& frames,
                                    const Eigen::Isometry3d& pMw, int neighbours) {
  std::vector<float> oriented;
  const pclb::Points normals =
      pclb::normals(floats(object.points), std::min<int>(neighbours, int(object.points.size()) - 1));
  for (size_t i = 0; i < object.points.size(); ++i) {
    Eigen::Vector3d nn(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
    if (!nn.allFinite() || nn.norm() < 0.5) continue;
    const Eigen::Vector3d cam = pMw * frames[size_t(object.seen_by[i])].camera.centre();
    if (nn.dot(cam - object.points[i]) < 0) nn = -nn;
    add_oriented(oriented, object.points[i], nn);
  }
  return oriented;
}

/// The prism that closes the seen surface (plane frame): the footprint's hull, its bounding
/// box, and the height of the seen surface where it meets the prism's wall at each boundary
/// point (the lowest object point within two voxels: a flat top's height; near 0 at a dome's
/// rim), tabulated along the boundary, one entry a voxel.
struct Prism {
  Hull hull;
  Eigen::Vector2d lo, hi;
  double perimeter = 0;
  std::vector<double> tops;

  Prism(Hull h, const std::vector<Eigen::Vector3d>& object, double voxel) : hull(std::move(h)) {
    perimeter = hull.perimeter();
    tops.resize(size_t(std::max(1.0, std::ceil(perimeter / voxel))));
    for (size_t k = 0; k < tops.size(); ++k) {
      const Eigen::Vector2d c = hull.at((double(k) + 0.5) * perimeter / double(tops.size()));
      double top = INFINITY;
      for (const Eigen::Vector3d& q : object)
        if ((q.head<2>() - c).squaredNorm() < 4 * voxel * voxel) top = std::min(top, q.z());
      tops[k] = std::isfinite(top) && top > 2 * voxel ? top : 0.0;
    }
    lo = hull.v[0], hi = hull.v[0];
    for (const Eigen::Vector2d& v : hull.v) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  }
  double top_at(double arc) const {
    return tops[std::min(tops.size() - 1, size_t(arc / perimeter * double(tops.size())))];
  }
  double wall_top(const Eigen::Vector2d& c) const {
    double arc = 0;
    hull.distance(c, nullptr, &arc);
    return top_at(arc);
  }
};

/// 5. The closure by the prism: the plane inside the hull, the walls up to the seen surface.
void add_closure(const Prism& prism, double voxel, std::vector<float>& oriented) {
  const Hull& hull = prism.hull;
  for (double y = prism.lo.y() + 0.5 * voxel; y < prism.hi.y(); y += voxel)
    for (double x = prism.lo.x() + 0.5 * voxel; x < prism.hi.x(); x += voxel)
      if (hull.distance({x, y}) < -0.5 * voxel) add_oriented(oriented, {x, y, 0.0}, -Eigen::Vector3d::UnitZ());
  for (size_t e = 0; e < hull.v.size(); ++e) {
    const Eigen::Vector2d a = hull.v[e], b = hull.v[(e + 1) % hull.v.size()];
    const double len = (b - a).norm();
    const Eigen::Vector2d out = Eigen::Vector2d((b - a).y(), -(b - a).x()) / len;
    for (double s = 0.5 * voxel; s < len; s += voxel) {
      const Eigen::Vector2d c = a + (b - a) * (s / len);
      const double top = prism.wall_top(c);
      for (double z = 0.5 * voxel; z < top - 0.5 * voxel; z += voxel)
        add_oriented(oriented, {c.x(), c.y(), z}, {out.x(), out.y(), 0});
    }
  }
}

/// 6. Poisson's surface of the oriented points: its vertices (3 x V) and triangles.
void poisson_surface(const std::vector<float>& oriented, const BuildModelOptions& o, BuildModelReport& rep,
                     Eigen::Matrix3Xd& sx, std::vector<Eigen::Vector3i>& tris) {
  pclb::Points vertices;
  std::vector<int> triangles;
  const int threads = o.threads > 0 ? o.threads : std::max(1, int(std::thread::hardware_concurrency()));
  pclb::poisson(oriented, o.poisson_depth, o.poisson_samples_per_node, threads, vertices, triangles);
  rep.poisson_vertices = int(vertices.size() / 3);
  rep.poisson_triangles = int(triangles.size() / 3);
  sx.resize(3, rep.poisson_vertices);
  for (int i = 0; i < rep.poisson_vertices; ++i)
    sx.col(i) << vertices[3 * size_t(i)], vertices[3 * size_t(i) + 1], vertices[3 * size_t(i) + 2];
  for (size_t t = 0; t + 2 < triangles.size(); t += 3)
    tris.emplace_back(triangles[t], triangles[t + 1], triangles[t + 2]);
  MSM_CHECK_ARG(tris.size() >= 4 && sx.allFinite(), "build_model: the Poisson reconstruction gave no closed surface (",
                tris.size(), " triangles from ", oriented.size() / 6, " oriented points)");
}

/// 7. What is inside the object: within `snap` of the prism's plane, or of a wall more than
/// `snap` below its top, the prism is the surface (Poisson rounds the closure's edges by about
/// its leaves' size, a voxel or two, so there the vertices are moved onto the prism and a
/// point counts as inside); elsewhere Poisson's surface decides. `snap` is at most a quarter
/// of the object's height (a low object keeps its Poisson top).
struct Solid {
  const Prism& prism;
  const InsideTest& surface;
  double height, voxel, snap;

  bool on_wall(double out, double arc, double z) const { return out > -snap && z < prism.top_at(arc) - snap; }
  bool inside(const Eigen::Vector3d& p) const {
    if (p.z() <= 0 || p.z() >= height + voxel) return false;
    double arc = 0;
    const double out = prism.hull.distance(p.head<2>(), nullptr, &arc);
    if (out >= 0) return false;
    if (p.z() < snap || on_wall(out, arc, p.z())) return true;
    return surface(p);
  }
  /// The Poisson vertices trimmed to the prism: those outside it by up to 2 voxels, and those
  /// in the band along its plane and walls, moved onto it.
  pclb::Points trimmed(const Eigen::Matrix3Xd& sx) const {
    pclb::Points out;
    for (Eigen::Index i = 0; i < sx.cols(); ++i) {
      Eigen::Vector3d p = sx.col(i);
      Eigen::Vector2d c;
      double arc = 0;
      const double d = prism.hull.distance(p.head<2>(), &c, &arc);
      if (d > 2 * voxel || p.z() < -2 * voxel || p.z() > height + 2 * voxel) continue;
      if (d > 0 || on_wall(d, arc, p.z())) p.head<2>() = c;
      p.z() = p.z() < snap ? 0.0 : std::min(p.z(), height);
      out.insert(out.end(), {float(p.x()), float(p.y()), float(p.z())});
    }
    return out;
  }
};

/// The points as the columns of a matrix.
Eigen::Matrix3Xd columns(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, Eigen::Index(points.size()));
  for (size_t i = 0; i < points.size(); ++i) m.col(Eigen::Index(i)) = points[i];
  return m;
}

/// Whether p is at least r from every column of `nodes` (`grid` indexes them).
bool clear_of(detail::Grid& grid, const Eigen::Matrix3Xd& nodes, const Eigen::Vector3d& p, double r) {
  double best;
  grid.nearest(
      p, r, [&](int j) { return (nodes.col(j) - p).norm(); }, best);
  return best >= r;
}

/// The nodes at spacing h: the prism's edges first (its corners, the footprint's boundary on
/// the plane and the walls' top), which the smooth Poisson surface rounds; then the trimmed
/// surface's samples farther than h / 2 from them (`surf`); and a jittered grid inside, farther
/// than 0.6 h from the surface nodes (`interior`).
void sample(const Solid& solid, const pclb::Points& trimmed, double h, Eigen::Matrix3Xd& surf,
            Eigen::Matrix3Xd& interior) {
  const Prism& prism = solid.prism;
  std::vector<Eigen::Vector3d> edge;
  for (size_t e = 0; e < prism.hull.v.size(); ++e) {
    const Eigen::Vector2d a = prism.hull.v[e], b = prism.hull.v[(e + 1) % prism.hull.v.size()];
    const int k = std::max(1, int(std::round((b - a).norm() / h)));
    for (int i = 0; i < k; ++i) {
      const Eigen::Vector2d c = a + (b - a) * (double(i) / k);
      edge.emplace_back(c.x(), c.y(), 0.0);
      const double top = prism.wall_top(c);
      if (top > 0.5 * h) edge.emplace_back(c.x(), c.y(), top);
    }
  }
  const Eigen::Matrix3Xd ex = columns(edge);
  detail::Grid eg(ex, ex, h);
  const pclb::Points us = pclb::uniform_sampling(trimmed, float(h));
  std::vector<Eigen::Vector3d> sp = edge;
  for (size_t i = 0; i + 2 < us.size(); i += 3) {
    const Eigen::Vector3d p(us[i], us[i + 1], us[i + 2]);
    if (clear_of(eg, ex, p, 0.5 * h)) sp.push_back(p);
  }
  surf = columns(sp);
  detail::Grid g(surf, surf, h);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.15 * h, 0.15 * h);
  std::vector<Eigen::Vector3d> in;
  for (double z = 0.5 * h; z < solid.height; z += h)
    for (double y = prism.lo.y() + 0.5 * h; y < prism.hi.y(); y += h)
      for (double x = prism.lo.x() + 0.5 * h; x < prism.hi.x(); x += h) {
        const Eigen::Vector3d p(x + jitter(rng), y + jitter(rng), z + jitter(rng));
        if (solid.inside(p) && clear_of(g, surf, p, 0.6 * h)) in.push_back(p);
      }
  interior = columns(in);
}

/// The Delaunay tetrahedra of the nodes `x` whose centre is inside the solid and whose volume
/// is not degenerate, then their largest connected part (tetrahedra sharing a node, by
/// union-find on the nodes), renumbered, in the world frame wMp.
Mesh largest_solid_part(const Eigen::Matrix3Xd& x, const Solid& solid, double h, const Eigen::Isometry3d& wMp) {
  const Eigen::Matrix4Xi all_tets = delaunay_tetrahedra(x);
  std::vector<Eigen::Vector4i> kept;
  for (Eigen::Index t = 0; t < all_tets.cols(); ++t) {
    const Eigen::Vector4i tet = all_tets.col(t);
    const Eigen::Vector3d c = (x.col(tet[0]) + x.col(tet[1]) + x.col(tet[2]) + x.col(tet[3])) / 4;
    if (tet_volume(x, tet) > 1e-6 * h * h * h && solid.inside(c)) kept.push_back(tet);
  }
  MSM_CHECK_ARG(!kept.empty(), "build_model: no tetrahedron inside the reconstructed surface");
  std::vector<int> parent(size_t(x.cols()));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int i) {
    while (parent[size_t(i)] != i) i = parent[size_t(i)] = parent[size_t(parent[size_t(i)])];
    return i;
  };
  for (const Eigen::Vector4i& t : kept)
    for (int k = 1; k < 4; ++k) parent[size_t(root(t[k]))] = root(t[0]);
  std::vector<int> count(size_t(x.cols()), 0);
  for (const Eigen::Vector4i& t : kept) ++count[size_t(root(t[0]))];
  const int main_part = int(std::max_element(count.begin(), count.end()) - count.begin());
  std::vector<int> index(size_t(x.cols()), -1);
  std::vector<Eigen::Vector4i> tets;
  int nodes = 0;
  for (const Eigen::Vector4i& t : kept) {
    if (root(t[0]) != main_part) continue;
    Eigen::Vector4i r;
    for (int k = 0; k < 4; ++k) {
      if (index[size_t(t[k])] < 0) index[size_t(t[k])] = nodes++;
      r[k] = index[size_t(t[k])];
    }
    tets.push_back(r);
  }
  Eigen::Matrix3Xd nx(3, nodes);
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    if (index[size_t(i)] >= 0) nx.col(index[size_t(i)]) = wMp * Eigen::Vector3d(x.col(i));
  Eigen::Matrix4Xi nt(4, Eigen::Index(tets.size()));
  for (size_t t = 0; t < tets.size(); ++t) nt.col(Eigen::Index(t)) = tets[t];
  return mesh_from_tetrahedra(nx, nt);
}

}  // namespace

Mesh build_model(const std::vector<DepthFrame>& frames, const BuildModelOptions& o, BuildModelReport* report) {
  check_build_options(o);
  BuildModelReport rep;
  Clock::time_point t0 = Clock::now(), lap = t0;
  MSM_CHECK_ARG(!frames.empty(), "build_model: no depth frame");
  pclb::Points all;
  const std::vector<Eigen::Matrix3Xf> pts = frame_points(frames, all);
  rep.cloud_points = int(all.size() / 3);
  MSM_CHECK_ARG(rep.cloud_points > 0, "build_model: no valid depth in the ", frames.size(), " frame(s)");
  const pclb::Points down = pclb::voxel_grid(all, float(o.voxel));
  Eigen::Vector3d n;
  double d = 0;
  support_plane(down, frames, o, rep, n, d);

  // 3. The object: the largest cluster above the plane, its hull, the prism's points; the hull
  // is then theirs.
  const std::vector<Eigen::Vector3d> cluster_w = object_cluster(down, n, d, o);
  const Eigen::Isometry3d wMp = plane_frame(n, d, cluster_w);
  const Eigen::Isometry3d pMw = wMp.inverse();
  std::vector<Eigen::Vector3d> cluster;
  for (const Eigen::Vector3d& p : cluster_w) cluster.push_back(pMw * p);
  ObjectPoints object = prism_points(frames, pts, pMw, footprint(cluster, o, rep), o);
  Hull hull = footprint(object.points, o, rep);
  voxelise(object, o.voxel);
  rep.object_points = int(object.points.size());
  MSM_CHECK_ARG(rep.object_points >= o.min_object_points, "build_model: only ", rep.object_points,
                " points on the object after the voxel grid (min_object_points ", o.min_object_points,
                "): too small or too far for the cameras to give a closed object");
  for (const Eigen::Vector3d& q : object.points) rep.height = std::max(rep.height, q.z());
  rep.seconds_segmentation = since(lap);

  std::vector<float> oriented = oriented_normals(object, frames, pMw, o.normal_neighbours);
  rep.seconds_normals = since(lap);
  const size_t seen_points = oriented.size() / 6;
  const Prism prism(std::move(hull), object.points, o.voxel);
  add_closure(prism, o.voxel, oriented);
  rep.closure_points = int(oriented.size() / 6 - seen_points);

  Eigen::Matrix3Xd sx;
  std::vector<Eigen::Vector3i> tris;
  poisson_surface(oriented, o, rep, sx, tris);
  rep.seconds_poisson = since(lap);

  // 7. The volume mesh at a spacing h that gives the target node count.
  const InsideTest inside_surface(sx, tris, 2 * o.voxel);
  const Solid solid{prism, inside_surface, rep.height, o.voxel, std::min(1.5 * o.voxel, 0.25 * rep.height)};
  const pclb::Points trimmed = solid.trimmed(sx);
  double h = std::cbrt(rep.hull_area * rep.height / o.nodes);
  Eigen::Matrix3Xd surf, interior;
  for (int it = 0; it < 8; ++it) {
    sample(solid, trimmed, h, surf, interior);
    const double ratio = double(surf.cols() + interior.cols()) / o.nodes;
    if (std::abs(ratio - 1) < 0.04) break;
    h *= std::pow(ratio, 1 / 2.6);
  }
  rep.spacing = h;
  rep.surface_samples = int(surf.cols());
  rep.interior_points = int(interior.cols());
  Eigen::Matrix3Xd x(3, surf.cols() + interior.cols());
  x << surf, interior;
  Mesh mesh = largest_solid_part(x, solid, h, wMp);
  rep.nodes = mesh.num_nodes();
  rep.tetrahedra = int(mesh.tetrahedra.cols());
  rep.volume = mesh_volume(mesh);
  rep.seconds_meshing = since(lap);
  rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  if (report) *report = rep;
  return mesh;
}

}  // namespace msm
