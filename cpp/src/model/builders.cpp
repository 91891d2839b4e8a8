// Mesh builders: chain, disc, block, hemisphere.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <Eigen/Geometry>
#include "msm/core/check.hpp"
#include "msm/model/mesh.hpp"

#ifdef MSM_HAVE_TETGEN
#include <tetgen.h>
#endif

namespace msm {

namespace {
constexpr double kPi = 3.14159265358979323846;

/// Splits `total` items over rings 1..K proportionally to the ring index (largest remainder),
/// at least 3 per ring.
std::vector<int> ring_counts(int total, int rings) {
  const double weight_sum = rings * (rings + 1) / 2.0;
  std::vector<int> n(static_cast<size_t>(rings));
  std::vector<std::pair<double, int>> rem;
  int used = 0;
  for (int k = 1; k <= rings; ++k) {
    const double exact = total * k / weight_sum;
    n[k - 1] = std::max(3, static_cast<int>(std::floor(exact)));
    used += n[k - 1];
    rem.emplace_back(exact - std::floor(exact), k - 1);
  }
  std::sort(rem.begin(), rem.end(), std::greater<>());
  for (size_t r = 0; used < total && r < rem.size(); ++r, ++used) ++n[rem[r].second];
  return n;
}

/// Triangles between two concentric closed rings (CCW, both starting at angle ~0):
/// the classic zipper over increasing angle.
void zip_rings(const std::vector<int>& inner, const std::vector<double>& ai, const std::vector<int>& outer,
               const std::vector<double>& ao, std::vector<std::array<int, 3>>& tris) {
  const size_t ni = inner.size(), no = outer.size();
  size_t i = 0, j = 0;
  while (i < ni || j < no) {
    const double next_i = i < ni ? ai[i + 1 < ni ? i + 1 : 0] + (i + 1 < ni ? 0 : 2 * kPi) : 1e300;
    const double next_o = j < no ? ao[j + 1 < no ? j + 1 : 0] + (j + 1 < no ? 0 : 2 * kPi) : 1e300;
    if (next_i < next_o) {
      tris.push_back({inner[i % ni], outer[j % no], inner[(i + 1) % ni]});
      ++i;
    } else {
      tris.push_back({inner[i % ni], outer[j % no], outer[(j + 1) % no]});
      ++j;
    }
  }
}

/// Reorders a tetrahedron's corners so that its signed volume is positive.
Eigen::Vector4i positively_oriented(const Eigen::Matrix3Xd& x, Eigen::Vector4i tet) {
  const Eigen::Vector3d a = x.col(tet[0]);
  if ((x.col(tet[1]) - a).dot((x.col(tet[2]) - a).cross(x.col(tet[3]) - a)) < 0) std::swap(tet[2], tet[3]);
  return tet;
}

Eigen::Matrix3Xi to_matrix(const std::vector<std::array<int, 3>>& tris) {
  Eigen::Matrix3Xi m(3, static_cast<Eigen::Index>(tris.size()));
  for (size_t t = 0; t < tris.size(); ++t) m.col(t) << tris[t][0], tris[t][1], tris[t][2];
  return m;
}

/// Nodes on concentric rings of a unit disc: centre + K rings, `total` nodes in all.
/// Returns nodes (2 x N), triangles (CCW) and the index of the first outer-ring node.
struct RingDisc {
  Eigen::Matrix2Xd xy;
  std::vector<std::array<int, 3>> tris;
  std::vector<int> outer;  ///< outer ring nodes, CCW
  std::vector<double> outer_angle;
};

RingDisc ring_disc(int total) {
  // Ring spacing ~ arc spacing when ring k has ~2*pi*k nodes: total ~ 1 + pi K (K + 1).
  const int rings = std::max(1, static_cast<int>(std::lround((-1.0 + std::sqrt(1.0 + 4.0 * (total - 1) / kPi)) / 2.0)));
  const std::vector<int> counts = ring_counts(total - 1, rings);
  RingDisc d;
  int n = 1;
  for (int c : counts) n += c;
  d.xy.resize(2, n);
  d.xy.col(0).setZero();
  std::vector<int> prev{0};
  std::vector<double> prev_angle{0.0};
  int next = 1;
  for (int k = 1; k <= rings; ++k) {
    const int c = counts[k - 1];
    const double r = static_cast<double>(k) / rings;
    const double offset = (k % 2) * kPi / c;  // stagger rings for better triangles
    std::vector<int> ring(static_cast<size_t>(c));
    std::vector<double> angle(static_cast<size_t>(c));
    for (int p = 0; p < c; ++p) {
      angle[p] = offset + 2 * kPi * p / c;
      ring[p] = next;
      d.xy.col(next++) << r * std::cos(angle[p]), r * std::sin(angle[p]);
    }
    if (k == 1) {
      for (int p = 0; p < c; ++p) d.tris.push_back({0, ring[p], ring[(p + 1) % c]});
    } else {
      zip_rings(prev, prev_angle, ring, angle, d.tris);
    }
    prev = ring;
    prev_angle = angle;
  }
  d.outer = prev;
  d.outer_angle = prev_angle;
  return d;
}
}  // namespace

Mesh make_chain(int num_nodes, double length) {
  MSM_CHECK_ARG(num_nodes >= 2, "make_chain: num_nodes must be >= 2, got ", num_nodes);
  MSM_CHECK_ARG(length > 0 && std::isfinite(length), "make_chain: length must be > 0 m, got ", length);
  Mesh m;
  m.dim = 1;
  m.nodes = Eigen::Matrix3Xd::Zero(3, num_nodes);
  m.nodes.row(0) = Eigen::RowVectorXd::LinSpaced(num_nodes, 0.0, length);
  m.springs.resize(2, num_nodes - 1);
  for (int i = 0; i + 1 < num_nodes; ++i) m.springs.col(i) << i, i + 1;
  m.surface_nodes = {0, num_nodes - 1};
  validate(m);
  return m;
}

Mesh make_disc(double radius, int approx_nodes) {
  MSM_CHECK_ARG(radius > 0 && std::isfinite(radius), "make_disc: radius must be > 0 m, got ", radius);
  MSM_CHECK_ARG(approx_nodes >= 4, "make_disc: approx_nodes must be >= 4, got ", approx_nodes);
  const RingDisc d = ring_disc(approx_nodes);
  return mesh_from_triangles(radius * d.xy, to_matrix(d.tris));
}

Mesh make_block_grid(const Eigen::Vector3d& size, int nx, int ny, int nz) {
  MSM_CHECK_ARG((size.array() > 0).all() && size.allFinite(), "make_block: size must be > 0 m on every axis, got (",
                size.x(), ", ", size.y(), ", ", size.z(), ")");
  MSM_CHECK_ARG(nx >= 2 && ny >= 2 && nz >= 2, "make_block: need >= 2 nodes per axis, got ", nx, " x ", ny, " x ", nz);
  const auto id = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  Eigen::Matrix3Xd x(3, nx * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        x.col(id(i, j, k)) << size.x() * i / (nx - 1), size.y() * j / (ny - 1), size.z() * k / (nz - 1);
  // Kuhn split: the 6 tetrahedra of a cube along the paths 000 -> e_a -> e_a + e_b -> 111.
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  Eigen::Matrix4Xi t(4, 6 * (nx - 1) * (ny - 1) * (nz - 1));
  int c = 0;
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i)
        for (const auto& p : perms) {
          std::array<int, 3> o{0, 0, 0};
          Eigen::Vector4i tet;
          tet[0] = id(i, j, k);
          for (int s = 0; s < 3; ++s) {
            o[p[s]] = 1;
            tet[s + 1] = id(i + o[0], j + o[1], k + o[2]);
          }
          t.col(c++) = positively_oriented(x, tet);
        }
  return mesh_from_tetrahedra(x, t);
}

Mesh make_block(const Eigen::Vector3d& size, int approx_nodes) {
  MSM_CHECK_ARG(approx_nodes >= 8, "make_block: approx_nodes must be >= 8, got ", approx_nodes);
  MSM_CHECK_ARG((size.array() > 0).all() && size.allFinite(), "make_block: size must be > 0 m on every axis");
  // Search the grid counts that minimise |N - target| / target + anisotropy of the cells.
  const double h0 = std::cbrt(size.prod() / approx_nodes);
  double best = std::numeric_limits<double>::infinity();
  std::array<int, 3> best_n{2, 2, 2};
  auto range = [&](double len) {
    const int c = static_cast<int>(std::lround(len / h0)) + 1;
    return std::pair<int, int>{std::max(2, c - 3), std::max(2, c + 3)};
  };
  const auto [x0, x1] = range(size.x());
  const auto [y0, y1] = range(size.y());
  const auto [z0, z1] = range(size.z());
  for (int nx = x0; nx <= x1; ++nx)
    for (int ny = y0; ny <= y1; ++ny)
      for (int nz = z0; nz <= z1; ++nz) {
        const Eigen::Vector3d h(size.x() / (nx - 1), size.y() / (ny - 1), size.z() / (nz - 1));
        const double count_err = std::abs(nx * ny * nz - approx_nodes) / static_cast<double>(approx_nodes);
        const double aniso = h.maxCoeff() / h.minCoeff() - 1.0;
        const double score = count_err + 0.25 * aniso;
        if (score < best) {
          best = score;
          best_n = {nx, ny, nz};
        }
      }
  return make_block_grid(size, best_n[0], best_n[1], best_n[2]);
}

#ifdef MSM_HAVE_TETGEN
namespace {

/// A closed triangulated surface (outward triangles), TetGen's input.
struct Surface {
  std::vector<Eigen::Vector3d> pts;
  std::vector<std::array<int, 3>> tris;
};

/// The hemisphere's surface at spacing h: a flat base (ring disc) and dome rings sharing the
/// base's outer ring, closed by the pole.
Surface hemisphere_surface(double radius, double h) {
  Surface out;
  std::vector<Eigen::Vector3d>& pts = out.pts;
  std::vector<std::array<int, 3>>& tris = out.tris;
  const int base_nodes = std::max(8, static_cast<int>(std::lround(kPi * radius * radius / (0.8 * h * h))));
  RingDisc base = ring_disc(base_nodes);
  for (Eigen::Index i = 0; i < base.xy.cols(); ++i)
    pts.emplace_back(radius * base.xy(0, i), radius * base.xy(1, i), 0.0);
  for (const auto& t : base.tris) tris.push_back({t[0], t[2], t[1]});  // base faces point down (-z)
  const int levels = std::max(2, static_cast<int>(std::lround(kPi / 2 * radius / h)));
  std::vector<int> prev = base.outer;
  std::vector<double> prev_angle = base.outer_angle;
  for (int l = 1; l < levels; ++l) {
    const double polar = kPi / 2 * l / levels;  // elevation angle
    const double r = radius * std::cos(polar), z = radius * std::sin(polar);
    const int c = std::max(3, static_cast<int>(std::lround(2 * kPi * r / h)));
    std::vector<int> ring;
    std::vector<double> angle;
    for (int p = 0; p < c; ++p) {
      angle.push_back((l % 2) * kPi / c + 2 * kPi * p / c);
      ring.push_back(static_cast<int>(pts.size()));
      pts.emplace_back(r * std::cos(angle.back()), r * std::sin(angle.back()), z);
    }
    // The upper ring projects inside the lower one (`prev`): the zipper's CCW-from-above
    // triangles have an upward, hence outward, normal on the dome.
    zip_rings(ring, angle, prev, prev_angle, tris);
    prev = ring;
    prev_angle = angle;
  }
  const int top = static_cast<int>(pts.size());
  pts.emplace_back(0.0, 0.0, radius);
  for (size_t p = 0; p < prev.size(); ++p) tris.push_back({top, prev[p], prev[(p + 1) % prev.size()]});
  return out;
}

/// The tetrahedra inside `surface`, of volume about that of a regular one of edge h.
Mesh tetrahedralise(const Surface& surface, double h, int approx_nodes) {
  const std::vector<Eigen::Vector3d>& pts = surface.pts;
  const std::vector<std::array<int, 3>>& tris = surface.tris;
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(pts.size());
  in.pointlist = new REAL[pts.size() * 3];
  for (size_t i = 0; i < pts.size(); ++i)
    for (int a = 0; a < 3; ++a) in.pointlist[3 * i + a] = pts[i][a];
  in.numberoffacets = static_cast<int>(tris.size());
  in.facetlist = new tetgenio::facet[tris.size()];
  in.facetmarkerlist = nullptr;
  for (size_t f = 0; f < tris.size(); ++f) {
    tetgenio::facet& fa = in.facetlist[f];
    tetgenio::init(&fa);
    fa.numberofpolygons = 1;
    fa.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&fa.polygonlist[0]);
    fa.polygonlist[0].numberofvertices = 3;
    fa.polygonlist[0].vertexlist = new int[3]{tris[f][0], tris[f][1], tris[f][2]};
  }
  const double max_vol = std::sqrt(2.0) / 12.0 * h * h * h * 1.2;
  // p: PLC, q: quality (radius-edge <= 1.6), a: max volume (m^3), S: Steiner-point cap so a
  // bad input cannot loop, Q: quiet, Y: keep the surface triangulation.
  char switches[128];
  std::snprintf(switches, sizeof switches, "pq1.6a%.6eS%dQY", max_vol, 20 * approx_nodes);
  tetrahedralize(switches, &in, &out);
  Eigen::Matrix3Xd x(3, out.numberofpoints);
  for (int i = 0; i < out.numberofpoints; ++i)
    x.col(i) << out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2];
  Eigen::Matrix4Xi t(4, out.numberoftetrahedra);
  for (int k = 0; k < out.numberoftetrahedra; ++k) {
    Eigen::Vector4i tet;
    for (int a = 0; a < 4; ++a) tet[a] = out.tetrahedronlist[4 * k + a];
    t.col(k) = positively_oriented(x, tet);
  }
  return mesh_from_tetrahedra(x, t);
}

}  // namespace
#endif

Mesh make_hemisphere(double radius, int approx_nodes) {
  MSM_CHECK_ARG(radius > 0 && std::isfinite(radius), "make_hemisphere: radius must be > 0 m, got ", radius);
  MSM_CHECK_ARG(approx_nodes >= 20, "make_hemisphere: approx_nodes must be >= 20, got ", approx_nodes);
#ifndef MSM_HAVE_TETGEN
  throw std::runtime_error("make_hemisphere: this build has no TetGen (configure with MSM_WITH_TETGEN=ON)");
#else
  // Target spacing h from the node density of a regular tetrahedral packing.
  const double volume = 2.0 / 3.0 * kPi * radius * radius * radius;
  const auto build = [&](double h) { return tetrahedralise(hemisphere_surface(radius, h), h, approx_nodes); };
  double h = std::cbrt(volume / approx_nodes) * 1.1;
  Mesh m = build(h);
  for (int it = 0; it < 4; ++it) {  // a few secant corrections of the spacing on the node count
    const double ratio = static_cast<double>(m.num_nodes()) / approx_nodes;
    if (std::abs(ratio - 1.0) < 0.05) break;
    h *= std::cbrt(ratio);
    m = build(h);
  }
  return m;
#endif
}

Eigen::Matrix4Xi delaunay_tetrahedra(const Eigen::Matrix3Xd& points) {
  MSM_CHECK_ARG(points.cols() >= 4, "delaunay_tetrahedra: needs at least 4 points, got ", points.cols());
  MSM_CHECK_ARG(points.allFinite(), "delaunay_tetrahedra: a point is not finite");
#ifndef MSM_HAVE_TETGEN
  throw std::runtime_error("delaunay_tetrahedra: this build has no TetGen (configure with MSM_WITH_TETGEN=ON)");
#else
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(points.cols());
  in.pointlist = new REAL[points.size()];
  std::copy(points.data(), points.data() + points.size(), in.pointlist);
  char switches[] = "Q";  // Delaunay of the points alone, quiet
  tetrahedralize(switches, &in, &out);
  MSM_CHECK_ARG(out.numberoftetrahedra > 0, "delaunay_tetrahedra: the ", points.cols(),
                " points are coplanar (no tetrahedron)");
  Eigen::Matrix4Xi t(4, out.numberoftetrahedra);
  for (int k = 0; k < out.numberoftetrahedra; ++k) {
    Eigen::Vector4i tet;
    for (int a = 0; a < 4; ++a) tet[a] = out.tetrahedronlist[4 * k + a];
    t.col(k) = positively_oriented(points, tet);
  }
  return t;
#endif
}

}  // namespace msm
