// The ViSP stages: vpServo fed with the PA's A_s gives the PA's command (no feed-forward,
// Moore-Penrose), in one period and over a closed loop; what vpServo cannot do is refused.
#include <gtest/gtest.h>

#define MSM_TEST_CELL
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/loop.hpp"
#include "msm/visp/feature.hpp"
#include "msm/visp/servo.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// The two-tool cell (6 DOF) with what vpServo needs: no feed-forward, no damping.
CellConfig two_tool_config() {
  CellConfig c = test::two_tool_cell_config();
  c.controller.pa.feedforward = false;
  c.controller.pa.pinv_damping = 0;
  return c;
}

TEST(VispServo, GivesThePAsCommandAtADeformedState) {
  const CellConfig c = two_tool_config();
  Cell cell = build_cell(c);
  ModelTwin& twin = *cell.stages.twin;
  Eigen::Matrix3Xd push = Eigen::Matrix3Xd::Zero(3, 2);
  push.col(0) << 0.01, -0.004, 0.006;
  push.col(1) << -0.003, 0.008, 0.002;
  for (int k = 0; k < 5; ++k) twin.advance(push);  // a deformed, moving twin
  const Feature& f = *cell.stages.feature;
  const Eigen::VectorXd s = f.value(twin.positions(f.nodes()));
  const Eigen::VectorXd s_star = f.value(cell.target);
  ProposedController pa(twin.model_ptr(), cell.stages.feature, cell.clock, c.controller.pa);
  VispServoController visp(twin.model_ptr(), cell.stages.feature, cell.clock, c.controller.pa);
  const Eigen::Matrix3Xd u_pa = pa.update(s, s_star, twin, 0.15);
  const Eigen::Matrix3Xd u_visp = visp.update(s, s_star, twin, 0.15);
  ASSERT_GT(u_pa.norm(), 1e-4);
  EXPECT_LT((u_visp - u_pa).norm(), 1e-10 * u_pa.norm()) << "PA\n" << u_pa << "\nvpServo\n" << u_visp;
  EXPECT_EQ(visp.interaction(), pa.feature_jacobian().A);
  EXPECT_EQ(visp.diagnostics().rank, 6);
}

TEST(VispServo, RefusesWhatVpServoCannotDo) {
  CellConfig c = two_tool_config();
  const Cell cell = build_cell(c);
  const auto model = cell.stages.twin->model_ptr();
  PAOptions o = c.controller.pa;
  o.feedforward = true;
  expect_throw_with<std::invalid_argument>([&] { VispServoController(model, cell.stages.feature, cell.clock, o); },
                                           {"visp_servo", "feedforward: false"});
  o = c.controller.pa;
  o.pinv_damping = 0.01;
  expect_throw_with<std::invalid_argument>([&] { VispServoController(model, cell.stages.feature, cell.clock, o); },
                                           {"visp_servo", "pinv_damping: 0"});
  const CellConfig three = test::small_cell_config();  // 3 tools: 9 DOF
  const Cell c3 = build_cell(three);
  o = c.controller.pa;
  expect_throw_with<std::invalid_argument>(
      [&] { VispServoController(c3.stages.twin->model_ptr(), c3.stages.feature, c3.clock, o); },
      {"visp_servo", "6 components", "9 DOF"});
  VispFeature vf(4);
  expect_throw_with<std::invalid_argument>([&] { vf.update(Eigen::VectorXd::Zero(4), Eigen::MatrixXd::Zero(4, 9)); },
                                           {"VispFeature interaction matrix"});
}

TEST(VispServo, TheClosedLoopThroughVpServoIsThePAs) {
  // controller.type visp_servo from a config, once registered: every period's command the
  // PA's (the same run, period by period).
  register_visp_stages();
  CellConfig c = two_tool_config();
  test::MemoryLog pa_log, visp_log;
  const RunSummary pa = test::run_cell(c, &pa_log);
  c.controller.type = "visp_servo";
  ASSERT_EQ(parse_config("controller: {type: visp_servo}").controller.type, "visp_servo");
  const RunSummary visp = test::run_cell(c, &visp_log);
  EXPECT_TRUE(pa.converged) << pa.end_reason;
  EXPECT_TRUE(visp.converged) << visp.end_reason;
  EXPECT_EQ(visp.controller, "visp_servo");
  ASSERT_EQ(visp_log.records.size(), pa_log.records.size());
  for (size_t k = 0; k < pa_log.records.size(); ++k)
    EXPECT_LT((visp_log.records[k].command - pa_log.records[k].command).norm(), 1e-9) << "period " << k;
}

}  // namespace
}  // namespace msm
