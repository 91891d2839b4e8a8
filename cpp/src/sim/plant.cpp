#include "msm/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "msm/core/check.hpp"
#include "msm/jacobian/deformation_jacobian.hpp"

namespace msm {

namespace {
constexpr double kTwoPi = 6.283185307179586;
std::vector<int> concat_nodes(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
/// The nodes all tools hold, in tool order (and, if `owner`, the tool of each). Two tools
/// holding one node is an error that names them.
std::vector<int> flatten(const std::vector<std::vector<int>>& tools, std::vector<int>* owner) {
  std::vector<int> all;
  std::map<int, int> holder;
  for (size_t l = 0; l < tools.size(); ++l) {
    MSM_CHECK_ARG(!tools[l].empty(), "plant: tool ", l, " holds no node");
    for (int n : tools[l]) {
      const auto [it, fresh] = holder.emplace(n, static_cast<int>(l));
      MSM_CHECK_ARG(fresh, "plant: tools ", it->second, " and ", l, " both hold node ", n,
                    ": reduce tools.grasp_radius or move the tools apart");
      all.push_back(n);
      if (owner) owner->push_back(static_cast<int>(l));
    }
  }
  return all;
}
}  // namespace

std::vector<int> grasped_nodes(const Mesh& mesh, const Eigen::Vector3d& point, double radius) {
  MSM_CHECK_ARG(radius >= 0, "tools.grasp_radius must be >= 0 m, got ", radius);
  const int nearest = nearest_node(mesh, point);
  std::vector<int> nodes{nearest};
  for (int n = 0; n < mesh.num_nodes(); ++n)
    if (n != nearest && (mesh.nodes.col(n) - point).norm() <= radius) nodes.push_back(n);
  return nodes;
}

PlantNodes::PlantNodes(const Mesh& mesh, std::vector<std::vector<int>> tools_in, std::vector<int> features_in,
                       const std::vector<Perturbation>& perturbations_in)
    : tools(std::move(tools_in)), features(std::move(features_in)), perturbations(perturbations_in) {
  held = flatten(tools, &held_by);
  MSM_CHECK_ARG(!features.empty(), "plant: no feature points");
  for (int h : held) MSM_CHECK_ARG(h >= 0 && h < mesh.num_nodes(), "plant: tool node ", h, " out of range");
  for (size_t q = 0; q < features.size(); ++q) {
    MSM_CHECK_ARG(features[q] >= 0 && features[q] < mesh.num_nodes(), "plant: feature ", q, " node out of range");
    for (int h : held)
      MSM_CHECK_ARG(features[q] != h, "plant: feature ", q, " (node ", h,
                    ") is held by a tool: reduce "
                    "tools.grasp_radius or move the points apart");
  }
  for (const Perturbation& p : perturbations) {
    MSM_CHECK_ARG(p.period > 0, "perturbation period must be > 0 s, got ", p.period);
    MSM_CHECK_ARG(p.start >= 0 && p.start < p.until, "perturbation start must be in [0, until = ", p.until, ") s, got ",
                  p.start);
    const int n = nearest_node(mesh, p.point);
    for (int t : held) MSM_CHECK_ARG(n != t, "perturbation point (", p.point.transpose(), ") maps to tool node ", t);
    perturbers.push_back(n);
    perturbed_from = std::min(perturbed_from, p.start);
    perturbed_until = std::max(perturbed_until, p.until);
  }
}

Eigen::Matrix3Xd PlantNodes::node_velocities(const Eigen::Matrix3Xd& u) const {
  Eigen::Matrix3Xd un(3, held.size());
  for (size_t k = 0; k < held.size(); ++k) un.col(k) = u.col(held_by[k]);
  return un;
}

Eigen::Matrix3Xd PlantNodes::per_tool(const Eigen::Matrix3Xd& per_node) const {
  Eigen::Matrix3Xd sum = Eigen::Matrix3Xd::Zero(3, num_tools());
  for (size_t k = 0; k < held.size(); ++k) sum.col(held_by[k]) += per_node.col(k);
  return sum;
}

Eigen::Matrix3Xd PlantNodes::gather_features(const Eigen::Matrix3Xd& x) const {
  Eigen::Matrix3Xd f(3, features.size());
  for (size_t q = 0; q < features.size(); ++q) f.col(q) = x.col(features[q]);
  return f;
}

Eigen::Vector3d PlantNodes::perturbation_velocity(size_t p, double t, double dt) const {
  const Perturbation& pp = perturbations[p];
  if (t >= pp.until || t + dt <= pp.start) return Eigen::Vector3d::Zero();
  const double w = kTwoPi / pp.period;
  const double t0 = std::max(t, pp.start) - pp.start, t1 = std::min(t + dt, pp.until) - pp.start;
  return pp.amplitude * (std::sin(w * t1) - std::sin(w * t0)) / dt;
}

int whole_steps(double duration, double dt) {
  const double n = duration / dt;
  const long steps = std::lround(n);
  MSM_CHECK_ARG(steps >= 1 && std::abs(n - steps) < 1e-6, "plant: the period ", duration,
                " s is not a whole number of plant steps of ", dt, " s");
  return static_cast<int>(steps);
}

SimulatedPlant::SimulatedPlant(const Mesh& mesh, const ModelParams& params, std::vector<std::vector<int>> tools,
                               std::vector<int> features, const std::vector<Perturbation>& perturbations,
                               std::vector<int> fixed)
    : layout_(mesh, std::move(tools), std::move(features), perturbations),
      free_(std::make_shared<Model>(mesh, params, layout_.held, fixed)),
      data_(*free_) {
  driven_ = layout_.perturbers.empty()
                ? free_
                : std::make_shared<Model>(mesh, params, concat_nodes(layout_.held, layout_.perturbers), fixed);
  u_all_ = Eigen::Matrix3Xd::Zero(3, driven_->num_manipulated());
}

void SimulatedPlant::reset() { data_.reset(*free_); }

Eigen::Matrix3Xd SimulatedPlant::features() const { return layout_.gather_features(data_.x); }

Eigen::Matrix3Xd SimulatedPlant::step(const Eigen::Matrix3Xd& u, double duration) {
  MSM_CHECK_SIZE("plant u", u.rows(), u.cols(), 3, num_tools());
  const int steps = whole_steps(duration, free_->dt());
  const double dt = free_->dt();
  const Eigen::Matrix3Xd un = layout_.node_velocities(u);
  const int H = static_cast<int>(layout_.held.size());
  for (int k = 0; k < steps; ++k) {
    const double t = data_.time;
    if (!layout_.perturbers.empty() && t + dt > layout_.perturbed_from && t < layout_.perturbed_until) {
      u_all_.leftCols(H) = un;
      for (size_t p = 0; p < layout_.perturbers.size(); ++p)
        u_all_.col(H + p) = layout_.perturbation_velocity(p, t, dt);
      msm::step(*driven_, data_, u_all_);
    } else {
      msm::step(*free_, data_, un);
    }
  }
  return features();
}

PlantMetrics SimulatedPlant::metrics() const {
  PlantMetrics m;
  m.reaction_forces = layout_.per_tool(reaction_forces(*free_, data_));
  m.max_stretch = max_stretch_ratio(*free_, data_.x);
  return m;
}

Eigen::MatrixXd SimulatedPlant::true_jacobian(double duration) {
  JacobianOptions o;
  o.rho = whole_steps(duration, free_->dt());
  const Eigen::MatrixXd A_nodes = jacobian_tangent(*free_, data_, layout_.features, o).A;  // per held node
  const int dim = free_->dim();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(A_nodes.rows(), dim * num_tools());
  for (size_t k = 0; k < layout_.held.size(); ++k)  // all nodes of a tool share its velocity
    A.middleCols(dim * layout_.held_by[k], dim) += A_nodes.middleCols(dim * k, dim);
  return A;
}

}  // namespace msm
