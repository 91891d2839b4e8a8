// The feature's points chosen from a mesh: a planar contour in order, a surface spread.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "msm/core/check.hpp"
#include "msm/features/shape.hpp"

namespace {
constexpr double kPi = 3.14159265358979323846;

/// More points asked than there are to choose from is bad input, not a silent cap.
void check_count(int count, size_t available, const char* where) {
  MSM_CHECK_ARG(count <= static_cast<int>(available), "features.count = ", count, " is above the ", available, " ",
                where, " nodes there are to choose from (the tools' grasped nodes, the stacked features.points and ",
                "the polar margin's left out): ask at most ", available, ", or 0 for all");
}
}  // namespace

namespace msm {

std::vector<int> contour_nodes(const Mesh& mesh, int count, const std::vector<int>& exclude) {
  MSM_CHECK_ARG(mesh.dim == 2 && mesh.contour.cols() >= 3,
                "features.select contour: the object is not planar (its mesh "
                "has no contour); use surface");
  MSM_CHECK_ARG(count >= 0, "features.count must be >= 0 (0: all), got ", count);
  std::map<int, std::vector<int>> next;
  for (Eigen::Index e = 0; e < mesh.contour.cols(); ++e) {
    next[mesh.contour(0, e)].push_back(mesh.contour(1, e));
    next[mesh.contour(1, e)].push_back(mesh.contour(0, e));
  }
  for (const auto& [n, nb] : next)
    MSM_CHECK_ARG(nb.size() == 2, "features.select contour: contour node ", n, " has ", nb.size(),
                  " contour neighbours (the contour is not one closed loop)");
  // Walk the loop from its first node, counter-clockwise about the centroid.
  const Eigen::Vector2d g = mesh.nodes.topRows<2>().rowwise().mean();
  std::vector<int> loop{next.begin()->first};
  const auto cross = [&](int a, int b) {
    const Eigen::Vector2d pa = mesh.nodes.col(a).head<2>() - g, pb = mesh.nodes.col(b).head<2>() - g;
    return pa.x() * pb.y() - pa.y() * pb.x();
  };
  int prev = loop[0];
  int cur = cross(loop[0], next[loop[0]][0]) > 0 ? next[loop[0]][0] : next[loop[0]][1];
  while (cur != loop[0]) {
    loop.push_back(cur);
    const std::vector<int>& nb = next[cur];
    const int nxt = nb[0] == prev ? nb[1] : nb[0];
    prev = cur;
    cur = nxt;
    MSM_CHECK_ARG(loop.size() <= next.size(), "features.select contour: the contour has more than one loop");
  }
  MSM_CHECK_ARG(loop.size() == next.size(), "features.select contour: the contour has more than one loop (",
                loop.size(), " of ", next.size(), " nodes on the first)");
  std::vector<int> kept;
  for (int n : loop)
    if (std::find(exclude.begin(), exclude.end(), n) == exclude.end()) kept.push_back(n);
  check_count(count, kept.size(), "contour");
  if (count == 0 || count == static_cast<int>(kept.size())) return kept;
  // count nodes evenly by arc length along the loop.
  std::vector<double> s(kept.size() + 1, 0.0);
  for (size_t i = 0; i < kept.size(); ++i)
    s[i + 1] = s[i] + (mesh.nodes.col(kept[(i + 1) % kept.size()]) - mesh.nodes.col(kept[i])).norm();
  std::vector<int> out;
  for (int j = 0; j < count; ++j) {
    const double at = s.back() * j / count;
    size_t best = 0;
    for (size_t i = 0; i < kept.size(); ++i)
      if (std::abs(s[i] - at) < std::abs(s[best] - at)) best = i;
    if (out.empty() || out.back() != kept[best]) out.push_back(kept[best]);
  }
  return out;
}

std::vector<int> surface_nodes(const Mesh& mesh, int count, const std::vector<int>& exclude, double polar_margin) {
  if (mesh.dim == 2) return contour_nodes(mesh, count, exclude);
  MSM_CHECK_ARG(mesh.dim == 3 && !mesh.surface_nodes.empty(), "features.select surface: the mesh has no surface nodes");
  MSM_CHECK_ARG(count >= 0, "features.count must be >= 0 (0: all), got ", count);
  MSM_CHECK_ARG(polar_margin >= 0 && polar_margin < 0.25 * kPi, "features.polar_margin must be in [0, 45) deg, got ",
                polar_margin * 180 / kPi, " deg");
  std::vector<int> kept;
  for (int n : mesh.surface_nodes)
    if (std::find(exclude.begin(), exclude.end(), n) == exclude.end()) kept.push_back(n);
  // Away from the polar axis (z) through the centroid of what is kept, until no node leaves.
  for (size_t before = 0; polar_margin > 0 && before != kept.size();) {
    before = kept.size();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int n : kept) g += mesh.nodes.col(n);
    g /= static_cast<double>(kept.size());
    const double sin_margin = std::sin(polar_margin);
    kept.erase(std::remove_if(kept.begin(), kept.end(),
                              [&](int n) {
                                const Eigen::Vector3d c = mesh.nodes.col(n) - g;
                                return c.head<2>().norm() < sin_margin * c.norm();
                              }),
               kept.end());
    MSM_CHECK_ARG(!kept.empty(), "features.polar_margin: no surface node is outside the margin");
  }
  check_count(count, kept.size(), "surface");
  if (count == 0 || count == static_cast<int>(kept.size())) return kept;
  // Farthest-point sampling from the first kept node: an even spread, deterministic.
  std::vector<double> d(kept.size(), std::numeric_limits<double>::infinity());
  std::vector<int> out;
  size_t pick = 0;
  for (int j = 0; j < count; ++j) {
    out.push_back(kept[pick]);
    size_t far = 0;
    for (size_t i = 0; i < kept.size(); ++i) {
      d[i] = std::min(d[i], (mesh.nodes.col(kept[i]) - mesh.nodes.col(kept[pick])).squaredNorm());
      if (d[i] > d[far]) far = i;
    }
    pick = far;
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace msm
