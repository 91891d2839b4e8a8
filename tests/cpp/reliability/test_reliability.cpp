// Nothing lost, nothing silent (C++ side): each fault injected, each answered by an error
// that names the problem or by a run that stops and says why, never a crash or a silent NaN.
#define MSM_TEST_CELL
#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/jacobian/deformation_jacobian.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

TEST(Reliability, ADataOfAnotherModelIsRefusedEverywhere) {
  const test::BlockScene a = test::block_scene(300), b = test::block_scene(120);
  const Model ma(a.mesh, ModelParams(), a.tools), mb(b.mesh, ModelParams(), b.tools);
  Data db(mb);
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 3);
  expect_throw_with<std::invalid_argument>([&] { step(ma, db, u); }, {"step", "another model"});
  expect_throw_with<std::invalid_argument>([&] { advance(ma, db, u, 2); }, {"advance", "another model"});
  expect_throw_with<std::invalid_argument>([&] { velocities(ma, db); }, {"another model"});
  expect_throw_with<std::invalid_argument>([&] { kinetic_energy(ma, db); }, {"another model"});
  expect_throw_with<std::invalid_argument>([&] { reaction_forces(ma, db); }, {"wrong size"});
  TangentJacobian tj(ma, a.features);
  expect_throw_with<std::invalid_argument>([&] { tj.compute(db); }, {"TangentJacobian.compute", "another model"});
  expect_throw_with<std::invalid_argument>([&] { jacobian_finite_difference(ma, db, a.features); },
                                           {"jacobian_finite_difference", "another model"});
  expect_throw_with<std::invalid_argument>([&] { PropagationRecursion(ma, db, a.features, 20); },
                                           {"PropagationRecursion", "another model"});
  Data da(ma);  // and the other way round
  expect_throw_with<std::invalid_argument>([&] { step(mb, da, u); }, {"another model"});
}

TEST(Reliability, ANanPointHasNoNearestNode) {
  expect_throw_with<std::invalid_argument>([] { nearest_node(test::small_block(50), Eigen::Vector3d(NAN, 0, 0)); },
                                           {"nearest_node", "not finite"});
}

TEST(Reliability, AnAbsurdCommandRaisesInTheStepThatWouldProduceItAndKeepsTheState) {
  const test::BlockScene sc = test::block_scene(300);
  const Model model(sc.mesh, ModelParams(), sc.tools);
  Data d(model);
  const Eigen::Matrix3Xd before = d.x;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 3);
  u(0, 1) = 1e6;  // m/s
  expect_throw_with<DivergenceError>([&] { step(model, d, u); },
                                     {"manipulated node 1", "would stretch spring", "max_stretch"});
  EXPECT_EQ(d.x, before);
  EXPECT_EQ(d.steps, 0);
}

TEST(Reliability, ARunShorterThanOnePeriodAndAbsurdNodeCountsAreErrors) {
  CellConfig c = test::small_cell_config();
  c.controller.clock.rho = 1000;
  c.run.duration = 0.3;
  expect_throw_with<std::invalid_argument>([&] { test::run_cell(c); },
                                           {"run.duration", "shorter than one control period"});
  expect_throw_with<std::invalid_argument>([] { parse_config("plant: {nodes: 100000000}"); },
                                           {"plant.nodes", "5000000"});
}

TEST(Reliability, EmptyConfigsFoldersAndDuplicateKeysAreErrors) {
  expect_throw_with<std::invalid_argument>([] { parse_config("# only a comment\n", "c.yaml"); }, {"c.yaml", "empty"});
  expect_throw_with<std::invalid_argument>([] { load_config(MSM_SOURCE_DIR "/examples"); }, {"is a folder"});
  expect_throw_with<std::invalid_argument>(
      [] { parse_config("run: {duration: 3}\nseed: 2\nrun: {duration: 4}\n", "d.yaml"); },
      {"d.yaml", "run", "duplicate key (lines 1 and 3)"});
  expect_throw_with<std::invalid_argument>([] { parse_config("controller:\n  gain: 0.5\n  rho: 20\n  gain: 0.7\n"); },
                                           {"controller.gain", "duplicate key (lines 2 and 4)"});
}

TEST(Reliability, AnEmptyValueIsAnErrorNotTheDefault) {
  // `duration:` with nothing after it (or --set run.duration= from an unset variable).
  expect_throw_with<std::invalid_argument>([] { parse_config("run: {duration: }\n", "e.yaml"); },
                                           {"e.yaml", "run.duration", "a number > 0", "empty value"});
  expect_throw_with<std::invalid_argument>([] { parse_config("tools: {points: }\n"); },
                                           {"tools.points", "[x, y, z]", "empty value"});
  expect_throw_with<std::invalid_argument>([] { parse_config("sensor: {type: }\n"); }, {"sensor.type", "empty value"});
  expect_throw_with<std::invalid_argument>([] { parse_config("run: {duration: 3}\ncontroller:\n"); },
                                           {"controller", "a mapping of its keys", "empty value"});
  for (const char* list :
       {"robots: {arms: }\n", "sensor: {cameras: }\n", "plant: {rayleigh: }\n", "sensor: {seed: }\n"})
    expect_throw_with<std::invalid_argument>([&] { parse_config(list); }, {"empty value"});
  // Where absence means "none" (a table, a workspace, a fixed box), null is what clears it:
  // config_get's "null" for such a key sets back to what it read.
  CellConfig c = parse_config(
      "plant: {table: {height: 0}}\nsafety: {workspace: [[-1, -1, -1], [1, 1, 1]]}\n"
      "fixed: {box: [[0, 0, 0], [1, 1, 0]], boxes: [[[0, 0, 0], [1, 1, 0]]]}\n");
  ASSERT_TRUE(c.plant.params.table && c.safety.workspace.cols() == 2 && c.fixed.box.cols() == 2);
  for (const char* key : {"plant.table", "safety.workspace", "fixed.box", "fixed.boxes"}) config_set(c, key, "null");
  EXPECT_FALSE(c.plant.params.table);
  EXPECT_EQ(c.safety.workspace.cols(), 0);
  EXPECT_EQ(c.fixed.box.cols(), 0);
  EXPECT_TRUE(c.fixed.boxes.empty());
  EXPECT_EQ(config_get(c, "plant.table"), "null");
  // A value written in block style is shown on one line, the config named once.
  try {
    parse_config("object:\n  size:\n  - 0.1\n  - 0\n  - 0.1\n", "b.yaml");
    ADD_FAILURE() << "a zero size was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_NE(what.find("got '[0.1, 0, 0.1]'"), std::string::npos) << what;
    EXPECT_EQ(what.find("config 'b.yaml'"), what.rfind("config 'b.yaml'")) << what;
  }
}

TEST(Reliability, ConfigsThatCannotWorkTogetherAreRefusedBeforeAnythingIsBuilt) {
  const CellConfig base = test::small_cell_config();
  const auto refused = [](CellConfig c, std::initializer_list<std::string> words) {
    expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, words);
  };
  CellConfig c = base;
  c.perception.type = "image_markers";  // the marker sensor gives no image
  refused(c, {"perception.type image_markers", "sensor.type rgbd", "sensor.type is markers"});
  c = base;
  c.perception.type = "cloud";
  refused(c, {"perception.type cloud", "sensor.type depth or rgbd"});
  c.sensor.type = "depth";
  c.perception.cloud.texture_points = 10;  // the texture is followed in colour images
  refused(c, {"'cloud'", "sensor.type rgbd", "texture_points", "sensor.type is depth"});
  c = base;
  c.features.points.col(1) = c.features.points.col(0);  // one point, two targets
  refused(c, {"features.points[0] and [1]", "the same plant node"});
  c = base;
  c.fixed.box.resize(3, 2);
  c.fixed.box << -1, 1, -1, 1, -1, 1;  // holds the tools too
  refused(c, {"fixed (box, boxes, points)", "tools.points[0]", "cannot be fixed"});
  c = base;
  c.plant.params.table = TablePlane{0.0, 1.5};
  refused(c, {"plant.table.friction = 1.5", "[0, 1]"});
  c = base;
  c.safety.workspace.resize(3, 2);
  c.safety.workspace << 1, 2, 1, 2, 1, 2;
  refused(c, {"safety.workspace", "tools.points[0]", "starts outside it"});
  c = base;
  c.plant.params.stiffness = Eigen::Vector3d::Constant(1e300);
  refused(c, {"no finite stiffness eigenvalue", "too large"});
  expect_throw_with<std::invalid_argument>([] { parse_config("sensor: {min_range: 5, max_range: 1}\n", "r.yaml"); },
                                           {"r.yaml", "sensor.max_range = 1 m", "above sensor.min_range = 5 m"});
  // A planar object: a target off its plane is out of reach.
  CellConfig d = load_config(MSM_SOURCE_DIR "/examples/fig3_14_disc_5_tools_5_features.yaml");
  const Eigen::Matrix3Xd offsets = d.target.values;
  d.target.values(2, 0) = 0.005;
  expect_throw_with<std::invalid_argument>(
      [&] { build_cell(d); }, {"target.offsets (their z must be 0): feature point 0", "5 mm off the plane", "disc"});
  // Positions (a measured shape) carry the sensor's noise in z: within 1 mm they are put on
  // the plane, beyond it refused naming the key.
  d.target.mode = "positions";
  d.target.values = d.features.points + offsets;
  d.target.values.row(2).array() += 0.0004;
  const Cell on_plane = build_cell(d);
  for (Eigen::Index q = 0; q < on_plane.target.cols(); ++q)
    EXPECT_EQ(on_plane.target(2, q), on_plane.plant_mesh.nodes(2, on_plane.plant_features[size_t(q)])) << q;
  d.target.values(2, 1) += 0.005;
  expect_throw_with<std::invalid_argument>([&] { build_cell(d); },
                                           {"target.positions: feature point 1", "5.4 mm off the plane"});
}

std::string fresh_dir(const std::string& name) { return test::fresh_temp_dir(name); }

TEST(Reliability, ARunFolderIsNeverSilentlyOverwritten) {
  CellConfig c = test::small_cell_config();
  c.run.duration = 0.3;
  const std::string dir = fresh_dir("msm_overwrite");
  run_experiment(c, dir, true);
  expect_throw_with<std::invalid_argument>([&] { run_experiment(c, dir, true); }, {"not empty", "--overwrite"});
  std::ofstream(dir + "/stale.txt") << "x";  // not a run file: kept
  c.run.duration = 0.15;
  const RunSummary s = run_experiment(c, dir, true, nullptr, nullptr, true);
  EXPECT_EQ(s.periods, 5);
  EXPECT_TRUE(std::filesystem::exists(dir + "/stale.txt"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/.lock"));  // released at the end
}

/// The small cell's plant, whose first step waits until `open` is ready: a run that holds its
/// folder for as long as the test needs.
class GatedPlant : public Plant {
 public:
  GatedPlant(const CellConfig& c, std::shared_future<void> open)
      : inner_(test::cell_plant(c)), open_(std::move(open)) {}
  int num_tools() const override { return inner_->num_tools(); }
  int num_features() const override { return inner_->num_features(); }
  void reset() override { inner_->reset(); }
  Eigen::Matrix3Xd features() const override { return inner_->features(); }
  Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) override {
    open_.wait();
    return inner_->step(u, duration);
  }
  PlantMetrics metrics() const override { return inner_->metrics(); }

 private:
  std::shared_ptr<Plant> inner_;
  std::shared_future<void> open_;
};

TEST(Reliability, TwoRunsIntoOneFolderAtOnceTheSecondRefuses) {
  CellConfig c = test::small_cell_config();
  c.run.duration = 0.3;
  const std::string dir = fresh_dir("lock");
  std::filesystem::create_directories(dir);
  std::promise<void> open;
  const auto plant = std::make_shared<GatedPlant>(c, open.get_future().share());
  std::exception_ptr failed;
  std::thread first([&] {
    try {
      run_experiment(c, dir, true, plant);
    } catch (...) {
      failed = std::current_exception();
    }
  });
  // The first run holds the lock once its config.yaml is written, and until its plant is let go.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(dir + "/config.yaml") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const bool started = std::filesystem::exists(dir + "/config.yaml");
  if (started)
    expect_throw_with<std::invalid_argument>([&] { run_experiment(c, dir + "/", true, nullptr, nullptr, true); },
                                             {"another run is writing"});
  open.set_value();
  first.join();
  EXPECT_TRUE(started);
  EXPECT_FALSE(failed) << "the first run failed";
  EXPECT_FALSE(std::filesystem::exists(dir + "/.lock"));  // released at its end
}

TEST(Reliability, AFullDiskEndsTheRunNamingTheFileAndTheReason) {
  CellConfig c = test::small_cell_config();
  c.run.log_nodes_every = 1;  // a node snapshot every period: the log grows fast
  const std::string dir = fresh_dir("msm_full");
  std::filesystem::create_directories(dir);
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
  rlimit small = old;
  small.rlim_cur = 400 * 1024;
  setrlimit(RLIMIT_FSIZE, &small);
  RunSummary s;
  std::string thrown;
  try {
    s = run_experiment(c, dir, true);
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, previous);
  // The log's write fails: the run ends there with the file and the OS reason, and the
  // summary (small, written after) still says so. tests/python/test_reliability.py reads such
  // a log back.
  ASSERT_EQ(thrown, "");
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("error: HDF5 log"));
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("log.h5"));
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("File too large"));
  EXPECT_GT(s.periods, 0);
  EXPECT_EQ(exit_code(s), 3);
}

TEST(Reliability, TheSummaryWriterNamesTheFileAndTheReasonAndAFolderInItsPlaceIsRefused) {
  CellConfig c = test::small_cell_config();
  c.run.duration = 0.15;
  const std::string dir = fresh_dir("msm_ro");
  std::filesystem::create_directories(dir + "/summary.json");  // a folder where the file must go
  expect_throw_with<std::invalid_argument>([&] { run_experiment(c, dir, true); }, {"not empty"});
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  expect_throw_with<std::runtime_error>([&] { write_text_file(dir + "/no/such/summary.json", "{}"); },
                                        {"cannot write", "summary.json", "No such file"});
}

TEST(Reliability, ExitCodesSayHowTheRunEnded) {
  RunSummary s;
  set_end(s, EndReason::kConverged);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(exit_code(s), 0);
  for (const auto& [reason, code] :
       std::vector<std::pair<std::string, int>>{{"time_limit", 1},
                                                {"time_limit: nothing was measured in 3 periods (0.09 s)", 1},
                                                {"diverged: error 0.6 m > run.diverge_error", 1},
                                                {"fault: plant: x", 3},
                                                {"fault: identification: plant: element 3 inverted", 3},
                                                {"error: camera lost", 3},
                                                {"safety: a tool feels 3 N", 3},
                                                {"interrupted", 130}}) {
    set_end(s, parse_end_reason(reason));
    EXPECT_FALSE(s.converged) << reason;
    EXPECT_EQ(exit_code(s), code) << reason;
  }
  // The text is the class's name, then the detail.
  set_end(s, EndReason::kFault, "plant: x");
  EXPECT_EQ(s.end_reason, "fault: plant: x");
  EXPECT_EQ(parse_end_reason(s.end_reason), EndReason::kFault);
  expect_throw_with<std::invalid_argument>([] { parse_end_reason("time_limited"); }, {"end_reason", "time_limited"});
  expect_throw_with<std::invalid_argument>([] { parse_end_reason("plant: x"); }, {"end_reason"});
}

}  // namespace
}  // namespace msm

namespace msm {
namespace {

TEST(Reliability, APointOffTheObjectIsRefusedNotMovedToTheNearestNode) {
  CellConfig c = test::small_cell_config();
  c.tools.points.col(1) = Eigen::Vector3d(0.2, 0.03, 0.0625);  // 7.5 cm beyond the block's x = 0.125 face
  test::expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                                 {"tools.points[1]", "off the object", "mm from"});
  c = test::small_cell_config();
  c.features.points.col(0) = Eigen::Vector3d(0.06, 0.06, 0.09);
  test::expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"features.points[0]", "off the object"});
}

}  // namespace
}  // namespace msm
