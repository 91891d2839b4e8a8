// Nothing lost, nothing silent (C++ side): each fault injected, each answered by an error
// that names the problem or by a run that stops and says why, never a crash or a silent NaN.
#define MSM_TEST_CELL
#include <sys/resource.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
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
  expect_throw_with<DivergenceError>([&] { step(model, d, u); }, {"tool 1", "would stretch spring", "max_stretch"});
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

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + name;
  std::filesystem::remove_all(dir);
  return dir;
}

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

TEST(Reliability, TwoRunsIntoOneFolderAtOnceTheSecondRefuses) {
  CellConfig c = test::small_cell_config();
  const std::string dir = fresh_dir("msm_lock");
  std::filesystem::create_directories(dir);
  std::thread first([&] { run_experiment(c, dir, true); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(dir + "/config.yaml") && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));  // the first run holds the lock once this exists
  const bool started = std::filesystem::exists(dir + "/config.yaml");
  if (started)
    expect_throw_with<std::invalid_argument>([&] { run_experiment(c, dir + "/", true, nullptr, nullptr, true); },
                                             {"another run is writing"});
  first.join();
  EXPECT_TRUE(started);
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
