#include "msm/jacobian/deformation_jacobian.hpp"

#include "msm/model/spring.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "msm/core/check.hpp"
#include "msm/model/detail/kernels.hpp"
#include "msm/model/stiffness.hpp"

#ifdef MSM_HAVE_OPENMP
#include <omp.h>
#endif

namespace msm {

namespace {

void check_nodes(const Model& model, const std::vector<int>& nodes) {
  MSM_CHECK_ARG(!nodes.empty(), "nodes of interest: empty list");
  for (size_t q = 0; q < nodes.size(); ++q)
    MSM_CHECK_ARG(nodes[q] >= 0 && nodes[q] < model.num_nodes(), "nodes of interest[", q, "] = node ", nodes[q],
                  " is out of range [0, ", model.num_nodes(), ")");
}

void check_common(const Model& model, const std::vector<int>& nodes, int rho) {
  check_nodes(model, nodes);
  MSM_CHECK_ARG(rho >= 1, "rho (sub-steps per control period) must be >= 1, got ", rho);
  MSM_CHECK_ARG(model.num_manipulated() >= 1, "the model has no manipulated nodes: A has no columns");
}

/// Velocities (x - xp)/dt of `nodes`, dim rows each, into b.
void node_velocities(const Model& model, const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& xp,
                     const std::vector<int>& nodes, Eigen::Ref<Eigen::VectorXd> b) {
  const int dim = model.dim();
  for (size_t q = 0; q < nodes.size(); ++q)
    for (int a = 0; a < dim; ++a) b[dim * q + a] = (x(a, nodes[q]) - xp(a, nodes[q])) / model.dt();
}

}  // namespace

JacobianDiagnostics diagnose(const Eigen::Ref<const Eigen::MatrixXd>& A, double rel_tol) {
  JacobianDiagnostics d;
  if (A.size() == 0) return d;
  Eigen::BDCSVD<Eigen::MatrixXd> svd(A);
  d.singular_values = svd.singularValues();
  const double smax = d.singular_values.size() ? d.singular_values[0] : 0.0;
  d.rank = static_cast<int>((d.singular_values.array() > rel_tol * smax).count());
  const Eigen::Index full = std::min(A.rows(), A.cols());
  d.condition_number =
      (d.rank == full && d.rank > 0) ? smax / d.singular_values[full - 1] : std::numeric_limits<double>::infinity();
  return d;
}

// ---- tangent rollout ----------------------------------------------------------------------

TangentJacobian::TangentJacobian(const Model& model, std::vector<int> nodes, JacobianOptions options)
    : model_(model), nodes_(std::move(nodes)), options_(options) {
  check_common(model_, nodes_, options_.rho);
  MSM_CHECK_ARG(options_.num_threads >= 1, "num_threads must be >= 1, got ", options_.num_threads);
  MSM_CHECK_ARG(
      options_.snapshot_every >= 0 && (options_.snapshot_every == 0 || options_.rho % options_.snapshot_every == 0),
      "snapshot_every must be 0 or divide rho (", options_.rho, "), got ", options_.snapshot_every);
  const int N = model_.num_nodes(), S = model_.num_springs(), rho = options_.rho;
  dim_ = model_.dim();
  cols_ = dim_ * model_.num_manipulated();
  dist_m_ = hop_distances(model_.mesh(), model_.manipulated());
  dist_f_ = hop_distances(model_.mesh(), nodes_);
  const NodeKind* kind = model_.kind().data();
  std::vector<int> order(static_cast<size_t>(N)), rank(static_cast<size_t>(N));
  std::iota(order.begin(), order.end(), 0);
  if (options_.locality)
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist_f_[a] < dist_f_[b]; });
  for (int r = 0; r < N; ++r) rank[order[r]] = r;
  set_ = detail::SpringSet::build(model_.mesh(), model_.mesh_spring_stiffness(), model_.mesh_spring_damping(), rank);
  rows_.resize(static_cast<size_t>(rho));
  for (int k = 0; k < rho; ++k)
    rows_[k] =
        options_.locality
            ? static_cast<int>(std::count_if(dist_f_.begin(), dist_f_.end(), [&](int d) { return d <= rho - 1 - k; }))
            : N;
  tan_nodes_.resize(static_cast<size_t>(rho));
  tan_springs_.resize(static_cast<size_t>(rho));
  std::vector<unsigned char> ever(static_cast<size_t>(N), 0);
  long work = 0;
  for (int k = 0; k < rho; ++k) {
    for (int n = 0; n < N; ++n) {
      if (active(n, k) && kind[n] != NodeKind::kFixed) {
        tan_nodes_[k].push_back(n);
        ever[n] = 1;
      }
    }
    for (int s = 0; s < S; ++s) {
      const int i = set_.si[s], j = set_.sj[s];
      const bool ai = active(i, k) && kind[i] == NodeKind::kFree;
      const bool aj = active(j, k) && kind[j] == NodeKind::kFree;
      if (ai || aj) tan_springs_[k].push_back(s);
    }
    work += static_cast<long>(tan_nodes_[k].size());
  }
  for (int n = 0; n < N; ++n)
    if (ever[n]) touched_.push_back(n);
  work_fraction_ = static_cast<double>(work) / (static_cast<double>(N) * rho);
  const int threads = std::min(options_.num_threads, cols_);
  columns_.resize(static_cast<size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    Columns& c = columns_[t];
    c.c0 = cols_ * t / threads;
    c.c1 = cols_ * (t + 1) / threads;
    c.t0.assign(3 * static_cast<size_t>(N) * (c.c1 - c.c0), 0.0);
    c.t1 = c.t0;
    if (set_.damped) c.damp = c.t0;
  }
  x_.resize(3, N);
  xp_.resize(3, N);
  f_.resize(3, N);
  zero_u_ = Eigen::Matrix3Xd::Zero(3, model_.num_manipulated());
  contact_.assign(static_cast<size_t>(N), 0);
  geom_.resize(S);
  result_.A.resize(dim_ * static_cast<Eigen::Index>(nodes_.size()), cols_);
  result_.b.resize(dim_ * static_cast<Eigen::Index>(nodes_.size()));
  if (options_.snapshot_every > 0) {
    const int count = rho / options_.snapshot_every;
    snapshots_.S.assign(static_cast<size_t>(count), Eigen::MatrixXd::Zero(result_.A.rows(), cols_));
    snapshots_.free.resize(result_.A.rows(), count);
  }
}

// Snapshots: at the end of sub-step k (k + 1 a multiple of snapshot_every). Locality stays
// exact for them: a node that reaches a node of interest by sub-step k + 1 < rho reaches it
// by rho as well, so it is never pruned before it matters.
void TangentJacobian::record_free(int k) {
  const int every = options_.snapshot_every;
  if (every == 0 || (k + 1) % every) return;
  const int s = (k + 1) / every - 1;
  for (size_t q = 0; q < nodes_.size(); ++q)
    for (int a = 0; a < dim_; ++a) snapshots_.free(dim_ * q + a, s) = x_(a, nodes_[q]);
}

void TangentJacobian::record_tangent(int k, const Columns& cols, const double* t) {
  const int every = options_.snapshot_every;
  if (every == 0 || (k + 1) % every) return;
  Eigen::MatrixXd& S = snapshots_.S[static_cast<size_t>((k + 1) / every - 1)];
  const int C = cols.c1 - cols.c0;
  for (size_t q = 0; q < nodes_.size(); ++q) {
    const size_t n = static_cast<size_t>(nodes_[q]);
    for (int a = 0; a < dim_; ++a)
      for (int col = 0; col < C; ++col) S(dim_ * q + a, cols.c0 + col) = t[(3 * n + a) * C + col];
  }
}

bool TangentJacobian::active(int n, int k) const {
  return !options_.locality || (dist_m_[n] <= k && dist_f_[n] <= options_.rho - 1 - k);
}

// The free response, sub-step k, tools held still, only where it can still reach a node of
// interest. Afterwards x_ holds x[k+1] and xp_ holds x[k], where the tangent of step k is
// linearised.
void TangentJacobian::nominal_step(int k, const double* fext) {
  detail::spring_pass(model_, set_, rows_[k], x_.data(), f_.data(), geom_, true);
  detail::damping_pass(set_, rows_[k], x_.data(), xp_.data(), model_.dt(), f_.data());
  detail::integrate<false>(model_, x_.data(), xp_.data(), f_.data(), fext, zero_u_.data(), 3, contact_.data(),
                           set_.row_node.data(), rows_[k]);
  x_.swap(xp_);
}

// T rows are (node, axis); the columns of a thread are the tangent directions (tool l,
// axis a) -> l * dim + a in [c0, c1), stored row-major with C = c1 - c0 columns:
// T[(3 n + a) * C + (col - c0)]. `prev` holds T[k-1] on entry and T[k+1] on exit.
void TangentJacobian::tangent_step(int k, Columns& cols, double* __restrict cur, double* __restrict prev) {
  double* damp = set_.damped ? cols.damp.data() : nullptr;
  if (damp) gather_spring_damping(k, cols.c1 - cols.c0, cur, prev, damp);
  step_nodes(k, cols, cur, prev, damp);
  add_spring_forces(k, cols.c1 - cols.c0, cur, prev);
  if (model_.params().table) put_on_table(k, cols.c1 - cols.c0, cur, prev);
}

// Spring damping reads T[k] - T[k-1] of both ends: gathered before T[k-1] is overwritten,
// h2m_i c_s / dt ((T_j[k] - T_j[k-1]) - (T_i[k] - T_i[k-1])) on each free end.
void TangentJacobian::gather_spring_damping(int k, int C, const double* __restrict cur, const double* __restrict prev,
                                            double* __restrict damp) const {
  const double dt = model_.dt();
  const double* h2m = model_.h2m().data();
  const NodeKind* kind = model_.kind().data();
  const int* si = set_.si.data();
  const int* sj = set_.sj.data();
  for (int n : tan_nodes_[k]) std::fill_n(damp + 3 * static_cast<size_t>(n) * C, 3 * C, 0.0);
  for (int s : tan_springs_[k]) {
    const int i = si[s], j = sj[s];
    const double cs = set_.c[s] / dt;
    if (cs == 0) continue;
    const double hi = kind[i] == NodeKind::kFree && active(i, k) ? h2m[i] * cs : 0.0;
    const double hj = kind[j] == NodeKind::kFree && active(j, k) ? -h2m[j] * cs : 0.0;
    const double* ti = cur + 3 * static_cast<size_t>(i) * C;
    const double* tj = cur + 3 * static_cast<size_t>(j) * C;
    const double* oi = prev + 3 * static_cast<size_t>(i) * C;
    const double* oj = prev + 3 * static_cast<size_t>(j) * C;
    double* di = damp + 3 * static_cast<size_t>(i) * C;
    double* dj = damp + 3 * static_cast<size_t>(j) * C;
#pragma omp simd
    for (int r = 0; r < 3 * C; ++r) {
      const double w = (tj[r] - oj[r]) - (ti[r] - oi[r]);
      di[r] += hi * w;
      dj[r] += hj * w;
    }
  }
}

// Each node's own terms: a free node's inertia and absolute damping (and the spring
// damping gathered), a tool's T[k+1] = T[k] + dt E_l.
void TangentJacobian::step_nodes(int k, const Columns& cols, const double* __restrict cur, double* __restrict prev,
                                 const double* __restrict damp) const {
  const int C = cols.c1 - cols.c0;
  const double dt = model_.dt();
  const double* c = model_.velocity_factor().data();
  const NodeKind* kind = model_.kind().data();
  for (int n : tan_nodes_[k]) {
    double* p = prev + 3 * static_cast<size_t>(n) * C;
    const double* q = cur + 3 * static_cast<size_t>(n) * C;
    if (kind[n] == NodeKind::kFree) {
      const double cp = 1.0 + c[n], cn = c[n];
#pragma omp simd
      for (int r = 0; r < 3 * C; ++r) p[r] = cp * q[r] - cn * p[r];
      if (damp) {
        const double* d = damp + 3 * static_cast<size_t>(n) * C;
#pragma omp simd
        for (int r = 0; r < 3 * C; ++r) p[r] += d[r];
      }
    } else {  // manipulated: T[k+1] = T[k] + dt E_l
      std::copy(q, q + 3 * C, p);
      const int l = model_.manipulated_index(n);
      for (int a = 0; a < dim_; ++a) {
        const int col = l * dim_ + a;
        if (col >= cols.c0 && col < cols.c1) p[a * C + col - cols.c0] += dt;
      }
    }
  }
}

// The springs' stiffness: (3.32) of each spring on its free ends.
void TangentJacobian::add_spring_forces(int k, int C, const double* __restrict cur, double* __restrict prev) const {
  const double* h2m = model_.h2m().data();
  const NodeKind* kind = model_.kind().data();
  const int* si = set_.si.data();
  const int* sj = set_.sj.data();
  const double* kk = set_.k.data();
  const double* x = xp_.data();     // x[k]
  const bool iso = set_.isotropic;  // then a and b include k
  for (int s : tan_springs_[k]) {
    const int i = si[s], j = sj[s];
    const double hi = kind[i] == NodeKind::kFree && active(i, k) ? h2m[i] : 0.0;
    const double hj = kind[j] == NodeKind::kFree && active(j, k) ? -h2m[j] : 0.0;
    const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
    const double ga = geom_.a[s], gb = geom_.b[s];
    const double kx = iso ? 1.0 : kk[3 * s], ky = iso ? 1.0 : kk[3 * s + 1], kz = iso ? 1.0 : kk[3 * s + 2];
    const double* ti = cur + 3 * static_cast<size_t>(i) * C;
    const double* tj = cur + 3 * static_cast<size_t>(j) * C;
    double* pi = prev + 3 * static_cast<size_t>(i) * C;
    double* pj = prev + 3 * static_cast<size_t>(j) * C;
#pragma omp simd
    for (int col = 0; col < C; ++col) {
      const double wx = tj[col] - ti[col], wy = tj[C + col] - ti[C + col], wz = tj[2 * C + col] - ti[2 * C + col];
      double gx, gy, gz;
      spring_derivative_action(ga, gb, dx, dy, dz, wx, wy, wz, gx, gy, gz);  // (3.32)
      gx *= kx;
      gy *= ky;
      gz *= kz;
      pi[col] += hi * gx;
      pi[C + col] += hi * gy;
      pi[2 * C + col] += hi * gz;
      pj[col] += hj * gx;
      pj[C + col] += hj * gy;
      pj[2 * C + col] += hj * gz;
    }
  }
}

// Nodes put back on the table: T_z = 0, the tangential part scaled by (1 - friction).
void TangentJacobian::put_on_table(int k, int C, const double* __restrict cur, double* __restrict prev) const {
  const NodeKind* kind = model_.kind().data();
  const double keep = 1.0 - model_.params().table->friction;
  for (int n : tan_nodes_[k]) {
    if (!contact_[n] || kind[n] != NodeKind::kFree) continue;
    double* p = prev + 3 * static_cast<size_t>(n) * C;
    const double* q = cur + 3 * static_cast<size_t>(n) * C;
    for (int col = 0; col < C; ++col) {
      p[col] = q[col] + keep * (p[col] - q[col]);
      p[C + col] = q[C + col] + keep * (p[C + col] - q[C + col]);
      p[2 * C + col] = 0.0;
    }
  }
}

const DeformationJacobian& TangentJacobian::compute(const Data& data) {
  model_.check(data, "TangentJacobian.compute");
  MSM_CHECK_SIZE("data.x", data.x.rows(), data.x.cols(), 3, model_.num_nodes());
  const int rho = options_.rho;
  for (Columns& c : columns_) {
    const size_t w = 3 * static_cast<size_t>(c.c1 - c.c0);
    for (int n : touched_) {
      std::fill_n(c.t0.begin() + n * w, w, 0.0);
      std::fill_n(c.t1.begin() + n * w, w, 0.0);
    }
  }
  x_ = data.x;
  xp_ = data.x_prev;
  const double* fext = data.external_force().data();
  const int threads = static_cast<int>(columns_.size());
#ifdef MSM_HAVE_OPENMP
  if (threads > 1) {
#pragma omp parallel num_threads(threads)
    {
      Columns& mine = columns_[omp_get_thread_num()];
      double* cur = mine.t0.data();   // T[k]
      double* prev = mine.t1.data();  // T[k-1]
      for (int k = 0; k < rho; ++k) {
#pragma omp single
        {
          nominal_step(k, fext);  // implicit barrier: geometry of step k ready for all
          record_free(k);
        }
        tangent_step(k, mine, cur, prev);
        std::swap(cur, prev);
        record_tangent(k, mine, cur);
#pragma omp barrier  // the next nominal step overwrites the geometry all threads read
      }
    }
  } else
#endif
  {
    for (Columns& mine : columns_) {  // one share unless OpenMP is off
      double* cur = mine.t0.data();
      double* prev = mine.t1.data();
      x_ = data.x;
      xp_ = data.x_prev;
      for (int k = 0; k < rho; ++k) {
        nominal_step(k, fext);
        record_free(k);
        tangent_step(k, mine, cur, prev);
        std::swap(cur, prev);
        record_tangent(k, mine, cur);
      }
    }
  }
  // After an even number of swaps T[rho] is back in t0, else in t1.
  const double inv_dt = 1.0 / model_.dt();
  for (const Columns& mine : columns_) {
    const double* cur = rho % 2 ? mine.t1.data() : mine.t0.data();
    const double* prev = rho % 2 ? mine.t0.data() : mine.t1.data();
    const int C = mine.c1 - mine.c0;
    for (size_t q = 0; q < nodes_.size(); ++q) {
      const size_t n = static_cast<size_t>(nodes_[q]);
      for (int a = 0; a < dim_; ++a)
        for (int col = 0; col < C; ++col)
          result_.A(dim_ * q + a, mine.c0 + col) = (cur[(3 * n + a) * C + col] - prev[(3 * n + a) * C + col]) * inv_dt;
    }
  }
  node_velocities(model_, x_, xp_, nodes_, result_.b);
  return result_;
}

DeformationJacobian jacobian_tangent(const Model& model, const Data& data, const std::vector<int>& nodes,
                                     const JacobianOptions& options) {
  TangentJacobian tj(model, nodes, options);
  return tj.compute(data);
}

// ---- quasi-static ---------------------------------------------------------------------------

Eigen::MatrixXd jacobian_quasi_static(const Model& model, const Data& data, const std::vector<int>& nodes, bool psd,
                                      QuasiStaticSolver* solver, const TableContact& contact) {
  model.check(data, "jacobian_quasi_static");
  return jacobian_quasi_static(model, data, nodes, resting_on_table(model, data.x, contact), psd, solver);
}

Eigen::MatrixXd jacobian_quasi_static(const Model& model, const Data& data, const std::vector<int>& nodes,
                                      const std::vector<unsigned char>& on_plane, bool psd, QuasiStaticSolver* solver) {
  model.check(data, "jacobian_quasi_static");
  const int N = model.num_nodes(), dim = model.dim(), M = model.num_manipulated();
  for (int n : nodes) MSM_CHECK_ARG(n >= 0 && n < N, "jacobian_quasi_static: node ", n, " out of range [0, ", N, ")");
  QuasiStaticSolver own;
  QuasiStaticSolver& qs = solver ? *solver : own;
  const Eigen::MatrixXd G = qs.tool_influence(model, data.x, nodes, on_plane, "jacobian_quasi_static", psd);
  if (dim == 3) return G;
  Eigen::MatrixXd A(dim * static_cast<Eigen::Index>(nodes.size()), dim * M);  // a 2-D model's x, y
  for (Eigen::Index q = 0; q < static_cast<Eigen::Index>(nodes.size()); ++q)
    for (int a = 0; a < dim; ++a)
      for (int m = 0; m < M; ++m) A.block(dim * q + a, dim * m, 1, dim) = G.block(3 * q + a, 3 * m, 1, dim);
  return A;
}

// ---- finite differences -------------------------------------------------------------------

DeformationJacobian jacobian_finite_difference(const Model& model, const Data& data, const std::vector<int>& nodes,
                                               const JacobianOptions& options) {
  model.check(data, "jacobian_finite_difference");
  check_common(model, nodes, options.rho);
  MSM_CHECK_ARG(options.fd_velocity > 0, "fd_velocity must be > 0 m/s, got ", options.fd_velocity);
  const int dim = model.dim(), M = model.num_manipulated(), Q = static_cast<int>(nodes.size());
  DeformationJacobian r;
  r.A.resize(dim * Q, dim * M);
  r.b.resize(dim * Q);
  Data d(model);
  const auto rollout = [&](const Eigen::Matrix3Xd& u, Eigen::Ref<Eigen::VectorXd> v) {
    d = data;
    advance(model, d, u, options.rho);
    node_velocities(model, d.x, d.x_prev, nodes, v);
  };
  rollout(Eigen::Matrix3Xd::Zero(3, M), r.b);
  Eigen::VectorXd vp(dim * Q), vm(dim * Q);
  for (int l = 0; l < M; ++l)
    for (int a = 0; a < dim; ++a) {
      Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, M);
      u(a, l) = options.fd_velocity;
      rollout(u, vp);
      u(a, l) = -options.fd_velocity;
      rollout(u, vm);
      r.A.col(l * dim + a) = (vp - vm) / (2 * options.fd_velocity);
    }
  return r;
}

// ---- literal propagation-coefficient recursion ---------------------------------------------

PropagationRecursion::PropagationRecursion(const Model& model, const Data& data, std::vector<int> nodes, int rho,
                                           int history_periods)
    : model_(model), nodes_(std::move(nodes)), rho_(rho), history_periods_(history_periods) {
  model_.check(data, "PropagationRecursion");
  check_common(model_, nodes_, rho_);
  MSM_CHECK_ARG(history_periods_ == -1 || history_periods_ >= 1, "history_periods must be -1 (all) or >= 1, got ",
                history_periods_);
  MSM_CHECK_ARG((data.x - data.x_prev).cwiseAbs().maxCoeff() == 0.0,
                "PropagationRecursion: the state at construction must be at rest (x == x_prev): the recursion "
                "accounts only for tool motions it has seen");
  Eigen::Matrix2Xi springs(2, model_.num_springs());
  for (int s = 0; s < model_.num_springs(); ++s) springs.col(s) << model_.spring_i()[s], model_.spring_j()[s];
  adj_ = adjacency(model_.num_nodes(), springs);
  adj_spring_.resize(adj_.neighbours.size());
  std::vector<int> fill(adj_.offsets.begin(), adj_.offsets.end() - 1);
  for (int s = 0; s < model_.num_springs(); ++s) {
    adj_spring_[fill[model_.spring_i()[s]]++] = s;
    adj_spring_[fill[model_.spring_j()[s]]++] = s;
  }
}

PropagationRecursion::Entry PropagationRecursion::new_entry(long q, int tool, const Eigen::Vector3d& velocity) const {
  Entry e{q, tool, velocity, {}, {}};
  e.cur.assign(static_cast<size_t>(model_.num_nodes()), Eigen::Matrix3d::Zero());
  e.prev = e.cur;
  e.cur[model_.manipulated()[tool]] = Eigen::Matrix3d::Identity();  // gamma_{m m} = I (case 4)
  return e;
}

// (3.47)-(3.49): gamma(t+dt) = gamma(t) + dt^2/m sum_j df_nj/dx_j (gamma_j - gamma_n) + (1 - dt D/m) delta(t),
// plus, with spring damping, dt^2/m sum_j c_nj / dt (delta_j(t) - delta_n(t)),
// gathered per node over its springs, the derivative (3.32) evaluated at positions x.
void PropagationRecursion::propagate(std::vector<Entry>& entries, const Eigen::Matrix3Xd& x) const {
  const int N = model_.num_nodes();
  std::vector<Eigen::Matrix3d> J(static_cast<size_t>(model_.num_springs()));
  for (int s = 0; s < model_.num_springs(); ++s)
    J[s] = spring_derivative(x.col(model_.spring_j()[s]) - x.col(model_.spring_i()[s]), model_.rest_length()[s],
                             model_.spring_stiffness().col(s));
  std::vector<Eigen::Matrix3d> next(static_cast<size_t>(N));
  const bool damped = model_.springs().damped;
  const std::vector<double>& c = model_.springs().c;
  const double dt = model_.dt();
  for (Entry& e : entries) {
    for (int n = 0; n < N; ++n) {
      if (model_.kind()[n] != NodeKind::kFree) {
        next[n] = e.cur[n];  // tools and fixed nodes: kinematic, coefficient unchanged
        continue;
      }
      Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
      for (int a = adj_.offsets[n]; a < adj_.offsets[n + 1]; ++a) {
        const int j = adj_.neighbours[a], s = adj_spring_[a];
        // J[s] is df_{ij}/dx_j for the stored orientation; df_{ji}/dx_i is the same matrix
        // (it depends on d d^T and |d| only).
        sum += J[s] * (e.cur[j] - e.cur[n]);
        // spring damping c_s (v_j - v_n): its coefficient of the relative velocity
        if (damped) sum += (c[s] / dt) * ((e.cur[j] - e.prev[j]) - (e.cur[n] - e.prev[n]));
      }
      next[n] = e.cur[n] + model_.h2m()[n] * sum + model_.velocity_factor()[n] * (e.cur[n] - e.prev[n]);
    }
    e.prev.swap(e.cur);
    e.cur.swap(next);
  }
}

void PropagationRecursion::advance(Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  model_.check(data, "PropagationRecursion.advance");
  MSM_CHECK_SIZE("u (tool velocities)", u.rows(), u.cols(), 3, model_.num_manipulated());
  for (int r = 0; r < rho_; ++r) {
    propagate(entries_, data.x);
    step(model_, data, u);
    for (int l = 0; l < model_.num_manipulated(); ++l) entries_.push_back(new_entry(steps_, l, u.col(l)));
    ++steps_;
  }
  if (history_periods_ > 0) {
    const long oldest = steps_ - static_cast<long>(history_periods_) * rho_;
    entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return e.q < oldest; }),
                   entries_.end());
  }
}

DeformationJacobian PropagationRecursion::compute(const Data& data) const {
  model_.check(data, "PropagationRecursion.compute");
  const int dim = model_.dim(), M = model_.num_manipulated(), Q = static_cast<int>(nodes_.size());
  std::vector<Entry> past = entries_, coming;
  Data d = data;
  const Eigen::Matrix3Xd zero = Eigen::Matrix3Xd::Zero(3, M);
  for (int r = 0; r < rho_; ++r) {
    propagate(past, d.x);
    propagate(coming, d.x);
    step(model_, d, zero);
    for (int l = 0; l < M; ++l) coming.push_back(new_entry(steps_ + r, l, Eigen::Vector3d::Zero()));
  }
  DeformationJacobian out;
  out.A = Eigen::MatrixXd::Zero(dim * Q, dim * M);
  out.b = Eigen::VectorXd::Zero(dim * Q);
  for (int f = 0; f < Q; ++f) {
    const int n = nodes_[f];
    for (const Entry& e : coming)
      out.A.block(dim * f, dim * e.tool, dim, dim) += (e.cur[n] - e.prev[n]).topLeftCorner(dim, dim);
    for (const Entry& e : past) out.b.segment(dim * f, dim) += ((e.cur[n] - e.prev[n]) * e.velocity).head(dim);
  }
  return out;
}

Eigen::Matrix3d PropagationRecursion::gamma(int node, int tool, long q) const {
  MSM_CHECK_ARG(node >= 0 && node < model_.num_nodes(), "gamma: node ", node, " out of range");
  MSM_CHECK_ARG(tool >= 0 && tool < model_.num_manipulated(), "gamma: tool ", tool, " out of range");
  for (const Entry& e : entries_)
    if (e.q == q && e.tool == tool) return e.cur[node];
  return Eigen::Matrix3d::Zero();
}

}  // namespace msm
