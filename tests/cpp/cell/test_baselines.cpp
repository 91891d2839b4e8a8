// The baselines behind the controller interface, in the small cell of test_cell.cpp.
#define MSM_TEST_CELL
#include <random>

#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

CellConfig small(const std::string& controller) {
  CellConfig c = test::small_cell_config();
  c.run.duration = 20;
  c.controller.type = controller;
  return c;
}

RunSummary run(const CellConfig& c) { return test::run_cell(c); }

TEST(Baselines, BroydenAndWlsConvergeWithoutNoise) {
  for (const char* name : {"broyden", "wls"}) {
    const RunSummary s = run(small(name));
    EXPECT_EQ(s.controller, name);
    EXPECT_TRUE(s.converged) << name << ": " << s.end_reason;
  }
}

/// Runs the exploration of `c`'s estimator in its cell; returns the explored Jacobian.
Eigen::MatrixXd explore(const CellConfig& c, bool check_one_axis_at_a_time = false) {
  Cell cell = build_cell(c);
  Stages& st = cell.stages;
  auto* est = dynamic_cast<EstimatedJacobianController*>(st.controller.get());
  EXPECT_NE(est, nullptr);
  if (!est) return {};
  const Eigen::VectorXd s_star = st.feature->target(cell.target);
  // Exploration: one axis per (explore_settle + explore_periods) periods, 9 axes, and a
  // last still block.
  const int explore = 9 * (c.controller.estimator.explore_periods + c.controller.estimator.explore_settle) +
                      c.controller.estimator.explore_settle;
  EXPECT_EQ(est->exploration_periods(), explore);
  for (int k = 0; k < explore; ++k) {
    const double t = cell.clock.time(k);
    st.perception->update(st.sensor->acquire(t), *st.twin);
    const Eigen::Matrix3Xd u =
        st.controller->update(st.feature->measure(st.perception->percept()), s_star, *st.twin, t);
    if (check_one_axis_at_a_time) EXPECT_LE((u.array() != 0).count(), 1) << "period " << k;
    st.controller->applied(u);
    cell.world->command(u);
    cell.world->advance();
  }
  return est->jacobian();
}

TEST(Baselines, BroydenExploresOneAxisAtATime) {
  // The explored Jacobian has the quasi-static response's structure: each feature moves
  // most with its own nearby tool.
  const Eigen::MatrixXd J = explore(small("broyden"), true);
  EXPECT_GT(J(0, 0), 0.05);
  EXPECT_GT(J(8, 8), 0.05);
  EXPECT_GT(diagnose(J).rank, 8);
  for (int q = 0; q < 3; ++q)  // feature q's rows: its own tool's block the largest
    for (int l = 0; l < 3; ++l)
      if (l != q) EXPECT_GT(J.block(3 * q, 3 * q, 3, 3).norm(), J.block(3 * q, 3 * l, 3, 3).norm()) << q << ", " << l;
}

TEST(Baselines, ExplorationStandsAboveTheThesisNoise) {
  // With the thesis's 0.4 mm uniform noise the explored Jacobian stays close to the
  // noise-free one (a 0.3 mm exploratory motion, our first version, gave mostly noise).
  CellConfig c = small("wls");
  const Eigen::MatrixXd clean = explore(c);
  c.sensor.noise = NoiseType::kUniform;
  c.sensor.amplitude = 4e-4;
  const Eigen::MatrixXd noisy = explore(c);
  EXPECT_LT((noisy - clean).norm(), 0.2 * clean.norm());
  const double smin = diagnose(clean).singular_values.minCoeff(),
               smin_noisy = diagnose(noisy).singular_values.minCoeff();
  EXPECT_NEAR(smin_noisy, smin, 0.5 * smin);
}

// A first-order lagged linear object, s_k = s_{k-1} + a (J q_k - s_{k-1}), excited by a
// random walk of the tool: the per-period pairs of a horizon of 1 see about a J (the lagged
// first period), pairs over h periods see most of the settled J. This is why local_ls and
// wls fit over several periods (docs/baselines.md).
double lagged_fit_error(int horizon) {
  EstimatorOptions o;
  o.kind = EstimatorKind::kLocalLS;
  o.horizon = horizon;
  o.window = 200;
  o.explore_settle = 1;
  o.min_motion = 1e-9;  // every pair: the test is about the horizon
  EstimatedJacobianController est(1, 1, o);
  const ModelTwin twin(std::make_shared<const Model>(test::small_block(50), ModelParams(), std::vector<int>{0}),
                       ControlClock());  // not read by the estimator
  Eigen::Matrix3d J;
  J << 0.8, 0.1, 0.0, -0.2, 0.6, 0.1, 0.0, 0.3, 0.5;
  const double a = 0.2;
  Eigen::Vector3d q = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Zero();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> speed(-0.01, 0.01);
  for (int k = 0; k < 400; ++k) {
    est.update(s, Eigen::Vector3d::Zero(), twin, k * o.period);
    const Eigen::Matrix3Xd u = Eigen::Vector3d(speed(rng), speed(rng), speed(rng));
    est.applied(u);
    q += u.col(0) * o.period;
    s += a * (J * q - s);
  }
  return (est.jacobian() - J).norm() / J.norm();
}

TEST(Baselines, FitsOverSeveralPeriodsSeeTheSettledResponse) {
  const double one = lagged_fit_error(1), ten = lagged_fit_error(10), thirty = lagged_fit_error(30);
  EXPECT_GT(one, 0.6);  // about 1 - a
  EXPECT_LT(ten, 0.5 * one);
  EXPECT_LT(thirty, ten);  // the bias shrinks like lag / horizon
  EXPECT_LT(thirty, 0.2);
}

TEST(Baselines, LocalLsConvergesWithoutNoise) {
  const RunSummary s = run(small("local_ls"));
  EXPECT_TRUE(s.converged) << s.end_reason;
}

TEST(Baselines, PidNeedsOneToolPerFeatureAndConvergesNearTheTool) {
  CellConfig c = small("pid");
  c.tools.points.conservativeResize(3, 2);
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"controller", "needs M = Q"});
  const RunSummary s = run(small("pid"));
  EXPECT_TRUE(s.converged) << s.end_reason;
}

TEST(Baselines, NearestPDrivesEachToolByTheFeatureNearestToIt) {
  // Assignment: tools (0,0), (1,0), (0.1,1) and features (1.1,0), (0,0.9): each tool takes
  // its nearest feature, a feature may drive two tools.
  Eigen::Matrix3Xd tools(3, 3), features(3, 2);
  tools << 0, 1, 0.1, 0, 0, 1, 0, 0, 0;
  features << 1.1, 0, 0, 0.9, 0, 0;
  EXPECT_EQ(nearest_features(tools, features), (std::vector<int>{1, 0, 1}));
  PidOptions o;
  o.kp = 2;
  PidController p(3, 2, o, nearest_features(tools, features));
  EXPECT_EQ(p.name(), "nearest_p");
  Eigen::VectorXd s(6), s_star = Eigen::VectorXd::Zero(6);
  s << 1, 2, 3, 4, 5, 6;
  const ModelTwin twin(std::make_shared<const Model>(make_chain(4, 0.03), ModelParams{}, std::vector<int>{0, 1, 2}),
                       ControlClock(ModelParams{}.dt, 20, 1, 1));
  const Eigen::Matrix3Xd u = p.update(s, s_star, twin, 0);  // (the P law reads no twin)
  EXPECT_EQ(u.col(0), Eigen::Vector3d(-8, -10, -12));
  EXPECT_EQ(u.col(1), Eigen::Vector3d(-2, -4, -6));
  EXPECT_EQ(u.col(2), Eigen::Vector3d(-8, -10, -12));
  // In the small cell (tools next to the features) it converges.
  const RunSummary r = run(small("nearest_p"));
  EXPECT_TRUE(r.converged) << r.end_reason;
}

TEST(Baselines, PaWithAFiniteDifferenceModelJacobianMatchesPa) {
  const RunSummary pa = run(small("pa")), fd = run(small("pa_fd"));
  EXPECT_EQ(fd.controller, "pa_fd");
  EXPECT_TRUE(fd.converged);
  EXPECT_NEAR(fd.time_to_converge_s, pa.time_to_converge_s, 0.1);
}

TEST(Pa, PredictingOverTwoPeriodsSeesALargerResponseAndCommandsLess) {
  // prediction_periods = 2: A over 2 rho steps (larger singular values for a damped
  // object), so the first command is smaller; the model still advances one period per
  // update, and the loop converges.
  CellConfig one = small("pa"), two = small("pa");
  two.controller.pa.prediction_periods = 2;
  double smin[2], speed[2];
  int k = 0;
  for (const CellConfig* c : {&one, &two}) {
    Cell cell = build_cell(*c);
    const Stages& st = cell.stages;
    const Eigen::VectorXd s = st.feature->value(cell.world->markers());
    const Eigen::Matrix3Xd u = st.controller->update(s, st.feature->target(cell.target), *st.twin, 0.0);
    smin[k] = st.controller->diagnostics().sigma_min;
    speed[k++] = u.colwise().norm().maxCoeff();
  }
  EXPECT_GT(smin[1], 1.5 * smin[0]);
  EXPECT_LT(speed[1], speed[0]);
  const RunSummary s = run(two);
  EXPECT_TRUE(s.converged) << s.end_reason;
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {prediction_periods: 0}"); },
                                           {"controller.prediction_periods"});
}

TEST(Pa, TheQuasiStaticJacobianIsTheTwinsStaticResponse) {
  // controller.quasi_static: A_s is jacobian_quasi_static of the twin at the feature nodes
  // (larger than the one-period A: the whole settled response), b stays the one-period free
  // response, and the loop converges.
  CellConfig one = small("pa"), qs = small("pa");
  qs.controller.pa.quasi_static = true;
  double smin[2];
  int k = 0;
  for (const CellConfig* c : {&one, &qs}) {
    Cell cell = build_cell(*c);
    const Stages& st = cell.stages;
    st.twin->advance(Eigen::Matrix3Xd::Constant(3, 3, 0.005));  // a deformed, moving state
    const Eigen::VectorXd s = st.feature->value(st.twin->positions(st.feature->nodes()));
    st.controller->update(s, st.feature->target(cell.target), *st.twin, 0.0);
    smin[k++] = st.controller->diagnostics().sigma_min;
    const auto& pa = dynamic_cast<const ProposedController&>(*st.controller);
    const DeformationJacobian period = jacobian_tangent(st.twin->model(), st.twin->data(), st.feature->nodes());
    EXPECT_REL_NEAR(Eigen::MatrixXd(pa.feature_jacobian().b), Eigen::MatrixXd(period.b), 1e-12);
    if (c == &qs) {
      EXPECT_EQ(pa.name(), "pa_qs");
      EXPECT_REL_NEAR(pa.feature_jacobian().A,
                      jacobian_quasi_static(st.twin->model(), st.twin->data(), st.feature->nodes()), 1e-12);
    }
  }
  EXPECT_GT(smin[1], 1.5 * smin[0]);
  const RunSummary s = run(qs);
  EXPECT_EQ(s.controller, "pa_qs");
  EXPECT_TRUE(s.converged) << s.end_reason;
  // The summary counts the servo loop's factorisations and first-order A's: with the cell's
  // default refresh an A every 2nd period, with a refresh of 1 one a period.
  EXPECT_EQ(qs.controller.pa.quasi_static_refresh, 2);
  EXPECT_GE(s.quasi_static_factorisations, 1);
  EXPECT_EQ(s.quasi_static_factorisations + s.quasi_static_linearised, (s.periods + 1) / 2);
  qs.controller.pa.quasi_static_refresh = 1;
  const RunSummary every = run(qs);
  EXPECT_TRUE(every.converged) << every.end_reason;
  EXPECT_EQ(every.quasi_static_factorisations + every.quasi_static_linearised, every.periods);
  EXPECT_EQ(run(one).quasi_static_factorisations, 0);
  // With a refresh of 3 updates the quasi-static A is reused for two more periods.
  qs.controller.pa.quasi_static_refresh = 3;
  {
    Cell cell = build_cell(qs);
    const Stages& st = cell.stages;
    const auto& pa = dynamic_cast<const ProposedController&>(*st.controller);
    const Eigen::VectorXd s_star = st.feature->target(cell.target);
    std::vector<Eigen::MatrixXd> A;
    for (int k = 0; k < 4; ++k) {
      const Eigen::VectorXd s = st.feature->value(st.twin->positions(st.feature->nodes()));
      const Eigen::Matrix3Xd u = st.controller->update(s, s_star, *st.twin, 0.03 * k);
      A.push_back(pa.feature_jacobian().A);
      if (k < 3) EXPECT_EQ(A[k], A[0]) << "update " << k;
      // The twin's solver answers to first order about its last factorised state (second order
      // in its 20 % residual bound, QuasiStaticOptions::linearisation_tolerance).
      if (k == 3)
        EXPECT_LT(test::rel_diff(A[3], jacobian_quasi_static(st.twin->model(), st.twin->data(), st.feature->nodes())),
                  0.08);
      st.twin->advance(u);
    }
    EXPECT_GT(test::rel_diff(A[3], A[0]), 1e-9);
  }
  // The first order's residual bound is the PA's key; the twin's solver follows it (0: exact).
  EXPECT_EQ(parse_config("controller: {quasi_static_tolerance: 0.1}").controller.pa.quasi_static_tolerance, 0.1);
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {quasi_static_tolerance: 2}"); },
                                           {"controller.quasi_static_tolerance"});
  qs.controller.pa.quasi_static_refresh = 1;
  qs.controller.pa.quasi_static_tolerance = 0;
  const RunSummary exact = run(qs);
  EXPECT_EQ(exact.quasi_static_linearised, 0);
  EXPECT_GT(every.quasi_static_linearised, 0) << "the default answers some periods to first order";
  EXPECT_TRUE(parse_config("controller: {quasi_static: true}").controller.pa.quasi_static);
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {quasi_static_refresh: 0}"); },
                                           {"controller.quasi_static_refresh"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {quasi_static: 2}"); },
                                           {"controller.quasi_static"});
  // The A's table contacts: touching by default, bearing on request, round-tripped.
  EXPECT_EQ(parse_config("{}").controller.pa.table_contact.band, TableContact::touching().band);
  const CellConfig bearing = parse_config("controller: {table_contacts: bearing}");
  EXPECT_EQ(bearing.controller.pa.table_contact.band, TableContact::bearing().band);
  EXPECT_EQ(bearing.controller.pa.table_contact.load, TableContact::bearing().load);
  EXPECT_EQ(parse_config(to_yaml(bearing)).controller.pa.table_contact.load, TableContact::bearing().load);
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {table_contacts: sticky}"); },
                                           {"controller.table_contacts", "touching | bearing"});
}

TEST(Baselines, BadParametersNameTheKey) {
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: broyden, alpha: 3}"); },
                                           {"controller.alpha", "<= 1"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: kalman}"); },
                                           {"controller.type", "broyden"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: local_ls, horizon: -1}"); },
                                           {"controller.horizon", "[0, 100000]"});
}

}  // namespace
}  // namespace msm
