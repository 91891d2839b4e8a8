#include "msm/controller/mpc.hpp"

// proxsuite's dense ProxQP (header-only), in this one file.
#include <proxsuite/proxqp/dense/dense.hpp>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "msm/core/check.hpp"
#include "msm/model/spring.hpp"

namespace msm {

namespace {
namespace pq = proxsuite::proxqp;
// "No bound" for ProxQP: far beyond any length (mm) or force (N) here; 1e20 made its
// infeasibility test misfire on the soft rows.
constexpr double kQpInf = 1e9;
constexpr double kMm = 1e3;  // the QP works in mm: tool displacement per period, feature error
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

const char* qp_status_name(int status) {
  static const char* const names[] = {"solved",           "max_iter",        "primal_infeasible",
                                      "closest_feasible", "dual_infeasible", "not_run"};
  return status >= 0 && status < 6 ? names[status] : "none";
}

void validate(const MpcOptions& o) {
  check_keys(o, "MpcOptions");
  const auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  MSM_CHECK_ARG(finite_nonneg(o.gain), "MpcOptions: gain (the reference's rate) must be >= 0, got ", o.gain);
  MSM_CHECK_ARG(o.motion_weight + o.rate_weight > 0,
                "MpcOptions: motion_weight and rate_weight cannot both be 0 (the QP would be singular along "
                "motions the features do not see)");
  MSM_CHECK_ARG(std::isfinite(o.max_speed) && o.max_speed > 0,
                "MpcOptions: max_speed (the tools' speed bound) must be > 0, got ", o.max_speed);
  MSM_CHECK_ARG(finite_nonneg(o.max_acceleration), "MpcOptions: max_acceleration must be >= 0 m/s^2, got ",
                o.max_acceleration);
  MSM_CHECK_ARG(finite_nonneg(o.energy_weight), "MpcOptions: energy_weight must be >= 0, got ", o.energy_weight);
  MSM_CHECK_ARG(!(o.quasi_static && o.feedforward),
                "MpcOptions: the quasi-static prediction has no free response: feedforward must be off with "
                "quasi_static");
  MSM_CHECK_ARG(o.max_stretch == 0 || o.max_stretch > 1,
                "MpcOptions: max_stretch must be 0 (none) or a length ratio > 1, got ", o.max_stretch);
  if (o.workspace.cols() != 0) {
    MSM_CHECK_ARG(o.workspace.cols() == 2, "MpcOptions: workspace must be [min corner, max corner], got ",
                  o.workspace.cols(), " columns");
    for (int a = 0; a < 3; ++a)
      MSM_CHECK_ARG(o.workspace(a, 0) < o.workspace(a, 1), "MpcOptions: workspace: min corner >= max corner on axis ",
                    a);
  }
}

struct MpcController::Impl {
  struct ToolSpring {
    int tool, spring;           // tool index l, spring index
    int tool_node, other_node;  // the spring's ends: the tool's node and the other
    int row_tool, row_other;    // their indices into `nodes`
  };
  std::shared_ptr<const Model> model;
  std::shared_ptr<const Feature> feature;
  ControlClock clock;
  MpcOptions o;
  int dim = 3, M = 0, nu = 0, H = 0, S = 0;  // S = feature dimension
  double T = 0;
  std::vector<int> nodes;  // features' nodes, then the tools' spring neighbours
  std::vector<ToolSpring> springs;
  std::optional<TangentJacobian> tangent;
  std::vector<Eigen::MatrixXd> P;   // pulse responses (S_i - S_(i-1)) / T, rows of `nodes`, i = 1..H
  std::vector<Eigen::MatrixXd> Cs;  // step responses S_i / T, i = 0..H (mm per mm of a held command)
  Eigen::MatrixXd drift;            // (dim nodes) x (H + 1): free(k) - x at the refresh, k = 0..H (m)
  Eigen::MatrixXd W;                // quasi_static, energy_weight > 0: the motion cost's metric (nu x nu)
  int age = -1;
  Eigen::VectorXd last_d;                // the last applied command, mm per period
  std::vector<Eigen::VectorXd> history;  // applied commands, most recent first (at most H)
  Eigen::VectorXd warm_x;
  int n = 0, n_in = 0, slack_stretch = -1, slack_force = -1, slack_workspace = -1;
  std::unique_ptr<pq::dense::QP<double>> qp;

  bool stretch_on() const { return o.max_stretch > 0 && !springs.empty(); }
  bool force_on() const { return o.max_force > 0 && !springs.empty(); }
  bool workspace_on() const { return o.workspace.cols() == 2; }

  void build_tangent() {
    age = -1;
    if (o.quasi_static) return;  // no rollout
    JacobianOptions j;
    j.rho = clock.model_steps() * H;
    j.snapshot_every = clock.model_steps();
    j.locality = o.locality;
    tangent.emplace(*model, nodes, j);
  }

  void setup() {
    dim = model->dim();
    M = model->num_manipulated();
    nu = dim * M;
    H = o.horizon;
    S = feature->dimension();
    T = clock.period();
    nodes = feature->nodes();
    std::unordered_map<int, int> row;
    for (size_t q = 0; q < nodes.size(); ++q) row.emplace(nodes[q], static_cast<int>(q));
    const auto row_of = [&](int node) {
      auto it = row.find(node);
      if (it != row.end()) return it->second;
      nodes.push_back(node);
      row.emplace(node, static_cast<int>(nodes.size()) - 1);
      return static_cast<int>(nodes.size()) - 1;
    };
    springs.clear();
    if (o.max_stretch > 0 || o.max_force > 0)
      for (int l = 0; l < M; ++l) {
        const int tool = model->manipulated()[l];
        for (int a = model->tool_spring_start(l); a < model->tool_spring_start(l + 1); ++a) {
          const int s = model->tool_springs()[a];
          const int other = model->spring_i()[s] == tool ? model->spring_j()[s] : model->spring_i()[s];
          springs.push_back({l, s, tool, other, row_of(tool), row_of(other)});
        }
      }
    n = nu * H;
    slack_stretch = stretch_on() ? n++ : -1;
    slack_force = force_on() ? n++ : -1;
    slack_workspace = workspace_on() ? n++ : -1;
    n_in = 0;
    if (o.max_acceleration > 0) n_in += nu * H;
    if (workspace_on()) n_in += 2 * nu * H;
    if (stretch_on()) n_in += static_cast<int>(springs.size()) * H;
    if (force_on()) n_in += 2 * nu * H;
    qp = std::make_unique<pq::dense::QP<double>>(n, 0, n_in, true);
    qp->settings.eps_abs = o.tolerance;
    qp->settings.eps_rel = 0;
    qp->settings.max_iter = o.max_iterations;
    qp->settings.verbose = false;
    // The QP is feasible by construction (soft rows have an unbounded slack, the hard bounds
    // hold together): keep ProxQP's infeasibility test from firing on slow progress.
    qp->settings.eps_primal_inf = 1e-14;
    qp->settings.eps_dual_inf = 1e-14;
    qp->settings.initial_guess = pq::InitialGuessStatus::WARM_START;
    last_d = Eigen::VectorXd::Zero(nu);
    warm_x = Eigen::VectorXd::Zero(n);
    build_tangent();
  }

  /// The step response at the twin's state (every `refresh` periods).
  void refresh_prediction(const ModelTwin& twin) {
    if (o.quasi_static) return refresh_quasi_static(twin);
    const TangentJacobian& tj = *tangent;
    tangent->compute(twin.data());
    const TangentSnapshots& snap = tj.snapshots();
    P.resize(static_cast<size_t>(H));
    Cs.assign(static_cast<size_t>(H + 1), Eigen::MatrixXd::Zero(snap.S[0].rows(), nu));
    for (int i = 0; i < H; ++i) {
      P[i] = (i == 0 ? snap.S[0] : Eigen::MatrixXd(snap.S[i] - snap.S[i - 1])) / T;
      Cs[i + 1] = snap.S[i] / T;
    }
    const Eigen::Index R = dim * static_cast<Eigen::Index>(nodes.size());
    drift.resize(R, H + 1);
    drift.col(0).setZero();
    for (size_t q = 0; q < nodes.size(); ++q)
      for (int a = 0; a < dim; ++a)
        for (int k = 1; k <= H; ++k) drift(dim * q + a, k) = snap.free(dim * q + a, k - 1) - twin.data().x(a, nodes[q]);
    age = 0;
  }

  /// The quasi-static step response: every period's pulse moves the nodes by G at once and
  /// for good (P_i = G, S_i / T = i G), nothing drifts; W at the same state and contacts.
  void refresh_quasi_static(const ModelTwin& twin) {
    const std::vector<unsigned char> on_plane = resting_on_table(*model, twin.data().x, o.table_contact);
    const Eigen::MatrixXd G = jacobian_quasi_static(*model, twin.data(), nodes, on_plane, true, &twin.quasi_static());
    P.assign(static_cast<size_t>(H), G);
    Cs.resize(static_cast<size_t>(H + 1));
    for (int i = 0; i <= H; ++i) Cs[i] = static_cast<double>(i) * G;
    drift = Eigen::MatrixXd::Zero(G.rows(), H + 1);
    if (o.energy_weight > 0) W = tool_energy_metric(twin, on_plane, o.energy_weight, "MpcController energy_weight");
    age = 0;
  }

  /// Where a command held for one period leaves the nodes m periods after its start (mm per
  /// mm): S_m - S_(m-1); past the horizon, the last one (the settled displacement).
  Eigen::MatrixXd pulse(int m) const {
    if (m <= 0) return Eigen::MatrixXd::Zero(Cs[0].rows(), nu);
    m = std::min(m, H);
    return Cs[m] - Cs[m - 1];
  }
  /// The refresh's free response (m) at k periods after it, linearly extrapolated past H.
  Eigen::VectorXd free_at(int k) const {
    if (k <= H) return drift.col(k);
    return drift.col(H) + (k - H) * (drift.col(H) - drift.col(H - 1));
  }
  /// The motion of the nodes of interest from now over k = 1..H periods with the tools held
  /// still, mm, one column per k: what the commands already sent have still to do (each
  /// one's pulse response, from where it is to where it will be) and, with feedforward, the
  /// twin's own free response at the refresh, shifted by its age (it contains the commands
  /// sent before the refresh).
  Eigen::MatrixXd in_flight() const {
    Eigen::MatrixXd out = Eigen::MatrixXd::Zero(drift.rows(), H);
    const int sent = static_cast<int>(history.size());
    const int from = o.feedforward ? std::min(age, sent) : sent;
    for (int k = 1; k <= H; ++k) {
      if (o.feedforward) out.col(k - 1) = kMm * (free_at(age + k) - free_at(age));
      for (int i = 1; i <= from; ++i) out.col(k - 1) += (pulse(i + k) - pulse(i)) * history[i - 1];
    }
    return out;
  }

  // The steps of update(), in its order.

  /// The QP of a period, in mm (tool displacement per period, feature error): the cost
  /// 1/2 z^T Hq z + g^T z, the box lbox <= z <= ubox, the inequalities l <= C z <= u.
  struct Qp {
    Eigen::MatrixXd G;         ///< the features' motion over the horizon per planned displacement
    Eigen::MatrixXd flight_s;  ///< the features' motion still to come from the commands sent
    Eigen::MatrixXd flight;    ///< the same of the nodes of interest
    Eigen::VectorXd c, w;      ///< prediction offset minus reference, and its weights
    Eigen::MatrixXd Hq, C;
    Eigen::VectorXd g, lbox, ubox, l, u;
    Eigen::VectorXd d_prev;  ///< the last command kept in the speed box
    double dmax = 0;         ///< the speed box, mm per period
  };
  /// A twin that took a model of other parameters (same mesh and tools): follow it.
  void follow(const ModelTwin& twin);
  /// The features' prediction over the horizon as a linear function of the plan.
  void predict(const Eigen::VectorXd& e0, const FeatureJacobian& Jx, Qp& q) const;
  /// Twice the tracking, motion, rate and slack costs; the speed box.
  void cost(Qp& q) const;
  /// The rows of each limit that is on, from row r; each returns the next free row.
  int acceleration_rows(Qp& q, int r) const;
  int workspace_rows(const ModelTwin& twin, Qp& q, int r) const;
  int stretch_rows(const Eigen::Matrix3Xd& x, Qp& q, int r) const;
  int force_rows(const Eigen::Matrix3Xd& x, Qp& q, int r) const;
  /// The last plan shifted by a period (its last period repeated), no slack, in the box.
  Eigen::VectorXd warm_start(double dmax) const;
};

MpcController::MpcController(std::shared_ptr<const Model> model, std::shared_ptr<const Feature> feature,
                             const ControlClock& clock, MpcOptions options)
    : impl_(std::make_unique<Impl>()), options_(std::move(options)) {
  validate(options_);
  MSM_CHECK_ARG(model != nullptr, "MpcController: no model");
  MSM_CHECK_ARG(feature != nullptr, "MpcController: no feature");
  MSM_CHECK_ARG(model->num_manipulated() >= 1, "MpcController: the model has no tools (manipulated nodes)");
  MSM_CHECK_ARG(feature->coords() == model->dim(), "MpcController: the feature '", feature->name(), "' reads ",
                feature->coords(), "-D points but the model is ", model->dim(), "-D");
  for (int q : feature->nodes())
    MSM_CHECK_ARG(q >= 0 && q < model->num_nodes(), "MpcController: feature node ", q, " is not a node of the model (",
                  model->num_nodes(), " nodes)");
  impl_->model = std::move(model);
  impl_->feature = std::move(feature);
  impl_->clock = clock;
  impl_->o = options_;
  impl_->setup();
  plan_ = Eigen::MatrixXd::Zero(impl_->nu, impl_->H);
  predicted_ = Eigen::MatrixXd::Zero(impl_->S, impl_->H);
}

MpcController::~MpcController() = default;

int MpcController::num_tools() const { return impl_->M; }
int MpcController::dimension() const { return impl_->S; }

void MpcController::applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  Impl& m = *impl_;
  MSM_CHECK_SIZE("MpcController.applied u (tool velocities)", u.rows(), u.cols(), 3, m.M);
  for (int l = 0; l < m.M; ++l)
    for (int a = 0; a < m.dim; ++a) m.last_d[m.dim * l + a] = kMm * m.T * u(a, l);
  m.history.insert(m.history.begin(), m.last_d);
  if (static_cast<int>(m.history.size()) > m.H) m.history.pop_back();
}

ControllerDiagnostics MpcController::diagnostics() const {
  ControllerDiagnostics d;
  d.qp = report_;
  return d;
}

void MpcController::Impl::follow(const ModelTwin& twin) {
  if (&twin.model() == model.get()) return;
  MSM_CHECK_ARG(twin.model().num_nodes() == model->num_nodes() && twin.model().manipulated() == model->manipulated(),
                "MpcController.update: the twin's model (", twin.model().num_nodes(), " nodes, ",
                twin.model().num_manipulated(), " tools) is not of the mesh and tools this controller was built for (",
                model->num_nodes(), ", ", M, ")");
  model = twin.model_ptr();
  build_tangent();
}

void MpcController::Impl::predict(const Eigen::VectorXd& e0, const FeatureJacobian& Jx, Qp& q) const {
  const int nU = nu * H;
  const int Qf = static_cast<int>(feature->nodes().size());
  // Feature rows of the pulse responses, mm of feature per mm of tool motion.
  std::vector<Eigen::MatrixXd> F(static_cast<size_t>(H));
  for (int i = 0; i < H; ++i) F[i] = Jx * P[i].topRows(dim * Qf);
  q.G = Eigen::MatrixXd::Zero(S * H, nU);
  for (int k = 1; k <= H; ++k)
    for (int j = 0; j < k; ++j) q.G.block(S * (k - 1), nu * j, S, nu) = F[k - 1 - j];
  q.flight = in_flight();                        // mm, rows of the nodes of interest
  q.flight_s = Jx * q.flight.topRows(dim * Qf);  // the feature's, mm
  q.c.resize(S * H);
  for (int k = 1; k <= H; ++k) {
    Eigen::VectorXd ck = kMm * e0 + q.flight_s.col(k - 1);
    if (o.reference) ck -= kMm * std::exp(-o.gain * k * T) * e0;
    q.c.segment(S * (k - 1), S) = ck;
  }
  q.w = Eigen::VectorXd::Ones(S * H);
  q.w.tail(S).setConstant(o.terminal_weight);
}

void MpcController::Impl::cost(Qp& q) const {
  const int nU = nu * H;
  q.Hq = Eigen::MatrixXd::Zero(n, n);
  q.g = Eigen::VectorXd::Zero(n);
  q.Hq.topLeftCorner(nU, nU) = 2 * q.G.transpose() * q.w.asDiagonal() * q.G;
  q.g.head(nU) = 2 * q.G.transpose() * (q.w.asDiagonal() * q.c);
  if (W.size())
    for (int k = 0; k < H; ++k) q.Hq.block(nu * k, nu * k, nu, nu) += 2 * o.motion_weight * W;
  else
    q.Hq.topLeftCorner(nU, nU).diagonal().array() += 2 * o.motion_weight;
  const double rw = 2 * o.rate_weight;
  for (int k = 0; k < H; ++k) {
    q.Hq.block(nu * k, nu * k, nu, nu).diagonal().array() += rw * (k < H - 1 ? 2.0 : 1.0);
    if (k + 1 < H) {
      q.Hq.block(nu * k, nu * (k + 1), nu, nu).diagonal().array() -= rw;
      q.Hq.block(nu * (k + 1), nu * k, nu, nu).diagonal().array() -= rw;
    }
  }
  // The speed box, and the last command kept in it (what is feasible from it).
  q.dmax = kMm * T * o.max_speed / std::sqrt(static_cast<double>(dim));
  q.d_prev = last_d.cwiseMax(-q.dmax).cwiseMin(q.dmax);
  q.g.head(nu) -= rw * q.d_prev;
  // Slack: slack_weight (sigma^2 + sigma) in the scaled units (the linear part an exact
  // penalty while the bound's multiplier is below it). 1e6 made ProxQP stall at its iteration
  // limit, a linear term alone took it 10x the iterations (docs/benchmarks.md).
  for (int f : {slack_stretch, slack_force, slack_workspace})
    if (f >= 0) {
      q.Hq(f, f) = 2 * o.slack_weight;
      q.g[f] = o.slack_weight;
    }
  q.lbox.resize(n);
  q.ubox.resize(n);
  q.lbox.head(nU).setConstant(-q.dmax);
  q.ubox.head(nU).setConstant(q.dmax);
  q.lbox.tail(n - nU).setZero();
  q.ubox.tail(n - nU).setConstant(kQpInf);
}

int MpcController::Impl::acceleration_rows(Qp& q, int r) const {
  if (!(o.max_acceleration > 0)) return r;
  const double da = kMm * T * T * o.max_acceleration / std::sqrt(static_cast<double>(dim));
  for (int k = 0; k < H; ++k)
    for (int i = 0; i < nu; ++i, ++r) {
      q.C(r, nu * k + i) = 1;
      if (k > 0) q.C(r, nu * (k - 1) + i) = -1;
      q.l[r] = (k == 0 ? q.d_prev[i] : 0.0) - da;
      q.u[r] = (k == 0 ? q.d_prev[i] : 0.0) + da;
    }
  return r;
}

int MpcController::Impl::workspace_rows(const ModelTwin& twin, Qp& q, int r) const {
  if (!workspace_on()) return r;
  const Eigen::Matrix3Xd p0 = twin.positions(model->manipulated());
  for (int k = 1; k <= H; ++k)
    for (int i = 0; i < nu; ++i) {
      const int tool = i / dim, a = i % dim;
      for (int j = 0; j < k; ++j) q.C(r, nu * j + i) = q.C(r + 1, nu * j + i) = 1;
      q.C(r, slack_workspace) = -1;  // sum d - sigma <= max
      q.u[r] = kMm * (o.workspace(a, 1) - p0(a, tool));
      q.C(r + 1, slack_workspace) = 1;  // sum d + sigma >= min
      q.l[r + 1] = kMm * (o.workspace(a, 0) - p0(a, tool));
      r += 2;
    }
  return r;
}

int MpcController::Impl::stretch_rows(const Eigen::Matrix3Xd& x, Qp& q, int r) const {
  if (!stretch_on()) return r;
  for (const ToolSpring& ts : springs) {
    const int tool = ts.tool_node, other = ts.other_node;
    const Eigen::VectorXd dvec = (x.col(other) - x.col(tool)).head(dim);
    const double L = dvec.norm(), lmax = o.max_stretch * model->rest_length()[ts.spring];
    const Eigen::RowVectorXd nvec = dvec.transpose() / std::max(L, 1e-12);
    std::vector<Eigen::RowVectorXd> rho(static_cast<size_t>(H));
    for (int i = 0; i < H; ++i)
      rho[i] = nvec * (P[i].middleRows(dim * ts.row_other, dim) - P[i].middleRows(dim * ts.row_tool, dim));
    for (int k = 1; k <= H; ++k, ++r) {
      for (int j = 0; j < k; ++j) q.C.block(r, nu * j, 1, nu) = rho[k - 1 - j];
      q.C(r, slack_stretch) = -1;
      const double free = nvec.dot(q.flight.col(k - 1).segment(dim * ts.row_other, dim) -
                                   q.flight.col(k - 1).segment(dim * ts.row_tool, dim));
      q.u[r] = kMm * (lmax - L) - free;
    }
  }
  return r;
}

int MpcController::Impl::force_rows(const Eigen::Matrix3Xd& x, Qp& q, int r) const {
  if (!force_on()) return r;
  // Reaction at each tool, linearised: f = f0 + sum_s J_s (dx_other - dx_tool), N per mm.
  Eigen::MatrixXd f0 = Eigen::MatrixXd::Zero(dim, M);
  std::vector<std::vector<Eigen::MatrixXd>> phi(static_cast<size_t>(M),
                                                std::vector<Eigen::MatrixXd>(H, Eigen::MatrixXd::Zero(dim, nu)));
  Eigen::MatrixXd f_free = Eigen::MatrixXd::Zero(dim * M, H);  // N, per tool and axis
  for (const ToolSpring& ts : springs) {
    const Eigen::Vector3d d = x.col(ts.other_node) - x.col(ts.tool_node);
    const Eigen::Vector3d kk = model->spring_stiffness().col(ts.spring);
    const double l0 = model->rest_length()[ts.spring];
    const SpringCoefficients sc = spring_coefficients(d.norm(), l0);
    f0.col(ts.tool) += (kk.asDiagonal() * (sc.a * d)).head(dim);
    const Eigen::MatrixXd J = spring_derivative(d, l0, kk).topLeftCorner(dim, dim) / kMm;
    for (int i = 0; i < H; ++i)
      phi[ts.tool][i] += J * (P[i].middleRows(dim * ts.row_other, dim) - P[i].middleRows(dim * ts.row_tool, dim));
    for (int k = 1; k <= H; ++k)  // the in-flight motion's force
      f_free.col(k - 1).segment(dim * ts.tool, dim) += J * (q.flight.col(k - 1).segment(dim * ts.row_other, dim) -
                                                            q.flight.col(k - 1).segment(dim * ts.row_tool, dim));
  }
  for (int k = 1; k <= H; ++k)
    for (int tl = 0; tl < M; ++tl)
      for (int a = 0; a < dim; ++a) {
        for (int j = 0; j < k; ++j)
          q.C.block(r, nu * j, 1, nu) = q.C.block(r + 1, nu * j, 1, nu) = phi[tl][k - 1 - j].row(a);
        q.C(r, slack_force) = -1;
        const double fk = f0(a, tl) + f_free(dim * tl + a, k - 1);
        q.u[r] = o.max_force - fk;
        q.C(r + 1, slack_force) = 1;
        q.l[r + 1] = -o.max_force - fk;
        r += 2;
      }
  return r;
}

Eigen::VectorXd MpcController::Impl::warm_start(double dmax) const {
  const int nU = nu * H;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(n);
  if (H > 1) x0.head(nu * (H - 1)) = warm_x.segment(nu, nu * (H - 1));
  x0.segment(nu * (H - 1), nu) = warm_x.segment(nu * (H - 1), nu);
  x0.head(nU) = x0.head(nU).cwiseMax(-dmax).cwiseMin(dmax);
  return x0;
}

Eigen::Matrix3Xd MpcController::update(const Eigen::Ref<const Eigen::VectorXd>& s,
                                       const Eigen::Ref<const Eigen::VectorXd>& s_star, const ModelTwin& twin,
                                       double /*t*/) {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  m.follow(twin);
  MSM_CHECK_SIZE("MpcController.update s", s.size(), 1, m.S, 1);
  MSM_CHECK_SIZE("MpcController.update s_star", s_star.size(), 1, m.S, 1);
  if (m.age < 0 || ++m.age >= options_.refresh) m.refresh_prediction(twin);
  const int H = m.H, nu = m.nu, S = m.S, nU = nu * H;
  Impl::Qp q;
  m.predict(s - s_star, m.feature->jacobian(twin.positions(m.feature->nodes())), q);
  m.cost(q);
  q.C = Eigen::MatrixXd::Zero(m.n_in, m.n);
  q.l = Eigen::VectorXd::Constant(m.n_in, -kQpInf);
  q.u = Eigen::VectorXd::Constant(m.n_in, kQpInf);
  int r = m.acceleration_rows(q, 0);
  r = m.workspace_rows(twin, q, r);
  r = m.stretch_rows(twin.data().x, q, r);
  r = m.force_rows(twin.data().x, q, r);
  if (r != m.n_in) throw std::logic_error("MpcController: constraint rows miscounted");
  const Eigen::VectorXd x0 = m.warm_start(q.dmax);
  report_.predict_time_s = seconds_since(t0);
  const auto t1 = Clock::now();
  m.qp->init(q.Hq, q.g, std::nullopt, std::nullopt, q.C, q.l, q.u, q.lbox, q.ubox);
  const double init_s = seconds_since(t1);
  problem_ = {std::move(q.Hq), std::move(q.C),    std::move(q.g),   std::move(q.l),
              std::move(q.u),  std::move(q.lbox), std::move(q.ubox)};
  const auto t2 = Clock::now();  // ProxQP keeps its own copy: the problem is kept by moving, untimed
  // x only: ProxQP 0.7's warm start replaces z by a vector without the box rows.
  m.qp->solve(x0, std::nullopt, std::nullopt);
  report_.solve_time_s = init_s + seconds_since(t2);
  const auto& res = m.qp->results;
  report_.status = static_cast<int>(res.info.status);
  report_.iterations = static_cast<int>(res.info.iter);
  report_.active = static_cast<int>((res.z.array().abs() > 1e-9).count());
  const bool usable = (res.info.status == pq::QPSolverOutput::PROXQP_SOLVED ||
                       res.info.status == pq::QPSolverOutput::PROXQP_MAX_ITER_REACHED ||
                       res.info.status == pq::QPSolverOutput::PROXQP_SOLVED_CLOSEST_PRIMAL_FEASIBLE) &&
                      res.x.allFinite();
  Eigen::VectorXd z = usable ? Eigen::VectorXd(res.x) : Eigen::VectorXd::Zero(m.n);
  if (usable) z.head(nU) = z.head(nU).cwiseMax(-q.dmax).cwiseMin(q.dmax);  // the solver's tolerance, not a clip
  m.warm_x = z;
  const auto slack = [&](int f, double scale) { return f >= 0 ? std::max(0.0, z[f]) * scale : 0.0; };
  report_.slack = {slack(m.slack_stretch, 1 / kMm), slack(m.slack_force, 1.0), slack(m.slack_workspace, 1 / kMm)};
  for (int k = 0; k < H; ++k) plan_.col(k) = z.segment(nu * k, nu) / (kMm * m.T);
  const Eigen::VectorXd pred = q.G * z.head(nU) / kMm;  // feature motion from the plan
  for (int k = 1; k <= H; ++k) predicted_.col(k - 1) = s + pred.segment(S * (k - 1), S) + q.flight_s.col(k - 1) / kMm;
  report_.predicted_error = (predicted_.col(H - 1) - s_star).norm();
  Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, m.M);
  for (int tl = 0; tl < m.M; ++tl) out.col(tl).head(m.dim) = plan_.col(0).segment(m.dim * tl, m.dim);
  return out;
}

}  // namespace msm
