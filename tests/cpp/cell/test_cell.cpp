// The closed loop's contract: config validation, sensor, faults, teaching, logs.
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#define MSM_TEST_CELL
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/core/check.hpp"
#include "msm/log/hdf5_log.hpp"
#include "stop_signals.hpp"  // the cell's own (cpp/src/cell)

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
  c.controller.pa.pinv_damping = 0.005;
  c.tools.grasp_radius = 0.004;
  c.sensor.noise = NoiseType::kGaussian;
  c.sensor.amplitude = 2e-4;
  const CellConfig back = parse_config(to_yaml(c));
  EXPECT_EQ(to_yaml(back), to_yaml(c));
  EXPECT_EQ(back.plant.nodes, 300);
  EXPECT_EQ(back.perturbations.size(), 1u);
  EXPECT_DOUBLE_EQ(back.controller.pa.pinv_damping, 0.005);
  EXPECT_EQ(back.sensor.noise, NoiseType::kGaussian);
}

TEST(Config, ThesisDefaultIsTheFig3_8Example) {
  EXPECT_EQ(to_yaml(CellConfig::thesis_default()),
            to_yaml(load_config(MSM_SOURCE_DIR "/examples/fig3_8_dense_plant_sparse_model.yaml")));
}

TEST(Config, AKeyNotGivenKeepsTheRobustDefaultAndTheThesisLawIsExplicit) {
  // What a config does not set is the zoo's controller (docs/comparison.md), whatever the
  // controller's type says; the thesis's law (3.70) differs from it in exactly four keys.
  for (const char* text : {"scenario: x\n", "controller: {type: pa}\n", "controller: {type: broyden}\n"}) {
    const CellConfig c = parse_config(text);
    EXPECT_FALSE(c.controller.pa.feedforward) << text;
    EXPECT_TRUE(c.controller.pa.quasi_static) << text;
    EXPECT_DOUBLE_EQ(c.controller.pa.pinv_damping, 0.05) << text;
    EXPECT_DOUBLE_EQ(c.perception.correction.projection, 1.0) << text;
  }
  EXPECT_FALSE(parse_config("controller: {type: pa_no_b, feedforward: true}\n").controller.pa.feedforward);
  CellConfig thesis = CellConfig::thesis_default();
  EXPECT_TRUE(thesis.controller.pa.feedforward && !thesis.controller.pa.quasi_static);
  EXPECT_EQ(thesis.controller.pa.pinv_damping, 0.0);
  EXPECT_EQ(thesis.perception.correction.projection, 0.0);
  thesis.controller.pa = CellConfig::defaults().controller.pa;
  thesis.perception.correction = CellConfig::defaults().perception.correction;
  EXPECT_EQ(to_yaml(thesis), to_yaml(CellConfig::defaults()));
}

TEST(Config, ImpossibleSetupsFailBeforeAnythingMoves) {
  CellConfig c = small_config();
  c.tools.points.col(1) = c.tools.points.col(0);
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"tools.points[0] and [1]", "same"});
  c = small_config();
  c.plant.params = ModelParams::thesis_dense();
  c.plant.params.dt = 1.5e-3;  // explicit and unstable
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"plant", "unstable time step"});
}

using test::MemoryLog;
using test::run_cell;

/// A sensor that loses the measurements of the given periods of another sensor.
struct LosingSensor : Sensor {
  std::shared_ptr<Sensor> inner;
  std::vector<int> lose;
  int k = 0;
  void reset() override { k = 0; }
  Measurement acquire(double t) override {
    Measurement m = inner->acquire(t);
    if (std::find(lose.begin(), lose.end(), k++) != lose.end()) m.valid = false;
    return m;
  }
};

/// A controller that goes bad at a given period (and stays bad from `until` on).
struct BadController : Controller {
  int M, dim, at, until, k = 0;
  BadController(int m, int d, int a, int u = 1 << 30) : M(m), dim(d), at(a), until(u) {}
  std::string name() const override { return "bad"; }
  int num_tools() const override { return M; }
  int dimension() const override { return dim; }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                          const ModelTwin&, double) override {
    Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, M, 1e-3);
    if (k == at || k >= until) u(1, 0) = NAN;
    ++k;
    return u;
  }
};

TEST(Loop, ConvergesAndRecordsEveryPeriod) {
  MemoryLog log;
  const RunSummary s = run_cell(small_config(), &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  EXPECT_EQ(s.end_reason, "converged");
  EXPECT_EQ(static_cast<int>(log.records.size()), s.periods);
  EXPECT_LT(s.final_error_m, 2e-3);
  EXPECT_GT(s.initial_error_m, 10e-3);
  EXPECT_EQ(log.records.front().rank, 9);
  EXPECT_LE(s.max_tool_speed_mps, small_config().safety.max_speed + 1e-12);
}

TEST(Loop, TheSummaryTimesEachStageOfThePeriod) {
  // A fake wall clock that advances 1 ms at every reading: each stage's timer reads it twice
  // (the safety filter once more, for the overrun), so its total is exact.
  CellConfig c = small_config();
  c.run.duration = 0.3;  // 10 periods
  c.run.converge_hold = 1000;
  Cell cell = build_cell(c);
  double now = 0;
  const WallClock tick = [&] { return now += 1e-3; };
  MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log, "", nullptr, tick);
  ASSERT_EQ(s.periods, 10) << s.end_reason;
  const std::map<std::string, double> per_period = {{"sense", 1e-3},  {"perceive", 1e-3}, {"control", 1e-3},
                                                    {"safety", 2e-3}, {"act", 1e-3},      {"twin", 1e-3},
                                                    {"world", 1e-3},  {"log", 1e-3}};
  ASSERT_EQ(s.stage_wall_s.size(), per_period.size());
  double sum = 0;
  for (const auto& [stage, seconds] : per_period) {
    ASSERT_EQ(s.stage_wall_s.count(stage), 1u) << stage;
    EXPECT_NEAR(s.stage_wall_s.at(stage), 10 * seconds, 1e-12) << stage;
    sum += s.stage_wall_s.at(stage);
  }
  EXPECT_LE(sum, s.wall_time_s);
  EXPECT_NEAR(log.summary.stage_wall_s.at("world"), 10e-3, 1e-12);  // what the log's summary holds
}

TEST(Loop, ALostMeasurementHoldsTheToolsStill) {
  CellConfig c = small_config();
  Cell cell = build_cell(c);
  auto sensor = std::make_shared<LosingSensor>();
  sensor->inner = cell.stages.sensor;
  sensor->lose = {3, 4, 10};
  cell.stages.sensor = sensor;
  MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
  EXPECT_EQ(s.lost_measurements, 3);
  EXPECT_EQ(s.held_periods, 3);
  for (int k : sensor->lose) {
    EXPECT_FALSE(log.records[k].measured);
    EXPECT_EQ(log.records[k].command.norm(), 0.0);
  }
  EXPECT_TRUE(s.converged);
}

TEST(Loop, ANonFiniteCommandIsNeverSentTheToolsHoldAndARunOfThemEndsTheRun) {
  CellConfig c = small_config();
  Cell cell = build_cell(c);
  cell.stages.controller = std::make_shared<BadController>(3, 9, 5);
  MemoryLog log;
  RunOptions o = c.run;
  o.duration = 0.6;  // 20 periods
  RunSummary s = run_loop(cell.stages, cell.target, cell.clock, o, cell.world.get(), &log);
  EXPECT_EQ(s.end_reason, "time_limit");  // one bad period: held, counted, the run goes on
  EXPECT_EQ(s.non_finite_periods, 1);
  ASSERT_EQ(log.records.size(), 20u);
  EXPECT_EQ(log.records[5].command.norm(), 0.0);
  EXPECT_TRUE(log.records[5].safety & kSafetyNonFinite);
  EXPECT_TRUE(log.records[5].safety & kSafetyHeld);
  EXPECT_GT(log.records[6].command.norm(), 0.0);
  // From period 3 on always bad: safety.max_faults (10) in a row end the run.
  cell = build_cell(c);
  cell.stages.controller = std::make_shared<BadController>(3, 9, -1, 3);
  log.records.clear();
  s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("non-finite command"));
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("safety.max_faults"));
  ASSERT_EQ(log.records.size(), 13u);  // periods 0..12 recorded, the last bad one included
  for (size_t k = 3; k < 13; ++k) EXPECT_EQ(log.records[k].command.norm(), 0.0);
  EXPECT_TRUE(cell.world->plant().nodes().allFinite());
}

TEST(Loop, ADivergingPlantEndsTheRunWithTheReason) {
  CellConfig c = small_config();
  c.plant.params.max_stretch = 1.05;
  c.safety.max_speed = 0.25;
  MemoryLog log;
  const RunSummary s = run_cell(c, &log);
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
  const Eigen::Matrix3Xd rest = cell.world->plant().features();
  EXPECT_GT((cell.target - rest).row(2).minCoeff(), 1e-3);  // lifted
  EXPECT_EQ(cell.world->markers(), rest);                   // plant reset after teaching
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get());
  EXPECT_TRUE(s.converged);
}

TEST(Loop, ADesiredShapeLoadsFromAPointsFileOrTheWholeMeshsNodes) {
  CellConfig c = small_config();
  const Cell offset = build_cell(c);
  const std::string dir = test::fresh_temp_dir("desired_shape") + "/";
  std::filesystem::create_directories(dir);
  // The feature points in order, as msmpy shape writes them: the same target.
  write_points(offset.target, dir + "msm_target.xyz");
  CellConfig f = c;
  f.target.mode = "file";
  f.target.file = dir + "msm_target.xyz";
  EXPECT_EQ(build_cell(f).target, offset.target);
  // Every node of the plant mesh (a TetGen .node file of the deformed object): read at the
  // feature nodes.
  Mesh deformed = offset.plant_mesh;
  deformed.nodes.row(2).array() += 0.01 * deformed.nodes.row(0).array();
  write_tetgen(deformed, dir + "msm_deformed");
  f.target.file = dir + "msm_deformed.node";
  const Cell from_mesh = build_cell(f);
  for (int q = 0; q < 3; ++q)
    EXPECT_EQ(from_mesh.target.col(q), deformed.nodes.col(offset.plant_features[static_cast<size_t>(q)]));
  // Another number of points, a bad line, a missing file: named before anything moves.
  write_points(offset.target.leftCols(2), dir + "msm_two.xyz");
  f.target.file = dir + "msm_two.xyz";
  expect_throw_with<std::invalid_argument>([&] { build_cell(f); }, {"target.file", "msm_two.xyz", "2 points",
                                                                    "features have 3", "every node of the plant mesh"});
  {
    std::ofstream bad(dir + "msm_bad.xyz");
    bad << "# x y z\n0 0 0\n0.1 0.2\n";
  }
  f.target.file = dir + "msm_bad.xyz";
  expect_throw_with<std::invalid_argument>([&] { build_cell(f); }, {"target.file", "msm_bad.xyz:3", "three numbers"});
  f.target.file = dir + "msm_none.xyz";
  expect_throw_with<std::invalid_argument>([&] { build_cell(f); }, {"target.file", "cannot open", "msm_none.xyz"});
  expect_throw_with<std::invalid_argument>([] { parse_config("target: {mode: file}"); }, {"target.file", "mode file"});
  // A relative path is from the config's folder.
  {
    std::ofstream yaml(dir + "msm_file_target.yaml");
    yaml << "target: {mode: file, file: msm_target.xyz}\n";
  }
  EXPECT_EQ(std::filesystem::path(load_config(dir + "msm_file_target.yaml").target.file),
            (std::filesystem::path(dir) / "msm_target.xyz").lexically_normal());
}

TEST(Config, EveryFileKeyIsFromTheConfigsFolderAndAMissingFileNamesBothPaths) {
  namespace fs = std::filesystem;
  const fs::path dir = test::fresh_temp_dir("path_rule");
  fs::create_directories(dir / "meshes");
  write_tetgen(test::small_block(100), (dir / "meshes" / "block").string());
  {
    std::ofstream(dir / "shape.xyz") << "0 0 0\n";
    std::ofstream(dir / "run.yaml") << "object: {shape: file, file: meshes/block}\nmodel: {file: meshes/block}\n"
                                       "target: {mode: file, file: shape.xyz}\n";
  }
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());  // another working folder: the rule does not depend on it
  const CellConfig c = load_config((dir / "run.yaml").string());
  fs::current_path(cwd);
  EXPECT_EQ(c.object.file, (dir / "meshes" / "block").string());
  EXPECT_EQ(c.model.file, (dir / "meshes" / "block").string());
  EXPECT_EQ(c.target.file, (dir / "shape.xyz").string());
  // Stored absolute: the run folder's config.yaml reloads from anywhere.
  EXPECT_EQ(parse_config(to_yaml(c)).model.file, c.model.file);
  // A missing file: the key, the path as written and where it was looked for.
  std::ofstream(dir / "bad.yaml") << "model: {file: meshes/ball}\n";
  expect_throw_with<std::invalid_argument>([&] { load_config((dir / "bad.yaml").string()); },
                                           {"model.file", "'meshes/ball'", (dir / "meshes" / "ball").string(),
                                            "ball.node does not exist", "from the config's folder"});
  std::ofstream(dir / "bad2.yaml") << "target: {mode: file, file: none.xyz}\n";
  expect_throw_with<std::invalid_argument>(
      [&] { load_config((dir / "bad2.yaml").string()); },
      {"target.file", "'none.xyz'", (dir / "none.xyz").string(), "does not exist"});
}

TEST(Loop, FixedBoxHoldsTheObjectAndOneToolPositionsOneFeature) {
  // Table 4.1's setup: the block held on one side, one tool, one feature point.
  CellConfig c = small_config();
  c.fixed.box.resize(3, 2);
  c.fixed.box << 0, 0.001, 0, 0.125, 0, 0.0625;  // the x = 0 face
  c.tools.points = c.tools.points.leftCols(1).eval();
  c.features.points = c.features.points.leftCols(1).eval();
  c.target.values = Eigen::Vector3d(0.004, 0.003, 0.006);
  Cell cell = build_cell(c);
  MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
  EXPECT_TRUE(s.converged) << s.end_reason;
  // The held face did not move.
  const Eigen::Matrix3Xd x = cell.world->plant().nodes();
  for (int n = 0; n < cell.plant_mesh.num_nodes(); ++n)
    if (cell.plant_mesh.nodes(0, n) <= 0.001) ASSERT_EQ(x.col(n), cell.plant_mesh.nodes.col(n)) << "node " << n;
  expect_throw_with<std::invalid_argument>([] { parse_config("fixed: {box: [[1, 0, 0], [0, 1, 1]]}"); },
                                           {"fixed.box", "min <= max"});
  CellConfig empty = small_config();
  empty.fixed.box.resize(3, 2);
  empty.fixed.box << 1, 2, 1, 2, 1, 2;
  expect_throw_with<std::invalid_argument>([&] { build_cell(empty); }, {"fixed.box", "no node"});
  EXPECT_EQ(to_yaml(parse_config(to_yaml(c))), to_yaml(c));
}

TEST(Loop, StabilityMarginOfAGoodModelIsPositive) {
  CellConfig c = small_config();
  c.run.stability_check = true;
  c.run.duration = 0.3;
  MemoryLog log;
  run_cell(c, &log);
  // Plant and model are the same mesh and parameters here: A_true A^+ = I at the start.
  EXPECT_NEAR(log.records.front().stability_margin, 1.0, 1e-6);
  for (const PeriodRecord& r : log.records) EXPECT_GT(r.stability_margin, 0.0);
}

/// A dataset of an HDF5 log read back: its extent, and its doubles (or characters).
struct Dataset {
  std::vector<hsize_t> dims;
  std::vector<double> values;
  std::string text;
};
Dataset read_dataset(const std::string& path, const std::string& name, bool as_text = false) {
  Dataset d;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0) << path;
  if (file < 0) return d;
  const hid_t set = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(set, 0) << path << ": " << name;
  if (set >= 0) {
    const hid_t space = H5Dget_space(set);
    d.dims.resize(static_cast<size_t>(H5Sget_simple_extent_ndims(space)));
    H5Sget_simple_extent_dims(space, d.dims.data(), nullptr);
    hsize_t n = 1;
    for (hsize_t k : d.dims) n *= k;
    if (as_text) {
      d.text.resize(n);
      if (n) H5Dread(set, H5T_NATIVE_CHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.text.data());
    } else {
      d.values.resize(n);
      if (n) H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.values.data());
    }
    H5Sclose(space);
    H5Dclose(set);
  }
  H5Fclose(file);
  return d;
}

TEST(Signals, AStopAskedByCodeDoesNotMakeTheFirstSignalASecondOne) {
  // Only a second signal 2 s or more after the first ends the process at once; a stop asked by
  // code (request_stop) before the first signal is not one (it was: the first SIGINT exited).
  const test::StopGuard clear;
  const detail::StopSignals signals;
  request_stop();
  std::raise(SIGINT);  // the first signal: asks the stop, the process goes on
  EXPECT_TRUE(stop_requested());
  {
    const detail::StopSignals nested;  // shares the handlers and the first signal's time
    std::raise(SIGINT);                // within 2 s of the first: the same request
  }
  EXPECT_TRUE(stop_requested());
}

TEST(Log, Hdf5LogHoldsEveryPeriodAndTheSummary) {
  const std::string dir = test::fresh_temp_dir("run");
  CellConfig c = small_config();
  c.run.log_nodes_every = 10;
  const RunSummary s = run_experiment(c, dir, true);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(to_yaml(load_config(dir + "/config.yaml")), to_yaml(c));
  // Every period: its time and its measurement (3 x 3 a period, finite), then the summary
  // as summary.json has it, and a node snapshot every 10th period.
  const std::string log = dir + "/log.h5";
  const Dataset time = read_dataset(log, "run/time");
  ASSERT_EQ(time.dims.size(), 1u);
  EXPECT_EQ(time.dims[0], static_cast<hsize_t>(s.periods));
  for (size_t k = 1; k < time.values.size(); ++k) EXPECT_GT(time.values[k], time.values[k - 1]) << "period " << k;
  const Dataset measurement = read_dataset(log, "run/measurement");
  ASSERT_EQ(measurement.dims.size(), 3u);
  EXPECT_EQ(measurement.dims[0], static_cast<hsize_t>(s.periods));
  EXPECT_EQ(measurement.dims[1] * measurement.dims[2], 9u);
  for (double v : measurement.values) EXPECT_TRUE(std::isfinite(v));
  // The first shape, one after every 10th period and the last (unless it was just logged).
  const int snapshots = 1 + s.periods / 10 + (s.periods % 10 != 0);
  EXPECT_EQ(read_dataset(log, "run/nodes_time").dims.at(0), static_cast<hsize_t>(snapshots));
  std::ifstream json(dir + "/summary.json");
  const std::string written((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_EQ(read_dataset(log, "run/summary", true).text + "\n", written);
  std::filesystem::remove_all(dir);
}

TEST(Log, ARecordOfAnotherSizeIsRefusedNotWrittenAsNaN) {
  const std::string path = test::fresh_temp_dir("size") + ".h5";
  std::filesystem::remove(path);
  {
    Hdf5RunLog log(path, "run", 2, 3, 0, "");
    PeriodRecord r;
    r.command = Eigen::Matrix3Xd::Zero(3, 2);
    r.time = 0.03;
    r.measurement = Eigen::Matrix3Xd::Zero(3, 32);  // a contour of 32 points, the log opened for 3
    expect_throw_with<std::invalid_argument>([&] { log.record(r); }, {"measurement has 32 columns", "opened for 3"});
    r.measurement = Eigen::Matrix3Xd::Constant(3, 3, 0.01);
    log.record(r);
  }
  // The refused period left nothing half-written: one period, its 3 x 3 measurement.
  const Dataset time = read_dataset(path, "run/time");
  ASSERT_EQ(time.dims, std::vector<hsize_t>{1});
  EXPECT_EQ(time.values.at(0), 0.03);
  const Dataset measurement = read_dataset(path, "run/measurement");
  ASSERT_EQ(measurement.values.size(), 9u);
  for (double v : measurement.values) EXPECT_EQ(v, 0.01);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace msm
