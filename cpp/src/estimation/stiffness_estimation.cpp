#include "msm/estimation/stiffness_estimation.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "msm/core/check.hpp"

namespace msm {

namespace {

double mean_mass(const ModelParams& p) { return p.masses.size() > 0 ? p.masses.mean() : p.mass; }

/// `p` with stiffness k (and D by (4.4) when `rule`).
ModelParams with_stiffness(ModelParams p, const Eigen::Vector3d& k, bool rule) {
  p.stiffness = k;
  if (rule) p.damping = critical_damping(mean_mass(p), k.maxCoeff());
  return p;
}

}  // namespace

DeformationRecord record_deformation(const Model& plant, const std::vector<Eigen::Matrix3Xd>& commands) {
  MSM_CHECK_ARG(!commands.empty(), "record_deformation: no command");
  DeformationRecord r;
  r.dt = plant.dt();
  r.tools = plant.manipulated();
  r.fixed = plant.fixed();
  Data d(plant);
  r.positions.push_back(d.x);
  for (const Eigen::Matrix3Xd& u : commands) {
    // What a force sensor reads: the force that moves each tool's node, a mass of the object,
    // as the tool does over the step ((3.3) solved for the external force).
    const Eigen::Matrix3Xd reaction = reaction_forces(plant, d), x = d.x, x_prev = d.x_prev;  // springs and dampers
    step(plant, d, u);
    Eigen::Matrix3Xd tf(3, r.tools.size());
    for (size_t l = 0; l < r.tools.size(); ++l) {
      const int n = r.tools[l];
      tf.col(l) = (d.x.col(n) - x.col(n) - plant.velocity_factor()[n] * (x.col(n) - x_prev.col(n))) / plant.h2m()[n] -
                  reaction.col(Eigen::Index(l)) - plant.mass()[n] * plant.params().gravity;
    }
    r.tool_forces.push_back(tf);
    r.positions.push_back(d.x);
  }
  return r;
}

DeformationRecord observe_on(const DeformationRecord& plant_record, const Mesh& plant_mesh, const Mesh& model_mesh) {
  MSM_CHECK_ARG(!plant_record.positions.empty(), "observe_on: an empty record");
  for (size_t t = 0; t < plant_record.positions.size(); ++t)
    MSM_CHECK_ARG(plant_record.positions[t].cols() == plant_mesh.num_nodes(), "observe_on: record ", t, " has ",
                  plant_record.positions[t].cols(), " points, the plant mesh ", plant_mesh.num_nodes(), " nodes");
  for (size_t t = 0; t < plant_record.tool_forces.size(); ++t)
    MSM_CHECK_ARG(plant_record.tool_forces[t].cols() == static_cast<Eigen::Index>(plant_record.tools.size()),
                  "observe_on: the tool forces of step ", t, " are not 3 x ", plant_record.tools.size());
  const int N = model_mesh.num_nodes();
  std::vector<int> seen(static_cast<size_t>(N));
  for (int n = 0; n < N; ++n) seen[size_t(n)] = nearest_node(plant_mesh, model_mesh.nodes.col(n));
  DeformationRecord r;
  r.dt = plant_record.dt;
  // Plant tool nodes (a tool may hold several) go to their nearest model nodes; the forces
  // of those that share one are summed.
  std::vector<int> column;
  for (int plant_tool : plant_record.tools) {
    const int n = nearest_node(model_mesh, plant_mesh.nodes.col(plant_tool));
    const auto it = std::find(r.tools.begin(), r.tools.end(), n);
    column.push_back(static_cast<int>(it - r.tools.begin()));
    if (it == r.tools.end()) r.tools.push_back(n);
  }
  for (const Eigen::Matrix3Xd& f : plant_record.tool_forces) {
    Eigen::Matrix3Xd g = Eigen::Matrix3Xd::Zero(3, Eigen::Index(r.tools.size()));
    for (size_t l = 0; l < column.size(); ++l) g.col(column[l]) += f.col(Eigen::Index(l));
    r.tool_forces.push_back(g);
  }
  for (int n = 0; n < N; ++n)
    if (std::find(plant_record.fixed.begin(), plant_record.fixed.end(), seen[size_t(n)]) != plant_record.fixed.end() &&
        std::find(r.tools.begin(), r.tools.end(), n) == r.tools.end())
      r.fixed.push_back(n);
  // Each model node moves as its plant node does (at rest the model lies on the object, as
  // the model built from the object's cloud does).
  const Eigen::Matrix3Xd& rest = plant_record.positions[0];
  for (const Eigen::Matrix3Xd& x : plant_record.positions) {
    Eigen::Matrix3Xd y = model_mesh.nodes;
    for (int n = 0; n < N; ++n) y.col(n) += x.col(seen[size_t(n)]) - rest.col(seen[size_t(n)]);
    r.positions.push_back(std::move(y));
  }
  return r;
}

std::vector<Eigen::Matrix3Xd> ramp_commands(const Eigen::Matrix3Xd& displacement, int steps, double dt) {
  MSM_CHECK_ARG(steps >= 1 && dt > 0, "ramp_commands: steps must be >= 1 and dt > 0 s");
  MSM_CHECK_ARG(displacement.allFinite(), "ramp_commands: a non-finite displacement");
  return std::vector<Eigen::Matrix3Xd>(static_cast<size_t>(steps), displacement / (steps * dt));
}

void check_estimation_options(const StiffnessEstimationOptions& o) {
  MSM_CHECK_ARG(o.method == "vision" || o.method == "force", "estimate: method must be vision or force, got '",
                o.method, "'");
  MSM_CHECK_ARG(o.distribution >= 1, "estimate: distribution (y_n) must be >= 1, got ", o.distribution);
  MSM_CHECK_ARG(o.learning_rate > 0 && o.learning_rate <= 1, "estimate: learning_rate must be in (0, 1], got ",
                o.learning_rate);
  MSM_CHECK_ARG(o.updates_per_step >= 1, "estimate: updates_per_step must be >= 1, got ", o.updates_per_step);
  MSM_CHECK_ARG(o.min_stiffness > 0, "estimate: min_stiffness must be > 0 N/m, got ", o.min_stiffness);
}

std::vector<int> free_surface_nodes(const Mesh& mesh, int distribution, const std::vector<int>& exclude) {
  MSM_CHECK_ARG(distribution >= 1, "estimate: distribution (y_n) must be >= 1, got ", distribution);
  std::vector<int> free;
  int k = 0;
  for (int n : mesh.surface_nodes) {
    if (std::find(exclude.begin(), exclude.end(), n) != exclude.end()) continue;
    if (k++ % (distribution + 1) == distribution) free.push_back(n);
  }
  return free;
}

double one_step_error(const Model& model, const Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u,
                      const std::vector<int>& points, const Eigen::Matrix3Xd& target, Eigen::Vector3d* gradient,
                      Eigen::Vector3d* curvature) {
  model.check(data, "one_step_error");
  MSM_CHECK_ARG(model.params().spring_stiffness.size() == 0, "one_step_error: the model must be homogeneous (one K)");
  MSM_CHECK_SIZE("one_step_error: target", target.rows(), target.cols(), 3, model.num_nodes());
  MSM_CHECK_ARG(!points.empty(), "one_step_error: no point to compare");
  Data next = data;
  step(model, next, u);
  // x_bar is linear in each k_a: d x_bar_a / d k_a = dt^2 / m (f_s / k)_a at the current state.
  const Eigen::Matrix3Xd f = spring_forces(model, data.x);
  const Eigen::Vector3d k = model.params().stiffness;
  double E = 0;
  Eigen::Vector3d g = Eigen::Vector3d::Zero(), H = Eigen::Vector3d::Zero();
  for (int i : points) {
    MSM_CHECK_ARG(i >= 0 && i < model.num_nodes() && model.kind()[static_cast<size_t>(i)] == NodeKind::kFree,
                  "one_step_error: compared node ", i, " is not a free node of the model");
    const Eigen::Vector3d r = next.x.col(i) - target.col(i);
    const Eigen::Vector3d s = model.h2m()[i] * f.col(i).cwiseQuotient(k);
    E += r.squaredNorm();
    g += r.cwiseProduct(s);
    H += s.cwiseProduct(s);
  }
  const double w = static_cast<double>(points.size());
  if (gradient) *gradient = g / w;
  if (curvature) *curvature = H / w;
  return E / (2 * w);
}

namespace {

/// The record must hold T + 1 finite shapes of the mesh's N nodes (and, for method force, T
/// finite tool forces); the start must be homogeneous and positive.
void check_record(const DeformationRecord& record, int N, bool force, const ModelParams& start) {
  MSM_CHECK_ARG(record.dt > 0, "estimate: the record's dt must be > 0 s, got ", record.dt);
  MSM_CHECK_ARG(record.positions.size() >= 2, "estimate: the record has ", record.positions.size(),
                " entries, at least 2 are needed");
  const size_t T = record.positions.size() - 1;
  for (size_t t = 0; t <= T; ++t) {
    MSM_CHECK_ARG(record.positions[t].rows() == 3 && record.positions[t].cols() == N, "estimate: record ", t, " has ",
                  record.positions[t].cols(), " points, the mesh ", N, " nodes");
    MSM_CHECK_ARG(record.positions[t].allFinite(), "estimate: record ", t, " holds a non-finite position");
  }
  if (force) {
    MSM_CHECK_ARG(record.tool_forces.size() == T, "estimate: method force needs one tool force per step (", T,
                  "), the record has ", record.tool_forces.size());
    for (size_t t = 0; t < T; ++t)
      MSM_CHECK_ARG(record.tool_forces[t].cols() == static_cast<Eigen::Index>(record.tools.size()) &&
                        record.tool_forces[t].allFinite(),
                    "estimate: the tool forces of step ", t, " are not 3 x ", record.tools.size(), " finite values");
  }
  MSM_CHECK_ARG(start.spring_stiffness.size() == 0, "estimate: the model must be homogeneous (one K for every spring)");
  MSM_CHECK_ARG((start.stiffness.array() > 0).all(), "estimate: the initial stiffness must be > 0 N/m");
}

/// The compared (free) surface nodes and those the model holds to the record (manipulated:
/// the tools and, for method shape, the surface nodes outside the compared distribution).
void compared_nodes(const Mesh& mesh, const DeformationRecord& record, const StiffnessEstimationOptions& o, bool force,
                    std::vector<int>& free, std::vector<int>& manipulated) {
  std::vector<int> exclude = record.tools;
  exclude.insert(exclude.end(), record.fixed.begin(), record.fixed.end());
  if (force) {
    for (int n : mesh.surface_nodes)
      if (std::find(exclude.begin(), exclude.end(), n) == exclude.end()) free.push_back(n);
  } else {
    free = free_surface_nodes(mesh, o.distribution, exclude);
    for (int n : mesh.surface_nodes)
      if (std::find(exclude.begin(), exclude.end(), n) == exclude.end() &&
          !std::binary_search(free.begin(), free.end(), n))
        manipulated.push_back(n);
    manipulated.insert(manipulated.end(), record.tools.begin(), record.tools.end());
  }
  MSM_CHECK_ARG(!free.empty(), "estimate: no free surface node to compare (distribution ", o.distribution, ")");
}

/// The largest isotropic K the scheme steps stably at params.dt: dt^2 lambda_max grows as K,
/// so one analysis brackets it; a short bisection (D follows K by (4.4)) settles it. 0.95 of it.
double stable_stiffness_cap(const Mesh& mesh, const ModelParams& params, const StiffnessEstimationOptions& o) {
  auto stable = [&](double k) {
    return analyse_stability(mesh, with_stiffness(params, Eigen::Vector3d::Constant(k), o.damping_rule)).stable;
  };
  const StabilityReport at1 = analyse_stability(mesh, with_stiffness(params, Eigen::Vector3d::Ones(), o.damping_rule));
  const double guess = at1.h > 0 ? at1.h_limit / at1.h : 1e9;
  double lo = std::max(o.min_stiffness, 0.25 * guess), hi = 1.5 * guess;
  MSM_CHECK_ARG(stable(o.min_stiffness), "estimate: even K = ", o.min_stiffness, " N/m is unstable at dt = ", params.dt,
                " s");
  if (!stable(lo)) lo = o.min_stiffness;
  while (stable(hi) && hi < 1e9) hi *= 2;
  for (int it = 0; it < 10; ++it) {
    const double mid = std::sqrt(lo * hi);
    (stable(mid) ? lo : hi) = mid;
  }
  return 0.95 * lo;
}

}  // namespace

StiffnessEstimate estimate_stiffness(const Mesh& mesh, const ModelParams& start, const DeformationRecord& record,
                                     const StiffnessEstimationOptions& o) {
  check_estimation_options(o);
  const bool force = o.method == "force";
  const int N = mesh.num_nodes();
  check_record(record, N, force, start);
  const size_t T = record.positions.size() - 1;
  std::vector<int> free, manipulated;
  compared_nodes(mesh, record, o, force, free, manipulated);
  ModelParams params = start;
  params.dt = record.dt;
  const double k_cap = stable_stiffness_cap(mesh, params, o);
  Eigen::Vector3d k = start.stiffness.cwiseMax(o.min_stiffness).cwiseMin(k_cap);

  StiffnessEstimate est;
  est.max_stable_stiffness = k_cap;
  est.free_points = static_cast<int>(free.size());
  est.held_points = static_cast<int>(manipulated.size() - (force ? 0 : record.tools.size()));
  // One model with K = 1 and the start's D; a step with K and D is that model's step under
  // the external force (K - 1) f_s(K = 1) - (D - D_0) v (+ the tools' forces), which is exact
  // for (3.3) and spares a model (and its stability analysis) per update.
  const double mass = mean_mass(params);
  ModelParams unit = with_stiffness(params, Eigen::Vector3d::Ones(), false);
  if (o.damping_rule) unit.damping = critical_damping(mass, k.maxCoeff());  // stable: k is within k_cap
  const Model model(mesh, unit, manipulated, record.fixed);
  const double D0 = unit.damping;
  Data d(model);
  Eigen::Matrix3Xd x = record.positions[0], x_prev = record.positions[0];
  Eigen::Matrix3Xd tools_f = Eigen::Matrix3Xd::Zero(3, N);
  Eigen::Matrix3Xd u(3, manipulated.size());
  auto load = [&](const Eigen::Vector3d& kk, const Eigen::Matrix3Xd& g) {
    const double D = o.damping_rule ? critical_damping(mass, kk.maxCoeff()) : D0;
    Eigen::Matrix3Xd f = (g.array().colwise() * (kk.array() - 1)).matrix() - (D - D0) / record.dt * (x - x_prev);
    for (int n : record.fixed) f.col(n).setZero();
    d.set_state(x, x_prev);
    d.set_external_force(f + tools_f);
  };
  Eigen::Vector3d H_sum = Eigen::Vector3d::Zero();
  for (size_t t = 0; t < T; ++t) {
    if (o.reseat && t > 0)  // the compared nodes start the step where they were seen
      for (const std::vector<int>* set :
           {static_cast<const std::vector<int>*>(&free), &record.tools})  // the robot knows its tools
        for (int n : *set) x.col(n) = record.positions[t].col(n), x_prev.col(n) = record.positions[t - 1].col(n);
    if (force)
      for (size_t l = 0; l < record.tools.size(); ++l) tools_f.col(record.tools[l]) = record.tool_forces[t].col(l);
    const Eigen::Matrix3Xd& target = record.positions[t + 1];
    for (size_t j = 0; j < manipulated.size(); ++j)
      u.col(j) = (target.col(manipulated[j]) - x.col(manipulated[j])) / record.dt;
    const Eigen::Matrix3Xd g = spring_forces(model, x);  // f_s at K = 1
    load(k, g);
    Eigen::Vector3d grad, H;
    est.error.push_back(one_step_error(model, d, u, free, target, &grad, &H));
    // (4.3) on the step's quadratic E(k') = E + grad . (k' - k) + 1/2 sum H_a (k'_a - k_a)^2,
    // each update scaled by the curvature gathered over the record so far rather than the
    // step's own (one step's motion alone is too small to fix K; the steps are averaged).
    H_sum += H;
    Eigen::Vector3d kn = k;
    for (int it = 0; it < o.updates_per_step; ++it)
      for (int a = 0; a < 3; ++a)
        if (H_sum[a] > 0) kn[a] -= o.learning_rate * (grad[a] + H[a] * (kn[a] - k[a])) / H_sum[a];
    k = kn.cwiseMax(o.min_stiffness).cwiseMin(k_cap);
    est.stiffness.push_back(k);
    load(k, g);  // the model takes the step with the new K
    step(model, d, u);
    x_prev = x;
    x = d.x;
  }
  est.final_stiffness = k;
  est.curvature = H_sum;
  est.damping = critical_damping(mass, k.maxCoeff());
  return est;
}

}  // namespace msm
