// The simulated world: its tools, its camera, a push by hand.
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

TEST(SimWorld, ToolsMoveWhenTheWorldAdvancesAndTheCameraStampsItsFrames) {
  CellConfig c = test::small_cell_config();
  Cell cell = build_cell(c);
  auto tools = std::make_shared<KinematicTools>(cell.world);
  const Eigen::Matrix3Xd before = tools->tool_poses();
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 3, 0.01);
  tools->send(u, 0);
  EXPECT_EQ(tools->tool_poses(), before);  // nothing moves until time passes
  cell.world->advance();
  EXPECT_REL_NEAR(Eigen::MatrixXd(tools->tool_poses() - before), Eigen::MatrixXd(u * 0.03), 1e-12);
  EXPECT_EQ(tools->tool_forces().cols(), 3);
  EXPECT_THROW(tools->send(Eigen::Matrix3Xd::Constant(3, 3, NAN), 0), std::invalid_argument);
  MarkerCamera cam(cell.world, SensorOptions{});
  const Measurement m = cam.acquire(0.03);
  EXPECT_TRUE(m.valid);
  EXPECT_EQ(m.stamp, 0.03);
  EXPECT_EQ(m.markers, cell.world->markers());
}
// Teaching by showing with target.min_displacement: a stroke that moves the farthest feature
// less than asked is scaled up and taught again from rest until it moves that far, 4x at most
// in all; without the key the motions are taught as given; the plant is at rest after either.
TEST(SimWorld, ATaughtStrokeTooSmallIsScaledUpUntilAFeatureMovesAsFarAsAsked) {
  const CellConfig c = test::small_cell_config();
  Cell cell = build_cell(c);
  Plant& plant = cell.world->plant();
  const Eigen::Matrix3Xd rest = plant.features();
  const double period = cell.clock.period();
  std::vector<ToolMotion> stroke{{0.3, Eigen::Matrix3Xd::Zero(3, plant.num_tools())}};
  stroke[0].velocities(2, 0) = 0.002;  // 0.6 mm of tool 0 upward
  const auto farthest = [&](const Eigen::Matrix3Xd& taught) { return (taught - rest).colwise().norm().maxCoeff(); };
  const double as_given = farthest(teach_by_showing(plant, stroke, 0.1, period));
  ASSERT_GT(as_given, 1e-5);
  ASSERT_LT(as_given, 1e-3);
  EXPECT_EQ(plant.features(), rest) << "back at rest";
  const double asked = 1.5 * as_given;  // reachable within 4x
  const double scaled = farthest(teach_by_showing(plant, stroke, 0.1, period, asked));
  EXPECT_GE(scaled, asked);
  EXPECT_LT(scaled, 2 * asked) << "scaled up by what it lacked, not beyond";
  EXPECT_EQ(plant.features(), rest);
  const double capped = farthest(teach_by_showing(plant, stroke, 0.1, period, 100 * as_given));
  EXPECT_NEAR(capped, 4 * as_given, 0.5 * as_given) << "4x in all at most";
  EXPECT_EQ(farthest(teach_by_showing(plant, stroke, 0.1, period, 0.0)), as_given) << "0: as given";
  expect_throw_with<std::invalid_argument>([&] { teach_by_showing(plant, stroke, 0.1, period, -1e-3); },
                                           {"target.min_displacement", ">= 0"});
}

TEST(SimWorld, APushByHandMovesItsPointOnlyInItsWindowAndReleasesItWhereItStarted) {
  // Figs. 4.13-4.14: half a sine period from `start`; before it the point is free (it moves
  // with the object), inside it follows x0 + a sin(2 pi (t - start) / period), then it is released.
  const test::BlockScene s = test::block_scene();
  ModelParams p = ModelParams::thesis_sparse();
  p.dt = 0.0015;
  const Eigen::Vector3d at(0.0625, 0.0625, 0.0), a(0, 0, 0.01);
  const int node = nearest_node(s.mesh, at);
  SimulatedPlant plant(s.mesh, p, {{s.tools[0]}, {s.tools[1]}, {s.tools[2]}}, s.features,
                       {Perturbation{at, a, 0.6, 0.6, 0.3}});
  const Eigen::Vector3d x0 = plant.nodes().col(node);
  const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, 3);
  plant.step(still, 0.15);  // before the window (from t = 0 it would be at x0 + a now): still
  EXPECT_LT((plant.nodes().col(node) - x0).norm(), 1e-12);
  plant.step(still, 0.15);
  plant.step(still, 0.15);  // a quarter period in: the full amplitude
  EXPECT_LT((plant.nodes().col(node) - (x0 + a)).norm(), 1e-9);
  plant.step(still, 0.15);  // half a period: back at the start, released
  EXPECT_LT((plant.nodes().col(node) - x0).norm(), 1e-9);
  expect_throw_with<std::invalid_argument>(
      [&] {
        SimulatedPlant(s.mesh, p, {{s.tools[0]}}, s.features, {Perturbation{at, a, 0.6, 0.3, 0.3}});
      },
      {"perturbation start", "until"});
  expect_throw_with<std::invalid_argument>(
      [] { parse_config("perturbations: [{point: [0, 0, 0], period: 1, until: 2, start: 3}]"); },
      {"perturbations[0].start", "before until"});
}

}  // namespace
}  // namespace msm
