// A real cell (run.real_cell) with fakes of its hardware: a camera that sees the object
// still and an arm that keeps what it was sent, registered as a user would register drivers.
// No simulated world is built, the target is relative to the model's rest shape, and the
// loop is paced on a fake wall clock: each period waits for its slot, a period that ends
// late is an overrun, counted, logged, and safety.max_overruns in a row stop the arms.
#define MSM_TEST_CELL
#include <gtest/gtest.h>

#include <memory>

#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/registries.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// The fake wall clock: time passes only when a stage works (`cost` per acquisition) or the
/// loop sleeps.
struct FakeTime {
  double now = 100.0;  ///< s, any origin
  double cost = 0.0;   ///< s an acquisition takes
  std::vector<double> sleeps;
};
FakeTime* g_time = nullptr;

/// A camera that sees the object's markers where the model has them at rest.
class StillCamera : public Sensor {
 public:
  explicit StillCamera(Eigen::Matrix3Xd markers) : markers_(std::move(markers)) {}
  std::string name() const override { return "still_camera"; }
  Measurement acquire(double t) override {
    if (g_time) g_time->now += g_time->cost;
    return Measurement{t, true, markers_, {}};
  }

 private:
  Eigen::Matrix3Xd markers_;
};

/// An arm that keeps the commands it was sent (its tool points never move: the object is
/// fixed, a test).
class RecordingArm : public Robot {
 public:
  explicit RecordingArm(Eigen::Matrix3Xd tools) : tools_(std::move(tools)) {}
  std::string name() const override { return "recording_arm"; }
  int num_tools() const override { return static_cast<int>(tools_.cols()); }
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double) override { sent.push_back(twists); }
  Eigen::Matrix3Xd tool_poses() const override { return tools_; }
  std::vector<Eigen::Matrix3Xd> sent;

 private:
  Eigen::Matrix3Xd tools_;
};

void register_fakes() {
  sensor_registry().add("still_camera", [](const SensorConfig&, const StageContext& ctx) -> std::shared_ptr<Sensor> {
    EXPECT_EQ(ctx.world, nullptr);  // a real cell has no simulated world
    return std::make_shared<StillCamera>(ctx.twin->positions(ctx.model_features));
  });
  robot_registry().add("recording_arm", [](const RobotsConfig&, const StageContext& ctx) -> std::shared_ptr<Robot> {
    return std::make_shared<RecordingArm>(ctx.tool_points);
  });
}

CellConfig real_cell() {
  CellConfig c = test::small_cell_config();
  c.run.real_cell = true;
  c.sensor.type = "still_camera";
  c.robots.type = "recording_arm";
  c.run.duration = 0.3;  // 10 periods of 30 ms
  return c;
}

struct PacedRun {
  Cell cell;
  test::MemoryLog log;
  RunSummary summary;
  FakeTime time;
  PacedRun(const CellConfig& c, double cost) {
    register_fakes();
    cell = build_cell(c);
    time.cost = cost;
    g_time = &time;
    summary = run_loop(
        cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log, c.scenario, nullptr,
        [this] { return time.now; }, {}, [this](double s) { time.sleeps.push_back(s), time.now += s; });
    g_time = nullptr;
  }
};

TEST(RealCell, BuildsNoSimulatedWorldAndTargetsTheModelsRestShape) {
  register_fakes();
  const CellConfig c = real_cell();
  const Cell cell = build_cell(c);
  EXPECT_EQ(cell.world, nullptr);
  EXPECT_TRUE(cell.target.isApprox(cell.stages.twin->positions(cell.model_features) + c.target.values));
  // What simulates is refused, naming the key and why.
  CellConfig d = real_cell();
  d.sensor.type = "markers";
  expect_throw_with<std::invalid_argument>([&] { build_cell(d); }, {"sensor.type markers", "run.real_cell"});
  d = real_cell();
  d.robots.type = "kinematic";
  expect_throw_with<std::invalid_argument>([&] { build_cell(d); }, {"robots.type kinematic", "run.real_cell"});
  d = real_cell();
  d.target.mode = "teach";
  expect_throw_with<std::invalid_argument>([&] { build_cell(d); }, {"target.mode teach", "run.real_cell"});
  d = real_cell();
  d.identify.enabled = true;
  expect_throw_with<std::invalid_argument>([&] { build_cell(d); }, {"identify.enabled", "run.real_cell"});
}

TEST(RealCell, EachPeriodWaitsForItsSlotOnTheWallClock) {
  // A period's work takes 10 ms of the 30 ms period: the loop sleeps the other 20 ms.
  PacedRun run(real_cell(), 0.010);
  ASSERT_EQ(run.log.records.size(), 10u) << run.summary.end_reason;
  ASSERT_EQ(run.time.sleeps.size(), 10u);
  for (double s : run.time.sleeps) EXPECT_NEAR(s, 0.020, 1e-9);
  EXPECT_NEAR(run.time.now - 100.0, 0.3, 1e-9);  // the run took its duration on the wall clock
  EXPECT_EQ(run.summary.overruns, 0);
  EXPECT_NEAR(run.summary.realtime_factor, 1.0, 1e-9);
  const auto* arm = dynamic_cast<const RecordingArm*>(run.cell.stages.robot.get());
  ASSERT_NE(arm, nullptr);
  EXPECT_GE(arm->sent.size(), 10u);  // every period's command reached the arm
  for (const PeriodRecord& r : run.log.records) {
    EXPECT_TRUE(r.measured);
    EXPECT_EQ(r.truth.size(), 0);  // no truth on a real cell
    EXPECT_EQ(r.safety & kSafetyOverrun, 0);
  }
}

TEST(RealCell, LatePeriodsAreOverrunsAndStopTheArms) {
  // Each acquisition takes 45 ms of a 30 ms period: every period is late (never slept), each
  // is an overrun in the log, and safety.max_overruns = 3 in a row stop the run.
  CellConfig c = real_cell();
  PacedRun counted(c, 0.045);
  ASSERT_EQ(counted.log.records.size(), 10u);
  EXPECT_TRUE(counted.time.sleeps.empty());
  EXPECT_EQ(counted.summary.overruns, 10);
  for (const PeriodRecord& r : counted.log.records) EXPECT_NE(r.safety & kSafetyOverrun, 0) << r.period;
  c.safety.max_overruns = 3;
  PacedRun stopped(c, 0.045);
  EXPECT_EQ(stopped.log.records.size(), 3u);
  EXPECT_NE(stopped.summary.end_reason.find("safety.max_overruns"), std::string::npos) << stopped.summary.end_reason;
  const auto* arm = dynamic_cast<const RecordingArm*>(stopped.cell.stages.robot.get());
  ASSERT_FALSE(arm->sent.empty());
  EXPECT_EQ(arm->sent.back().norm(), 0.0);  // the arms were stopped
  EXPECT_EQ(parse_config("run: {real_cell: true}\n").run.real_cell, true);
}

}  // namespace
}  // namespace msm
