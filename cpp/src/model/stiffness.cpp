#include "msm/model/stiffness.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>
#ifdef MSM_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#endif
#ifdef MSM_HAVE_OPENMP
#include <omp.h>
#endif

#include "msm/core/check.hpp"
#include "msm/model/spring.hpp"

namespace msm {

Eigen::Matrix3d spring_stiffness_block(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x, int s,
                                       bool psd) {
  const int i = model.spring_i()[s], j = model.spring_j()[s];
  const Eigen::Vector3d d = x.col(j) - x.col(i);
  const double L = d.norm();
  MSM_CHECK_ARG(L > 0, "stiffness_matrix: spring ", model.spring_mesh_index()[s], " (nodes ", i, ", ", j,
                ") has zero length");
  SpringCoefficients c = spring_coefficients(L, model.rest_length()[s]);
  if (psd) c.a = std::max(c.a, 0.0);
  return model.spring_stiffness().col(s).mean() * (c.a * Eigen::Matrix3d::Identity() + c.b * d * d.transpose());
}

Eigen::SparseMatrix<double> stiffness_matrix(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                             bool psd) {
  MSM_CHECK_SIZE("stiffness_matrix x", x.rows(), x.cols(), 3, model.num_nodes());
  MSM_CHECK_ARG(x.allFinite(), "stiffness_matrix: non-finite positions");
  const int N = model.num_nodes(), S = model.num_springs();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(S) * 36);
  for (int s = 0; s < S; ++s) {
    const int i = model.spring_i()[s], j = model.spring_j()[s];
    const Eigen::Matrix3d H = spring_stiffness_block(model, x, s, psd);
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) {
        const double h = H(r, q);
        t.emplace_back(3 * i + r, 3 * i + q, h);
        t.emplace_back(3 * j + r, 3 * j + q, h);
        t.emplace_back(3 * i + r, 3 * j + q, -h);
        t.emplace_back(3 * j + r, 3 * i + q, -h);
      }
  }
  Eigen::SparseMatrix<double> K(3 * N, 3 * N);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

std::vector<unsigned char> resting_on_table(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                            const TableContact& rule) {
  if (!model.params().table) return {};
  MSM_CHECK_SIZE("resting_on_table x", x.rows(), x.cols(), 3, model.num_nodes());
  MSM_CHECK_ARG(rule.band >= 0 && std::isfinite(rule.band), "resting_on_table: band must be >= 0 m, got ", rule.band);
  MSM_CHECK_ARG(!std::isnan(rule.load) && rule.load < std::numeric_limits<double>::infinity(),
                "resting_on_table: load must be a number or -inf, got ", rule.load);
  const double z = model.params().table->height + std::max(rule.band, 1e-9);
  const double g = model.params().gravity.z();
  const bool by_load = rule.load > -std::numeric_limits<double>::infinity();
  const Eigen::Matrix3Xd f = by_load ? spring_forces(model, x) : Eigen::Matrix3Xd();
  std::vector<unsigned char> on(static_cast<size_t>(model.num_nodes()), 0);
  for (int n = 0; n < model.num_nodes(); ++n) {
    if (model.kind()[n] != NodeKind::kFree || x(2, n) > z) continue;
    const double m = model.mass()[n];
    on[n] = !by_load || f(2, n) + m * g <= -rule.load * m * std::abs(g);
  }
  return on;
}

// ---- QuasiStaticSolver ------------------------------------------------------------------------

QuasiStaticBackend QuasiStaticOptions::default_backend() {
#ifdef MSM_HAVE_CHOLMOD
  return QuasiStaticBackend::kCholmod;
#else
  return QuasiStaticBackend::kEigenLDLT;
#endif
}

namespace {
using SpMat = Eigen::SparseMatrix<double>;  // column-major, int indices

/// CHOLMOD runs serially inside this scope. Debian's SuiteSparse 5 opens an OpenMP region of
/// CHOLMOD_OMP_NUM_THREADS = 4 threads (compiled in; OMP_NUM_THREADS does not reach it) in
/// its supernodal factorisation: on a 2-core machine the team of four spent more time in
/// futex waits than in the factor (1542 nodes: 147 ms of wall time for 70 ms of CPU a
/// factorisation, serially 40-44 ms; docs/benchmarks.md). max-active-levels 0 makes every
/// region met inside inactive (one thread) and is restored on leaving; the solver is not
/// thread-safe, so no other region of ours runs meanwhile.
class SerialOpenMP {
 public:
#ifdef MSM_HAVE_OPENMP
  SerialOpenMP() : saved_(omp_get_max_active_levels()) { omp_set_max_active_levels(0); }
  ~SerialOpenMP() { omp_set_max_active_levels(saved_); }

 private:
  int saved_;
#endif
};
}  // namespace

struct QuasiStaticSolver::Impl {
  // The pattern: what it was analysed for.
  int N = -1;
  std::vector<int> si, sj;
  std::vector<double> l0;  ///< rest lengths: a model of another mesh with the same topology is another pattern
  std::vector<NodeKind> kind;
  // Free nodes: node -> index f (coordinates 3 f + axis), -1 held.
  std::vector<int> free_index, free_nodes;
  int U = 0;                  ///< 3 x free nodes
  SpMat K;                    ///< K_ff, lower triangle, fixed pattern (values refreshed per state)
  std::vector<int> pos;       ///< per spring, 36 value slots (4 blocks ii, jj, ij, ji x 9), -1 outside or upper
  std::vector<int> diag_pos;  ///< per coordinate, the slot of its diagonal
  // The state K holds.
  Eigen::Matrix3Xd x;
  std::vector<unsigned char> pinned;  ///< per coordinate
  bool psd = true;
  Eigen::Matrix3Xd k_springs;  ///< the springs' stiffness K's values were assembled with
  double eps = 0;              ///< the regularisation on K's diagonal, N/m
  bool have_values = false;
  // The factor: of K at some earlier state (a preconditioner) or of the current one.
#ifdef MSM_HAVE_CHOLMOD
  std::unique_ptr<Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>> llt;
#endif
  std::unique_ptr<Eigen::SimplicialLDLT<SpMat, Eigen::Lower>> ldlt;
  bool factor_current = false;  ///< the factor is of the current values
  bool have_factor = false;
  std::map<std::pair<std::vector<int>, int>, Eigen::MatrixXd> warm;  ///< last solutions, by right-hand side
  /// tool_influence's linearisation point: a factorised state's X0 = K0^-1 F0 (the tools'
  /// columns, F0 = K_ft there) and Y0 = K0^-1 E (the rows asked). Y0 is solved when first
  /// needed, by the same factor (the residual test needs X0 alone): where the contacts
  /// change every period the first order is rarely taken, and Y0's solve was a third of a
  /// period's solver time.
  struct Linearisation {
    bool valid = false;
    std::vector<int> rows;
    bool psd = true;  ///< the psd it was taken with: a change is no small change of K
    Eigen::MatrixXd X0, Y0;
    bool have_y = false;
    long factorisation = -1;  ///< the solver's factorisation count when X0 was solved: Y0 needs that factor
    long point = 0;           ///< counts the points taken (X0 set anew)
    /// pinned_solution's last answer: tool_influence and tool_stiffness ask it of the same state
    /// and point every period (K X0 is a product of K with 3M columns: 2 ms at 7710 nodes).
    struct Residual {
      long values = -1, point = -1;  ///< of values_version and point
      Eigen::MatrixXd X0, R;
      double scale = 0;  ///< |F|
    };
    mutable Residual residual;
  } lin;
  long values_version = 0;  ///< counts the values assembled (a new state)

  bool matches(const Model& m) const {
    return N == m.num_nodes() && si == m.spring_i() && sj == m.spring_j() && kind == m.kind() && l0 == m.rest_length();
  }

  void analyse(const Model& m) {
    N = m.num_nodes();
    si = m.spring_i();
    sj = m.spring_j();
    l0 = m.rest_length();
    kind = m.kind();
    free_index.assign(N, -1);
    free_nodes.clear();
    for (int n = 0; n < N; ++n)
      if (kind[n] == NodeKind::kFree) {
        free_index[n] = static_cast<int>(free_nodes.size());
        free_nodes.push_back(n);
      }
    U = 3 * static_cast<int>(free_nodes.size());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(si.size()) * 24 + U);
    const auto block = [&](int a, int b) {  // coordinates of free nodes a, b: lower entries
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
          if (3 * a + r >= 3 * b + q) t.emplace_back(3 * a + r, 3 * b + q, 1.0);
    };
    for (int f = 0; f < U / 3; ++f) block(f, f);
    for (size_t s = 0; s < si.size(); ++s) {
      const int fi = free_index[si[s]], fj = free_index[sj[s]];
      if (fi >= 0 && fj >= 0) {
        block(fi, fj);
        block(fj, fi);
      }
    }
    K = SpMat(U, U);
    K.setFromTriplets(t.begin(), t.end());
    K.makeCompressed();
    const auto slot = [&](int r, int c) -> int {  // the value index of (r, c), r >= c
      const int* begin = K.innerIndexPtr() + K.outerIndexPtr()[c];
      const int* end = K.innerIndexPtr() + K.outerIndexPtr()[c + 1];
      const int* it = std::lower_bound(begin, end, r);
      return static_cast<int>(it - K.innerIndexPtr());
    };
    diag_pos.resize(U);
    for (int c = 0; c < U; ++c) diag_pos[c] = slot(c, c);
    pos.assign(si.size() * 36, -1);
    for (size_t s = 0; s < si.size(); ++s) {
      const int f[2] = {free_index[si[s]], free_index[sj[s]]};
      for (int b = 0; b < 4; ++b) {  // ii, jj, ij, ji
        const int fr = f[b == 0 || b == 2 ? 0 : 1], fc = f[b == 0 || b == 3 ? 0 : 1];
        if (fr < 0 || fc < 0) continue;
        for (int r = 0; r < 3; ++r)
          for (int q = 0; q < 3; ++q)
            if (3 * fr + r >= 3 * fc + q) pos[36 * s + 9 * b + 3 * r + q] = slot(3 * fr + r, 3 * fc + q);
      }
    }
    pinned.assign(U, 0);
    lin = Linearisation{};
    have_values = factor_current = have_factor = false;
    warm.clear();
#ifdef MSM_HAVE_CHOLMOD
    llt.reset();
#endif
    ldlt.reset();
  }
};

QuasiStaticSolver::QuasiStaticSolver(QuasiStaticOptions options) : options_(options), impl_(std::make_unique<Impl>()) {
  MSM_CHECK_ARG(options_.max_cg_iterations >= 0, "quasi_static: max_cg_iterations must be >= 0, got ",
                options_.max_cg_iterations);
  MSM_CHECK_ARG(options_.cg_tolerance > 0 && options_.cg_tolerance < 1,
                "quasi_static: cg_tolerance must be in (0, 1), got ", options_.cg_tolerance);
  MSM_CHECK_ARG(options_.regularisation > 0 && options_.regularisation < 1,
                "quasi_static: regularisation must be in (0, 1), got ", options_.regularisation);
#ifndef MSM_HAVE_CHOLMOD
  MSM_CHECK_ARG(options_.backend != QuasiStaticBackend::kCholmod,
                "quasi_static: the CHOLMOD backend was asked for but msm was built without SuiteSparse");
#endif
}
void QuasiStaticSolver::set_linearisation_tolerance(double tolerance) {
  MSM_CHECK_ARG(std::isfinite(tolerance) && tolerance >= 0 && tolerance <= 1,
                "QuasiStaticSolver: linearisation_tolerance must be in [0, 1], got ", tolerance);
  options_.linearisation_tolerance = tolerance;
}

QuasiStaticSolver::~QuasiStaticSolver() = default;
QuasiStaticSolver::QuasiStaticSolver(QuasiStaticSolver&&) noexcept = default;
QuasiStaticSolver& QuasiStaticSolver::operator=(QuasiStaticSolver&&) noexcept = default;

namespace {

/// Per node: -2 free (an unknown), -1 held (a tool's or fixed, not driven), else its slot
/// among the driven. Checks the driven nodes and the flags.
std::vector<int> driven_slots(const Model& model, const std::vector<int>& driven,
                              const std::vector<unsigned char>& on_plane, const char* who) {
  const int N = model.num_nodes();
  MSM_CHECK_ARG(on_plane.empty() || static_cast<int>(on_plane.size()) == N, who, ": ", on_plane.size(),
                " contact flags for ", N, " nodes");
  std::vector<int> slot(N, -2);
  for (int n = 0; n < N; ++n)
    if (model.kind()[n] != NodeKind::kFree) slot[n] = -1;
  for (size_t d = 0; d < driven.size(); ++d) {
    const int n = driven[d];
    MSM_CHECK_ARG(n >= 0 && n < N, who, ": node ", n, " out of range [0, ", N, ")");
    MSM_CHECK_ARG(slot[n] < 0, who, ": node ", n, " is driven twice");
    slot[n] = static_cast<int>(d);
  }
  return slot;
}

}  // namespace

namespace detail {
/// The solver's work on one state (a friend in all but name: it reaches Impl through the
/// solver's own methods below).
struct QuasiStaticWork {
  QuasiStaticSolver::Impl& m;
  const QuasiStaticOptions& o;
  QuasiStaticStats& stats;
  const char* who;

  /// K_ff at x with the coordinates `pinned` replaced by their diagonal; refreshes the values
  /// only when the state, the parameters or the pins changed.
  void set_state(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                 const std::vector<unsigned char>& pinned, bool psd) {
    MSM_CHECK_SIZE(std::string(who) + " x", x.rows(), x.cols(), 3, model.num_nodes());
    MSM_CHECK_ARG(x.allFinite(), who, ": non-finite positions");
    if (!m.matches(model)) {
      m.analyse(model);
      ++stats.analyses;
    }
    if (m.have_values && m.psd == psd && m.pinned == pinned && m.x.cols() == x.cols() && m.x == x &&
        m.k_springs.cols() == model.spring_stiffness().cols() && m.k_springs == model.spring_stiffness())
      return;
    m.have_values = m.factor_current = false;  // a throw below leaves no half-built K taken for a state
    double* v = m.K.valuePtr();
    std::fill(v, v + m.K.nonZeros(), 0.0);
    const int S = model.num_springs();
    for (int s = 0; s < S; ++s) {
      const int* p = &m.pos[36 * static_cast<size_t>(s)];
      if (m.free_index[model.spring_i()[s]] < 0 && m.free_index[model.spring_j()[s]] < 0) continue;
      const Eigen::Matrix3d H = spring_stiffness_block(model, x, s, psd);
      for (int b = 0; b < 4; ++b) {
        const double sign = b < 2 ? 1.0 : -1.0;
        for (int e = 0; e < 9; ++e)
          if (p[9 * b + e] >= 0) v[p[9 * b + e]] += sign * H(e / 3, e % 3);
      }
    }
    double dmax = 0;
    for (int c = 0; c < m.U; ++c) dmax = std::max(dmax, std::abs(v[m.diag_pos[c]]));
    const double eps = o.regularisation * (dmax > 0 ? dmax : 1.0);
    bool any_pin = false;
    for (int c = 0; c < m.U; ++c) any_pin |= pinned[c] != 0;
    if (any_pin) {
      for (int c = 0; c < m.U; ++c)
        for (int k = m.K.outerIndexPtr()[c]; k < m.K.outerIndexPtr()[c + 1]; ++k) {
          const int r = m.K.innerIndexPtr()[k];
          if (r != c && (pinned[r] || pinned[c])) v[k] = 0;
        }
    }
    for (int c = 0; c < m.U; ++c) {
      double& d = v[m.diag_pos[c]];
      if (pinned[c]) d = std::max(std::abs(d), dmax > 0 ? dmax : 1.0);
      d += eps;
    }
    m.x = x;
    m.pinned = pinned;
    m.psd = psd;
    m.k_springs = model.spring_stiffness();
    m.eps = eps;
    m.have_values = true;
    m.factor_current = false;
    ++m.values_version;
  }

  /// set_state() with the model's tools held and the free nodes on the plane pinned (the
  /// state of tool_influence() and tool_stiffness()).
  void set_tools_state(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                       const std::vector<unsigned char>& on_plane, bool psd);

  void factorise() {
    ++stats.factorisations;
#ifdef MSM_HAVE_CHOLMOD
    if (o.backend == QuasiStaticBackend::kCholmod) {
      const SerialOpenMP serial;
      if (!m.llt) {
        m.llt = std::make_unique<Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>>();
        // METIS's nested dissection: on the blocks of issue 25 a factor 10 % sparser and
        // 20 % fewer flops than CHOLMOD's default AMD (1542 nodes: 0.93 M non-zeros and
        // 0.28 GFlop against 1.01 M and 0.35), which the A pays at every factorisation.
        m.llt->cholmod().nmethods = 1;
        m.llt->cholmod().method[0].ordering = CHOLMOD_METIS;
        m.llt->analyzePattern(m.K);
        if (m.llt->cholmod().status != CHOLMOD_OK) {  // a CHOLMOD built without METIS: its default
          m.llt->cholmod().nmethods = 0;
          m.llt->analyzePattern(m.K);
        }
      }
      m.llt->factorize(m.K);
      if (m.llt->info() == Eigen::Success) {
        m.factor_current = m.have_factor = true;
        return;
      }
      // Not positive definite (psd = false away from a stable equilibrium): the LDL^T below.
    }
#endif
    if (!m.ldlt || o.backend == QuasiStaticBackend::kEigenLDLT) {  // the reference path: analysed at every call
      m.ldlt = std::make_unique<Eigen::SimplicialLDLT<SpMat, Eigen::Lower>>();
      m.ldlt->analyzePattern(m.K);
    }
    m.ldlt->factorize(m.K);
    if (m.ldlt->info() != Eigen::Success) {
      m.have_factor = m.factor_current = false;
      m.lin.valid = false;
      throw std::runtime_error(
          detail::concat(who, ": the stiffness matrix (", m.U, " free coordinates) could not be factorised"));
    }
    m.factor_current = m.have_factor = true;
#ifdef MSM_HAVE_CHOLMOD
    m.llt.reset();  // the LDL^T is the factor now
#endif
  }

  Eigen::MatrixXd apply_factor(const Eigen::MatrixXd& B) const {
#ifdef MSM_HAVE_CHOLMOD
    if (m.llt) {
      const SerialOpenMP serial;
      return m.llt->solve(B);
    }
#endif
    return m.ldlt->solve(B);
  }

  /// X = K^-1 B: by factor-preconditioned CG from the warm start under `key` where the factor
  /// is of an earlier state, else (or when CG does not converge in time) by a new factor.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B, const std::pair<std::vector<int>, int>& key) {
    ++stats.solves;
    Eigen::MatrixXd X;
    if (B.cols() == 0) return Eigen::MatrixXd::Zero(m.U, 0);
    const bool reference = o.backend == QuasiStaticBackend::kEigenLDLT;
    if (m.have_factor && !m.factor_current && !reference && o.max_cg_iterations > 0) {
      auto w = m.warm.find(key);
      X = w != m.warm.end() && w->second.rows() == B.rows() && w->second.cols() == B.cols() ? w->second
                                                                                            : apply_factor(B);
      if (cg(B, X)) {
        ++stats.cg_solves;
        m.warm[key] = X;
        return X;
      }
    }
    if (!m.factor_current) factorise();
    X = apply_factor(B);
    m.warm[key] = X;
    return X;
  }

  /// Conjugate gradients on K X = B, column by column in lockstep (one factor application a
  /// step for all columns). True when every column converged within the iterations.
  bool cg(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) {
    const auto Kx = [&](const Eigen::MatrixXd& P) -> Eigen::MatrixXd {
      return m.K.selfadjointView<Eigen::Lower>() * P;
    };
    const Eigen::Index C = B.cols();
    Eigen::VectorXd bound(C);
    for (Eigen::Index c = 0; c < C; ++c) bound[c] = o.cg_tolerance * std::max(B.col(c).norm(), 1e-300);
    for (Eigen::Index c = 0; c < C; ++c)
      if (B.col(c).isZero(0)) X.col(c).setZero();  // its solution, exactly
    Eigen::MatrixXd R = B - Kx(X);
    const auto done = [&] {
      for (Eigen::Index c = 0; c < C; ++c)
        if (!(R.col(c).norm() <= bound[c])) return false;
      return true;
    };
    if (done()) return true;
    Eigen::MatrixXd Z = apply_factor(R), P = Z;
    Eigen::VectorXd rz = (R.array() * Z.array()).colwise().sum().transpose();
    for (int it = 0; it < o.max_cg_iterations; ++it) {
      ++stats.cg_iterations;
      const Eigen::MatrixXd Q = Kx(P);
      for (Eigen::Index c = 0; c < C; ++c) {
        const double pq = P.col(c).dot(Q.col(c));
        if (!(pq > 0)) continue;  // converged (or a direction K does not see): nothing to add
        const double alpha = rz[c] / pq;
        X.col(c) += alpha * P.col(c);
        R.col(c) -= alpha * Q.col(c);
      }
      if (done()) return X.allFinite();
      Z = apply_factor(R);
      for (Eigen::Index c = 0; c < C; ++c) {
        const double rz_new = R.col(c).dot(Z.col(c));
        const double beta = rz[c] > 0 ? rz_new / rz[c] : 0.0;
        P.col(c) = Z.col(c) + beta * P.col(c);
        rz[c] = rz_new;
      }
    }
    return false;
  }
};
}  // namespace detail

namespace {
/// The pins: the z of every free, undriven node on the plane.
std::vector<unsigned char> pins(const QuasiStaticSolver::Impl& m, const std::vector<int>& slot,
                                const std::vector<unsigned char>& on_plane) {
  std::vector<unsigned char> p(static_cast<size_t>(m.U), 0);
  if (on_plane.empty()) return p;
  for (size_t f = 0; f < m.free_nodes.size(); ++f) {
    const int n = m.free_nodes[f];
    p[3 * f + 2] = on_plane[n] && slot[n] == -2;
  }
  return p;
}
}  // namespace

void detail::QuasiStaticWork::set_tools_state(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                              const std::vector<unsigned char>& on_plane, bool psd) {
  const std::vector<int> slot = driven_slots(model, model.manipulated(), on_plane, who);
  if (!m.matches(model)) {  // pins() needs the free nodes of this mesh
    m.analyse(model);
    ++stats.analyses;
  }
  set_state(model, x, pins(m, slot, on_plane), psd);
}

namespace {

/// K_ft: the free coordinates' coupling to the tools' (-H of each spring between them), the
/// pins' rows 0.
Eigen::MatrixXd free_tool_coupling(const QuasiStaticSolver::Impl& m, const Model& model,
                                   const Eigen::Ref<const Eigen::Matrix3Xd>& x, bool psd) {
  Eigen::MatrixXd Kft = Eigen::MatrixXd::Zero(m.U, 3 * model.num_manipulated());
  for (int s = 0; s < model.num_springs(); ++s) {
    const int i = model.spring_i()[s], j = model.spring_j()[s];
    const int fi = m.free_index[i], fj = m.free_index[j];
    const int ti = model.manipulated_index(i), tj = model.manipulated_index(j);
    int f = -1, t = -1;
    if (fi >= 0 && tj >= 0)
      f = fi, t = tj;
    else if (fj >= 0 && ti >= 0)
      f = fj, t = ti;
    else
      continue;
    Kft.block(3 * f, 3 * t, 3, 3) -= spring_stiffness_block(model, x, s, psd);
  }
  for (int c = 0; c < m.U; ++c)
    if (m.pinned[c]) Kft.row(c).setZero();
  return Kft;
}

/// The rows of G asked (3 per node of `nodes`) that are free coordinates: `rows` their
/// coordinates, `at` their rows in G; a tool's rows are set in G (identity) here.
void asked_rows(const QuasiStaticSolver::Impl& m, const Model& model, const std::vector<int>& nodes, Eigen::MatrixXd& G,
                std::vector<int>& rows, std::vector<int>& at) {
  for (size_t q = 0; q < nodes.size(); ++q) {
    const int n = nodes[q], f = m.free_index[n], l = model.manipulated_index(n);
    for (int a = 0; a < 3; ++a) {
      if (f >= 0) {
        rows.push_back(3 * f + a);
        at.push_back(3 * static_cast<int>(q) + a);
      } else if (l >= 0) {
        G(3 * q + a, 3 * l + a) = 1.0;
      }
    }
  }
}

/// The linearisation point's X0 = K0^-1 F0 on this state's pins, and its residual R = F - K X0
/// on this state; false when the point has none for these columns (or another psd), F is 0 or
/// |R| > tolerance |F|. The point moved onto this state's pins (the table contacts change by a
/// few nodes from one period to the next): a pinned coordinate's equation, d x_c = b_c, holds
/// exactly (X0: 0, its right-hand side is 0); the contacts made or lost since then are in the
/// residual like any other change of K.
/// Kft is the state's own (free_tool_coupling's): a state and a point give one answer, kept.
const QuasiStaticSolver::Impl::Linearisation::Residual* pinned_solution(const QuasiStaticSolver::Impl& m,
                                                                        const Eigen::MatrixXd& Kft, double tolerance) {
  const auto& lin = m.lin;
  if (!(lin.valid && lin.psd == m.psd && lin.X0.rows() == m.U && lin.X0.cols() == Kft.cols())) return nullptr;
  auto& r = lin.residual;
  if (r.values != m.values_version || r.point != lin.point || r.R.cols() != Kft.cols()) {
    r.X0 = lin.X0;
    for (int c = 0; c < m.U; ++c)
      if (m.pinned[c]) r.X0.row(c).setZero();
    r.R = Kft - m.K.selfadjointView<Eigen::Lower>() * r.X0;
    r.scale = Kft.norm();
    r.values = m.values_version;
    r.point = lin.point;
  }
  return r.scale > 0 && r.R.norm() <= tolerance * r.scale ? &r : nullptr;
}

/// E_rows: the unit columns of the rows asked (U x rows).
Eigen::MatrixXd unit_columns(int U, const std::vector<int>& rows) {
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(U, static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) E(rows[r], static_cast<Eigen::Index>(r)) = 1.0;
  return E;
}

}  // namespace

bool QuasiStaticSolver::first_order(const Eigen::MatrixXd& Kft, const std::vector<int>& rows, Eigen::MatrixXd& Gf) {
  Impl& m = *impl_;
  Impl::Linearisation& lin = m.lin;
  if (lin.rows != rows) return false;
  const auto* point = pinned_solution(m, Kft, options_.linearisation_tolerance);
  if (!point) return false;
  const Eigen::MatrixXd& X0 = point->X0;
  const Eigen::MatrixXd& R = point->R;
  Eigen::MatrixXd EX(static_cast<Eigen::Index>(rows.size()), Kft.cols());  // E^T X0: the rows asked
  for (size_t r = 0; r < rows.size(); ++r) EX.row(static_cast<Eigen::Index>(r)) = X0.row(rows[r]);
  if (!lin.have_y) {
    if (!(m.have_factor && stats_.factorisations == lin.factorisation)) return false;  // its factor is gone
    lin.Y0 = detail::QuasiStaticWork{m, options_, stats_, "quasi_static"}.apply_factor(unit_columns(m.U, rows));
    lin.have_y = true;
  }
  Eigen::MatrixXd Y0 = lin.Y0;
  const double* v = m.K.valuePtr();
  for (int c = 0; c < m.U; ++c)
    if (m.pinned[c]) Y0.row(c).setZero();
  for (size_t r = 0; r < rows.size(); ++r)
    if (m.pinned[rows[r]]) Y0(rows[r], static_cast<Eigen::Index>(r)) = 1.0 / v[m.diag_pos[rows[r]]];
  Gf = -(EX + Y0.transpose() * R);  // exact at the point, first order about it
  ++stats_.linearised;
  return true;
}

Eigen::MatrixXd QuasiStaticSolver::tool_influence(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                                  const std::vector<int>& nodes,
                                                  const std::vector<unsigned char>& on_plane, const char* who,
                                                  bool psd) {
  const int N = model.num_nodes(), M = model.num_manipulated();
  for (int n : nodes) MSM_CHECK_ARG(n >= 0 && n < N, who, ": node ", n, " out of range [0, ", N, ")");
  detail::QuasiStaticWork w{*impl_, options_, stats_, who};
  w.set_tools_state(model, x, on_plane, psd);
  Impl& m = *impl_;
  Eigen::MatrixXd G = Eigen::MatrixXd::Zero(3 * static_cast<Eigen::Index>(nodes.size()), 3 * M);
  const Eigen::MatrixXd Kft = free_tool_coupling(m, model, x, psd);
  std::vector<int> rows, at;  // the free coordinates asked, and their rows in G
  asked_rows(m, model, nodes, G, rows, at);
  if (rows.empty() || M == 0) return G;
  Eigen::MatrixXd Gf;  // rows x 3M: G = -K^-1 K_ft restricted to the rows
  Impl::Linearisation& lin = m.lin;
  const bool linearise = options_.linearisation_tolerance > 0 && options_.backend != QuasiStaticBackend::kEigenLDLT;
  if (linearise && first_order(Kft, rows, Gf)) {
  } else if (linearise) {  // a new linearisation point: this state factorised, X0 exact (Y0 when needed)
    ++stats_.solves;
    lin.valid = false;  // until both solutions are in
    if (!m.factor_current) w.factorise();
    lin.X0 = w.apply_factor(Kft);
    lin.Y0.resize(0, 0);
    lin.have_y = false;
    lin.factorisation = stats_.factorisations;
    ++lin.point;
    lin.rows = rows;
    lin.psd = m.psd;
    lin.valid = true;
    Gf.resize(static_cast<Eigen::Index>(rows.size()), 3 * M);
    for (size_t r = 0; r < rows.size(); ++r) Gf.row(static_cast<Eigen::Index>(r)) = -lin.X0.row(rows[r]);
  } else if (rows.size() < static_cast<size_t>(3 * M)) {  // adjoint: Y = K^-1 E_rows, G_rows = -Y^T K_ft
    const Eigen::MatrixXd Y = w.solve(unit_columns(m.U, rows), {rows, 0});
    Gf = -Y.transpose() * Kft;
  } else {
    const Eigen::MatrixXd X = w.solve(Kft, {{}, 1});
    Gf.resize(static_cast<Eigen::Index>(rows.size()), 3 * M);
    for (size_t r = 0; r < rows.size(); ++r) Gf.row(static_cast<Eigen::Index>(r)) = -X.row(rows[r]);
  }
  for (size_t r = 0; r < rows.size(); ++r) {
    if (m.pinned[rows[r]])
      G.row(at[r]).setZero();  // its z stays
    else
      G.row(at[r]) = Gf.row(static_cast<Eigen::Index>(r));
  }
  if (!G.allFinite()) throw std::runtime_error(detail::concat(who, ": non-finite quasi-static displacements"));
  return G;
}

Eigen::MatrixXd QuasiStaticSolver::tool_stiffness(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                                  const std::vector<unsigned char>& on_plane, const char* who,
                                                  bool psd) {
  const int M = model.num_manipulated();
  detail::QuasiStaticWork w{*impl_, options_, stats_, who};
  w.set_tools_state(model, x, on_plane, psd);
  Impl& m = *impl_;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3 * M, 3 * M);
  for (int s = 0; s < model.num_springs(); ++s) {  // K_tt
    const int ti = model.manipulated_index(model.spring_i()[s]), tj = model.manipulated_index(model.spring_j()[s]);
    if (ti < 0 && tj < 0) continue;
    const Eigen::Matrix3d H = spring_stiffness_block(model, x, s, psd);
    if (ti >= 0) S.block<3, 3>(3 * ti, 3 * ti) += H;
    if (tj >= 0) S.block<3, 3>(3 * tj, 3 * tj) += H;
    if (ti >= 0 && tj >= 0) {
      S.block<3, 3>(3 * ti, 3 * tj) -= H;
      S.block<3, 3>(3 * tj, 3 * ti) -= H;
    }
  }
  if (m.U == 0 || M == 0) return S;
  const Eigen::MatrixXd Kft = free_tool_coupling(m, model, x, psd);
  const auto* point = options_.linearisation_tolerance > 0 && !Kft.isZero(0)
                          ? pinned_solution(m, Kft, options_.linearisation_tolerance)
                          : nullptr;
  if (Kft.isZero(0)) {
    // no spring between a tool and a free node: S = K_tt
  } else if (point) {
    S -= Kft.transpose() * point->X0 + point->X0.transpose() * point->R;  // 2 F^T X0 - X0^T K X0
  } else {
    ++stats_.solves;
    if (!m.factor_current) w.factorise();
    S -= Kft.transpose() * w.apply_factor(Kft);
  }
  S = 0.5 * (S + S.transpose()).eval();
  if (!S.allFinite()) throw std::runtime_error(detail::concat(who, ": non-finite tool stiffness"));
  return S;
}

namespace {

/// The driven nodes of a response split by kind: held ones (a tool's or a fixed node's, in
/// `held`, their slot among the held in `held_slot`) and free ones constrained by their
/// reaction forces (`freed`), as indices into `driven`.
struct DrivenSplit {
  std::vector<int> held, freed, held_slot;
  DrivenSplit(const QuasiStaticSolver::Impl& m, const std::vector<int>& driven, int N) : held_slot(N, -1) {
    for (int d = 0; d < static_cast<int>(driven.size()); ++d)
      (m.free_index[driven[d]] >= 0 ? freed : held).push_back(d);
    for (size_t h = 0; h < held.size(); ++h) held_slot[driven[held[h]]] = static_cast<int>(h);
  }
};

/// Nothing free: S = K_dd, the springs between held nodes.
void held_only_schur(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x, const DrivenSplit& d, bool psd,
                     Eigen::MatrixXd& schur) {
  for (int s = 0; s < model.num_springs(); ++s) {
    const int hi = d.held_slot[model.spring_i()[s]], hj = d.held_slot[model.spring_j()[s]];
    if (hi < 0 && hj < 0) continue;
    const Eigen::Matrix3d B = spring_stiffness_block(model, x, s, psd);
    const int di = hi >= 0 ? d.held[hi] : -1, dj = hj >= 0 ? d.held[hj] : -1;
    if (di >= 0) schur.block<3, 3>(3 * di, 3 * di) += B;
    if (dj >= 0) schur.block<3, 3>(3 * dj, 3 * dj) += B;
    if (di >= 0 && dj >= 0) {
      schur.block<3, 3>(3 * di, 3 * dj) -= B;
      schur.block<3, 3>(3 * dj, 3 * di) -= B;
    }
  }
}

/// K_fh (the free coordinates' coupling to the held nodes, the pins' rows 0) and K_hh.
void held_coupling(const QuasiStaticSolver::Impl& m, const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                   const DrivenSplit& d, bool psd, Eigen::MatrixXd& Kfh, Eigen::MatrixXd& Khh) {
  const int H = static_cast<int>(d.held.size());
  Kfh = Eigen::MatrixXd::Zero(m.U, 3 * H);
  Khh = Eigen::MatrixXd::Zero(3 * H, 3 * H);
  for (int s = 0; s < model.num_springs(); ++s) {
    const int i = model.spring_i()[s], j = model.spring_j()[s];
    const int hi = d.held_slot[i], hj = d.held_slot[j];
    if (hi < 0 && hj < 0) continue;
    const Eigen::Matrix3d B = spring_stiffness_block(model, x, s, psd);
    const int fi = m.free_index[i], fj = m.free_index[j];
    if (hi >= 0) Khh.block<3, 3>(3 * hi, 3 * hi) += B;
    if (hj >= 0) Khh.block<3, 3>(3 * hj, 3 * hj) += B;
    if (hi >= 0 && hj >= 0) {
      Khh.block<3, 3>(3 * hi, 3 * hj) -= B;
      Khh.block<3, 3>(3 * hj, 3 * hi) -= B;
    }
    if (hi >= 0 && fj >= 0) Kfh.block<3, 3>(3 * fj, 3 * hi) -= B;
    if (hj >= 0 && fi >= 0) Kfh.block<3, 3>(3 * fi, 3 * hj) -= B;
  }
  for (int c = 0; c < m.U; ++c)
    if (m.pinned[c]) Kfh.row(c).setZero();
}

/// Every free coordinate's response to the held (Gh) and the driven free (Gc) coordinates,
/// and the reactions at the driven free ones (lam_h, lam_c), from Z = K^-1 K_fh and
/// W = K^-1 E_c: x_f = -Z dh + W lambda, the constraint x_c = dc gives lambda.
struct FreeResponse {
  Eigen::MatrixXd Gh, Gc, lam_h, lam_c;
};
FreeResponse free_response(const QuasiStaticSolver::Impl& m, const std::vector<int>& driven, const DrivenSplit& d,
                           const Eigen::MatrixXd& Z, const Eigen::MatrixXd& W, const char* who) {
  const int H = static_cast<int>(d.held.size()), C = static_cast<int>(d.freed.size());
  FreeResponse g{-Z, Eigen::MatrixXd::Zero(m.U, 3 * C), Eigen::MatrixXd::Zero(3 * C, 3 * H),
                 Eigen::MatrixXd::Zero(3 * C, 3 * C)};
  if (C == 0) return g;
  Eigen::MatrixXd Wcc(3 * C, 3 * C), Zc(3 * C, 3 * H);
  for (int c = 0; c < C; ++c) {
    const int f = m.free_index[driven[d.freed[c]]];
    Wcc.middleRows(3 * c, 3) = W.middleRows(3 * f, 3);
    Zc.middleRows(3 * c, 3) = Z.middleRows(3 * f, 3);
  }
  const Eigen::LDLT<Eigen::MatrixXd> Winv(0.5 * (Wcc + Wcc.transpose()));  // symmetric to round-off
  if (Winv.info() != Eigen::Success)
    throw std::runtime_error(detail::concat(who, ": the driven free nodes' compliance could not be inverted"));
  g.lam_c = Winv.solve(Eigen::MatrixXd::Identity(3 * C, 3 * C));
  g.lam_h = g.lam_c * Zc;
  g.Gh += W * g.lam_h;
  g.Gc = W * g.lam_c;
  g.lam_c.diagonal().array() -= m.eps;  // the force on the node itself, less the regularisation's share
  return g;
}

/// G in driven order for the free nodes that are not driven, and S: the forces holding the
/// driven nodes (held: K_hh dh + K_hf x_f; free: lambda).
void scatter_response(const QuasiStaticSolver::Impl& m, const DrivenSplit& d, const FreeResponse& g,
                      const Eigen::MatrixXd& Kfh, const Eigen::MatrixXd& Khh, QuasiStaticResponse& r) {
  const int H = static_cast<int>(d.held.size()), C = static_cast<int>(d.freed.size());
  for (size_t f = 0; f < r.free_nodes.size(); ++f) {
    const int k = m.free_index[r.free_nodes[f]];
    for (int a = 0; a < 3; ++a) {
      if (m.pinned[3 * k + a]) continue;  // its z stays
      for (int h = 0; h < H; ++h)
        r.influence.block(3 * f + a, 3 * d.held[h], 1, 3) = g.Gh.block(3 * k + a, 3 * h, 1, 3);
      for (int c = 0; c < C; ++c)
        r.influence.block(3 * f + a, 3 * d.freed[c], 1, 3) = g.Gc.block(3 * k + a, 3 * c, 1, 3);
    }
  }
  const Eigen::MatrixXd Shh = Khh + Kfh.transpose() * g.Gh, Shc = Kfh.transpose() * g.Gc;
  for (int a = 0; a < H; ++a) {
    for (int b = 0; b < H; ++b) r.schur.block<3, 3>(3 * d.held[a], 3 * d.held[b]) = Shh.block<3, 3>(3 * a, 3 * b);
    for (int c = 0; c < C; ++c) r.schur.block<3, 3>(3 * d.held[a], 3 * d.freed[c]) = Shc.block<3, 3>(3 * a, 3 * c);
  }
  for (int c = 0; c < C; ++c) {
    for (int b = 0; b < H; ++b) r.schur.block<3, 3>(3 * d.freed[c], 3 * d.held[b]) = g.lam_h.block<3, 3>(3 * c, 3 * b);
    for (int e = 0; e < C; ++e) r.schur.block<3, 3>(3 * d.freed[c], 3 * d.freed[e]) = g.lam_c.block<3, 3>(3 * c, 3 * e);
  }
}

}  // namespace

QuasiStaticResponse QuasiStaticSolver::response(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                                const std::vector<int>& driven,
                                                const std::vector<unsigned char>& on_plane, const char* who, bool psd) {
  const int N = model.num_nodes(), D = static_cast<int>(driven.size());
  const std::vector<int> slot = driven_slots(model, driven, on_plane, who);
  QuasiStaticResponse r;
  r.free_index.assign(N, -1);
  for (int n = 0; n < N; ++n)
    if (slot[n] == -2) {
      r.free_index[n] = static_cast<int>(r.free_nodes.size());
      r.free_nodes.push_back(n);
    }
  const int F = static_cast<int>(r.free_nodes.size());
  r.influence = Eigen::MatrixXd::Zero(3 * F, 3 * D);
  r.schur = Eigen::MatrixXd::Zero(3 * D, 3 * D);
  if (D == 0) return r;
  MSM_CHECK_SIZE(std::string(who) + " x", x.rows(), x.cols(), 3, N);
  MSM_CHECK_ARG(x.allFinite(), who, ": non-finite positions");
  detail::QuasiStaticWork w{*impl_, options_, stats_, who};
  if (!impl_->matches(model)) {
    impl_->analyse(model);
    ++stats_.analyses;
  }
  Impl& m = *impl_;
  const DrivenSplit d(m, driven, N);
  const int H = static_cast<int>(d.held.size()), C = static_cast<int>(d.freed.size());
  if (F == 0 && C == 0) {
    held_only_schur(model, x, d, psd, r.schur);
    return r;
  }
  w.set_state(model, x, pins(m, slot, on_plane), psd);
  Eigen::MatrixXd Kfh, Khh;
  held_coupling(m, model, x, d, psd, Kfh, Khh);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(m.U, 3 * C);
  for (int c = 0; c < C; ++c)
    for (int a = 0; a < 3; ++a) E(3 * m.free_index[driven[d.freed[c]]] + a, 3 * c + a) = 1.0;
  Eigen::MatrixXd B(m.U, 3 * H + 3 * C);
  B << Kfh, E;
  // Directly, not by CG: W's errors are amplified by cond(Wcc) in lambda (called once a run).
  ++stats_.solves;
  if (!m.factor_current) w.factorise();
  const Eigen::MatrixXd X = w.apply_factor(B);
  const FreeResponse g = free_response(m, driven, d, X.leftCols(3 * H), X.rightCols(3 * C), who);
  scatter_response(m, d, g, Kfh, Khh, r);
  if (!r.influence.allFinite() || !r.schur.allFinite())
    throw std::runtime_error(detail::concat(who, ": non-finite quasi-static displacements"));
  return r;
}

QuasiStaticResponse quasi_static_response(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                          const std::vector<int>& driven, const std::vector<unsigned char>& on_plane,
                                          const char* who, bool psd) {
  QuasiStaticSolver solver;
  return solver.response(model, x, driven, on_plane, who, psd);
}

}  // namespace msm
