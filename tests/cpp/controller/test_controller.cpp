// The PA (3.70) through any feature's Jacobian (a fake nonlinear feature).
#define MSM_TEST_CELL
#include "common/fakes.hpp"
#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/registries.hpp"
#include "msm/model/stiffness.hpp"
#include "msm/sensor/frame_loss.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

TEST(Controller, ThePaServoesAnyFeatureThroughItsJacobian) {
  test::BlockScene scene = test::block_scene(200);
  auto model = std::make_shared<const Model>(scene.mesh, ModelParams(), scene.tools);
  const ControlClock clock;
  ModelTwin twin(model, clock);
  twin.advance(Eigen::Matrix3Xd::Constant(3, 3, 0.005));  // a moving state: b != 0
  auto points = std::make_shared<PointFeature>(3, scene.features);
  auto centroid = std::make_shared<test::CentroidFeature>(scene.features);
  ProposedController pa_points(model, points, clock), pa_centroid(model, centroid, clock);
  const Eigen::Matrix3Xd x = twin.positions(scene.features);
  pa_points.update(points->value(x), points->value(x), twin, 0);
  const Eigen::VectorXd s_star = centroid->value(x) + Eigen::Vector3d(1e-4, 0, 0);
  const Eigen::Matrix3Xd u = pa_centroid.update(centroid->value(x), s_star, twin, 0);
  // A_s = (ds/dx) A and b_s = (ds/dx) b, A and b of the feature points.
  const Eigen::MatrixXd J = centroid->jacobian(x);
  EXPECT_REL_NEAR(pa_centroid.feature_jacobian().A, Eigen::MatrixXd(J * pa_points.feature_jacobian().A), 1e-12);
  EXPECT_REL_NEAR(Eigen::MatrixXd(pa_centroid.feature_jacobian().b),
                  Eigen::MatrixXd(J * pa_points.feature_jacobian().b), 1e-12);
  EXPECT_TRUE(u.allFinite());
  // A twin whose model was replaced by one of other parameters (the online identification)
  // is followed: A as a controller built for that model computes it.
  const Eigen::MatrixXd A_before = pa_points.feature_jacobian().A;
  ModelParams stiffer;
  stiffer.stiffness *= 1.5;
  auto model2 = std::make_shared<const Model>(scene.mesh, stiffer, scene.tools);
  twin.set_model(model2);
  ProposedController pa_fresh(model2, points, clock);
  pa_points.update(points->value(x), points->value(x), twin, 0);
  pa_fresh.update(points->value(x), points->value(x), twin, 0);
  EXPECT_REL_NEAR(pa_points.feature_jacobian().A, pa_fresh.feature_jacobian().A, 1e-12);
  EXPECT_GT((pa_points.feature_jacobian().A - A_before).norm(), 1e-3 * A_before.norm());
  // A twin of another mesh is refused, and so is such a model in the twin.
  test::BlockScene coarse = test::block_scene(120);
  ModelTwin other(std::make_shared<const Model>(coarse.mesh, ModelParams(), coarse.tools), clock);
  expect_throw_with<std::invalid_argument>([&] { pa_points.update(points->value(x), points->value(x), other, 0); },
                                           {"not of the mesh and tools"});
  expect_throw_with<std::invalid_argument>(
      [&] { twin.set_model(std::make_shared<const Model>(coarse.mesh, ModelParams(), coarse.tools)); },
      {"ModelTwin.set_model", "nodes"});
  ModelParams finer_dt;
  finer_dt.dt = 0.75e-3;
  expect_throw_with<std::invalid_argument>(
      [&] { twin.set_model(std::make_shared<const Model>(scene.mesh, finer_dt, scene.tools)); }, {"dt = 0.00075"});
}

TEST(Controller, TheEnergyWeightedInverseMovesTheFeatureAlikeAndStrainsTheObjectLess) {
  // Three tools, one feature: a 6-D family of commands moves the feature the same way; with
  // energy_weight the damped inverse takes the one that stores less elastic energy (u^T S u).
  test::BlockScene scene = test::block_scene(300);
  auto model = std::make_shared<const Model>(scene.mesh, ModelParams(), scene.tools);
  const ControlClock clock;
  ModelTwin twin(model, clock);
  auto feature = std::make_shared<PointFeature>(3, std::vector<int>{scene.features[0]});
  PAOptions plain;
  plain.quasi_static = true;
  plain.feedforward = false;
  plain.pinv_damping = 0.05;
  PAOptions weighted = plain;
  weighted.energy_weight = 10;
  ProposedController a(model, feature, clock, plain), b(model, feature, clock, weighted);
  const Eigen::VectorXd s = feature->value(twin.positions(feature->nodes()));
  const Eigen::VectorXd s_star = s + Eigen::Vector3d(2e-3, -1e-3, 1e-3);
  const Eigen::Matrix3Xd ua = a.update(s, s_star, twin, 0), ub = b.update(s, s_star, twin, 0);
  const Eigen::Map<const Eigen::VectorXd> va(ua.data(), ua.size()), vb(ub.data(), ub.size());
  QuasiStaticSolver solver;
  const Eigen::MatrixXd S = solver.tool_stiffness(*model, twin.data().x);
  const Eigen::MatrixXd& A = a.feature_jacobian().A;
  EXPECT_REL_NEAR(A, b.feature_jacobian().A, 1e-12);
  const Eigen::VectorXd wanted = 0.9 * (s_star - s);  // lambda (s* - s): what both command
  EXPECT_LE((A * va - wanted).norm(), 0.2 * wanted.norm());
  EXPECT_LE((A * vb - wanted).norm(), 0.2 * wanted.norm());
  const double ea = va.dot(S * va), eb = vb.dot(S * vb);
  std::printf("energy rate: plain %.3e, weighted %.3e (x%.2f)\n", ea, eb, eb / ea);
  EXPECT_LT(eb, 0.7 * ea);
  // W = I is the plain damped inverse; bad weights and damping name the problem.
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(A.cols(), A.cols());
  EXPECT_REL_NEAR(weighted_damped_inverse(A, 0.05, I), pseudo_inverse(A, 0.05), 1e-10);
  expect_throw_with<std::invalid_argument>([&] { weighted_damped_inverse(A, 0.05, -I); }, {"not positive definite"});
  expect_throw_with<std::invalid_argument>([&] { weighted_damped_inverse(A, 0.0, I); }, {"mu must be > 0"});
}

TEST(Controller, TheScheduledGainRisesFromTheFarGainToTheNearOneAsTheErrorFalls) {
  // lambda(e) = far + (near - far) exp(-|e|_inf / scale) (ViSP's vpAdaptiveGain).
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero(), at_scale(0.001, -0.006, 0.002);
  EXPECT_DOUBLE_EQ(scheduled_gain(0.9, 6, 0.006, zero), 6);
  EXPECT_NEAR(scheduled_gain(0.9, 6, 0.006, at_scale), 0.9 + 5.1 / std::exp(1.0), 1e-12);
  EXPECT_NEAR(scheduled_gain(0.9, 6, 0.006, 100 * at_scale), 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(scheduled_gain(0.9, 0, 0.006, zero), 0.9);    // near 0: off
  EXPECT_DOUBLE_EQ(scheduled_gain(0.9, 0.5, 0.006, zero), 0.9);  // never below the far gain
  // The PA's command is the constant gain's times lambda(e) / lambda: the direction kept.
  test::BlockScene scene = test::block_scene(200);
  auto model = std::make_shared<const Model>(scene.mesh, ModelParams(), scene.tools);
  const ControlClock clock;
  ModelTwin twin(model, clock);
  auto points = std::make_shared<PointFeature>(3, scene.features);
  PAOptions constant = PAOptions::robust(), scheduled = constant;
  scheduled.gain_near = 6;
  scheduled.gain_trust_periods = 0;  // trusted from the first update (GainGuard: the next test)
  ProposedController a(model, points, clock, constant), b(model, points, clock, scheduled);
  const Eigen::VectorXd s = points->value(twin.positions(scene.features));
  Eigen::VectorXd s_star = s;
  s_star.head(3) += at_scale;
  const Eigen::Matrix3Xd ua = a.update(s, s_star, twin, 0), ub = b.update(s, s_star, twin, 0);
  ASSERT_GT(ua.norm(), 0);
  EXPECT_REL_NEAR(ub, Eigen::Matrix3Xd(ua * (scheduled_gain(0.9, 6, 0.006, at_scale) / 0.9)), 1e-12);
  // Its keys are checked where the options are.
  scheduled.gain_scale = 0;
  expect_throw_with<std::invalid_argument>([&] { ProposedController(model, points, clock, scheduled); },
                                           {"gain_scale"});
}

TEST(Controller, TheGainRisesOnlyWhileTheFeaturesMoveAsTheAPredicts) {
  // GainGuard: the misses |ds - A u T|_inf; the rise while none of the last trust_periods
  // exceeds trust_ratio x their median; the far gain before trust_periods are known.
  PAOptions o;
  o.gain = 1;
  o.gain_near = 5;
  o.gain_scale = 0.01;
  o.gain_trust_periods = 3;
  o.gain_trust_ratio = 2;
  const double T = 0.1;
  GainGuard guard(o, T);
  const Eigen::MatrixXd A = 2 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::Vector2d v(0.01, 0), e(0.01, 0);  // A v T = (2 mm, 0)
  Eigen::Vector2d s(0, 0);
  const double rise = scheduled_gain(1, 5, 0.01, e);
  std::vector<double> gains;
  std::vector<bool> held;                                  // GainGuard::held(): the far gain where the schedule rose
  const auto period = [&](const Eigen::Vector2d& noise) {  // the features move as predicted, plus noise
    gains.push_back(guard.gain(s, e));
    held.push_back(guard.held());
    guard.applied(A, v);
    s += A * v * T + noise;
  };
  for (double n : {1e-4, -1e-4, 1.5e-4}) period(Eigen::Vector2d(n, 0));
  period(Eigen::Vector2d(0, 1e-4));  // 3 misses known, none above 2 x their median
  ASSERT_EQ(gains.size(), 4u);
  EXPECT_EQ(gains[0], 1);  // before 3 misses
  EXPECT_EQ(gains[2], 1);
  EXPECT_DOUBLE_EQ(gains[3], rise);
  ASSERT_EQ(guard.misses().size(), 3u);
  EXPECT_NEAR(guard.misses()[0], 1e-4, 1e-12);  // |ds - A v T|_inf
  period(Eigen::Vector2d(0, 3e-3));             // the features jump: a miss 15x the median
  for (int k = 0; k < 3; ++k) period(Eigen::Vector2d(1e-4, 0));
  EXPECT_DOUBLE_EQ(gains[4], rise);  // that miss is seen at the next update
  EXPECT_EQ(gains[5], 1);            // ... and holds the far gain for 3 periods
  EXPECT_EQ(gains[6], 1);
  EXPECT_EQ(gains[7], 1);
  period(Eigen::Vector2d(1e-4, 0));
  EXPECT_DOUBLE_EQ(gains.back(), rise);  // then the rise again
  const std::vector<bool> held_expected{true, true, true, false, false, true, true, true, false};
  EXPECT_EQ(held, held_expected);  // the summary's gain_held_periods counts these
  // A period without an update (a lost measurement) adds its command to the prediction.
  GainGuard lost(o, T);
  Eigen::Vector2d s2(0, 0);
  for (int k = 0; k < 4; ++k) {
    lost.gain(s2, e);
    lost.applied(A, v);
    lost.applied(A, v);  // two periods of commands before the next measurement
    s2 += 2 * A * v * T + Eigen::Vector2d(1e-4, 0);
  }
  for (double m : lost.misses()) EXPECT_NEAR(m, 1e-4, 1e-12);
  // No rise asked: the far gain, nothing recorded.
  o.gain_near = 0;
  GainGuard off(o, T);
  EXPECT_EQ(off.gain(s, e), 1);
  EXPECT_FALSE(off.held());  // nothing to hold
  EXPECT_TRUE(off.misses().empty());
}

}  // namespace
}  // namespace msm
