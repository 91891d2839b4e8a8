// The receding-horizon controller: its step response is the twin's (finite differences of
// the nonlinear rollout), its prediction is what the twin does under its plan, its bounds
// hold without the safety filter, a soft constraint that cannot hold gives way through its
// named slack, and it converges where the PA's one-period inverse cannot.
#define MSM_TEST_CELL
#include <cmath>

#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/controller/mpc.hpp"
#include "msm/features/feature.hpp"
#include "msm/model/twin.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

struct Twin {
  std::shared_ptr<const Model> model;
  ControlClock clock{1.5e-3, 20};
  std::shared_ptr<ModelTwin> twin;
  std::shared_ptr<PointFeature> feature;
};

/// The 300-node block of Fig. 3.8 as a twin, pulled for a few periods (deformed, moving).
Twin pulled_twin() {
  const test::BlockScene s = test::block_scene(300);
  Twin t;
  t.model = std::make_shared<const Model>(s.mesh, ModelParams::thesis_sparse(), s.tools);
  t.twin = std::make_shared<ModelTwin>(t.model, t.clock);
  t.feature = std::make_shared<PointFeature>(3, s.features);
  Eigen::Matrix3Xd u(3, 3);
  u << 0.01, -0.01, 0.0, 0.0, 0.01, 0.01, 0.005, 0.0, -0.005;
  for (int k = 0; k < 3; ++k) t.twin->advance(u);
  return t;
}

Eigen::VectorXd features_of(const Twin& t) { return t.feature->value(t.twin->positions(t.feature->nodes())); }

TEST(StepResponse, SnapshotsAreTheNonlinearRolloutsDerivativeAndFreeResponse) {
  const Twin t = pulled_twin();
  const Model& model = *t.model;
  const int periods = 3, rho = 20;
  for (bool locality : {true, false}) {
    JacobianOptions o;
    o.rho = periods * rho;
    o.snapshot_every = rho;
    o.locality = locality;
    TangentJacobian tj(model, t.feature->nodes(), o);
    tj.compute(t.twin->data());
    const TangentSnapshots& snap = tj.snapshots();
    ASSERT_EQ(static_cast<int>(snap.S.size()), periods);
    for (int i = 0; i < periods; ++i) {
      const auto rollout = [&](const Eigen::VectorXd& v) {
        Data d = t.twin->data();
        advance(model, d, Eigen::Map<const Eigen::Matrix3Xd>(v.data(), 3, model.num_manipulated()), (i + 1) * rho);
        return Eigen::VectorXd(t.feature->value(d.x(Eigen::all, t.feature->nodes())));
      };
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3 * model.num_manipulated());
      test::expect_jacobian_matches(snap.S[i], test::finite_difference_jacobian(rollout, zero, 1e-5), 1e-6,
                                    "S after " + std::to_string(i + 1) + " periods");
      EXPECT_LT((snap.free.col(i) - rollout(zero)).cwiseAbs().maxCoeff(), 1e-12) << "free response, period " << i + 1;
    }
    // The last snapshot is the A of a rollout of the same length: its velocity is A's.
    EXPECT_GT(snap.S.back().norm(), snap.S.front().norm());
  }
  expect_throw_with<std::invalid_argument>(
      [&] {
        JacobianOptions o;
        o.rho = 20;
        o.snapshot_every = 7;
        TangentJacobian(model, t.feature->nodes(), o);
      },
      {"snapshot_every", "divide rho"});
}

TEST(Mpc, WithTheToolsStillItPredictsWhatTheTwinDoesAlone) {
  // The plan held at zero (a prohibitive motion weight): the prediction is the twin's motion
  // with the tools still, what the commands already sent have still to do. At a refresh with
  // the free response: the twin's own rollout (exact); between refreshes: the refresh's free
  // response shifted plus the pulse responses of the commands sent since (within 5 %);
  // without the free response, from rest: the pulse responses of every command sent.
  struct Case {
    int refresh;
    bool feedforward, from_rest;
    double tol;
  };
  for (const Case& c : {Case{1, true, false, 1e-9}, Case{100, true, false, 0.05}, Case{1, false, true, 0.15}}) {
    Twin t = pulled_twin();
    if (c.from_rest) t.twin->reset();
    MpcOptions o;
    o.feedforward = c.feedforward;
    o.refresh = c.refresh;
    o.motion_weight = 1e12;
    MpcController mpc(t.model, t.feature, t.clock, o);
    Eigen::Matrix3Xd u(3, 3);
    u << 0.01, -0.01, 0.0, 0.0, 0.01, 0.01, 0.005, 0.0, -0.005;
    for (int k = 0; k < 2; ++k) {
      mpc.update(features_of(t), features_of(t), *t.twin, 0);
      t.twin->advance(u);
      mpc.applied(u);
    }
    const Eigen::VectorXd s0 = features_of(t);
    mpc.update(s0, s0, *t.twin, 0);
    EXPECT_LT(mpc.plan().cwiseAbs().maxCoeff(), 1e-9);
    ModelTwin still = *t.twin;
    double worst = 0, motion = 0;
    for (int k = 0; k < o.horizon; ++k) {
      still.advance(Eigen::Matrix3Xd::Zero(3, 3));
      const Eigen::VectorXd s = still.positions(t.feature->nodes()).reshaped();
      worst = std::max(worst, (s - mpc.predicted().col(k)).norm());
      motion = std::max(motion, (s - s0).norm());
    }
    EXPECT_GT(motion, 1e-4);
    EXPECT_LE(worst, c.tol * motion) << "refresh " << c.refresh << ", feedforward " << c.feedforward;
  }
}

TEST(Mpc, ItsPredictionIsWhatTheTwinDoesUnderThePlan) {
  // The plan applied to a copy of the twin period by period moves the features where the
  // controller predicted, to first order: within 10 % of the motion at a refresh, 30 %
  // between two (the step response of two periods ago, before a saturated start).
  for (int refresh : {1, 3}) {
    Twin t = pulled_twin();
    MpcOptions o;
    o.feedforward = true;
    o.refresh = refresh;
    MpcController mpc(t.model, t.feature, t.clock, o);
    const Eigen::VectorXd target = features_of(t) + Eigen::VectorXd::Constant(9, 0.002);
    for (int k = 0; k < 2; ++k) {  // two periods in closed loop: the second is between refreshes
      const Eigen::Matrix3Xd u = mpc.update(features_of(t), target, *t.twin, 0);
      EXPECT_EQ(mpc.report().status, 0) << qp_status_name(mpc.report().status) << ", period " << k;
      t.twin->advance(u);
      mpc.applied(u);
    }
    const Eigen::VectorXd s0 = features_of(t);
    mpc.update(s0, target, *t.twin, 0);
    EXPECT_EQ(mpc.report().status, 0) << qp_status_name(mpc.report().status);
    ModelTwin copy = *t.twin;
    double worst = 0, motion = 0;
    for (int k = 0; k < mpc.options().horizon; ++k) {
      Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 3);
      for (int l = 0; l < 3; ++l) u.col(l) = mpc.plan().col(k).segment(3 * l, 3);
      copy.advance(u);
      const Eigen::VectorXd s = copy.positions(t.feature->nodes()).reshaped();
      worst = std::max(worst, (s - mpc.predicted().col(k)).norm());
      motion = std::max(motion, (s - s0).norm());
    }
    EXPECT_GT(motion, 5e-4) << "the plan moves the features";
    EXPECT_LT(worst, (refresh == 1 ? 0.1 : 0.3) * motion) << "refresh " << refresh;
  }
}

TEST(Mpc, KeepsEveryToolUnderItsSpeedAndAccelerationWithoutTheFilter) {
  Twin t = pulled_twin();
  MpcOptions o;
  o.max_speed = 0.02;
  o.max_acceleration = 0.2;
  MpcController mpc(t.model, t.feature, t.clock, o);
  const Eigen::VectorXd target = features_of(t) + Eigen::VectorXd::Constant(9, 0.03);  // far: saturating
  Eigen::Matrix3Xd last = Eigen::Matrix3Xd::Zero(3, 3);
  mpc.applied(last);
  for (int k = 0; k < 5; ++k) {
    const Eigen::Matrix3Xd u = mpc.update(features_of(t), target, *t.twin, 0);
    EXPECT_LE(u.colwise().norm().maxCoeff(), o.max_speed * (1 + 1e-6));
    EXPECT_LE((u - last).colwise().norm().maxCoeff() / t.clock.period(), o.max_acceleration * (1 + 1e-6));
    EXPECT_LE(mpc.plan().cwiseAbs().maxCoeff(), o.max_speed / std::sqrt(3.0) * (1 + 1e-6));
    t.twin->advance(u);
    mpc.applied(u);
    last = u;
  }
  EXPECT_GT(last.colwise().norm().maxCoeff(), 0.5 * o.max_speed / std::sqrt(3.0)) << "it does use the speed it has";
}

TEST(Mpc, ALimitThatCannotHoldGivesWayThroughItsNamedSlack) {
  // A workspace box the tools are already out of: the QP is still solved (the hard bounds
  // hold together), the workspace slack reports the violation, the stretch and force slacks
  // stay zero, the command is finite and moves the tools back towards the box.
  Twin t = pulled_twin();
  MpcOptions o;
  const Eigen::Matrix3Xd p = t.twin->positions(t.model->manipulated());
  o.workspace.resize(3, 2);
  o.workspace.col(0) = p.rowwise().minCoeff().array() + 0.01;  // every tool 1 cm out on some axis
  o.workspace.col(1) = p.rowwise().maxCoeff().array() + 0.05;
  o.max_stretch = 10;
  o.max_force = 100;
  MpcController mpc(t.model, t.feature, t.clock, o);
  const Eigen::Matrix3Xd u = mpc.update(features_of(t), features_of(t), *t.twin, 0);
  const QpReport& r = mpc.report();
  EXPECT_EQ(r.status, 0) << qp_status_name(r.status);
  EXPECT_GT(r.slack[2], 0.005) << "workspace slack, m";
  EXPECT_EQ(r.slack[0], 0);
  EXPECT_EQ(r.slack[1], 0);
  EXPECT_GT(r.active, 0);
  EXPECT_TRUE(u.allFinite());
  ASSERT_TRUE(mpc.diagnostics().qp.has_value());
  // The tool with the largest shortfall moves towards the box's min corner.
  for (int l = 0; l < 3; ++l)
    for (int a = 0; a < 3; ++a)
      if (p(a, l) < o.workspace(a, 0) - 0.005) EXPECT_GT(u(a, l), 0) << "tool " << l << " axis " << a;
}

TEST(Mpc, AStretchBoundKeepsTheToolsSpringsShorterThanWithout) {
  // A far target pulls the springs at the tools; with mpc_max_stretch they stay near the
  // bound (linearised each period, so within a small overshoot), without it they go past.
  double peak[2] = {0, 0};
  for (int bounded = 0; bounded < 2; ++bounded) {
    Twin t = pulled_twin();
    MpcOptions o;
    o.max_stretch = bounded ? 1.15 : 0;
    MpcController mpc(t.model, t.feature, t.clock, o);
    Eigen::VectorXd target = features_of(t);
    for (int q = 0; q < 3; ++q) target[3 * q + 2] += 0.03;  // lift every feature 3 cm
    for (int k = 0; k < 40; ++k) {
      const Eigen::Matrix3Xd u = mpc.update(features_of(t), target, *t.twin, 0);
      EXPECT_EQ(mpc.report().status, 0) << qp_status_name(mpc.report().status) << ", period " << k;
      t.twin->advance(u);
      mpc.applied(u);
      for (int l = 0; l < 3; ++l) {
        const int tool = t.model->manipulated()[l];
        for (int a = t.model->tool_spring_start(l); a < t.model->tool_spring_start(l + 1); ++a) {
          const int s = t.model->tool_springs()[a];
          const int other = t.model->spring_i()[s] == tool ? t.model->spring_j()[s] : t.model->spring_i()[s];
          const double L = (t.twin->data().x.col(other) - t.twin->data().x.col(tool)).norm();
          peak[bounded] = std::max(peak[bounded], L / t.model->rest_length()[s]);
        }
      }
    }
  }
  EXPECT_GT(peak[0], 1.25) << "unbounded, the tools' springs stretch";
  EXPECT_LT(peak[1], 1.15 + 0.03) << "bounded";
}

TEST(Mpc, AForceBoundKeepsTheToolsReactionsLowerThanWithout) {
  // The same far target: with mpc_max_force (set above the pulled twin's reactions at the
  // start) the springs' pull on each tool, per axis, stays near the bound (linearised each
  // period), without it it goes well past.
  const auto reaction = [](const Twin& t) {
    const Eigen::Matrix3Xd f = spring_forces(*t.model, t.twin->data().x);
    double worst = 0;
    for (int n : t.model->manipulated()) worst = std::max(worst, f.col(n).cwiseAbs().maxCoeff());
    return worst;
  };
  const double bound = reaction(pulled_twin()) + 0.05;
  double peak[2] = {0, 0};
  for (int bounded = 0; bounded < 2; ++bounded) {
    Twin t = pulled_twin();
    MpcOptions o;
    o.max_force = bounded ? bound : 0;
    // Some of these force-bounded QPs take ProxQP 150-220 iterations, near the default cap of
    // 200: at the cap, whether a period reports solved turns on the last bits of the data (a
    // refactoring that moved no formula flipped two periods). The cap is raised here so that
    // the check below is about the QP, not about those bits.
    o.max_iterations = 1000;
    MpcController mpc(t.model, t.feature, t.clock, o);
    Eigen::VectorXd target = features_of(t);
    for (int q = 0; q < 3; ++q) target[3 * q + 2] += 0.03;
    for (int k = 0; k < 40; ++k) {
      const Eigen::Matrix3Xd u = mpc.update(features_of(t), target, *t.twin, 0);
      EXPECT_EQ(mpc.report().status, 0) << qp_status_name(mpc.report().status) << ", period " << k;
      t.twin->advance(u);
      mpc.applied(u);
      peak[bounded] = std::max(peak[bounded], reaction(t));
    }
  }
  EXPECT_GT(peak[0], 2 * bound) << "unbounded, N";
  EXPECT_LT(peak[1], 1.1 * bound) << "bounded, N";
}

TEST(Mpc, QuasiStaticOverOnePeriodIsThePasEnergyWeightedLaw) {
  // H = 1, no rate cost, the quasi-static prediction: the QP's minimiser is the PA's command
  // (3.70) with the quasi-static A and the energy-weighted damped inverse, mu^2 =
  // motion_weight / terminal_weight, but for the reference's exponential: the MPC asks for
  // (1 - exp(-lambda T)) e in a period where the PA asks for lambda T e.
  const Twin t = pulled_twin();
  PAOptions pa;
  pa.quasi_static = true;
  pa.feedforward = false;
  pa.pinv_damping = 0.05;
  pa.energy_weight = 5;
  MpcOptions o;
  o.quasi_static = true;
  o.horizon = 1;
  o.rate_weight = 0;
  o.motion_weight = pa.pinv_damping * pa.pinv_damping * o.terminal_weight;
  o.energy_weight = pa.energy_weight;
  o.gain = pa.gain;
  o.max_speed = 10;  // never binding
  ProposedController law(t.model, t.feature, t.clock, pa);
  MpcController mpc(t.model, t.feature, t.clock, o);
  const Eigen::VectorXd s = features_of(t);
  const Eigen::VectorXd s_star = s + Eigen::Vector3d(1e-3, -5e-4, 5e-4).replicate(3, 1);
  const Eigen::Matrix3Xd u_pa = law.update(s, s_star, *t.twin, 0);
  const Eigen::Matrix3Xd u_mpc = mpc.update(s, s_star, *t.twin, 0);
  ASSERT_EQ(mpc.report().status, 0) << qp_status_name(mpc.report().status);
  const double T = t.clock.period(), scale = (1 - std::exp(-o.gain * T)) / (o.gain * T);
  EXPECT_GT(u_pa.norm(), 1e-4);
  EXPECT_LT((u_mpc - scale * u_pa).norm(), 1e-6 * u_pa.norm());
  // Its prediction: the features follow the tools at once, by the PA's A.
  const Eigen::Map<const Eigen::VectorXd> v(u_mpc.data(), u_mpc.size());
  EXPECT_REL_NEAR(mpc.predicted().col(0), s + law.feature_jacobian().A * v * T, 1e-9);
}

TEST(Mpc, BadOptionsNameTheKey) {
  const Twin t = pulled_twin();
  const auto build = [&](MpcOptions o) { MpcController(t.model, t.feature, t.clock, o); };
  MpcOptions o;
  o.horizon = 0;
  expect_throw_with<std::invalid_argument>([&] { build(o); }, {"MpcOptions: horizon", "[1, 200]"});
  o = {};
  o.max_stretch = 0.9;
  expect_throw_with<std::invalid_argument>([&] { build(o); }, {"MpcOptions: max_stretch"});
  o = {};
  o.motion_weight = o.rate_weight = 0;
  expect_throw_with<std::invalid_argument>([&] { build(o); }, {"MpcOptions: motion_weight"});
  o = {};
  o.workspace.resize(3, 2);
  o.workspace << 0, -1, 0, 1, 1, -2;
  expect_throw_with<std::invalid_argument>([&] { build(o); }, {"MpcOptions: workspace", "axis 0"});
  o = {};
  o.quasi_static = o.feedforward = true;
  expect_throw_with<std::invalid_argument>([&] { build(o); }, {"no free response", "feedforward must be off"});
  o = {};
  o.energy_weight = -1;
  expect_throw_with<std::invalid_argument>([&] { build(o); }, {"MpcOptions: energy_weight"});
  MpcController ok(t.model, t.feature, t.clock);
  expect_throw_with<std::invalid_argument>([&] { ok.applied(Eigen::Matrix3Xd::Zero(3, 2)); },
                                           {"MpcController.applied"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: mpc, mpc_horizon: 0}"); },
                                           {"controller.mpc_horizon"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: mpc, mpc_refresh: -1}"); },
                                           {"controller.mpc_refresh"});
}

TEST(Mpc, ConvergesWhereThePasOnePeriodInverseStalls) {
  // Tools four springs from the features of a 300-node block (plant = model, no noise): the
  // PA's one-period response is nearly singular there (docs/comparison.md), the MPC's
  // horizon sees the response arrive. The cell logs every QP.
  CellConfig c = test::small_cell_config();
  c.tools.points << 0.0, 0.125, 0.0625, 0.0, 0.0, 0.125, 0.0625, 0.0625, 0.0625;
  c.features.points << 0.045, 0.08, 0.0625, 0.05, 0.05, 0.08, 0.0625, 0.0625, 0.0625;
  c.run.duration = 12;
  c.tools.grasp_radius = 0.015;  // patch grasps: a single node of this coarse mesh would tear its springs
  c.controller.type = "pa";
  const RunSummary pa = test::run_cell(c);
  c.controller.type = "mpc";
  test::MemoryLog log;
  const RunSummary mpc = test::run_cell(c, &log);
  EXPECT_FALSE(pa.converged) << pa.end_reason;
  EXPECT_TRUE(mpc.converged) << mpc.end_reason << " " << mpc.final_error_m << " from " << mpc.initial_error_m << " pa "
                             << pa.final_error_m;
  ASSERT_FALSE(log.records.empty());
  for (const PeriodRecord& r : log.records) {
    EXPECT_EQ(r.qp_status, 0) << "period " << r.period;
    EXPECT_GE(r.qp_iterations, 0);
    EXPECT_GT(r.qp_time, 0);
  }
  EXPECT_TRUE(std::isfinite(mpc.max_qp_time_s));
  EXPECT_TRUE(mpc.qp_statuses.empty());
}

}  // namespace
}  // namespace msm
