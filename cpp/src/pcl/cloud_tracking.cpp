#include "msm/pcl/cloud_tracking.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "geometry.hpp"
#include "grid.hpp"
#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"
#include "msm/pcl/frames.hpp"
#include "pcl_bridge.hpp"

namespace msm {

namespace {

/// Seconds since the last call (the parts of an update).
class Lap {
 public:
  double operator()() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

void check_cloud_options(const CloudTrackingOptions& o) {
  check_keys(o, "CloudTrackingOptions");  // each key in its declared range (perception.* in a config)
  for (const auto& [value, key] : {std::pair{o.gain, "gain"}, std::pair{o.max_force, "max_force"}})
    MSM_CHECK_ARG(std::isfinite(value) && value >= 0, "CloudTrackingOptions: ", key, " must be >= 0 (perception.", key,
                  "), got ", value);
}

CloudTracking::CloudTracking(std::vector<int> feature_nodes, Eigen::Matrix3Xd offsets, CloudTrackingOptions options,
                             std::shared_ptr<SurfaceTracker> texture)
    : nodes_(std::move(feature_nodes)), offsets_(std::move(offsets)), options_(options), texture_(std::move(texture)) {
  check_cloud_options(options_);
  MSM_CHECK_ARG(!nodes_.empty(), "perception.type cloud: no feature node of the twin to read");
  if (offsets_.size() == 0) offsets_ = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(nodes_.size()));
  MSM_CHECK_SIZE("perception.type cloud: feature offsets", offsets_.rows(), offsets_.cols(), 3,
                 static_cast<Eigen::Index>(nodes_.size()));
  MSM_CHECK_ARG(offsets_.allFinite(), "perception.type cloud: a non-finite feature offset");
}

CloudTracking::~CloudTracking() = default;

void CloudTracking::reset() {
  percept_ = Percept{};
  held_.resize(3, 0);
  object_.resize(3, 0);
  if (texture_) texture_->reset();
  anchors_.clear();
}

namespace {

/// The crop box: the twin's surface nodes' bounds grown by crop_margin, above the table by
/// table_margin (segmentation: inside it, off the table).
std::pair<Eigen::Vector3d, Eigen::Vector3d> crop_box(const Model& model, const Eigen::Matrix3Xd& x,
                                                     const CloudTrackingOptions& o) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int n : model.mesh().surface_nodes) {
    lo = lo.cwiseMin(x.col(n));
    hi = hi.cwiseMax(x.col(n));
  }
  lo.array() -= o.crop_margin;
  hi.array() += o.crop_margin;
  if (model.params().table) lo.z() = std::max(lo.z(), model.params().table->height + o.table_margin);
  return {lo, hi};
}

/// The pixels of camera `c` that can see the box [lo, hi]: its corners' projections' bounds
/// (the whole image when a corner is behind the camera). {u_lo, u_hi, v_lo, v_hi}.
std::array<int, 4> pixels_seeing(const PinholeCamera& c, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::array<int, 4> r{0, c.width - 1, 0, c.height - 1};
  const Eigen::Isometry3d cMw = c.pose.inverse();
  double ul = INFINITY, uh = -INFINITY, vl = INFINITY, vh = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d q =
        cMw * Eigen::Vector3d(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    if (q.z() <= 1e-6) return r;
    const Eigen::Vector2d uv = c.project(q);
    ul = std::min(ul, uv.x()), uh = std::max(uh, uv.x()), vl = std::min(vl, uv.y()), vh = std::max(vh, uv.y());
  }
  r[0] = std::max(r[0], static_cast<int>(std::floor(ul))), r[1] = std::min(r[1], static_cast<int>(std::ceil(uh)));
  r[2] = std::max(r[2], static_cast<int>(std::floor(vl))), r[3] = std::min(r[3], static_cast<int>(std::ceil(vh)));
  return r;
}

/// The frames' points inside the crop box and off the tools (world frame, x y z floats), with
/// the frames' pixel counts for the status of an empty cloud.
struct Segmented {
  pclb::Points points;
  long valid = 0, non_finite = 0, pixels = 0;
};

Segmented segment(const std::vector<DepthFrame>& frames, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  const Eigen::Matrix3Xd& tools, double tool_clearance) {
  const double clear2 = tool_clearance * tool_clearance;
  Segmented out;
  for (const DepthFrame& f : frames) {
    const PinholeCamera& c = f.camera;
    MSM_CHECK_ARG(f.depth.rows() == c.height && f.depth.cols() == c.width, "perception.type cloud: a depth image of ",
                  f.depth.cols(), " x ", f.depth.rows(), " for a camera of ", c.width, " x ", c.height);
    const Eigen::Matrix3d R = c.pose.linear();
    const Eigen::Vector3d t = c.pose.translation();
    out.pixels += f.depth.size();
    const auto d = f.depth.array();
    out.non_finite += (!d.isFinite()).count();
    out.valid += (d.isFinite() && d > 0.0f).count();
    const auto [u_lo, u_hi, v_lo, v_hi] = pixels_seeing(c, lo, hi);
    for (int v = v_lo; v <= v_hi; ++v)
      for (int u = u_lo; u <= u_hi; ++u) {
        const float z = f.depth(v, u);
        if (!(z > 0) || !std::isfinite(z)) continue;
        const Eigen::Vector3d p = R * c.point(u, v, z) + t;
        if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
        bool on_tool = false;
        for (Eigen::Index l = 0; l < tools.cols() && !on_tool; ++l) on_tool = (p - tools.col(l)).squaredNorm() < clear2;
        if (!on_tool)
          out.points.insert(out.points.end(),
                            {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
      }
  }
  return out;
}

/// Whether the points (3 x P) lie on a line within `tolerance` (no surface to correct with).
bool on_a_line(const Eigen::Matrix3Xd& points, double tolerance) {
  const Eigen::Vector3d mean = points.rowwise().mean();
  const Eigen::Matrix3Xd d = points.colwise() - mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(d * d.transpose() / static_cast<double>(points.cols()));
  return std::sqrt(std::max(0.0, es.eigenvalues()(1))) < tolerance;
}

/// The twin's visible surface: the triangles facing a camera whose centre lies in its image
/// and that no nearer triangle hides there (the twin's own z-buffer in each camera: a concave
/// twin hides parts of itself), and their nodes.
struct Visible {
  std::vector<int> triangles, nodes;
};

Visible visible_surface(const Mesh& mesh, const Eigen::Matrix3Xd& x, const std::vector<DepthFrame>& frames,
                        double occlusion_tolerance) {
  const Eigen::Index F = mesh.triangles.cols();
  Eigen::Matrix3Xd centre(3, F);
  std::vector<std::vector<int>> facing(frames.size());
  for (Eigen::Index f = 0; f < F; ++f) {
    const Eigen::Vector3d a = x.col(mesh.triangles(0, f)), b = x.col(mesh.triangles(1, f)),
                          c = x.col(mesh.triangles(2, f));
    const Eigen::Vector3d nrm = (b - a).cross(c - a);
    centre.col(f) = (a + b + c) / 3;
    for (size_t k = 0; k < frames.size(); ++k)
      if (nrm.dot(frames[k].camera.centre() - centre.col(f)) > 0) facing[k].push_back(static_cast<int>(f));
  }
  std::vector<unsigned char> seen(static_cast<size_t>(F), 0);
  for (size_t k = 0; k < frames.size(); ++k) {
    const PinholeCamera& cam = frames[k].camera;
    Eigen::Matrix3Xi ft(3, static_cast<Eigen::Index>(facing[k].size()));
    for (size_t i = 0; i < facing[k].size(); ++i)
      ft.col(static_cast<Eigen::Index>(i)) = mesh.triangles.col(facing[k][i]);
    const DepthImage z = render_depth(cam, x, ft, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 1e-3, 1e3);
    const Eigen::Isometry3d cMw = cam.pose.inverse();
    for (int f : facing[k]) {
      const Eigen::Vector3d q = cMw * Eigen::Vector3d(centre.col(f));
      if (!(q.z() > 0)) continue;
      const Eigen::Vector2d uv = cam.project(q);
      if (!(uv.x() > -0.5 && uv.x() < cam.width - 0.5 && uv.y() > -0.5 && uv.y() < cam.height - 0.5)) continue;
      const float zb = z(static_cast<int>(std::lround(uv.y())), static_cast<int>(std::lround(uv.x())));
      // Within occlusion_tolerance of the nearest surface at its pixel (or none drawn there:
      // a triangle smaller than a pixel).
      if (!(zb > 0) || q.z() <= zb + occlusion_tolerance) seen[size_t(f)] = 1;
    }
  }
  Visible out;
  std::vector<unsigned char> node_visible(static_cast<size_t>(x.cols()), 0);
  for (Eigen::Index f = 0; f < F; ++f) {
    if (!seen[size_t(f)]) continue;
    out.triangles.push_back(static_cast<int>(f));
    for (int k = 0; k < 3; ++k) node_visible[mesh.triangles(k, f)] = 1;
  }
  for (int n = 0; n < static_cast<int>(x.cols()); ++n)
    if (node_visible[n]) out.nodes.push_back(n);
  return out;
}

/// Point-to-point ICP of at most icp_points of the visible nodes `xv` (evenly spread) on the
/// cloud `c`, each paired with its nearest cloud point within 2 max_correspondence, the
/// transform of each iteration by Eigen's umeyama; converged when an iteration moves by under
/// 10 um / 10 urad. False when it did not converge; `rms`: the last iteration's pair distance.
/// (PCL's IterativeClosestPoint took 12 ms of the 15 ms frame budget in its kd-tree searches:
/// bench/bench_perception.cpp.)
bool icp(const Eigen::Matrix3Xd& xv, const Eigen::Matrix3Xd& c, detail::Grid& cloud_grid, const CloudTrackingOptions& o,
         Eigen::Isometry3d& T, double& rms) {
  const double R = o.max_correspondence;
  const Eigen::Index stride = std::max<Eigen::Index>(1, (xv.cols() + o.icp_points - 1) / o.icp_points);
  Eigen::Matrix3Xd src(3, (xv.cols() + stride - 1) / stride);
  for (Eigen::Index i = 0; i < src.cols(); ++i) src.col(i) = xv.col(i * stride);
  bool converged = false;
  double sq = 0;
  for (int it = 0; it < o.icp_iterations && !converged; ++it) {
    Eigen::Matrix3Xd from(3, src.cols()), to(3, src.cols());
    Eigen::Index k = 0;
    sq = 0;
    for (Eigen::Index i = 0; i < src.cols(); ++i) {
      const Eigen::Vector3d q = T * src.col(i);
      double best;
      const int j = cloud_grid.nearest(
          q, 2 * R, [&](int j) { return (c.col(j) - q).norm(); }, best);
      if (j < 0) continue;
      from.col(k) = q;
      to.col(k++) = c.col(j);
      sq += best * best;
    }
    if (k < 3) break;  // nothing to align on
    sq /= static_cast<double>(k);
    const Eigen::Matrix4d D = Eigen::umeyama(from.leftCols(k), to.leftCols(k), false);
    T = Eigen::Isometry3d(D) * T;
    converged = D.topRightCorner<3, 1>().norm() < 1e-5 &&
                Eigen::AngleAxisd(Eigen::Matrix3d(D.topLeftCorner<3, 3>())).angle() < 1e-5;
  }
  rms = std::sqrt(sq);
  return converged;
}

/// The gaps of (4.7), summed per node with their weights: from each cloud point to the nearest
/// point of the visible surface (its barycentric weights on the triangle's nodes) and from
/// each visible node to its nearest cloud point, sought on the aligned twin `y`, measured to
/// the twin as it is `x`.
struct Gaps {
  Eigen::Matrix3Xd sum;
  Eigen::VectorXd weight;
  int pairs = 0;
  double distance_sum = 0, distance_max = 0;  ///< of the object's own points (not the tools') to the surface
};

/// The visible triangles of the aligned twin `y` in a grid: the nearest surface point to a
/// point, as a triangle (an index of `tris`) and its barycentric weights.
class SurfaceGrid {
 public:
  SurfaceGrid(const Mesh& mesh, const std::vector<int>& tris, const Eigen::Matrix3Xd& y, double cell)
      : mesh_(mesh), tris_(tris), y_(y), grid_(boxes(true), boxes(false), cell) {}
  /// The nearest visible triangle to `p` within `reach` (-1: none), its distance `best` and
  /// the weights `w` of its nearest point.
  int nearest(const Eigen::Vector3d& p, double reach, double& best, Eigen::Vector3d& w) {
    double nearest = INFINITY;
    Eigen::Vector3d wj;
    return grid_.nearest(
        p, reach,
        [&](int j) {
          const Eigen::Vector3i t = triangle(j);
          const double d = (p - detail::closest_on_triangle(p, y_.col(t(0)), y_.col(t(1)), y_.col(t(2)), wj)).norm();
          if (d < nearest) nearest = d, w = wj;  // the weights of the nearest so far
          return d;
        },
        best);
  }
  Eigen::Vector3i triangle(int j) const { return mesh_.triangles.col(tris_[static_cast<size_t>(j)]); }
  int mesh_triangle(int j) const { return tris_[static_cast<size_t>(j)]; }

 private:
  Eigen::Matrix3Xd boxes(bool lower) const {
    Eigen::Matrix3Xd b(3, static_cast<Eigen::Index>(tris_.size()));
    for (Eigen::Index j = 0; j < b.cols(); ++j) {
      const Eigen::Vector3i t = triangle(static_cast<int>(j));
      if (lower)
        b.col(j) = y_.col(t(0)).cwiseMin(y_.col(t(1))).cwiseMin(y_.col(t(2)));
      else
        b.col(j) = y_.col(t(0)).cwiseMax(y_.col(t(1))).cwiseMax(y_.col(t(2)));
    }
    return b;
  }
  const Mesh& mesh_;
  const std::vector<int>& tris_;
  const Eigen::Matrix3Xd& y_;
  detail::Grid grid_;
};

/// The point of triangle `tri` with barycentric weights `w` on the twin's nodes `x`.
Eigen::Vector3d surface_point(const Eigen::Vector3i& tri, const Eigen::Vector3d& w, const Eigen::Matrix3Xd& x) {
  return w(0) * x.col(tri(0)) + w(1) * x.col(tri(1)) + w(2) * x.col(tri(2));
}

/// Spreads the gap from the surface point `at` of `tri` (weights `w`) to `p` on the
/// triangle's nodes, with weight `scale`.
void add_gap(const Eigen::Vector3i& tri, const Eigen::Vector3d& w, const Eigen::Vector3d& at, const Eigen::Vector3d& p,
             double scale, Gaps& g) {
  for (int k = 0; k < 3; ++k) {
    g.sum.col(tri(k)) += scale * w(k) * (p - at);
    g.weight(tri(k)) += scale * w(k);
  }
  ++g.pairs;
}

/// Cloud -> model: each point of `c` (its first P the object's own) to the visible surface.
void cloud_to_model(SurfaceGrid& surface, const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& c, int P, double R,
                    double reach, Gaps& g) {
  Eigen::Vector3d w;
  for (int i = 0; i < static_cast<int>(c.cols()); ++i) {
    const Eigen::Vector3d p = c.col(i);
    double best;
    const int j = surface.nearest(p, reach, best, w);
    if (i < P) {  // the object's own points (not the added tool points) in the distance metrics
      const double d = j < 0 ? reach : best;
      g.distance_sum += d;
      g.distance_max = std::max(g.distance_max, d);
    }
    if (j < 0 || best > R) continue;
    const Eigen::Vector3i tri = surface.triangle(j);
    add_gap(tri, w, surface_point(tri, w, x), p, 1.0, g);  // the same surface point on the twin as it is
  }
}

/// Model -> cloud: each visible node to its nearest cloud point.
void model_to_cloud(const std::vector<int>& vis, const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                    const Eigen::Matrix3Xd& c, detail::Grid& cloud_grid, double R, Gaps& g) {
  for (int n : vis) {
    double best;
    const int i = cloud_grid.nearest(
        y.col(n), R, [&](int i) { return (c.col(i) - y.col(n)).norm(); }, best);
    if (i < 0) continue;
    g.sum.col(n) += c.col(i) - x.col(n);
    g.weight(n) += 1;
    ++g.pairs;
  }
}

/// The tracks used: each one's anchor on the twin as it is and its gap (3 x L, m).
struct TextureGaps {
  Eigen::Matrix3Xd at, gap;
  Eigen::Index used = 0;
  void add(const Eigen::Vector3d& a, const Eigen::Vector3d& p) {
    at.col(used) = a;
    gap.col(used++) = p - a;
  }
  /// The mean gap of the first `n` tracks anchored within `radius` of `q`, weighted by a
  /// Gaussian of sigma radius / 2 (zero where there is none).
  Eigen::Vector3d near(const Eigen::Vector3d& q, Eigen::Index n, double radius) const {
    const double s2 = 2 * (0.5 * radius) * (0.5 * radius);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double w = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d2 = (at.col(i) - q).squaredNorm();
      if (d2 > radius * radius) continue;
      const double wi = std::exp(-d2 / s2);
      sum += wi * gap.col(i);
      w += wi;
    }
    return w > 0 ? Eigen::Vector3d(sum / w) : Eigen::Vector3d::Zero();
  }
};

/// Texture -> model: each track of the frames pulls the twin's surface point it is anchored
/// on toward it, with weight texture_weight; a track that strays farther than
/// max_correspondence from its anchor is dropped. A track seen for the first time is anchored
/// on the twin's visible surface as it is (`x`, not the aligned twin: ICP's own error would
/// shift every anchor), at the point nearest to it less the gap of the older tracks within
/// texture_radius of it (what the twin has not followed yet: else each new track would take the twin's lag
/// for the truth), within half max_correspondence (else not the object's: the table's
/// edge, a tool).
TextureGaps texture_to_model(SurfaceTracker& tracker, std::unordered_map<long, TextureAnchor>& anchors,
                             const Mesh& mesh, const std::vector<DepthFrame>& frames, const Eigen::Vector3d& lo,
                             const Eigen::Vector3d& hi, const Eigen::Matrix3Xd& tools, const std::vector<int>& visible,
                             const Eigen::Matrix3Xd& x, const CloudTrackingOptions& o, Gaps& g) {
  const std::vector<SurfaceTrack> tracks = tracker.update(frames, lo, hi, tools, o.texture_clearance);
  std::unordered_map<long, TextureAnchor> kept;
  TextureGaps out{Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(tracks.size())),
                  Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(tracks.size()))};
  const auto use = [&](const SurfaceTrack& t, const TextureAnchor& a) {
    const Eigen::Vector3i tri = mesh.triangles.col(a.triangle);
    const Eigen::Vector3d at = surface_point(tri, a.weights, x);
    if ((t.point - at).norm() > o.max_correspondence) return tracker.drop(t.id);
    add_gap(tri, a.weights, at, t.point, o.texture_weight, g);
    kept.emplace(t.id, a);
    out.add(at, t.point);
  };
  std::vector<const SurfaceTrack*> fresh;
  for (const SurfaceTrack& t : tracks) {
    const auto it = anchors.find(t.id);
    if (it == anchors.end())
      fresh.push_back(&t);
    else
      use(t, it->second);
  }
  if (!fresh.empty()) {
    SurfaceGrid surface(mesh, visible, x, o.max_correspondence);
    const Eigen::Index older = out.used;
    for (const SurfaceTrack* t : fresh) {
      double best;
      Eigen::Vector3d w;
      const Eigen::Vector3d lag = out.near(t->point, older, o.texture_radius);
      const int j = surface.nearest(t->point - lag, 0.5 * o.max_correspondence, best, w);
      if (j < 0)
        tracker.drop(t->id);
      else
        use(*t, TextureAnchor{surface.mesh_triangle(j), w});
    }
  }
  anchors = std::move(kept);  // an anchor lives as long as its track
  out.at.conservativeResize(3, out.used);
  out.gap.conservativeResize(3, out.used);
  return out;
}

/// The texture's reading of the feature points: each point (3 x Q, m, the twin's) moved by
/// the mean gap of the tracks anchored within `radius` of it (TextureGaps::near; no track
/// there: the twin's point).
void read_texture(const TextureGaps& tex, double radius, Eigen::Matrix3Xd& points) {
  for (Eigen::Index q = 0; q < points.cols(); ++q) points.col(q) += tex.near(points.col(q), tex.used, radius);
}

/// Each point of `rest` (3 x Q, m) as a material point of the mesh: the tetrahedron whose
/// barycentric weights of it are the least negative (the one holding it, or the nearest one
/// for a point just off the mesh), and those weights.
std::pair<std::vector<Eigen::Vector4i>, std::vector<Eigen::Vector4d>> material_points(const Mesh& mesh,
                                                                                      const Eigen::Matrix3Xd& rest) {
  std::vector<Eigen::Vector4i> cells;
  std::vector<Eigen::Vector4d> weights;
  for (Eigen::Index q = 0; q < rest.cols(); ++q) {
    double best = -INFINITY;
    Eigen::Vector4i cell = Eigen::Vector4i::Zero();
    Eigen::Vector4d w = Eigen::Vector4d::Zero();
    for (Eigen::Index t = 0; t < mesh.tetrahedra.cols(); ++t) {
      const Eigen::Vector4i c = mesh.tetrahedra.col(t);
      Eigen::Matrix3d D;
      for (int k = 0; k < 3; ++k) D.col(k) = mesh.nodes.col(c(k + 1)) - mesh.nodes.col(c(0));
      const Eigen::Vector3d l = D.lu().solve(rest.col(q) - mesh.nodes.col(c(0)));
      const Eigen::Vector4d b(1 - l.sum(), l(0), l(1), l(2));
      if (b.minCoeff() > best) best = b.minCoeff(), cell = c, w = b;
    }
    cells.push_back(cell);
    weights.push_back(w);
  }
  return {cells, weights};
}

/// The material points of `cells` and `weights` on the twin's nodes `x` (3 x Q, m).
Eigen::Matrix3Xd at_material_points(const std::vector<Eigen::Vector4i>& cells,
                                    const std::vector<Eigen::Vector4d>& weights, const Eigen::Matrix3Xd& x) {
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(cells.size()));
  for (size_t q = 0; q < cells.size(); ++q)
    for (int k = 0; k < 4; ++k) p.col(static_cast<Eigen::Index>(q)) += weights[q](k) * x.col(cells[q](k));
  return p;
}

/// What the cloud tracking needs of its input: depth frames, a twin with surface triangles.
void check_input(const Measurement& m, const Mesh& mesh) {
  MSM_CHECK_ARG(!m.frames.empty() || m.markers.cols() == 0,
                "perception.type cloud: the sensor gives markers, no "
                "depth frames (use sensor.type depth)");
  MSM_CHECK_ARG(mesh.dim == 3 && mesh.triangles.cols() > 0,
                "perception.type cloud: the twin has no surface triangles "
                "(a volumetric model is needed)");
}

/// The feature points read on the twin: at their material points (the tetrahedra holding each
/// at rest, `cells` and `weights`, found on first use), or at their nodes plus `offsets` on a
/// mesh without tetrahedra.
Eigen::Matrix3Xd feature_points(const ModelTwin& twin, const std::vector<int>& nodes, const Eigen::Matrix3Xd& offsets,
                                std::vector<Eigen::Vector4i>& cells, std::vector<Eigen::Vector4d>& weights) {
  const Mesh& mesh = twin.model().mesh();
  if (cells.empty() && mesh.tetrahedra.cols() > 0) {  // each feature point at rest
    Eigen::Matrix3Xd rest = offsets;
    for (size_t q = 0; q < nodes.size(); ++q) rest.col(static_cast<Eigen::Index>(q)) += mesh.nodes.col(nodes[q]);
    std::tie(cells, weights) = material_points(mesh, rest);
  }
  return cells.empty() ? Eigen::Matrix3Xd(twin.positions(nodes) + offsets)
                       : at_material_points(cells, weights, twin.data().x);
}

}  // namespace

PerceptionStatus CloudTracking::update(const Measurement& m, ModelTwin& twin) {
  const CloudTrackingOptions& o = options_;
  percept_ = Percept{};
  percept_.stamp = m.stamp;
  timings_ = CloudTimings{};
  Lap lap;
  if (!m.valid) return PerceptionStatus::kNoData;
  const Model& model = twin.model();
  const Mesh& mesh = model.mesh();
  check_input(m, mesh);
  const Eigen::Matrix3Xd& x = twin.data().x;
  const int N = model.num_nodes();

  // Segmentation: inside the twin's box, off its table, off the tools; downsampled.
  const auto [lo, hi] = crop_box(model, x, o);
  const Eigen::Matrix3Xd tools = twin.positions(model.manipulated());
  const Segmented raw = segment(m.frames, lo, hi, tools, o.tool_clearance);
  if (raw.valid == 0)
    return raw.pixels > 0 && raw.non_finite == raw.pixels ? PerceptionStatus::kNonFinite
                                                          : PerceptionStatus::kEmptyCloud;
  if (raw.valid < o.min_points) return PerceptionStatus::kDegenerateCloud;
  timings_.segment = lap();
  const pclb::Points cloud = o.voxel > 0 ? pclb::voxel_grid(raw.points, static_cast<float>(o.voxel)) : raw.points;
  const int P = static_cast<int>(cloud.size() / 3);
  timings_.downsample = lap();
  percept_.cloud_points = P;
  if (P < o.min_points) return PerceptionStatus::kObjectLost;
  object_.resize(3, P);
  for (int i = 0; i < P; ++i)
    object_.col(i) << cloud[3 * size_t(i)], cloud[3 * size_t(i) + 1], cloud[3 * size_t(i) + 2];
  if (on_a_line(object_, o.line_tolerance)) return PerceptionStatus::kDegenerateCloud;
  // The tool points are known points of the object's surface (4.1.3.1).
  Eigen::Matrix3Xd c(3, P + tools.cols());
  c << object_, tools;

  const Visible visible = visible_surface(mesh, x, m.frames, o.occlusion_tolerance);
  const std::vector<int>& vis = visible.nodes;
  if (vis.empty()) return PerceptionStatus::kObjectLost;  // no part of the twin in any image
  Eigen::Matrix3Xd xv(3, static_cast<Eigen::Index>(vis.size()));
  for (size_t i = 0; i < vis.size(); ++i) xv.col(static_cast<Eigen::Index>(i)) = x.col(vis[i]);

  // Rigid alignment of the visible surface on the cloud: the correspondences are sought with
  // the aligned twin (y = T x), the gaps measured to the twin as it is.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const double R = o.max_correspondence, reach = std::max(R, 2 * o.max_distance);
  detail::Grid cloud_grid(c, c, R);
  if (o.icp) {
    double rms = 0;
    if (!icp(xv, c, cloud_grid, o, T, rms)) return PerceptionStatus::kIcpFailed;
    percept_.icp_rms = rms;
  }
  Eigen::Matrix3Xd y = x;
  for (int n : vis) y.col(n) = T * x.col(n);
  timings_.icp = lap();

  Gaps g{Eigen::Matrix3Xd::Zero(3, N), Eigen::VectorXd::Zero(N)};
  SurfaceGrid surface(mesh, visible.triangles, y, R);
  cloud_to_model(surface, x, c, P, R, reach, g);
  percept_.cloud_distance_mean = g.distance_sum / P;
  percept_.cloud_distance_max = g.distance_max;
  model_to_cloud(vis, x, y, c, cloud_grid, R, g);
  timings_.correspondences = lap();
  TextureGaps tex;
  if (texture_) {
    tex = texture_to_model(*texture_, anchors_, mesh, m.frames, lo, hi, tools, visible.triangles, x, o, g);
    percept_.texture_points = static_cast<int>(tex.at.cols());
  }
  percept_.correspondences = g.pairs;
  percept_.twin_error = g.distance_max;
  timings_.texture = lap();
  if (percept_.cloud_distance_mean > o.max_distance) return PerceptionStatus::kDriftTooLarge;
  if (g.pairs == 0) return PerceptionStatus::kObjectLost;
  twin.set_constraint_forces(held_forces(g.sum, g.weight, model));
  percept_.points = feature_points(twin, nodes_, offsets_, material_cells_, material_weights_);
  if (o.texture_radius > 0) read_texture(tex, o.texture_radius, percept_.points);
  timings_.forces = lap();
  percept_.valid = true;
  return PerceptionStatus::kOk;
}

Eigen::Matrix3Xd CloudTracking::held_forces(const Eigen::Matrix3Xd& gap_sum, const Eigen::VectorXd& weight,
                                            const Model& model) {
  // (4.7) on the corresponded free surface nodes, held until the next frame.
  const CloudTrackingOptions& o = options_;
  const int N = model.num_nodes();
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, N);
  if (held_.cols() != N) held_ = Eigen::Matrix3Xd::Zero(3, N);
  for (int n = 0; n < N; ++n) {
    if (weight(n) <= 0 || model.kind()[n] != NodeKind::kFree) {
      held_.col(n).setZero();  // an integral only while the node is seen
      continue;
    }
    const Eigen::Vector3d gap = gap_sum.col(n) / weight(n);
    held_.col(n) += o.integral * gap;
    Eigen::Vector3d fn = o.gain * gap + held_.col(n);
    const double norm = fn.norm();
    if (o.max_force > 0 && norm > o.max_force) {
      fn *= o.max_force / norm;
      held_.col(n) = fn - o.gain * gap;  // no wind-up beyond the saturation
    }
    f.col(n) = fn;
  }
  return f;
}

void register_pcl_stages() {
  if (perception_registry().has("cloud")) return;
  sensor_registry().add(
      "depth_replay",
      [](const SensorConfig& c, const StageContext&) -> std::shared_ptr<Sensor> {
        MSM_CHECK_ARG(!c.replay.empty(), "sensor.type depth_replay: sensor.replay names no folder");
        return std::make_shared<FrameReplay>(c.replay);
      },
      "depth frames recorded by sensor.record (or from a real camera in that format), replayed in order");
  sensor_registry().add(
      "record",
      [](const SensorConfig& c, const StageContext& ctx) -> std::shared_ptr<Sensor> {
        return std::make_shared<FrameRecorder>(ctx.sensor, c.record);
      },
      "internal: sensor.record's recorder around the sensor (not a sensor.type of its own)");
  perception_registry().add(
      "cloud",
      [](const PerceptionConfig& c, const StageContext& ctx) -> std::shared_ptr<Perception> {
        CloudTrackingOptions o = c.cloud;
        o.gain = c.correction.gain;  // perception.gain and max_force: one key for either perception
        o.max_force = c.correction.max_force;
        MSM_CHECK_ARG(c.correction.projection == 0,
                      "perception.projection: markers only (type cloud corrects by forces)");
        check_held_correction_gain(o.gain, ctx);
        // Each feature point beside its twin node as on the rest shape (the plant's marker
        // points in a simulated cell: where the truth is; features.points on a real one).
        MSM_CHECK_ARG(ctx.feature_rest.cols() == ctx.num_points, "perception.type cloud: ", ctx.num_points,
                      " feature points, but the context gives ", ctx.feature_rest.cols(), " of them at rest");
        Eigen::Matrix3Xd offsets(3, ctx.num_points);
        for (int q = 0; q < ctx.num_points; ++q)
          offsets.col(q) =
              ctx.feature_rest.col(q) - ctx.model->mesh().nodes.col(ctx.model_features[static_cast<size_t>(q)]);
        std::shared_ptr<SurfaceTracker> texture;
        if (o.texture_points > 0) {
          MSM_CHECK_ARG(surface_tracker_registry().has("klt"),
                        "perception.texture_points needs msm::visp's KLT tracker, not in this build");
          texture = surface_tracker_registry().make("klt", o);
        }
        return std::make_shared<CloudTracking>(ctx.model_features, offsets, o, std::move(texture));
      },
      "the twin tracked on the depth cameras' point clouds (4.1.3): constraint forces on its surface; the features "
      "read its nodes (sensor.type depth)");
}

}  // namespace msm
