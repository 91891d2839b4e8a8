// How a run ends, in every phase: refusals before any work (cost, identification inputs,
// target), a stop asked while settling, teaching or identifying, a fault before the loop
// (the run folder still says what happened), and end states that read right.
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#define MSM_TEST_CELL
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"
#include "msm/estimation/identification.hpp"
#include "msm/log/hdf5_log.hpp"
#include "msm/model/twin.hpp"
#include "msm/sim/fem_plant.hpp"
#include "msm/sim/plant.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// The small cell's own MSM plant, which at its `at`-th step asks for a stop (with `signal`)
/// or fails (PlantFault): a stop or a fault in whatever phase is running then.
class ScriptedPlant : public Plant {
 public:
  enum class Event { kStop, kFault };
  ScriptedPlant(const CellConfig& c, int at, Event event, int signal = SIGINT)
      : inner_(test::cell_plant(c)), at_(at), event_(event), signal_(signal) {}
  int num_tools() const override { return inner_->num_tools(); }
  int num_features() const override { return inner_->num_features(); }
  void reset() override { inner_->reset(); }
  Eigen::Matrix3Xd features() const override { return inner_->features(); }
  Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) override {
    if (++steps_ == at_) {
      if (event_ == Event::kFault) throw PlantFault("element 7 inverted (scripted)");
      request_stop(signal_);
    }
    return inner_->step(u, duration);
  }
  PlantMetrics metrics() const override { return inner_->metrics(); }
  int steps() const { return steps_; }

 private:
  std::shared_ptr<Plant> inner_;
  int at_, steps_ = 0;
  Event event_;
  int signal_;
};

CellConfig taught_config() {
  CellConfig c = test::small_cell_config();
  c.target.mode = "teach";
  c.target.motions = {{0.5, Eigen::Matrix3Xd::Constant(3, 3, 0.005)}};
  c.target.settle = 0.5;
  return c;
}

CellConfig identified_config() {
  CellConfig c = test::small_cell_config();
  c.identify.enabled = true;
  c.identify.periods = 20;
  c.identify.settle_periods = 5;
  c.identify.options.max_iterations = 2;
  return c;
}

std::string fresh_dir(const std::string& name) { return test::fresh_temp_dir("end_states_" + name); }

nlohmann::json summary_in(const std::string& dir) {
  std::ifstream f(dir + "/summary.json");
  EXPECT_TRUE(f.good()) << dir << "/summary.json";
  return nlohmann::json::parse(f);
}

TEST(EndStates, AStopWhileTeachingEndsTheRunThereWithItsFolder) {
  const test::StopGuard clears;
  const CellConfig c = taught_config();
  const auto plant = std::make_shared<ScriptedPlant>(c, 3, ScriptedPlant::Event::kStop, SIGTERM);
  const std::string dir = fresh_dir("teach");
  const RunSummary s = run_experiment(c, dir, true, plant);
  EXPECT_EQ(s.end, EndReason::kInterrupted);
  EXPECT_EQ(s.end_reason, "interrupted");
  EXPECT_EQ(s.end_phase, "teach");
  EXPECT_EQ(s.periods, 0);
  EXPECT_EQ(plant->steps(), 3);  // the next step of the teaching was not taken
  EXPECT_EQ(exit_code(s), 143);
  EXPECT_TRUE(std::filesystem::exists(dir + "/config.yaml"));
  const nlohmann::json j = summary_in(dir);
  EXPECT_EQ(j["end_reason"], "interrupted");
  EXPECT_EQ(j["end_phase"], "teach");
  EXPECT_TRUE(j["final_error_m"].is_null());  // nothing was measured: not a perfect 0
  EXPECT_TRUE(j["max_stretch_ratio"].is_null());
}

TEST(EndStates, AStopDuringTheIdentificationsExcitationEndsItAtTheNextPeriod) {
  const test::StopGuard clears;
  const CellConfig c = identified_config();
  const auto plant = std::make_shared<ScriptedPlant>(c, 10, ScriptedPlant::Event::kStop, SIGINT);
  const std::string dir = fresh_dir("identify");
  const RunSummary s = run_experiment(c, dir, true, plant);
  EXPECT_EQ(s.end, EndReason::kInterrupted);
  EXPECT_EQ(s.end_phase, "identification");
  EXPECT_EQ(exit_code(s), 130);
  EXPECT_EQ(plant->steps(), 10);  // the next period of the excitation was not run (one plant step a period)
  EXPECT_EQ(summary_in(dir)["end_phase"], "identification");
}

TEST(EndStates, AFaultDuringTheIdentificationKeepsTheFolderAndSaysWhere) {
  const CellConfig c = identified_config();
  const auto plant = std::make_shared<ScriptedPlant>(c, 12, ScriptedPlant::Event::kFault);
  const std::string dir = fresh_dir("identify_fault");
  const RunSummary s = run_experiment(c, dir, true, plant);
  EXPECT_EQ(s.end, EndReason::kFault);
  EXPECT_EQ(s.end_reason, "fault: identification: element 7 inverted (scripted)");
  EXPECT_EQ(s.end_phase, "identification");
  EXPECT_EQ(exit_code(s), 3);
  EXPECT_TRUE(std::filesystem::exists(dir + "/config.yaml"));
  EXPECT_EQ(summary_in(dir)["end_reason"], s.end_reason);
}

TEST(EndStates, EveryPhaseBeforeTheLoopStopsWhenAsked) {
  const test::StopGuard clears;
  const CellConfig c = test::small_cell_config();
  const Cell cell = build_cell(c);
  request_stop(SIGINT);
  // The twin settling under gravity.
  ModelTwin twin(cell.stages.twin->model_ptr(), cell.clock);
  expect_throw_with<Interrupted>([&] { twin.settle(1.0); }, {"interrupted during model settle"});
  // Teaching on the plant.
  expect_throw_with<Interrupted>(
      [&] {
        teach_by_showing(cell.world->plant(), {{0.3, Eigen::Matrix3Xd::Zero(3, 3)}}, 0.1, cell.clock.period());
      },
      {"interrupted during teach"});
  // The identification's fit (its rollouts).
  const Model& m = cell.stages.twin->model();
  const auto u = excitation_commands(3, 0.01, 20, 0, cell.clock.period(), 3);
  const std::vector<Eigen::Matrix3Xd> measured(u.size() + 1, cell.target);
  expect_throw_with<Interrupted>(
      [&] {
        identify_dynamics(m.mesh(), m.params(), m.manipulated(), m.fixed(), cell.model_features, cell.clock.period(),
                          cell.clock.model_steps(), u, measured, IdentifyOptions{});
      },
      {"interrupted during identification"});
  // The FEM plant settling at construction.
  FemParams fp;
  fp.dt = 1e-5;
  fp.gravity = Eigen::Vector3d(0, 0, -9.81);
  fp.settle = 1.0;
  expect_throw_with<Interrupted>(
      [&] { FemPlant(cell.plant_mesh, fp, cell.plant_tools, cell.plant_features, {}, cell.plant_fixed); },
      {"interrupted during settle"});
  clear_stop();
  EXPECT_FALSE(stop_requested());
}

TEST(EndStates, ExpensiveSettingsAreRefusedBeforeTheWorkWithTheEstimate) {
  CellConfig c = load_config(MSM_SOURCE_DIR "/examples/fem_block_on_table.yaml");
  c.plant.nodes = 300;
  c.model.nodes = 300;
  CellConfig stiff = c;
  stiff.plant.material.young = 1e12;
  expect_throw_with<std::invalid_argument>(
      [&] { build_cell(stiff); }, {"the simulated plant would take about", "min", "run.max_plant_cost", "plant.young"});
  stiff.run.max_plant_cost = 1e12;  // raised: it builds (the plant is not settled here: no gravity)
  stiff.plant.params.gravity.setZero();
  stiff.model.params.gravity.setZero();
  stiff.run.duration = 1e-3;
  EXPECT_NO_THROW(make_clock(stiff, make_block({0.1, 0.1, 0.05}, 100), make_block({0.1, 0.1, 0.05}, 100)));
  CellConfig huge = c;
  huge.plant.nodes = 5000000;
  expect_throw_with<std::invalid_argument>([&] { build_cell(huge); },
                                           {"plant.nodes = 5000000", "run.max_nodes = 100000"});
  // The estimate grows with the plant's steps: the run's duration and its node count.
  const Cell cell = build_cell(c);
  CellConfig longer = c;
  longer.run.duration = 10 * c.run.duration;
  EXPECT_GT(plant_cost_estimate(longer, cell.plant_mesh, cell.clock),
            5 * plant_cost_estimate(c, cell.plant_mesh, cell.clock));
}

TEST(EndStates, AnIdentificationThatCannotIdentifyIsRefusedBeforeAnythingMoves) {
  CellConfig c = identified_config();
  c.identify.periods = 1;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"identify.periods = 1", "3 tools", "19 periods"});
  // The bound follows the object's dimension: a disc's 5 tools move in 2 axes (21 periods).
  CellConfig disc = load_config(MSM_SOURCE_DIR "/examples/fig3_14_disc_5_tools_5_features.yaml");
  disc.identify.enabled = true;
  disc.identify.periods = 20;
  expect_throw_with<std::invalid_argument>([&] { build_cell(disc); }, {"identify.periods = 20", "21 periods"});
  disc.identify.periods = 21;  // accepted: the build goes on to the next check (a target too far, to stop it there)
  disc.target.mode = "offset";
  disc.target.values = Eigen::Matrix3Xd::Constant(3, disc.features.points.cols(), 17.0);
  disc.target.values.row(2).setZero();  // in the disc's plane
  expect_throw_with<std::invalid_argument>([&] { build_cell(disc); }, {"target:", "run.diverge_error"});
  c = identified_config();
  c.identify.options.fit_stiffness = c.identify.options.fit_damping = c.identify.options.fit_spring_damping = false;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"nothing to fit", "identify.fit_stiffness"});
  c = identified_config();
  c.sensor.dropout = 0.1;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"sensor.dropout", "every period"});
  // Feature points that cannot move (held by a fixed box): the excitation shows nothing.
  c = identified_config();
  c.fixed.box.resize(3, 2);
  c.fixed.box.col(0) = c.features.points.rowwise().minCoeff() - Eigen::Vector3d::Constant(0.004);
  c.fixed.box.col(1) = c.features.points.rowwise().maxCoeff() + Eigen::Vector3d::Constant(0.004);
  expect_throw_with<PhaseFault>([&] { build_cell(c); },
                                {"identification", "mm (RMS) during the excitation", "nothing to fit"});
}

TEST(EndStates, TheFitReportsItsConditioning) {
  const CellConfig c = identified_config();
  const Cell cell = build_cell(c);
  ASSERT_TRUE(cell.identification);
  EXPECT_GE(cell.identification->condition, 1.0);
  EXPECT_TRUE(std::isfinite(cell.identification->condition));
}

TEST(EndStates, ATargetBeyondTheDivergenceBoundIsBadInput) {
  CellConfig c = test::small_cell_config();
  c.target.values.row(0).setConstant(17.0);
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                           {"target:", "run.diverge_error = 0.5", "first period"});
}

TEST(EndStates, ATimeLimitSaysWhatHappened) {
  CellConfig c = test::small_cell_config();
  c.run.duration = 0.3;
  // Nothing measured: every measurement lost.
  CellConfig blind = c;
  blind.sensor.dropout = 0.999;
  const RunSummary b = test::run_cell(blind);
  EXPECT_EQ(b.end, EndReason::kTimeLimit);
  EXPECT_EQ(b.end_reason.rfind("time_limit: nothing was measured in ", 0), 0u) << b.end_reason;
  EXPECT_EQ(exit_code(b), 1);
  // An error that grew: a feature point pushed 10 mm by hand, faster than the tools follow.
  CellConfig pushed = c;
  pushed.target.values.setConstant(0.001);
  pushed.perturbations.push_back({c.features.points.col(0), Eigen::Vector3d(0.01, 0, 0), 1.2, 30.0, 0.0});
  pushed.safety.error_growth = 0;
  const RunSummary w = test::run_cell(pushed);
  EXPECT_EQ(w.end, EndReason::kTimeLimit);
  EXPECT_NE(w.end_reason.find("the measured error grew"), std::string::npos) << w.end_reason;
}

}  // namespace
}  // namespace msm
