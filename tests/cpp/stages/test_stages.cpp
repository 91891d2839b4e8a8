// Each stage on its own, with small fakes of its neighbours: the clock, the marker sensor,
// perception, features (ds/dx by the shared finite-difference checker), the twin, the PA's
// A_s = (ds/dx) A, the simulated world's robot and camera, and the registries.
#define MSM_TEST_CELL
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
  c.clock.rho = 40;  // set from code: once made the plant advance 30 ms and the model 60 ms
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

TEST(MarkerSensor, NoiseIsBoundedSeededStampedAndDelayed) {
  SensorOptions o;
  o.noise = NoiseType::kUniform;
  o.amplitude = 4e-4;
  o.seed = 7;
  MarkerNoise a(o), b(o);
  const Eigen::Matrix3Xd truth = Eigen::Matrix3Xd::Random(3, 4);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const Measurement ma = a.apply(truth, k), mb = b.apply(truth, k);
    ASSERT_TRUE(ma.valid && mb.valid);
    EXPECT_EQ(ma.markers, mb.markers);  // same seed, same noise
    EXPECT_EQ(ma.stamp, k);
    worst = std::max(worst, (ma.markers - truth).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 4e-4);
  EXPECT_GT(worst, 3e-4);
  o.noise = NoiseType::kNone;
  o.latency = 2;
  MarkerNoise late(o);
  EXPECT_FALSE(late.apply(truth, 0).valid);
  EXPECT_FALSE(late.apply(2 * truth, 1).valid);
  const Measurement m = late.apply(3 * truth, 2);
  EXPECT_EQ(m.markers, truth);  // the first one, two periods late, with its own stamp
  EXPECT_EQ(m.stamp, 0);
  o.latency = 0;
  o.dropout = 0.5;
  MarkerNoise lossy(o);
  int lost = 0;
  for (int k = 0; k < 1000; ++k) lost += !lossy.apply(truth, k).valid;
  EXPECT_NEAR(lost, 500, 60);
  o.dropout = 1.0;
  expect_throw_with<std::invalid_argument>([&] { MarkerNoise bad(o); }, {"sensor.dropout"});
}

/// A fake sensor: every frame valid, its stamp the time asked, one marker at (t, 0, 0).
class ClockSensor : public Sensor {
 public:
  Measurement acquire(double t) override {
    Measurement m;
    m.stamp = t;
    m.valid = true;
    m.markers = Eigen::Matrix3Xd::Zero(3, 1);
    m.markers(0, 0) = t;
    ++acquired;
    return m;
  }
  void reset() override { ++resets; }
  int acquired = 0, resets = 0;
};

TEST(FrameLoss, AnySensorLosesAndDelaysFramesAsTheMarkerTrackerDoes) {
  // sensor.dropout and sensor.latency on a sensor that is not the marker tracker (the
  // depth cameras, a user's own): the same rule, seeded, the stamps kept.
  const auto inner = std::make_shared<ClockSensor>();
  CellConfig c;
  EXPECT_EQ(with_frame_loss(inner, c), inner);  // nothing to apply: the sensor itself
  c.sensor.latency = 2;
  const std::shared_ptr<Sensor> late = with_frame_loss(inner, c);
  ASSERT_NE(late, inner);
  EXPECT_FALSE(late->acquire(0).valid);
  EXPECT_FALSE(late->acquire(1).valid);
  const Measurement m = late->acquire(2);
  EXPECT_TRUE(m.valid);
  EXPECT_EQ(m.stamp, 0);  // the first frame, two periods late, with its own stamp
  EXPECT_EQ(m.markers(0, 0), 0);
  late->reset();
  EXPECT_EQ(inner->resets, 1);
  EXPECT_FALSE(late->acquire(3).valid);  // the delay fills again after a reset
  c.sensor.latency = 0;
  c.sensor.dropout = 0.5;
  c.sensor.seed = 3;
  const std::shared_ptr<Sensor> lossy = with_frame_loss(inner, c), again = with_frame_loss(inner, c);
  int lost = 0, same = 0;
  for (int k = 0; k < 1000; ++k) {
    const bool a = lossy->acquire(k).valid, b = again->acquire(k).valid;
    lost += !a;
    same += a == b;
  }
  EXPECT_NEAR(lost, 500, 60);
  EXPECT_EQ(same, 1000);  // seeded: the same config loses the same frames
  c.sensor.dropout = 1.0;
  expect_throw_with<std::invalid_argument>([&] { with_frame_loss(inner, c); }, {"sensor.dropout"});
}

/// The smallest twin: a 50-node block with one tool.
std::shared_ptr<ModelTwin> small_twin() {
  return std::make_shared<ModelTwin>(
      std::make_shared<const Model>(test::small_block(50), ModelParams(), std::vector<int>{0}), ControlClock());
}

TEST(Perception, MarkersBecomeThePerceptOrSayWhyNot) {
  MarkerPerception p(2);
  auto twin = small_twin();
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

/// A fake feature of another kind: the centroid of K nodes scaled by their spread,
/// s = c |x_0 - c|, nonlinear, to exercise ds/dx != I through the PA.
struct CentroidFeature : Feature {
  std::vector<int> n;
  explicit CentroidFeature(std::vector<int> nodes) : n(std::move(nodes)) {}
  std::string name() const override { return "centroid"; }
  int dimension() const override { return 3; }
  int coords() const override { return 3; }
  const std::vector<int>& nodes() const override { return n; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    const Eigen::Vector3d c = x.rowwise().mean();
    return c * (x.col(0) - c).norm();
  }
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    const int K = static_cast<int>(x.cols());
    const Eigen::Vector3d c = x.rowwise().mean(), d = x.col(0) - c;
    const double r = d.norm();
    Eigen::MatrixXd J(3, 3 * K);
    for (int k = 0; k < K; ++k) {
      // ds/dx_k = (r / K) I + c dr/dx_k^T, dr/dx_k = (delta_k0 - 1/K) d / r
      const double w = (k == 0 ? 1.0 : 0.0) - 1.0 / K;
      J.middleCols(3 * k, 3) = (r / K) * Eigen::Matrix3d::Identity() + c * (w * d / r).transpose();
    }
    return J.sparseView();
  }
  Eigen::VectorXd measure(const Percept& p) const override { return value(p.points); }
};

TEST(Features, JacobiansMatchFiniteDifferences) {
  const Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Random(3, 4);
  test::expect_feature_jacobian_matches_fd(PointFeature(3, {1, 2, 3, 4}), x);
  test::expect_feature_jacobian_matches_fd(PointFeature(2, {1, 2, 3, 4}), x);
  test::expect_feature_jacobian_matches_fd(CentroidFeature({1, 2, 3, 4}), x);
  const PointFeature f(3, {5, 6});
  Percept p{0, true, Eigen::Matrix3Xd::Random(3, 2)};
  EXPECT_EQ(f.measure(p), stack_points(p.points, 3));
  EXPECT_EQ(unstack_points(stack_points(p.points, 3), 3), p.points);
  expect_throw_with<std::invalid_argument>([] { PointFeature(4, {1}); }, {"dim must be 2 or 3"});
}

TEST(Controller, ThePaServoesAnyFeatureThroughItsJacobian) {
  test::BlockScene scene = test::block_scene(200);
  auto model = std::make_shared<const Model>(scene.mesh, ModelParams(), scene.tools);
  const ControlClock clock;
  ModelTwin twin(model, clock);
  twin.advance(Eigen::Matrix3Xd::Constant(3, 3, 0.005));  // a moving state: b != 0
  auto points = std::make_shared<PointFeature>(3, scene.features);
  auto centroid = std::make_shared<CentroidFeature>(scene.features);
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

TEST(Twin, AdvancesOnePeriodWithTheClockAndChecksItsInputs) {
  auto twin = small_twin();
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

TEST(Registry, AnUnknownTypeListsTheRegisteredOnes) {
  CellConfig c = test::small_cell_config();
  c.feature = "contour";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                           {"features.type", "unknown type 'contour'", "points"});
  c = test::small_cell_config();
  c.robot = "viper850";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"robots.type", "kinematic"});
  expect_throw_with<std::invalid_argument>([] { parse_config("perception: {type: icp}\n"); },
                                           {"perception.type", "markers", "icp"});
  // A new controller is one registration away; the cell builds it by name.
  controller_registry().add("hold", [](const CellConfig&, const StageContext& ctx) -> std::shared_ptr<Controller> {
    struct Hold : Controller {
      int M, d;
      Hold(int m, int dd) : M(m), d(dd) {}
      std::string name() const override { return "hold"; }
      int num_tools() const override { return M; }
      int dimension() const override { return d; }
      Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                              const ModelTwin&, double) override {
        return Eigen::Matrix3Xd::Zero(3, M);
      }
    };
    return std::make_shared<Hold>(ctx.num_tools, ctx.feature->dimension());
  });
  c = parse_config("controller: {type: hold}\n");  // a registered type is a config value at once
  EXPECT_EQ(c.controller, "hold");
  c = test::small_cell_config();
  c.controller = "hold";
  c.run.duration = 0.3;
  const RunSummary s = test::run_cell(c);
  EXPECT_EQ(s.controller, "hold");
  EXPECT_EQ(s.max_tool_speed_mps, 0.0);
}

}  // namespace
}  // namespace msm

namespace msm {
namespace {

TEST(Perception, TheMarkerCorrectionPullsTheTwinsMarkerNodesOnly) {
  auto twin = small_twin();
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
      {"perception.projection", "[0, 1]"});
  expect_throw_with<std::invalid_argument>(
      [] {
        MarkerPerception(1, {}, MarkerCorrection{0, 0, 1, 0});
      },
      {"perception.projection", "twin nodes"});
  expect_throw_with<std::invalid_argument>([] { parse_config("perception: {projection: 2}\n"); },
                                           {"perception.projection"});
}

TEST(Perception, TheProjectionKeepsTheTwinOnAnObjectOfOtherParameters) {
  CellConfig c = test::small_cell_config();
  c.plant.stiffness_factor = 0.3;  // as the held-force test below, but no bound on the gain
  c.plant.damping_factor = 3.0;
  c.run.duration = 6;
  const RunSummary open_loop = test::run_cell(c);
  c.correction.projection = 1.0;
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
  c.correction.gain = 8.0;  // below 2 D_v / T = 8.67 N/m
  const RunSummary corrected = test::run_cell(c);
  EXPECT_TRUE(open_loop.converged && corrected.converged);
  EXPECT_LT(corrected.final_twin_error_m, 0.8 * open_loop.final_twin_error_m);
  EXPECT_LT(corrected.max_twin_error_m, 0.8 * open_loop.max_twin_error_m);
  c.correction.gain = 50.0;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"perception.gain = 50", "unstable from 2 D_v / T"});
}

}  // namespace
}  // namespace msm

namespace msm {
namespace {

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
