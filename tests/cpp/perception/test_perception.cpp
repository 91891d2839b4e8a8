// The marker perception: percepts, the twin corrections and the projection (on small fake twins).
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

TEST(Perception, MarkersBecomeThePerceptOrSayWhyNot) {
  MarkerPerception p(2);
  auto twin = test::small_twin();
  Measurement m{0.3, true, Eigen::Matrix3Xd::Random(3, 2), {}};
  EXPECT_EQ(p.update(m, *twin), PerceptionStatus::kOk);
  EXPECT_EQ(p.percept().points, m.markers);
  EXPECT_EQ(p.percept().stamp, 0.3);
  m.valid = false;
  EXPECT_EQ(p.update(m, *twin), PerceptionStatus::kNoData);
  EXPECT_FALSE(p.percept().valid);
  m.valid = true;
  m.markers(1, 1) = NAN;
  EXPECT_EQ(p.update(m, *twin), PerceptionStatus::kNonFinite);
  m.markers = Eigen::Matrix3Xd::Zero(3, 3);
  expect_throw_with<std::invalid_argument>([&] { p.update(m, *twin); }, {"measurement.markers", "3 x 2"});
}
TEST(Perception, TheMarkerCorrectionPullsTheTwinsMarkerNodesOnly) {
  auto twin = test::small_twin();
  MarkerCorrection k;
  k.gain = 4.0;
  k.max_force = 0.01;
  MarkerPerception p(2, {3, 7}, k);
  Measurement m{0.0, true, twin->positions({3, 7}), {}};
  m.markers(0, 0) += 1e-3;  // 1 mm off: 4 mN
  m.markers(1, 1) += 1e-2;  // 10 mm off: 40 mN, saturated at 10 mN
  ASSERT_EQ(p.update(m, *twin), PerceptionStatus::kOk);
  const Eigen::Matrix3Xd& f = twin->constraint_forces();
  EXPECT_NEAR(f(0, 3), 4e-3, 1e-15);
  EXPECT_NEAR(f.col(7).norm(), 0.01, 1e-15);
  EXPECT_NEAR(f(1, 7), 0.01, 1e-15);
  EXPECT_NEAR(p.percept().twin_error, 1e-2, 1e-12);
  Eigen::Matrix3Xd elsewhere = f;  // no force on any other node
  elsewhere.col(3).setZero();
  elsewhere.col(7).setZero();
  EXPECT_EQ(elsewhere.norm(), 0.0);
  expect_throw_with<std::invalid_argument>([] { MarkerPerception(2, {1}, {}); }, {"1 twin nodes for 2 markers"});
}
/// A twin on a 50-node block whose bottom face is fixed (no tool).
std::shared_ptr<ModelTwin> standing_twin() {
  const Mesh mesh = test::small_block(50);
  std::vector<int> bottom;
  for (int n = 0; n < mesh.num_nodes(); ++n)
    if (mesh.nodes(2, n) < 1e-9) bottom.push_back(n);
  return std::make_shared<ModelTwin>(std::make_shared<const Model>(mesh, ModelParams(), std::vector<int>{}, bottom),
                                     ControlClock());
}
TEST(Perception, TheProjectionPutsTheMarkerNodesOnTheMarkersAndTheirNeighboursFollow) {
  auto twin = standing_twin();
  const Model& model = twin->model();
  const Eigen::Matrix3Xd x0 = twin->data().x;
  Eigen::Matrix3Xd x_prev0 = x0;
  const int a = nearest_node(model.mesh(), {0.0625, 0.0625, 0.0625}), b = model.fixed().front();
  const int moving = nearest_node(model.mesh(), {0.0, 0.125, 0.0625});
  x_prev0(0, moving) -= 1e-6;  // this node moves at 1e-6 / dt along x: the velocity must be kept
  twin->set_state(x0, x_prev0);
  MarkerCorrection k;
  k.projection = 1.0;
  MarkerPerception p(2, {a, b}, k);
  Measurement m{0.0, true, twin->positions({a, b}), {}};
  const Eigen::Vector3d shift(2e-3, -1e-3, 1.5e-3);
  m.markers.col(0) += shift;
  m.markers.col(1) += shift;  // on a fixed node: not moved
  ASSERT_EQ(p.update(m, *twin), PerceptionStatus::kOk);
  const Eigen::Matrix3Xd& x = twin->data().x;
  EXPECT_LT((x.col(a) - m.markers.col(0)).norm(), 1e-15);
  EXPECT_EQ(x.col(b), x0.col(b));
  EXPECT_NEAR(p.percept().twin_error, shift.norm(), 1e-15);  // measured before the correction
  EXPECT_LT(((x - twin->data().x_prev) - (x0 - x_prev0)).cwiseAbs().maxCoeff(), 1e-15);  // velocities kept
  // The free nodes follow as the springs' statics say: no net elastic force K d at any free
  // node, and at the moved node the force K d that holds it there, now held on the twin.
  const Eigen::Matrix3Xd d = x - x0;
  const Eigen::VectorXd Kd = stiffness_matrix(model, x0, true) * Eigen::Map<const Eigen::VectorXd>(d.data(), d.size());
  const Eigen::Map<const Eigen::Matrix3Xd> net(Kd.data(), 3, model.num_nodes());
  const double scale = net.col(a).norm();
  EXPECT_GT(scale, 0);
  double along = 0;
  for (int n = 0; n < model.num_nodes(); ++n) {
    if (n == a || model.kind()[n] != NodeKind::kFree) continue;
    EXPECT_LT(net.col(n).norm(), 1e-6 * scale) << "node " << n;
    EXPECT_LE(d.col(n).norm(), shift.norm()) << "node " << n;
    along += d.col(n).dot(shift);
  }
  EXPECT_GT(along, 0);
  EXPECT_LT((twin->constraint_forces().col(a) - net.col(a)).norm(), 1e-9 * scale);
  Eigen::Matrix3Xd elsewhere = twin->constraint_forces();
  elsewhere.col(a).setZero();
  EXPECT_EQ(elsewhere.norm(), 0.0);
  // A part-way projection closes that part of the gap; a saturated one moves max_shift.
  auto twin2 = standing_twin();
  k.projection = 0.5;
  k.max_shift = 1e-3;
  MarkerPerception half(2, {a, b}, k);
  Measurement m2{0.0, true, twin2->positions({a, b}), {}};
  m2.markers.col(0) += Eigen::Vector3d(1.6e-3, 0, 0);  // half is 0.8 mm: not saturated
  ASSERT_EQ(half.update(m2, *twin2), PerceptionStatus::kOk);
  EXPECT_NEAR(twin2->data().x(0, a) - x0(0, a), 0.8e-3, 1e-15);
  m2.markers.col(0) = twin2->positions({a}).col(0) + Eigen::Vector3d(0, 0, 4e-3);  // half is 2 mm: 1 mm
  ASSERT_EQ(half.update(m2, *twin2), PerceptionStatus::kOk);
  EXPECT_NEAR(twin2->data().x(2, a) - x0(2, a), 1e-3, 1e-15);
  expect_throw_with<std::invalid_argument>(
      [] {
        MarkerPerception(1, {0}, MarkerCorrection{0, 0, 1.5, 0});
      },
      {"MarkerCorrection: projection", "<= 1"});
  expect_throw_with<std::invalid_argument>(
      [] {
        MarkerPerception(1, {}, MarkerCorrection{0, 0, 1, 0});
      },
      {"MarkerCorrection: projection", "twin nodes"});
  expect_throw_with<std::invalid_argument>([] { parse_config("perception: {projection: 2}\n"); },
                                           {"perception.projection"});
}
TEST(Perception, TheProjectionKeepsTheTwinOnAnObjectOfOtherParameters) {
  CellConfig c = test::small_cell_config();
  c.plant.stiffness_factor = 0.3;  // as the held-force test below, but no bound on the gain
  c.plant.damping_factor = 3.0;
  c.run.duration = 6;
  const RunSummary open_loop = test::run_cell(c);
  c.perception.correction.projection = 1.0;
  const RunSummary projected = test::run_cell(c);
  EXPECT_TRUE(open_loop.converged && projected.converged);
  EXPECT_LT(projected.final_twin_error_m, 0.2 * open_loop.final_twin_error_m);
  EXPECT_LT(projected.max_twin_error_m, 0.5 * open_loop.max_twin_error_m);
  // The twin's dynamics are still its own: the one-period prediction is no better, and not
  // spoiled by the state being moved between periods.
  EXPECT_LT(projected.mean_prediction_error_m, 1.5 * open_loop.mean_prediction_error_m);
}
TEST(Perception, TheCorrectionKeepsTheTwinCloserToAnObjectOfOtherParametersAndItsGainIsBounded) {
  CellConfig c = test::small_cell_config();
  c.plant.stiffness_factor = 0.3;  // the object is softer and more damped than the twin
  c.plant.damping_factor = 3.0;
  c.run.duration = 6;
  const RunSummary open_loop = test::run_cell(c);
  c.perception.correction.gain = 8.0;  // below 2 D_v / T = 8.67 N/m
  const RunSummary corrected = test::run_cell(c);
  EXPECT_TRUE(open_loop.converged && corrected.converged);
  EXPECT_LT(corrected.final_twin_error_m, 0.8 * open_loop.final_twin_error_m);
  EXPECT_LT(corrected.max_twin_error_m, 0.8 * open_loop.max_twin_error_m);
  c.perception.correction.gain = 50.0;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"perception.gain = 50", "unstable from 2 D_v / T"});
}

}  // namespace
}  // namespace msm
