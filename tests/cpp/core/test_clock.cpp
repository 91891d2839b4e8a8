// The one clock of a loop.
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

TEST(Clock, DerivedNumbersComeFromOnePlace) {
  const ControlClock c(1.5e-3, 20, 2, 3);
  EXPECT_DOUBLE_EQ(c.period(), 0.03);
  EXPECT_EQ(c.model_steps(), 40);
  EXPECT_DOUBLE_EQ(c.model_dt(), 0.75e-3);
  EXPECT_EQ(c.plant_steps(), 60);
  EXPECT_EQ(c.periods_in(0.3), 10);
  expect_throw_with<std::invalid_argument>([] { ControlClock(0, 20); }, {"controller.dt"});
  expect_throw_with<std::invalid_argument>([] { ControlClock(1e-3, 0); }, {"controller.rho"});
}
TEST(Clock, RhoSetFromCodeMovesPlantAndModelByTheSamePeriodAndSurvivesAYamlRoundTrip) {
  CellConfig c = test::small_cell_config();
  c.controller.clock.rho = 40;  // set from code: once made the plant advance 30 ms and the model 60 ms
  c.run.duration = 1.2;
  Cell cell = build_cell(c);
  EXPECT_DOUBLE_EQ(cell.clock.period(), 0.06);
  EXPECT_EQ(cell.stages.twin->steps_per_period(), 40);
  const double t0 = cell.world->time();
  cell.world->advance();
  EXPECT_DOUBLE_EQ(cell.world->time() - t0, 0.06);
  const auto* plant = dynamic_cast<const SimulatedPlant*>(&cell.world->plant());
  ASSERT_NE(plant, nullptr);
  EXPECT_NEAR(plant->time(), 0.06, 1e-12);  // the plant itself advanced one 60 ms period
  const RunSummary a = test::run_cell(c), b = test::run_cell(parse_config(to_yaml(c)));
  EXPECT_EQ(a.periods, b.periods);
  EXPECT_EQ(a.final_error_m, b.final_error_m);
  EXPECT_EQ(a.max_tool_speed_mps, b.max_tool_speed_mps);
}

}  // namespace
}  // namespace msm
