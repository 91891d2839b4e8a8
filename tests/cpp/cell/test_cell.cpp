// The closed loop's contract: config validation, sensor, faults, teaching, logs.
#include <cmath>
#include <filesystem>

#define MSM_TEST_CELL
#include "common/helpers.hpp"
#include "msm/cell/config.hpp"
#include "msm/core/check.hpp"
#include "msm/log/hdf5_log.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

CellConfig small_config() { return test::small_cell_config(); }

TEST(Config, ErrorsNameTheKeyPathAndTheExpectedValue) {
  expect_throw_with<std::invalid_argument>([] { parse_config("plant: {stiffness: soft}", "a.yaml"); },
                                           {"config 'a.yaml'", "plant.stiffness", "number > 0", "soft"});
  expect_throw_with<std::invalid_argument>([] { parse_config("run: {duraton: 3}", "b.yaml"); },
                                           {"run.duraton", "unknown key", "duration"});
  expect_throw_with<std::invalid_argument>([] { parse_config("sensor: {noise: pink}"); }, {"sensor.noise", "uniform"});
  expect_throw_with<std::invalid_argument>([] { parse_config("tools: {points: [[0, 0]]}"); },
                                           {"tools.points[0]", "[x, y, z]"});
  expect_throw_with<std::invalid_argument>([] { parse_config("target: {mode: offset, offsets: [[0, 0, 0]]}"); },
                                           {"target.offsets", "list of 3"});
  expect_throw_with<std::invalid_argument>([] { parse_config("plant: [1, 2"); }, {"not valid YAML"});
  expect_throw_with<std::invalid_argument>([] { load_config("/nonexistent/x.yaml"); }, {"cannot open", "x.yaml"});
}

TEST(Config, YamlRoundTripKeepsEveryField) {
  CellConfig c = small_config();
  c.perturbations.push_back({Eigen::Vector3d(0.1, 0.1, 0.0625), Eigen::Vector3d(0, 0, 0.004), 4.0, 30.0});
  c.pa.pinv_damping = 0.005;
  c.grasp_radius = 0.004;
  c.sensor.noise = NoiseType::kGaussian;
  c.sensor.amplitude = 2e-4;
  const CellConfig back = parse_config(to_yaml(c));
  EXPECT_EQ(to_yaml(back), to_yaml(c));
  EXPECT_EQ(back.plant.nodes, 300);
  EXPECT_EQ(back.perturbations.size(), 1u);
  EXPECT_DOUBLE_EQ(back.pa.pinv_damping, 0.005);
  EXPECT_EQ(back.sensor.noise, NoiseType::kGaussian);
}

TEST(Config, ThesisDefaultIsTheDefaultExample) {
  EXPECT_EQ(to_yaml(CellConfig::thesis_default()), to_yaml(load_config(MSM_SOURCE_DIR "/examples/default.yaml")));
}

TEST(Config, ImpossibleSetupsFailBeforeAnythingMoves) {
  CellConfig c = small_config();
  c.tools.col(1) = c.tools.col(0);
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"tools.points[0] and [1]", "same"});
  c = small_config();
  c.plant.params = ModelParams::thesis_dense();
  c.plant.params.dt = 1.5e-3;  // explicit and unstable
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"plant", "unstable time step"});
}

TEST(Sensor, NoiseIsBoundedSeededAndDelayed) {
  SensorOptions o;
  o.noise = NoiseType::kUniform;
  o.amplitude = 4e-4;
  o.seed = 7;
  SimulatedSensor a(o), b(o);
  const Eigen::Matrix3Xd truth = Eigen::Matrix3Xd::Random(3, 4);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const auto ma = a.measure(truth, k), mb = b.measure(truth, k);
    ASSERT_TRUE(ma && mb);
    EXPECT_EQ(*ma, *mb);  // same seed, same noise
    worst = std::max(worst, (*ma - truth).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 4e-4);
  EXPECT_GT(worst, 3e-4);
  o.noise = NoiseType::kNone;
  o.latency = 2;
  o.dropout = 0.0;
  SimulatedSensor late(o);
  EXPECT_FALSE(late.measure(truth, 0));
  EXPECT_FALSE(late.measure(2 * truth, 1));
  EXPECT_EQ(*late.measure(3 * truth, 2), truth);  // the first one, two periods late
  o.latency = 0;
  o.dropout = 0.5;
  SimulatedSensor lossy(o);
  int lost = 0;
  for (int k = 0; k < 1000; ++k) lost += !lossy.measure(truth, k);
  EXPECT_NEAR(lost, 500, 60);
}

/// Captures every record.
struct MemoryLog : RunLogger {
  std::vector<PeriodRecord> records;
  RunSummary summary;
  void record(const PeriodRecord& r) override { records.push_back(r); }
  void finish(const RunSummary& s) override { summary = s; }
};

/// A sensor that loses the measurements of the given periods.
struct LosingSensor : Sensor {
  std::vector<int> lose;
  int k = 0;
  void reset() override { k = 0; }
  std::optional<Eigen::Matrix3Xd> measure(const Eigen::Matrix3Xd& truth, double) override {
    const bool lost = std::find(lose.begin(), lose.end(), k++) != lose.end();
    if (lost) return std::nullopt;
    return truth;
  }
};

/// A controller that goes bad at a given period.
struct BadController : Controller {
  int M, Q, at, k = 0;
  BadController(int m, int q, int a) : M(m), Q(q), at(a) {}
  std::string name() const override { return "bad"; }
  int num_tools() const override { return M; }
  int num_features() const override { return Q; }
  void set_target(const Eigen::Ref<const Eigen::Matrix3Xd>&) override {}
  Eigen::Matrix3Xd update(const Measurement&) override {
    Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, M, 1e-3);
    if (k++ == at) u(1, 0) = NAN;
    return u;
  }
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>&) override {}
};

TEST(Loop, ConvergesAndRecordsEveryPeriod) {
  Cell cell = build_cell(small_config());
  MemoryLog log;
  const RunSummary s = run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, small_config().run, &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  EXPECT_EQ(s.end_reason, "converged");
  EXPECT_EQ(static_cast<int>(log.records.size()), s.periods);
  EXPECT_LT(s.final_error_m, 2e-3);
  EXPECT_GT(s.initial_error_m, 10e-3);
  EXPECT_EQ(log.records.front().rank, 9);
  EXPECT_LE(s.max_tool_speed_mps, small_config().run.max_tool_speed + 1e-12);
}

TEST(Loop, ALostMeasurementHoldsTheToolsStill) {
  CellConfig c = small_config();
  Cell cell = build_cell(c);
  LosingSensor sensor;
  sensor.lose = {3, 4, 10};
  MemoryLog log;
  const RunSummary s = run_loop(*cell.plant, sensor, *cell.controller, cell.target, c.run, &log);
  EXPECT_EQ(s.lost_measurements, 3);
  for (int k : sensor.lose) {
    EXPECT_FALSE(log.records[k].measured);
    EXPECT_EQ(log.records[k].command.norm(), 0.0);
  }
  EXPECT_TRUE(s.converged);
}

TEST(Loop, ANonFiniteCommandIsNeverSentAndEndsTheRun) {
  CellConfig c = small_config();
  Cell cell = build_cell(c);
  BadController bad(3, 3, 5);
  MemoryLog log;
  const Eigen::Matrix3Xd before = cell.plant->nodes();
  const RunSummary s = run_loop(*cell.plant, *cell.sensor, bad, cell.target, c.run, &log);
  EXPECT_FALSE(s.converged);
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("non-finite command"));
  ASSERT_EQ(log.records.size(), 6u);  // periods 0..5 recorded, the bad one included
  EXPECT_TRUE(log.records.back().command.allFinite());
  EXPECT_EQ(log.records.back().command.norm(), 0.0);
  EXPECT_TRUE(cell.plant->nodes().allFinite());
  EXPECT_NE(cell.plant->nodes(), before);  // the first five periods did move it
}

TEST(Loop, ADivergingPlantEndsTheRunWithTheReason) {
  CellConfig c = small_config();
  c.plant.params.max_stretch = 1.05;
  c.run.max_tool_speed = 1.0;
  Cell cell = build_cell(c);
  MemoryLog log;
  const RunSummary s = run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, c.run, &log);
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("diverged"));
  EXPECT_EQ(static_cast<int>(log.records.size()), s.periods);
  EXPECT_FALSE(s.converged);
}

TEST(Loop, TeachingByShowingGivesReachableTargets) {
  CellConfig c = small_config();
  c.target.mode = "teach";
  ToolMotion m;
  m.duration = 1.0;
  m.velocities = Eigen::Matrix3Xd::Zero(3, 3);
  m.velocities.row(2).setConstant(0.008);
  c.target.motions = {m};
  c.target.settle = 2.0;
  Cell cell = build_cell(c);
  const Eigen::Matrix3Xd rest = cell.plant->features();
  EXPECT_GT((cell.target - rest).row(2).minCoeff(), 1e-3);  // lifted
  EXPECT_EQ(cell.plant->features(), rest);                   // plant reset after teaching
  const RunSummary s = run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, c.run);
  EXPECT_TRUE(s.converged);
}

TEST(Loop, FixedBoxHoldsTheObjectAndOneToolPositionsOneFeature) {
  // Table 4.1's setup: the block held on one side, one tool, one feature point.
  CellConfig c = small_config();
  c.fixed_box.resize(3, 2);
  c.fixed_box << 0, 0.001, 0, 0.125, 0, 0.0625;  // the x = 0 face
  c.tools = c.tools.leftCols(1).eval();
  c.features = c.features.leftCols(1).eval();
  c.target.values = Eigen::Vector3d(0.004, 0.003, 0.006);
  Cell cell = build_cell(c);
  MemoryLog log;
  const RunSummary s = run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, c.run, &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  // The held face did not move.
  const Eigen::Matrix3Xd x = cell.plant->nodes();
  for (int n = 0; n < cell.plant_mesh.num_nodes(); ++n)
    if (cell.plant_mesh.nodes(0, n) <= 0.001) ASSERT_EQ(x.col(n), cell.plant_mesh.nodes.col(n)) << "node " << n;
  expect_throw_with<std::invalid_argument>([] { parse_config("fixed: {box: [[1, 0, 0], [0, 1, 1]]}"); },
                                           {"fixed.box", "min <= max"});
  CellConfig empty = small_config();
  empty.fixed_box.resize(3, 2);
  empty.fixed_box << 1, 2, 1, 2, 1, 2;
  expect_throw_with<std::invalid_argument>([&] { build_cell(empty); }, {"fixed.box", "no node"});
  EXPECT_EQ(to_yaml(parse_config(to_yaml(c))), to_yaml(c));
}

TEST(Loop, StabilityMarginOfAGoodModelIsPositive) {
  CellConfig c = small_config();
  c.run.stability_check = true;
  c.run.duration = 0.3;
  Cell cell = build_cell(c);
  MemoryLog log;
  run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, c.run, &log);
  // Plant and model are the same mesh and parameters here: A_true A^+ = I at the start.
  EXPECT_NEAR(log.records.front().stability_margin, 1.0, 1e-6);
  for (const PeriodRecord& r : log.records) EXPECT_GT(r.stability_margin, 0.0);
}

TEST(Log, Hdf5LogHoldsEveryPeriodAndTheSummary) {
  const std::string dir = ::testing::TempDir() + "msm_run";
  CellConfig c = small_config();
  c.run.log_nodes_every = 10;
  const RunSummary s = run_experiment(c, dir, true);
  EXPECT_TRUE(std::filesystem::exists(dir + "/log.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/config.yaml"));
  EXPECT_EQ(to_yaml(load_config(dir + "/config.yaml")), to_yaml(c));
  EXPECT_TRUE(s.converged);
}

}  // namespace
}  // namespace msm
