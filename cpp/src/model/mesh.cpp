#include "msm/model/mesh.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <queue>
#include <sstream>

#include "msm/core/check.hpp"

namespace msm {

namespace {

double bbox_diagonal(const Eigen::Matrix3Xd& nodes) {
  if (nodes.cols() == 0) return 0.0;
  return (nodes.rowwise().maxCoeff() - nodes.rowwise().minCoeff()).norm();
}

double signed_volume(const Eigen::Matrix3Xd& x, const Eigen::Vector4i& t) {
  const Eigen::Vector3d a = x.col(t[0]);
  return (x.col(t[1]) - a).dot((x.col(t[2]) - a).cross(x.col(t[3]) - a)) / 6.0;
}

void check_indices(const Eigen::MatrixXi& cells, int n, const char* what) {
  for (Eigen::Index c = 0; c < cells.cols(); ++c)
    for (Eigen::Index r = 0; r < cells.rows(); ++r)
      MSM_CHECK_ARG(cells(r, c) >= 0 && cells(r, c) < n, what, " ", c, " refers to node ", cells(r, c),
                    ", out of range [0, ", n, ")");
}

/// Faces used by exactly one tetrahedron, oriented outward.
Eigen::Matrix3Xi boundary_faces(const Eigen::Matrix4Xi& tets) {
  std::map<std::array<int, 3>, std::pair<int, std::array<int, 3>>> faces;
  for (Eigen::Index t = 0; t < tets.cols(); ++t) {
    const int a = tets(0, t), b = tets(1, t), c = tets(2, t), d = tets(3, t);
    const std::array<std::array<int, 3>, 4> f = {{{b, c, d}, {a, d, c}, {a, b, d}, {a, c, b}}};
    for (const auto& face : f) {
      std::array<int, 3> key = face;
      std::sort(key.begin(), key.end());
      auto [it, inserted] = faces.try_emplace(key, 0, face);
      it->second.first += 1;
    }
  }
  std::vector<std::array<int, 3>> out;
  for (const auto& [key, v] : faces)
    if (v.first == 1) out.push_back(v.second);
  Eigen::Matrix3Xi m(3, static_cast<Eigen::Index>(out.size()));
  for (size_t i = 0; i < out.size(); ++i) m.col(i) << out[i][0], out[i][1], out[i][2];
  return m;
}

/// Edges used by exactly one triangle (the contour of a planar mesh), oriented as in it.
Eigen::Matrix2Xi boundary_edges(const Eigen::Matrix3Xi& tris) {
  std::map<std::pair<int, int>, std::pair<int, std::pair<int, int>>> edges;
  for (Eigen::Index t = 0; t < tris.cols(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = tris(k, t), b = tris((k + 1) % 3, t);
      auto [it, inserted] = edges.try_emplace({std::min(a, b), std::max(a, b)}, 0, std::make_pair(a, b));
      it->second.first += 1;
    }
  std::vector<std::pair<int, int>> out;
  for (const auto& [key, v] : edges)
    if (v.first == 1) out.push_back(v.second);
  Eigen::Matrix2Xi m(2, static_cast<Eigen::Index>(out.size()));
  for (size_t i = 0; i < out.size(); ++i) m.col(i) << out[i].first, out[i].second;
  return m;
}

std::vector<int> nodes_of(const Eigen::MatrixXi& cells) {
  std::vector<int> v(cells.data(), cells.data() + cells.size());
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

}  // namespace

Eigen::Matrix2Xi unique_edges(const Eigen::MatrixXi& cells) {
  std::vector<std::pair<int, int>> e;
  const int k = static_cast<int>(cells.rows());
  e.reserve(static_cast<size_t>(cells.cols() * k * (k - 1) / 2));
  for (Eigen::Index c = 0; c < cells.cols(); ++c)
    for (int a = 0; a < k; ++a)
      for (int b = a + 1; b < k; ++b) {
        const int i = cells(a, c), j = cells(b, c);
        e.emplace_back(std::min(i, j), std::max(i, j));
      }
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  Eigen::Matrix2Xi m(2, static_cast<Eigen::Index>(e.size()));
  for (size_t s = 0; s < e.size(); ++s) m.col(s) << e[s].first, e[s].second;
  return m;
}

Adjacency adjacency(int num_nodes, const Eigen::Matrix2Xi& springs) {
  Adjacency a;
  a.offsets.assign(static_cast<size_t>(num_nodes) + 1, 0);
  for (Eigen::Index s = 0; s < springs.cols(); ++s) {
    ++a.offsets[springs(0, s) + 1];
    ++a.offsets[springs(1, s) + 1];
  }
  std::partial_sum(a.offsets.begin(), a.offsets.end(), a.offsets.begin());
  a.neighbours.resize(static_cast<size_t>(a.offsets.back()));
  std::vector<int> fill(a.offsets.begin(), a.offsets.end() - 1);
  for (Eigen::Index s = 0; s < springs.cols(); ++s) {
    const int i = springs(0, s), j = springs(1, s);
    a.neighbours[fill[i]++] = j;
    a.neighbours[fill[j]++] = i;
  }
  return a;
}

std::vector<int> hop_distances(const Mesh& mesh, const std::vector<int>& sources) {
  const int n = mesh.num_nodes();
  const Adjacency adj = adjacency(n, mesh.springs);
  std::vector<int> dist(static_cast<size_t>(n), -1);
  std::queue<int> q;
  for (int s : sources) {
    MSM_CHECK_ARG(s >= 0 && s < n, "hop_distances: source node ", s, " out of range [0, ", n, ")");
    if (dist[s] < 0) {
      dist[s] = 0;
      q.push(s);
    }
  }
  while (!q.empty()) {
    const int u = q.front();
    q.pop();
    for (int k = adj.offsets[u]; k < adj.offsets[u + 1]; ++k) {
      const int v = adj.neighbours[k];
      if (dist[v] < 0) {
        dist[v] = dist[u] + 1;
        q.push(v);
      }
    }
  }
  return dist;
}

int nearest_node(const Mesh& mesh, const Eigen::Vector3d& point) {
  MSM_CHECK_ARG(mesh.num_nodes() > 0, "nearest_node: the mesh has no nodes");
  MSM_CHECK_ARG(point.allFinite(), "nearest_node: the point (", point.transpose(), ") is not finite");
  Eigen::Index best;
  (mesh.nodes.colwise() - point).colwise().squaredNorm().minCoeff(&best);
  return static_cast<int>(best);
}

void validate(const Mesh& mesh) {
  const int n = mesh.num_nodes();
  MSM_CHECK_ARG(mesh.dim >= 1 && mesh.dim <= 3, "mesh: dim must be 1, 2 or 3, got ", mesh.dim);
  MSM_CHECK_ARG(n >= 2, "mesh: needs at least 2 nodes, got ", n);
  MSM_CHECK_ARG(mesh.num_springs() >= 1, "mesh: has no springs");
  for (int i = 0; i < n; ++i)
    MSM_CHECK_ARG(mesh.nodes.col(i).allFinite(), "mesh: node ", i, " has a non-finite coordinate");
  check_indices(mesh.springs, n, "spring");
  check_indices(mesh.tetrahedra, n, "tetrahedron");
  check_indices(mesh.triangles, n, "triangle");
  check_indices(mesh.contour, n, "contour edge");
  const double tol = 1e-9 * bbox_diagonal(mesh.nodes);
  MSM_CHECK_ARG(tol > 0, "mesh: all nodes coincide");

  // Duplicate nodes: quantise to the tolerance grid and compare neighbours in sort order.
  {
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    auto key = [&](int i) {
      const Eigen::Vector3d q = (mesh.nodes.col(i) / tol).array().round();
      return std::array<double, 3>{q[0], q[1], q[2]};
    };
    std::sort(order.begin(), order.end(), [&](int a, int b) { return key(a) < key(b); });
    for (int k = 1; k < n; ++k)
      if ((mesh.nodes.col(order[k]) - mesh.nodes.col(order[k - 1])).norm() <= tol) {
        const int a = std::min(order[k], order[k - 1]), b = std::max(order[k], order[k - 1]);
        MSM_CHECK_ARG(false, "mesh: nodes ", a, " and ", b, " are duplicates (distance <= ", tol, " m)");
      }
  }
  // Springs: zero length, self-loops and repeats.
  std::vector<std::pair<int, int>> pairs;
  pairs.reserve(static_cast<size_t>(mesh.num_springs()));
  for (int s = 0; s < mesh.num_springs(); ++s) {
    const int i = mesh.springs(0, s), j = mesh.springs(1, s);
    MSM_CHECK_ARG(i != j, "spring ", s, " connects node ", i, " to itself");
    const double len = (mesh.nodes.col(i) - mesh.nodes.col(j)).norm();
    MSM_CHECK_ARG(len > tol, "spring ", s, " (nodes ", i, ", ", j, ") has zero length");
    pairs.emplace_back(std::min(i, j), std::max(i, j));
  }
  {
    std::vector<int> order(pairs.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return pairs[a] < pairs[b]; });
    for (size_t k = 1; k < order.size(); ++k)
      MSM_CHECK_ARG(pairs[order[k]] != pairs[order[k - 1]], "springs ", std::min(order[k], order[k - 1]), " and ",
                    std::max(order[k], order[k - 1]), " both connect nodes ", pairs[order[k]].first, " and ",
                    pairs[order[k]].second);
  }
  // Tetrahedra: positive volume.
  const double diag = bbox_diagonal(mesh.nodes);
  const double vol_tol = 1e-12 * diag * diag * diag;
  for (Eigen::Index t = 0; t < mesh.tetrahedra.cols(); ++t) {
    const Eigen::Vector4i tet = mesh.tetrahedra.col(t);
    const double v = signed_volume(mesh.nodes, tet);
    MSM_CHECK_ARG(v > vol_tol, "tetrahedron ", t, " (nodes ", tet[0], ", ", tet[1], ", ", tet[2], ", ", tet[3], ") is ",
                  (v < -vol_tol ? "inverted" : "flat"), " (signed volume ", v, " m^3)");
  }
  // Connectivity.
  const std::vector<int> dist = hop_distances(mesh, {0});
  const auto unreached = std::find(dist.begin(), dist.end(), -1);
  if (unreached != dist.end()) {
    const auto count = std::count(dist.begin(), dist.end(), -1);
    MSM_CHECK_ARG(false, "mesh: disconnected: ", count, " of ", n, " nodes (first: node ", unreached - dist.begin(),
                  ") are not connected to node 0 by springs");
  }
}

Mesh mesh_from_tetrahedra(const Eigen::Matrix3Xd& nodes, const Eigen::Matrix4Xi& tetrahedra) {
  Mesh m;
  m.dim = 3;
  m.nodes = nodes;
  m.tetrahedra = tetrahedra;
  MSM_CHECK_ARG(tetrahedra.cols() > 0, "mesh_from_tetrahedra: no tetrahedra given");
  check_indices(tetrahedra, m.num_nodes(), "tetrahedron");
  // Either consistent orientation is accepted: a mesh whose tetrahedra are all negatively
  // oriented (another simulator's convention) is flipped to ours (positive volume).
  Eigen::Index negative = 0, first_positive = -1, first_negative = -1;
  for (Eigen::Index t = 0; t < m.tetrahedra.cols(); ++t) {
    const double v = signed_volume(m.nodes, m.tetrahedra.col(t));
    if (v < 0) {
      ++negative;
      if (first_negative < 0) first_negative = t;
    } else if (v > 0 && first_positive < 0) {
      first_positive = t;
    }
  }
  if (negative == m.tetrahedra.cols()) {
    m.tetrahedra.row(2).swap(m.tetrahedra.row(3));
  } else if (negative > 0) {
    const bool few = 2 * negative < m.tetrahedra.cols();
    MSM_CHECK_ARG(false, "mesh_from_tetrahedra: mixed orientations: ", negative, " of ", m.tetrahedra.cols(),
                  " tetrahedra are negatively oriented, the others positively (first ", few ? "negative" : "positive",
                  ": tetrahedron ", few ? first_negative : first_positive,
                  "); a consistent orientation either way is accepted");
  }
  m.springs = unique_edges(tetrahedra);
  m.triangles = boundary_faces(tetrahedra);
  m.surface_nodes = nodes_of(m.triangles);
  validate(m);
  return m;
}

Mesh mesh_from_triangles(const Eigen::MatrixXd& nodes, const Eigen::Matrix3Xi& triangles) {
  MSM_CHECK_ARG(nodes.rows() == 2 || nodes.rows() == 3, "mesh_from_triangles: nodes must be 2 x N or 3 x N, got ",
                nodes.rows(), " x ", nodes.cols());
  MSM_CHECK_ARG(triangles.cols() > 0, "mesh_from_triangles: no triangles given");
  Mesh m;
  m.dim = 2;
  m.nodes = Eigen::Matrix3Xd::Zero(3, nodes.cols());
  m.nodes.topRows(nodes.rows()) = nodes;
  for (Eigen::Index i = 0; i < nodes.cols(); ++i)
    MSM_CHECK_ARG(std::abs(m.nodes(2, i)) <= 1e-12, "mesh_from_triangles: node ", i, " has z = ", m.nodes(2, i),
                  "; a planar mesh lies in z = 0");
  check_indices(triangles, m.num_nodes(), "triangle");
  m.triangles = triangles;
  // Orient every triangle counter-clockwise (normal +z).
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t) {
    const Eigen::Vector3d a = m.nodes.col(m.triangles(0, t));
    const double z = (m.nodes.col(m.triangles(1, t)) - a).cross(m.nodes.col(m.triangles(2, t)) - a).z();
    MSM_CHECK_ARG(std::abs(z) > 0, "triangle ", t, " (nodes ", m.triangles(0, t), ", ", m.triangles(1, t), ", ",
                  m.triangles(2, t), ") is degenerate (zero area)");
    if (z < 0) std::swap(m.triangles(1, t), m.triangles(2, t));
  }
  m.springs = unique_edges(m.triangles);
  m.contour = boundary_edges(m.triangles);
  m.surface_nodes = nodes_of(m.contour);
  validate(m);
  return m;
}

// ---- TetGen files -------------------------------------------------------------------------

namespace {
struct LineReader {
  std::ifstream in;
  std::string path;
  int line_no = 0;
  explicit LineReader(const std::string& p) : in(p), path(p) { MSM_CHECK_ARG(in.good(), "cannot open '", p, "'"); }
  /// Next non-empty, non-comment line as a stream; false at end of file.
  bool next(std::istringstream& ss) {
    std::string line;
    while (std::getline(in, line)) {
      ++line_no;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      ss.clear();
      ss.str(line);
      return true;
    }
    return false;
  }
  std::string where() const { return path + ":" + std::to_string(line_no); }
};
}  // namespace

namespace {
/// The points of a TetGen .node file and the number of its first point (0 or 1).
Eigen::Matrix3Xd read_node_file(const std::string& path, int* first_id) {
  LineReader node(path);
  std::istringstream ss;
  MSM_CHECK_ARG(node.next(ss), node.path, ": empty file");
  int n = 0, d = 0, nattr = 0, nbm = 0;
  MSM_CHECK_ARG(static_cast<bool>(ss >> n >> d) && n > 0 && d == 3, node.where(),
                ": expected header '<#points> 3 ...', got '", ss.str(), "'");
  ss >> nattr >> nbm;
  Eigen::Matrix3Xd x(3, n);
  int first = -1;
  for (int k = 0; k < n; ++k) {
    MSM_CHECK_ARG(node.next(ss), node.path, ": expected ", n, " points, file ends after ", k);
    int id;
    double a, b, c;
    MSM_CHECK_ARG(static_cast<bool>(ss >> id >> a >> b >> c), node.where(), ": expected '<id> <x> <y> <z>'");
    if (k == 0) first = id;
    MSM_CHECK_ARG(id == first + k, node.where(), ": point ids must be consecutive, expected ", first + k, ", got ", id);
    x.col(k) << a, b, c;
  }
  MSM_CHECK_ARG(first == 0 || first == 1, node.path, ": point numbering must start at 0 or 1, got ", first);
  if (first_id) *first_id = first;
  return x;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

Eigen::Matrix3Xd read_points(const std::string& path) {
  if (ends_with(path, ".node")) return read_node_file(path, nullptr);
  LineReader in(path);
  std::istringstream ss;
  std::vector<Eigen::Vector3d> points;
  while (in.next(ss)) {
    std::string line = ss.str();
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t') ch = ' ';
    std::istringstream row(line);
    Eigen::Vector3d p;
    std::string rest;
    MSM_CHECK_ARG(static_cast<bool>(row >> p[0] >> p[1] >> p[2]) && !(row >> rest), in.where(),
                  ": expected three numbers 'x y z' (m), got '", ss.str(), "'");
    MSM_CHECK_ARG(p.allFinite(), in.where(), ": a non-finite coordinate");
    points.push_back(p);
  }
  MSM_CHECK_ARG(!points.empty(), path, ": no point in the file");
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(points.size()));
  for (size_t k = 0; k < points.size(); ++k) x.col(static_cast<Eigen::Index>(k)) = points[k];
  return x;
}

void write_points(const Eigen::Ref<const Eigen::Matrix3Xd>& points, const std::string& path) {
  MSM_CHECK_ARG(points.allFinite(), "write_points: a non-finite coordinate (", path, ")");
  std::ofstream out(path);
  MSM_CHECK_ARG(out.good(), "write_points: cannot write '", path, "'");
  out.precision(17);
  out << "# " << points.cols() << " points, x y z (m)\n";
  for (Eigen::Index k = 0; k < points.cols(); ++k)
    out << points(0, k) << ' ' << points(1, k) << ' ' << points(2, k) << '\n';
  MSM_CHECK_ARG(out.good(), "write_points: writing '", path, "' failed");
}

Mesh read_tetgen(const std::string& stem) {
  int first = 0;
  const Eigen::Matrix3Xd x = read_node_file(stem + ".node", &first);
  const int n = static_cast<int>(x.cols());
  const std::string node_path = stem + ".node";
  std::istringstream ss;
  LineReader ele(stem + ".ele");
  MSM_CHECK_ARG(ele.next(ss), ele.path, ": empty file");
  int nt = 0, nc = 0;
  MSM_CHECK_ARG(static_cast<bool>(ss >> nt >> nc) && nt > 0 && (nc == 4 || nc == 10), ele.where(),
                ": expected header '<#tetrahedra> 4 ...', got '", ss.str(), "'");
  Eigen::Matrix4Xi t(4, nt);
  for (int k = 0; k < nt; ++k) {
    MSM_CHECK_ARG(ele.next(ss), ele.path, ": expected ", nt, " tetrahedra, file ends after ", k);
    int id;
    Eigen::Vector4i c;
    MSM_CHECK_ARG(static_cast<bool>(ss >> id >> c[0] >> c[1] >> c[2] >> c[3]), ele.where(),
                  ": expected '<id> <n1> <n2> <n3> <n4>'");
    c.array() -= first;
    for (int r = 0; r < 4; ++r)
      MSM_CHECK_ARG(c[r] >= 0 && c[r] < n, ele.where(), ": tetrahedron ", k, " refers to point ", c[r] + first,
                    ", not in ", node_path);
    t.col(k) = c;
  }
  return mesh_from_tetrahedra(x, t);
}

void write_tetgen(const Mesh& mesh, const std::string& stem) {
  MSM_CHECK_ARG(mesh.tetrahedra.cols() > 0, "write_tetgen: the mesh has no tetrahedra");
  std::ofstream node(stem + ".node"), ele(stem + ".ele");
  MSM_CHECK_ARG(node.good() && ele.good(), "write_tetgen: cannot write '", stem, ".node/.ele'");
  node.precision(17);
  node << mesh.num_nodes() << " 3 0 0\n";
  for (int i = 0; i < mesh.num_nodes(); ++i)
    node << i << ' ' << mesh.nodes(0, i) << ' ' << mesh.nodes(1, i) << ' ' << mesh.nodes(2, i) << '\n';
  ele << mesh.tetrahedra.cols() << " 4 0\n";
  for (Eigen::Index t = 0; t < mesh.tetrahedra.cols(); ++t)
    ele << t << ' ' << mesh.tetrahedra(0, t) << ' ' << mesh.tetrahedra(1, t) << ' ' << mesh.tetrahedra(2, t) << ' '
        << mesh.tetrahedra(3, t) << '\n';
}

}  // namespace msm
