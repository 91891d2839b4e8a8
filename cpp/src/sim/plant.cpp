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

SimulatedPlant::SimulatedPlant(const Mesh& mesh, const ModelParams& params, std::vector<std::vector<int>> tools,
                               std::vector<int> features, const std::vector<Perturbation>& perturbations,
                               std::vector<int> fixed)
    : tools_(std::move(tools)), held_(flatten(tools_, nullptr)), features_(std::move(features)),
      perturbations_(perturbations), free_(std::make_shared<Model>(mesh, params, held_, fixed)), data_(*free_) {
  flatten(tools_, &held_by_);
  MSM_CHECK_ARG(!features_.empty(), "plant: no feature points");
  for (size_t q = 0; q < features_.size(); ++q)
    for (int h : held_)
      MSM_CHECK_ARG(features_[q] != h, "plant: feature ", q, " (node ", h, ") is held by a tool: reduce "
                    "tools.grasp_radius or move the points apart");
  for (size_t q = 0; q < features_.size(); ++q)
    MSM_CHECK_ARG(features_[q] >= 0 && features_[q] < mesh.num_nodes(), "plant: feature ", q, " node out of range");
  for (const Perturbation& p : perturbations_) {
    MSM_CHECK_ARG(p.period > 0, "perturbation period must be > 0 s, got ", p.period);
    const int n = nearest_node(mesh, p.point);
    for (int t : held_) MSM_CHECK_ARG(n != t, "perturbation point (", p.point.transpose(), ") maps to tool node ", t);
    perturbers_.push_back(n);
    perturbed_until_ = std::max(perturbed_until_, p.until);
  }
  driven_ = perturbers_.empty() ? free_
                                : std::make_shared<Model>(mesh, params, concat_nodes(held_, perturbers_), fixed);
  u_all_ = Eigen::Matrix3Xd::Zero(3, driven_->num_manipulated());
}

void SimulatedPlant::reset() { data_.reset(*free_); }

Eigen::Matrix3Xd SimulatedPlant::features() const {
  Eigen::Matrix3Xd f(3, features_.size());
  for (size_t q = 0; q < features_.size(); ++q) f.col(q) = data_.x.col(features_[q]);
  return f;
}

int SimulatedPlant::steps_for(double duration) const {
  const double n = duration / free_->dt();
  const long steps = std::lround(n);
  MSM_CHECK_ARG(steps >= 1 && std::abs(n - steps) < 1e-6, "plant: the period ", duration,
                " s is not a whole number of plant steps of ", free_->dt(), " s");
  return static_cast<int>(steps);
}

Eigen::Matrix3Xd SimulatedPlant::step(const Eigen::Matrix3Xd& u, double duration) {
  MSM_CHECK_SIZE("plant u", u.rows(), u.cols(), 3, num_tools());
  const int steps = steps_for(duration);
  const double dt = free_->dt();
  const Eigen::Matrix3Xd un = node_velocities(u);
  const int H = static_cast<int>(held_.size());
  for (int k = 0; k < steps; ++k) {
    const double t = data_.time;
    const bool active = !perturbers_.empty() && t < perturbed_until_;
    if (active) {
      u_all_.leftCols(H) = un;
      for (size_t p = 0; p < perturbers_.size(); ++p) {
        const Perturbation& pp = perturbations_[p];
        // velocity making the position follow amplitude * sin(2 pi t / T) exactly at step ends
        const double w = kTwoPi / pp.period;
        u_all_.col(H + p) = pp.amplitude * (std::sin(w * (t + dt)) - std::sin(w * t)) / dt;
        if (t >= pp.until) u_all_.col(H + p).setZero();
      }
      msm::step(*driven_, data_, u_all_);
    } else {
      msm::step(*free_, data_, un);
    }
  }
  return features();
}

Eigen::Matrix3Xd SimulatedPlant::node_velocities(const Eigen::Matrix3Xd& u) const {
  Eigen::Matrix3Xd un(3, held_.size());
  for (size_t k = 0; k < held_.size(); ++k) un.col(k) = u.col(held_by_[k]);
  return un;
}

PlantMetrics SimulatedPlant::metrics() const {
  PlantMetrics m;
  const Eigen::Matrix3Xd per_node = reaction_forces(*free_, data_);
  m.reaction_forces = Eigen::Matrix3Xd::Zero(3, num_tools());
  for (size_t k = 0; k < held_.size(); ++k) m.reaction_forces.col(held_by_[k]) += per_node.col(k);
  m.max_stretch = max_stretch_ratio(*free_, data_.x);
  return m;
}

Eigen::MatrixXd SimulatedPlant::true_jacobian(double duration) {
  JacobianOptions o;
  o.rho = steps_for(duration);
  const Eigen::MatrixXd A_nodes = jacobian_tangent(*free_, data_, features_, o).A;  // per held node
  const int dim = free_->dim();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(A_nodes.rows(), dim * num_tools());
  for (size_t k = 0; k < held_.size(); ++k)  // all nodes of a tool share its velocity
    A.middleCols(dim * held_by_[k], dim) += A_nodes.middleCols(dim * k, dim);
  return A;
}

}  // namespace msm
