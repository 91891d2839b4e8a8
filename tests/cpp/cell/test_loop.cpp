// The loop's one-period prediction diagnostic.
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

TEST(Loop, TheOnePeriodPredictionErrorIsZeroWhenTheTwinIsThePlantAndGrowsWithAMismatch) {
  CellConfig c = test::small_cell_config();  // plant and twin: one mesh, one parameter set, no noise
  c.run.duration = 1.5;
  test::MemoryLog same;
  const RunSummary exact = test::run_cell(c, &same);
  double motion = 0;
  for (const PeriodRecord& r : same.records)
    if (std::isfinite(r.measured_motion)) motion = std::max(motion, r.measured_motion);
  EXPECT_GT(motion, 1e-4);                                         // the features moved...
  EXPECT_LT(exact.mean_prediction_error_m, 1e-12);                 // ...exactly as the twin predicted
  EXPECT_TRUE(std::isnan(same.records.front().prediction_error));  // nothing to compare in period 0
  c.plant.stiffness_factor = 0.3;
  c.plant.damping_factor = 3.0;
  const RunSummary off = test::run_cell(c);
  EXPECT_GT(off.mean_prediction_error_m, 1e-5);
}

}  // namespace
}  // namespace msm
