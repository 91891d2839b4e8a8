#pragma once
// Shared test helpers: relative matrix comparison and the thesis's standard scenes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>

#include "msm/core/stop.hpp"
#include "msm/model/model.hpp"
#ifdef MSM_TEST_CELL
#include "msm/cell/cell.hpp"
#include "msm/sim/plant.hpp"
#endif

namespace msm::test {

inline double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0 ? 0.0 : (a - b).norm() / scale;
}

#define EXPECT_REL_NEAR(a, b, tol) \
  EXPECT_LE(::msm::test::rel_diff((a), (b)), (tol)) << "lhs:\n" << (a) << "\nrhs:\n" << (b)

/// Calls f and checks it throws E with a message containing every one of `parts`.
template <typename E, typename F>
void expect_throw_with(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "expected an exception";
  } catch (const E& e) {
    for (const auto& p : parts) EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(p));
  }
}

/// A fresh folder in the temporary one, of this test process alone (`name` and its pid), removed
/// if it was there: two suites running at once never share one.
inline std::string fresh_temp_dir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("msm_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir.string();
}

/// Clears a stop asked in a test when the test ends, however it ends (the stop flag is the
/// process's: left set, every later test of the binary would start interrupted).
struct StopGuard {
  StopGuard() = default;
  StopGuard(const StopGuard&) = delete;
  StopGuard& operator=(const StopGuard&) = delete;
  ~StopGuard() { clear_stop(); }
};

/// The thesis's sparse 3D block (12.5 x 12.5 x 6.25 cm) at a test-friendly resolution.
inline Mesh small_block(int nodes = 300) { return make_block({0.125, 0.125, 0.0625}, nodes); }

/// Three tools on the top face and three feature points elsewhere, as in Fig. 3.8.
struct BlockScene {
  Mesh mesh;
  std::vector<int> tools, features;
};
inline BlockScene block_scene(int nodes = 300) {
  BlockScene s{small_block(nodes), {}, {}};
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.0, 0.0, 0.0625), Eigen::Vector3d(0.125, 0.0, 0.0625), Eigen::Vector3d(0.0625, 0.125, 0.0625)})
    s.tools.push_back(nearest_node(s.mesh, p));
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.06, 0.06, 0.0625), Eigen::Vector3d(0.03, 0.09, 0.03), Eigen::Vector3d(0.1, 0.1, 0.0)})
    s.features.push_back(nearest_node(s.mesh, p));
  return s;
}

#ifdef MSM_TEST_CELL
/// A fast cell: the default scenario on a 300-node block for plant and model (sparse
/// parameters, single-node grasps, no noise), tools near the features.
inline CellConfig small_cell_config() {
  CellConfig c = CellConfig::thesis_default();
  c.plant.nodes = 300;
  c.plant.params = ModelParams::thesis_sparse();
  c.model.nodes = 300;
  c.tools.grasp_radius = 0;
  c.tools.points.resize(3, 3);
  c.tools.points << 0.03, 0.095, 0.0625, 0.03, 0.03, 0.095, 0.0625, 0.0625, 0.0625;
  c.features.points.resize(3, 3);
  c.features.points << 0.045, 0.08, 0.0625, 0.05, 0.05, 0.075, 0.0625, 0.0625, 0.0625;
  c.sensor.noise = NoiseType::kNone;
  c.run.duration = 8;
  c.run.log_nodes_every = 0;
  return c;
}

/// small_cell_config with two tools and two feature points (6 tool DOF, dim s = 6), the
/// features lifted 4 mm: the cell of the ViSP stages' tests (vpServo's 6 DOF, two arms).
inline CellConfig two_tool_cell_config() {
  CellConfig c = small_cell_config();
  c.tools.points.resize(3, 2);
  c.tools.points << 0.03, 0.095, 0.03, 0.095, 0.0625, 0.0625;
  c.features.points.resize(3, 2);
  c.features.points << 0.045, 0.08, 0.05, 0.075, 0.0625, 0.0625;
  c.target.values = Eigen::Matrix3Xd::Zero(3, 2);
  c.target.values.row(2).setConstant(0.004);
  c.run.duration = 3;
  return c;
}

/// Two RGB-D cameras looking obliquely at the small block (front and side, 0.6 m away): the
/// perception tests' rig.
inline std::vector<CameraConfig> two_oblique_cameras() {
  CameraConfig a, b;
  a.position = {0.0625, -0.3, 0.5};
  b.position = {0.45, 0.0625, 0.45};
  a.look_at = b.look_at = Eigen::Vector3d(0.0625, 0.0625, 0.03);
  return {a, b};
}

/// Builds the cell of `c` and runs its loop.
inline RunSummary run_cell(const CellConfig& c, RunLogger* log = nullptr) {
  Cell cell = build_cell(c);
  return run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), log, c.scenario);
}

/// The plant `c` builds (its meshes and points, built without teaching or identifying), on
/// its own: for fakes that wrap it.
inline std::shared_ptr<Plant> cell_plant(const CellConfig& c) {
  CellConfig plain = c;
  plain.identify.enabled = false;
  plain.target = small_cell_config().target;
  const Cell cell = build_cell(plain);
  ModelParams p = c.plant.params;
  p.dt = cell.clock.plant_dt();
  return std::make_shared<SimulatedPlant>(cell.plant_mesh, p, cell.plant_tools, cell.plant_features,
                                          std::vector<Perturbation>{}, cell.plant_fixed);
}

/// Captures every record.
struct MemoryLog : RunLogger {
  std::vector<PeriodRecord> records;
  RunSummary summary;
  void record(const PeriodRecord& r) override { records.push_back(r); }
  void finish(const RunSummary& s) override { summary = s; }
};
#endif

}  // namespace msm::test
