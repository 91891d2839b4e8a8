// The model twin beside the object.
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

TEST(Twin, AdvancesOnePeriodWithTheClockAndChecksItsInputs) {
  auto twin = test::small_twin();
  Data d(twin->model());
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0.01, 0, 0);
  twin->advance(u);
  advance(twin->model(), d, u, 20);
  EXPECT_EQ(twin->data().x, d.x);
  EXPECT_EQ(twin->last_command(), u);
  expect_throw_with<std::invalid_argument>([&] { twin->advance(Eigen::Matrix3Xd::Zero(3, 2)); }, {"3 x 1"});
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, 50);
  f(0, 7) = NAN;
  EXPECT_THROW(twin->set_constraint_forces(f), std::invalid_argument);
  ModelParams p;
  p.dt = 1e-3;
  expect_throw_with<std::invalid_argument>(
      [&] { ModelTwin(std::make_shared<const Model>(test::small_block(50), p, std::vector<int>{0}), ControlClock()); },
      {"model's dt", "clock"});
  twin->reset();
  EXPECT_EQ(twin->data().x, twin->model().mesh().nodes);
}

}  // namespace
}  // namespace msm
