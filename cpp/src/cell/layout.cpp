// Where the config's points fall on the meshes: the meshes built, the tools', features' and
// fixed nodes found on each (with errors naming the key and the point), the surface features
// chosen, a desired shape read from a file.
#include <algorithm>
#include <cmath>

#include "build_steps.hpp"
#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"
#include "msm/features/shape.hpp"

namespace msm {
namespace detail {

Mesh make_mesh(const ObjectConfig& o, int nodes, const char* which) {
  if (o.shape == "mesh") {
    MSM_CHECK_ARG(o.mesh != nullptr, "object.shape is mesh but object.mesh is not set");
    return *o.mesh;
  }
  try {
    if (o.shape == "block") return make_block(o.size, nodes);
    if (o.shape == "disc") return make_disc(o.radius, nodes);
    if (o.shape == "chain") return make_chain(nodes, o.length);
    if (o.shape == "hemisphere") return make_hemisphere(o.radius, nodes);
    return read_tetgen(o.file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(which) + ".nodes / object: " + e.what());
  }
}

namespace {

/// The mesh's mean spring length at rest, m: how far a point may lie from every node.
double resolution(const Mesh& mesh) {
  double sum = 0;
  for (Eigen::Index s = 0; s < mesh.springs.cols(); ++s)
    sum += (mesh.nodes.col(mesh.springs(1, s)) - mesh.nodes.col(mesh.springs(0, s))).norm();
  return sum / static_cast<double>(std::max<Eigen::Index>(1, mesh.springs.cols()));
}

}  // namespace

/// The nearest node of each point; a point farther than the mesh's resolution from every
/// node is off the object: an error naming the key, the point and the distance.
std::vector<int> map_points(const Mesh& mesh, const Eigen::Matrix3Xd& points, const std::string& key,
                            const char* which) {
  std::vector<int> nodes;
  const double tol = key.empty() ? 0.0 : resolution(mesh);
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const int n = nearest_node(mesh, points.col(i));
    const double d = (mesh.nodes.col(n) - points.col(i)).norm();
    MSM_CHECK_ARG(key.empty() || d <= tol, key, "[", i, "] = (", points.col(i).transpose(),
                  ") is off the object: ", 1e3 * d, " mm from the nearest node of the ", which, " mesh (tolerance ",
                  1e3 * tol, " mm, its mean spring length)");
    nodes.push_back(n);
  }
  return nodes;
}

void check_distinct(const std::vector<int>& tools, const std::vector<int>& features, const char* mesh) {
  for (size_t a = 0; a < tools.size(); ++a) {
    for (size_t b = a + 1; b < tools.size(); ++b)
      MSM_CHECK_ARG(tools[a] != tools[b], "tools.points[", a, "] and [", b, "] map to the same ", mesh, " node ",
                    tools[a], ": move them apart or refine the mesh");
    for (size_t q = 0; q < features.size(); ++q)
      MSM_CHECK_ARG(tools[a] != features[q], "tools.points[", a, "] and features.points[", q, "] map to the same ",
                    mesh, " node ", tools[a]);
  }
}

/// target.mode file: the feature points' desired positions from `path`, either the Q points
/// in order or every node of the plant mesh (then read at the feature nodes).
Eigen::Matrix3Xd desired_shape(const std::string& path, const std::vector<int>& features, int plant_nodes) {
  Eigen::Matrix3Xd points;
  try {
    points = read_points(path);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("target.file: ") + e.what());
  }
  const Eigen::Index Q = static_cast<Eigen::Index>(features.size());
  MSM_CHECK_ARG(points.allFinite(), "target.file '", path, "': a non-finite coordinate");
  if (points.cols() == Q) return points;
  MSM_CHECK_ARG(points.cols() == plant_nodes, "target.file '", path, "': ", points.cols(),
                " points, but the features "
                "have ",
                Q, " (or give every node of the plant mesh, ", plant_nodes, ")");
  Eigen::Matrix3Xd target(3, Q);
  for (Eigen::Index q = 0; q < Q; ++q) target.col(q) = points.col(features[static_cast<size_t>(q)]);
  return target;
}

CellConfig with_surface_features(const CellConfig& c) {
  MSM_CHECK_ARG(c.target.mode == "teach" || c.target.mode == "file",
                "target.mode: teach or file is needed with "
                "features.select: surface (the points are chosen here), got ",
                c.target.mode);
  const Mesh mesh = make_mesh(c.object, c.plant.nodes, "plant");
  std::vector<int> exclude;
  for (Eigen::Index l = 0; l < c.tools.points.cols(); ++l)
    for (int n : grasped_nodes(mesh, c.tools.points.col(l), c.tools.grasp_radius)) exclude.push_back(n);
  // A mixed type with points: features.points first, then the surface but those nodes.
  const std::vector<std::string> parts = feature_parts(c.features.type);
  const bool stacked = parts.size() > 1 && parts.front() == "points";
  Eigen::Matrix3Xd points(3, 0);
  if (stacked) {
    MSM_CHECK_ARG(c.features.points.cols() >= 1, "features.points: features.type ", c.features.type,
                  " stacks feature points before the descriptor of the surface; none given");
    points = c.features.points;
    for (int n : map_points(mesh, points, "features.points", "plant")) exclude.push_back(n);
  }
  const double polar_margin = c.features.polar_margin * 3.14159265358979323846 / 180;
  const std::vector<int> nodes = surface_nodes(mesh, c.features.count, exclude, polar_margin);
  CellConfig resolved = c;
  resolved.features.select = "points";
  resolved.features.stacked_points = stacked ? static_cast<int>(points.cols()) : -1;
  resolved.features.points.resize(3, points.cols() + static_cast<Eigen::Index>(nodes.size()));
  resolved.features.points.leftCols(points.cols()) = points;
  for (size_t q = 0; q < nodes.size(); ++q)
    resolved.features.points.col(points.cols() + static_cast<Eigen::Index>(q)) = mesh.nodes.col(nodes[q]);
  return resolved;
}

namespace {

/// Fixed nodes: inside any of `boxes` (each must hold a node of the mesh), or nearest to one
/// of `points`.
std::vector<int> fixed_nodes(const Mesh& mesh, const std::vector<std::pair<std::string, Eigen::Matrix3Xd>>& boxes,
                             const Eigen::Matrix3Xd& points, const char* which) {
  std::vector<unsigned char> is_fixed(static_cast<size_t>(mesh.num_nodes()), 0);
  for (const auto& [key, box] : boxes) {
    int count = 0;
    for (int n = 0; n < mesh.num_nodes(); ++n)
      if ((mesh.nodes.col(n).array() >= box.col(0).array()).all() &&
          (mesh.nodes.col(n).array() <= box.col(1).array()).all()) {
        is_fixed[n] = 1;
        ++count;
      }
    MSM_CHECK_ARG(count > 0, key, ": contains no node of the ", which, " mesh");
  }
  for (int n : map_points(mesh, points, "fixed.points", which)) is_fixed[n] = 1;
  std::vector<int> nodes;
  for (int n = 0; n < mesh.num_nodes(); ++n)
    if (is_fixed[n]) nodes.push_back(n);
  return nodes;
}

}  // namespace

void lay_out(Cell& cell, const CellConfig& c) {
  cell.plant_mesh = make_mesh(c.object, c.plant.nodes, "plant");
  if (c.model.file.empty()) {
    cell.model_mesh = make_mesh(c.object, c.model.nodes, "model");
  } else {
    try {
      cell.model_mesh = read_tetgen(c.model.file);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("model.file: ") + e.what());
    }
  }
  cell.plant_features = map_points(cell.plant_mesh, c.features.points, "features.points", "plant");
  const std::vector<int>& f = cell.plant_features;  // on the object, not in a model coarser than it
  for (size_t q = 0; q < f.size(); ++q)
    for (size_t r = q + 1; r < f.size(); ++r)
      MSM_CHECK_ARG(f[q] != f[r], "features.points[", q, "] and [", r, "] are the same plant node ", f[q],
                    ": one point, two targets; move them apart or refine plant.nodes");
  cell.model_tools = map_points(cell.model_mesh, c.tools.points, "tools.points", "model");
  cell.model_features = map_points(cell.model_mesh, c.features.points, "features.points", "model");
  check_distinct(map_points(cell.plant_mesh, c.tools.points, "tools.points", "plant"), cell.plant_features, "plant");
  for (const Perturbation& p : c.perturbations) map_points(cell.plant_mesh, p.point, "perturbations.point", "plant");
  check_distinct(cell.model_tools, cell.model_features, "model");
  for (Eigen::Index l = 0; l < c.tools.points.cols(); ++l)
    cell.plant_tools.push_back(grasped_nodes(cell.plant_mesh, c.tools.points.col(l), c.tools.grasp_radius));
  std::vector<std::pair<std::string, Eigen::Matrix3Xd>> boxes;
  if (c.fixed.box.cols() == 2) boxes.emplace_back("fixed.box", c.fixed.box);
  for (size_t i = 0; i < c.fixed.boxes.size(); ++i)
    boxes.emplace_back("fixed.boxes[" + std::to_string(i) + "]", c.fixed.boxes[i]);
  cell.plant_fixed = fixed_nodes(cell.plant_mesh, boxes, c.fixed.points, "plant");
  cell.model_fixed = fixed_nodes(cell.model_mesh, boxes, c.fixed.points, "model");
  // A tool's node cannot also be held still: named by the fixed keys, not by the model's check.
  const auto not_fixed = [](const std::vector<int>& fixed, const std::vector<int>& grasp, size_t l, const char* mesh) {
    for (int n : grasp)
      MSM_CHECK_ARG(std::find(fixed.begin(), fixed.end(), n) == fixed.end(), "fixed (box, boxes, points) holds ", mesh,
                    " node ", n, ", which tools.points[", l, "] grasps: a tool's node cannot be fixed");
  };
  for (size_t l = 0; l < cell.plant_tools.size(); ++l) {
    not_fixed(cell.plant_fixed, cell.plant_tools[l], l, "plant");
    not_fixed(cell.model_fixed, {cell.model_tools[l]}, l, "model");
  }
}

}  // namespace detail
}  // namespace msm
