// The baselines behind the controller interface, in the small cell of test_cell.cpp.
#define MSM_TEST_CELL
#include "common/helpers.hpp"
#include "msm/cell/config.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

CellConfig small(const std::string& controller) {
  CellConfig c = test::small_cell_config();
  c.run.duration = 20;
  c.controller = controller;
  return c;
}

RunSummary run(const CellConfig& c) {
  Cell cell = build_cell(c);
  return run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, c.run, nullptr, c.scenario);
}

TEST(Baselines, BroydenAndWlsConvergeWithoutNoise) {
  for (const char* name : {"broyden", "wls"}) {
    const RunSummary s = run(small(name));
    EXPECT_EQ(s.controller, name);
    EXPECT_TRUE(s.converged) << name << ": " << s.end_reason;
  }
}

TEST(Baselines, BroydenExploresFirstThenLearns) {
  CellConfig c = small("broyden");
  Cell cell = build_cell(c);
  auto* est = dynamic_cast<EstimatedJacobianController*>(cell.controller.get());
  ASSERT_NE(est, nullptr);
  cell.controller->set_target(cell.target);
  // Exploration: one axis per (1 + explore_settle) periods, 9 axes.
  const int explore = 9 * (1 + c.estimator.explore_settle);
  Eigen::Matrix3Xd x = cell.plant->features();
  for (int k = 0; k <= explore; ++k) {
    const Eigen::Matrix3Xd u = cell.controller->update(Measurement{k * c.run.period, x});
    if (k < explore) {
      EXPECT_LE((u.array() != 0).count(), 1) << "period " << k;  // at most one axis moves
    }
    cell.controller->applied(u);
    x = cell.plant->step(u, c.run.period);
  }
  // The explored Jacobian has the quasi-static response's structure: each feature moves
  // most with its own nearby tool.
  const Eigen::MatrixXd& J = est->jacobian();
  EXPECT_GT(J(0, 0), 0.05);
  EXPECT_GT(J(8, 8), 0.05);
  EXPECT_GT(diagnose(J).rank, 8);
}

TEST(Baselines, PidNeedsOneToolPerFeatureAndConvergesNearTheTool) {
  CellConfig c = small("pid");
  c.tools.conservativeResize(3, 2);
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"controller", "needs M = Q"});
  const RunSummary s = run(small("pid"));
  EXPECT_TRUE(s.converged) << s.end_reason;
}

TEST(Baselines, PaWithAFiniteDifferenceModelJacobianMatchesPa) {
  const RunSummary pa = run(small("pa")), fd = run(small("pa_fd"));
  EXPECT_EQ(fd.controller, "pa_fd");
  EXPECT_TRUE(fd.converged);
  EXPECT_NEAR(fd.time_to_converge_s, pa.time_to_converge_s, 0.1);
}

TEST(Baselines, BadParametersNameTheKey) {
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: broyden, alpha: 3}"); },
                                           {"controller.alpha", "<= 1"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {type: kalman}"); },
                                           {"controller.type", "broyden"});
}

}  // namespace
}  // namespace msm
