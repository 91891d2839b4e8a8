#include "msm/model/model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "msm/core/check.hpp"
#include "msm/model/detail/kernels.hpp"

namespace msm {

ModelParams ModelParams::thesis_sparse() { return ModelParams{}; }

ModelParams ModelParams::thesis_dense() {
  ModelParams p;
  p.mass = 0.35e-3 / 5.0;
  p.stiffness.setConstant(8.0);
  p.damping = 0.05;
  return p;
}

double critical_damping(double mass, double k_max) {
  MSM_CHECK_ARG(mass > 0 && k_max >= 0, "critical_damping: need mass > 0 and k_max >= 0, got ", mass, ", ", k_max);
  return 2.0 * std::sqrt(mass * k_max);
}

namespace {

void check_params(const Mesh& mesh, const ModelParams& p) {
  const int N = mesh.num_nodes(), S = mesh.num_springs();
  MSM_CHECK_ARG(std::isfinite(p.dt) && p.dt > 0, "params.dt must be > 0 s, got ", p.dt);
  if (p.masses.size() == 0) {
    MSM_CHECK_ARG(std::isfinite(p.mass) && p.mass > 0, "params.mass must be > 0 kg, got ", p.mass);
  } else {
    MSM_CHECK_ARG(p.masses.size() == N, "params.masses: wrong size: expected ", N, " (one per node), got ",
                  p.masses.size());
    for (int n = 0; n < N; ++n)
      MSM_CHECK_ARG(std::isfinite(p.masses[n]) && p.masses[n] > 0, "params.masses[", n, "] must be > 0 kg, got ",
                    p.masses[n]);
  }
  if (p.spring_stiffness.cols() == 0) {
    MSM_CHECK_ARG(p.stiffness.allFinite() && (p.stiffness.array() > 0).all(),
                  "params.stiffness must be > 0 N/m on every axis, got (", p.stiffness.x(), ", ", p.stiffness.y(), ", ",
                  p.stiffness.z(), ")");
  } else {
    MSM_CHECK_SIZE("params.spring_stiffness", p.spring_stiffness.rows(), p.spring_stiffness.cols(), 3, S);
    for (int s = 0; s < S; ++s)
      MSM_CHECK_ARG(p.spring_stiffness.col(s).allFinite() && (p.spring_stiffness.col(s).array() > 0).all(),
                    "params.spring_stiffness of spring ", s, " must be > 0 N/m on every axis");
  }
  MSM_CHECK_ARG(std::isfinite(p.damping) && p.damping >= 0, "params.damping must be >= 0 N s/m, got ", p.damping);
  MSM_CHECK_ARG(std::isfinite(p.spring_damping) && p.spring_damping >= 0,
                "params.spring_damping must be >= 0 N s/m, got ", p.spring_damping);
  if (p.spring_dampings.size()) {
    MSM_CHECK_ARG(p.spring_dampings.size() == S, "params.spring_dampings: wrong size: expected ", S,
                  " (one per spring), got ", p.spring_dampings.size());
    for (int s = 0; s < S; ++s)
      MSM_CHECK_ARG(std::isfinite(p.spring_dampings[s]) && p.spring_dampings[s] >= 0, "params.spring_dampings[", s,
                    "] must be >= 0 N s/m, got ", p.spring_dampings[s]);
  }
  MSM_CHECK_ARG(p.gravity.allFinite(), "params.gravity must be finite");
  if (p.table) {
    MSM_CHECK_ARG(std::isfinite(p.table->height), "params.table.height must be finite");
    MSM_CHECK_ARG(p.table->friction >= 0 && p.table->friction <= 1, "params.table.friction must be in [0, 1], got ",
                  p.table->friction);
  }
  MSM_CHECK_ARG(p.max_stretch > 1, "params.max_stretch must be > 1, got ", p.max_stretch);
}

Eigen::VectorXd node_masses(const Mesh& mesh, const ModelParams& p) {
  return p.masses.size() ? p.masses : Eigen::VectorXd::Constant(mesh.num_nodes(), p.mass);
}

Eigen::Matrix3Xd spring_k(const Mesh& mesh, const ModelParams& p) {
  return p.spring_stiffness.cols() ? p.spring_stiffness
                                   : Eigen::Matrix3Xd(p.stiffness.replicate(1, mesh.num_springs()));
}

Eigen::VectorXd spring_c(const Mesh& mesh, const ModelParams& p) {
  return p.spring_dampings.size() ? p.spring_dampings : Eigen::VectorXd::Constant(mesh.num_springs(), p.spring_damping);
}

}  // namespace

StabilityReport analyse_stability(const Mesh& mesh, const ModelParams& params) {
  check_params(mesh, params);
  const Eigen::VectorXd m = node_masses(mesh, params);
  const Eigen::Matrix3Xd k = spring_k(mesh, params);
  const int N = mesh.num_nodes();
  // Power iteration on v -> M^-1 (-df/dx) v at rest, where the spring block is
  // K d^ d^T (3.32 with L = l0). Deterministic start vector.
  Eigen::Matrix3Xd v(3, N), w(3, N);
  unsigned long long seed = 88172645463325252ull;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    seed ^= seed << 13;
    seed ^= seed >> 7;
    seed ^= seed << 17;
    v.data()[i] = static_cast<double>(seed % 100000) / 100000.0 - 0.5;
  }
  double lambda = 0;
  for (int it = 0; it < 500; ++it) {
    v /= v.norm();
    w.setZero();
    for (int s = 0; s < mesh.num_springs(); ++s) {
      const int i = mesh.springs(0, s), j = mesh.springs(1, s);
      const Eigen::Vector3d d = (mesh.nodes.col(j) - mesh.nodes.col(i)).normalized();
      const Eigen::Vector3d g = k.col(s).cwiseProduct(d * d.dot(v.col(j) - v.col(i)));
      w.col(i) -= g;  // -df_i/dx applied to v
      w.col(j) += g;
    }
    for (int n = 0; n < N; ++n) w.col(n) /= m[n];
    const double next = w.norm();
    v.swap(w);
    if (it > 20 && std::abs(next - lambda) <= 1e-7 * next) {
      lambda = next;
      break;
    }
    lambda = next;
  }
  MSM_CHECK_ARG(std::isfinite(lambda), "stiffness k up to ", k.maxCoeff(), " N/m and masses down to ", m.minCoeff(),
                " kg give no finite stiffness eigenvalue: k is too large for doubles");
  StabilityReport r;
  r.lambda_max = lambda;
  const double dt = params.dt, D = params.damping;
  // The largest damping rate: Gershgorin on M^-1 (D I + the springs' damping Laplacian).
  const Eigen::VectorXd c = spring_c(mesh, params);
  Eigen::VectorXd row = Eigen::VectorXd::Constant(N, D);
  for (int s = 0; s < mesh.num_springs(); ++s) {
    row[mesh.springs(0, s)] += 2 * c[s];
    row[mesh.springs(1, s)] += 2 * c[s];
  }
  const double q = (row.array() / m.array()).maxCoeff();
  r.h = dt * dt * lambda;
  r.damping_ratio = dt * q;
  r.h_limit = 2.0 * (2.0 - r.damping_ratio);
  r.stable = r.damping_ratio < 2.0 && r.h < r.h_limit;
  // lambda dt^2 + 2 q dt - 4 < 0 and dt < 2 / q.
  double dt_max = lambda > 0 ? (-2.0 * q + std::sqrt(4.0 * q * q + 16.0 * lambda)) / (2.0 * lambda) : 1e300;
  if (q > 0) dt_max = std::min(dt_max, 2.0 / q);
  r.max_stable_dt = 0.9 * dt_max;
  return r;
}

double max_stable_time_step(const Mesh& mesh, const ModelParams& params) {
  return analyse_stability(mesh, params).max_stable_dt;
}

int stable_substeps(const Mesh& mesh, const ModelParams& params, double dt) {
  MSM_CHECK_ARG(std::isfinite(dt) && dt > 0, "stable_substeps: dt must be > 0 s, got ", dt);
  ModelParams p = params;
  p.dt = dt;
  return std::max(1, static_cast<int>(std::ceil(dt / max_stable_time_step(mesh, p) - 1e-12)));
}

Model::Model(Mesh mesh, ModelParams params, std::vector<int> manipulated, std::vector<int> fixed)
    : mesh_(std::move(mesh)),
      params_(std::move(params)),
      manipulated_(std::move(manipulated)),
      fixed_(std::move(fixed)) {
  validate(mesh_);
  check_params(mesh_, params_);
  const int N = mesh_.num_nodes();
  kind_.assign(static_cast<size_t>(N), NodeKind::kFree);
  manip_index_.assign(static_cast<size_t>(N), -1);
  for (size_t l = 0; l < manipulated_.size(); ++l) {
    const int n = manipulated_[l];
    MSM_CHECK_ARG(n >= 0 && n < N, "manipulated[", l, "] = node ", n, " is out of range [0, ", N, ")");
    MSM_CHECK_ARG(kind_[n] == NodeKind::kFree, "manipulated[", l, "] = node ", n, " is listed twice");
    kind_[n] = NodeKind::kManipulated;
    manip_index_[n] = static_cast<int>(l);
  }
  for (size_t l = 0; l < fixed_.size(); ++l) {
    const int n = fixed_[l];
    MSM_CHECK_ARG(n >= 0 && n < N, "fixed[", l, "] = node ", n, " is out of range [0, ", N, ")");
    MSM_CHECK_ARG(kind_[n] == NodeKind::kFree, "fixed[", l, "] = node ", n,
                  kind_[n] == NodeKind::kFixed ? " is listed twice" : " is also manipulated");
    kind_[n] = NodeKind::kFixed;
  }
  std::vector<int> identity(static_cast<size_t>(N));
  std::iota(identity.begin(), identity.end(), 0);
  springs_ = detail::SpringSet::build(mesh_, spring_k(mesh_, params_), spring_c(mesh_, params_), identity);
  tool_spring_start_.assign(manipulated_.size() + 1, 0);
  for (size_t l = 0; l < manipulated_.size(); ++l) {
    for (int sp = 0; sp < mesh_.num_springs(); ++sp)
      if (springs_.si[sp] == manipulated_[l] || springs_.sj[sp] == manipulated_[l]) tool_springs_.push_back(sp);
    tool_spring_start_[l + 1] = static_cast<int>(tool_springs_.size());
  }

  mass_ = node_masses(mesh_, params_);
  h2m_ = (params_.dt * params_.dt) * mass_.cwiseInverse();
  c_ = (1.0 - params_.dt * params_.damping * mass_.cwiseInverse().array()).matrix();
  stability_ = analyse_stability(mesh_, params_);
  if (!stability_.stable) {
    MSM_CHECK_ARG(false, "unstable time step: params.dt = ", params_.dt, " s with k = ", springs_.k.maxCoeff(),
                  " N/m, m = ", mass_.minCoeff(), " kg, D = ", params_.damping,
                  " N s/m gives dt^2 lambda_max = ", stability_.h, " (limit 2 (2 - dt D/m) = ", stability_.h_limit,
                  ") and dt D/m = ", stability_.damping_ratio, " (limit 2); the largest stable dt is ",
                  stability_.max_stable_dt, " s: lower params.dt or sub-step");
  }
}

Eigen::Matrix3Xd Model::mesh_spring_stiffness() const {
  Eigen::Matrix3Xd k(3, num_springs());
  for (int s = 0; s < num_springs(); ++s) k.col(springs_.mesh_index[s]) = springs_.k.col(s);
  return k;
}

Eigen::VectorXd Model::mesh_spring_damping() const {
  Eigen::VectorXd c(num_springs());
  for (int s = 0; s < num_springs(); ++s) c[springs_.mesh_index[s]] = springs_.c[s];
  return c;
}

namespace detail {
SpringSet SpringSet::build(const Mesh& mesh, const Eigen::Matrix3Xd& k_mesh, const Eigen::VectorXd& c_mesh,
                           const std::vector<int>& rank) {
  const int N = mesh.num_nodes(), S = mesh.num_springs();
  SpringSet set;
  // Row of a spring: its lower-ranked end; within a row, by the other end's rank.
  const auto ends = [&](int m) {
    int i = mesh.springs(0, m), j = mesh.springs(1, m);
    if (rank[j] < rank[i]) std::swap(i, j);
    return std::make_pair(i, j);
  };
  set.mesh_index.resize(static_cast<size_t>(S));
  std::iota(set.mesh_index.begin(), set.mesh_index.end(), 0);
  std::sort(set.mesh_index.begin(), set.mesh_index.end(), [&](int a, int b) {
    const auto [ai, aj] = ends(a);
    const auto [bi, bj] = ends(b);
    return std::make_pair(rank[ai], rank[aj]) < std::make_pair(rank[bi], rank[bj]);
  });
  set.si.resize(static_cast<size_t>(S));
  set.sj.resize(static_cast<size_t>(S));
  set.l0.resize(static_cast<size_t>(S));
  set.k.resize(3, S);
  set.c.resize(static_cast<size_t>(S));
  set.row_node.resize(static_cast<size_t>(N));
  for (int n = 0; n < N; ++n) set.row_node[rank[n]] = n;
  set.row_start.assign(static_cast<size_t>(N) + 1, 0);
  for (int s = 0; s < S; ++s) {
    const int m = set.mesh_index[s];
    const auto [i, j] = ends(m);
    set.si[s] = i;
    set.sj[s] = j;
    set.l0[s] = spring_length(mesh.nodes.data(), i, j);
    set.k.col(s) = k_mesh.col(m);
    set.c[s] = c_mesh[m];
    set.damped = set.damped || set.c[s] > 0;
    set.isotropic = set.isotropic && set.k(0, s) == set.k(1, s) && set.k(1, s) == set.k(2, s);
    ++set.row_start[rank[i] + 1];
  }
  std::partial_sum(set.row_start.begin(), set.row_start.end(), set.row_start.begin());
  return set;
}
}  // namespace detail

void Model::check(const Data& data, const char* where) const {
  const bool ok = data.x.cols() == num_nodes() && data.x_prev.cols() == num_nodes() &&
                  data.force.cols() == num_nodes() && data.external_force().cols() == num_nodes() &&
                  static_cast<int>(data.contact.size()) == num_nodes() &&
                  static_cast<int>(data.geometry.a.size()) == num_springs();
  MSM_CHECK_ARG(ok, where, ": this Data was made for another model (", data.x.cols(), " nodes, ",
                data.geometry.a.size(), " springs), not this one (", num_nodes(), " nodes, ", num_springs(),
                " springs): make it with Data(model)");
}

Data::Data(const Model& model) { reset(model); }

void Data::reset(const Model& model) {
  x = model.mesh().nodes;
  x_prev = x;
  force = Eigen::Matrix3Xd::Zero(3, model.num_nodes());
  f_ext_ = Eigen::Matrix3Xd::Zero(3, model.num_nodes());
  contact.assign(static_cast<size_t>(model.num_nodes()), 0);
  geometry.resize(model.num_springs());
  time = 0;
  steps = 0;
}

void Data::set_external_force(const Eigen::Ref<const Eigen::Matrix3Xd>& f) {
  MSM_CHECK_SIZE("external_force", f.rows(), f.cols(), 3, f_ext_.cols());
  for (Eigen::Index n = 0; n < f.cols(); ++n)
    MSM_CHECK_ARG(f.col(n).allFinite(), "external_force of node ", n, " is not finite");
  f_ext_ = f;
}

void Data::set_state(const Eigen::Ref<const Eigen::Matrix3Xd>& xs, const Eigen::Ref<const Eigen::Matrix3Xd>& xps) {
  MSM_CHECK_SIZE("x", xs.rows(), xs.cols(), 3, x.cols());
  MSM_CHECK_SIZE("x_prev", xps.rows(), xps.cols(), 3, x.cols());
  for (Eigen::Index n = 0; n < xs.cols(); ++n)
    MSM_CHECK_ARG(xs.col(n).allFinite() && xps.col(n).allFinite(), "state of node ", n, " is not finite");
  x = xs;
  x_prev = xps;
}

namespace {
void check_u(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  MSM_CHECK_SIZE("u (tool velocities)", u.rows(), u.cols(), 3, model.num_manipulated());
  for (Eigen::Index l = 0; l < u.cols(); ++l) {
    MSM_CHECK_ARG(u.col(l).allFinite(), "u: velocity of tool ", l, " (node ", model.manipulated()[l],
                  ") is not finite");
    for (int a = model.dim(); a < 3; ++a)
      MSM_CHECK_ARG(u(a, l) == 0.0, "u: tool ", l, " has a non-zero ", "xyz"[a], " velocity (", u(a, l), " m/s) in a ",
                    model.dim(), "D model");
  }
}

/// A command that would stretch a spring at a tool past params.max_stretch within this step
/// raises here, before the step (the state is kept): the check on the springs at the end of
/// a step would otherwise see it only one step later.
void check_tool_springs(const Model& model, const Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  const double limit = model.params().max_stretch, dt = model.dt();
  const detail::SpringSet& set = model.springs();
  for (int l = 0; l < model.num_manipulated(); ++l) {
    const int m = model.manipulated()[l];
    const Eigen::Vector3d next = data.x.col(m) + dt * u.col(l);
    for (int t = model.tool_spring_start(l); t < model.tool_spring_start(l + 1); ++t) {
      const int sp = model.tool_springs()[t];
      const int other = set.si[sp] == m ? set.sj[sp] : set.si[sp];
      const double L = (data.x.col(other) - next).norm();
      if (!(L <= limit * set.l0[sp]))
        throw DivergenceError(detail::concat(
            "simulation diverged: manipulated node ", l, " (mesh node ", m,
            ": a tool, or in a plant a node a tool grasps) at ", u.col(l).norm(), " m/s would stretch spring ",
            set.mesh_index[sp], " (nodes ", std::min(m, other), ", ", std::max(m, other), ") to ", L / set.l0[sp],
            " x its rest length in one step (limit params.max_stretch = ", limit, ")"));
    }
  }
}

void step_unchecked(const Model& model, Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  check_tool_springs(model, data, u);
  detail::spring_pass(model, model.springs(), model.num_nodes(), data.x.data(), data.force.data(), data.geometry,
                      false);
  detail::damping_pass(model.springs(), model.num_nodes(), data.x.data(), data.x_prev.data(), model.dt(),
                       data.force.data());
  detail::integrate<true>(model, data.x.data(), data.x_prev.data(), data.force.data(), data.external_force().data(),
                          u.data(), u.outerStride(), data.contact.data(), nullptr, model.num_nodes());
  data.time += model.dt();
  ++data.steps;
}

}  // namespace

void step(const Model& model, Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  model.check(data, "step");
  check_u(model, u);
  step_unchecked(model, data, u);
}

void advance(const Model& model, Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u, int n) {
  MSM_CHECK_ARG(n >= 0, "advance: number of steps must be >= 0, got ", n);
  model.check(data, "advance");
  check_u(model, u);
  for (int k = 0; k < n; ++k) step_unchecked(model, data, u);
}

Eigen::Matrix3Xd spring_forces(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x) {
  MSM_CHECK_SIZE("x", x.rows(), x.cols(), 3, model.num_nodes());
  Eigen::Matrix3Xd xs = x, f(3, model.num_nodes());
  detail::SpringGeometry g;
  g.resize(model.num_springs());
  detail::spring_pass(model, model.springs(), model.num_nodes(), xs.data(), f.data(), g, false);
  return f;
}

Eigen::Matrix3Xd velocities(const Model& model, const Data& data) {
  model.check(data, "velocities");
  return (data.x - data.x_prev) / model.dt();
}

double kinetic_energy(const Model& model, const Data& data) {
  return 0.5 * (velocities(model, data).colwise().squaredNorm().transpose().cwiseProduct(model.mass())).sum();
}

double elastic_energy(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x) {
  MSM_CHECK_SIZE("x", x.rows(), x.cols(), 3, model.num_nodes());
  double e = 0;
  for (int s = 0; s < model.num_springs(); ++s) {
    const double stretch = (x.col(model.spring_j()[s]) - x.col(model.spring_i()[s])).norm() - model.rest_length()[s];
    e += 0.5 * model.spring_stiffness().col(s).mean() * stretch * stretch;
  }
  return e;
}

double max_stretch_ratio(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x) {
  MSM_CHECK_SIZE("x", x.rows(), x.cols(), 3, model.num_nodes());
  double r = 0;
  for (int s = 0; s < model.num_springs(); ++s)
    r = std::max(r, (x.col(model.spring_j()[s]) - x.col(model.spring_i()[s])).norm() / model.rest_length()[s]);
  return r;
}

Eigen::Matrix3Xd reaction_forces(const Model& model, const Data& data) {
  Eigen::Matrix3Xd f = spring_forces(model, data.x);
  detail::damping_pass(model.springs(), model.num_nodes(), data.x.data(), data.x_prev.data(), model.dt(), f.data());
  Eigen::Matrix3Xd r(3, model.num_manipulated());
  for (int l = 0; l < model.num_manipulated(); ++l) r.col(l) = f.col(model.manipulated()[l]);
  return r;
}

}  // namespace msm
