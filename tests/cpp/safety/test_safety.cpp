// The safety layer on its own: each protection with the fault it guards against injected,
// and the loop's handling of exceptions, overruns and interruption with fake stages.
#define MSM_TEST_CELL
#include <atomic>

#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/safety/safety_filter.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

const ControlClock kClock;  // 30 ms

SafetyInput fresh(double t) {
  SafetyInput in;
  in.time = t;
  in.measured = true;
  in.stamp = t;
  return in;
}

TEST(Safety, NonFiniteCommandOrMeasurementHoldsAndIsCounted) {
  SafetyFilter f({}, kClock, 2);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 2, 0.01);
  u(0, 1) = NAN;
  const SafetyOutcome o = f.filter(&u, fresh(0));
  EXPECT_TRUE(o.held && o.non_finite);
  EXPECT_EQ(o.command.norm(), 0.0);
  SafetyInput in = fresh(0.03);
  in.measured = false;
  in.non_finite = true;
  EXPECT_TRUE(f.filter(nullptr, in).non_finite);
  EXPECT_EQ(f.counters().non_finite, 2);
}

TEST(Safety, ModelWatchdogStopsAnErrorThatGrowsBeyondTwiceItsStartAndTheFloor) {
  SafetyFilter f({}, kClock, 1);  // defaults: 2 x the first error and 10 mm
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 1, 0.01);
  const auto period = [&](int k, double error) {
    SafetyInput in = fresh(0.03 * k);
    in.error_m = error;
    return f.filter(&u, in);
  };
  EXPECT_TRUE(period(0, 0.004).stop.empty());  // the start: 4 mm
  EXPECT_TRUE(period(1, 0.009).stop.empty());  // beyond 2 x 4 mm but under the 10 mm floor
  const SafetyOutcome o = period(2, 0.0105);
  EXPECT_TRUE(o.model_watchdog && o.held);
  EXPECT_EQ(o.command.norm(), 0.0);
  EXPECT_NE(o.stop.find("model watchdog: the error grew from 4.0 mm to 10.5 mm"), std::string::npos) << o.stop;
  EXPECT_NE(o.stop.find("safety.error_growth"), std::string::npos);
  // Off: nothing stops it.
  SafetyOptions off;
  off.error_growth = 0;
  SafetyFilter g(off, kClock, 1);
  SafetyInput a = fresh(0), b = fresh(0.03);
  a.error_m = 0.004;
  b.error_m = 0.4;
  g.filter(&u, a);
  EXPECT_TRUE(g.filter(&u, b).stop.empty());
}

TEST(Safety, ModelWatchdogStopsMotionAgainstThePredictionButNotNoise) {
  SafetyOptions o;
  o.opposite_periods = 5;
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 1, 0.01);
  const Eigen::VectorXd predicted = (Eigen::VectorXd(3) << 0.001, 0, 0).finished();  // 1 mm a period along x
  std::srand(3);
  // Noise of 0.4 mm per coordinate around no motion: the window's sum is no evidence.
  SafetyFilter noisy(o, kClock, 1);
  for (int k = 0; k < 40; ++k) {
    SafetyInput in = fresh(0.03 * k);
    in.measured_motion = 4e-4 * Eigen::VectorXd::Random(3);
    in.predicted_motion = predicted;
    EXPECT_TRUE(noisy.filter(&u, in).stop.empty()) << "period " << k;
  }
  // The features going the other way at the same speed: stopped when the window is full.
  SafetyFilter f(o, kClock, 1);
  for (int k = 0; k < 5; ++k) {
    SafetyInput in = fresh(0.03 * k);
    in.measured_motion = -predicted;
    in.predicted_motion = predicted;
    const SafetyOutcome out = f.filter(&u, in);
    EXPECT_EQ(out.model_watchdog, k == 4) << "period " << k;
    if (k == 4) EXPECT_NE(out.stop.find("against the twin's predicted 5.0 mm"), std::string::npos) << out.stop;
  }
  // A lost measurement starts the window again: full again 5 periods after it.
  SafetyFilter h(o, kClock, 1);
  for (int k = 0; k <= 8; ++k) {
    SafetyInput in = fresh(0.03 * k);
    if (k != 3) {
      in.measured_motion = -predicted;
      in.predicted_motion = predicted;
    }
    EXPECT_EQ(h.filter(&u, in).model_watchdog, k == 8) << "period " << k;
  }
  expect_throw_with<std::invalid_argument>(
      [] {
        SafetyOptions bad;
        bad.error_growth = 0.5;
        SafetyFilter(bad, kClock, 1);
      },
      {"SafetyOptions: error_growth", "> 1"});
}

TEST(Safety, SaturationKeepsTheDirectionWithOneFactor) {
  SafetyOptions o;
  o.keep_direction = true;
  o.max_speed = 0.05;
  SafetyFilter f(o, kClock, 2);
  Eigen::Matrix3Xd u(3, 2);
  u << 0.1, 0.01, 0.0, 0.02, 0.0, 0.0;
  const SafetyOutcome out = f.filter(&u, fresh(0));
  EXPECT_TRUE(out.saturated);
  EXPECT_NEAR(out.command.colwise().norm().maxCoeff(), 0.05, 1e-15);
  EXPECT_REL_NEAR(Eigen::MatrixXd(out.command), Eigen::MatrixXd(u * 0.5), 1e-15);  // same direction, both tools
  o.keep_direction = false;  // per tool: the slow tool keeps its speed, the direction changes
  SafetyFilter g(o, kClock, 2);
  const SafetyOutcome per = g.filter(&u, fresh(0));
  EXPECT_EQ(per.command.col(1), u.col(1));
}

TEST(Safety, TheHardSpeedCapCannotBeRaised) {
  SafetyOptions o;
  o.max_speed = 0.3;
  expect_throw_with<std::invalid_argument>([&] { SafetyFilter(o, kClock, 1); }, {"tools.max_speed", "0.25"});
  expect_throw_with<std::invalid_argument>([] { parse_config("tools: {max_speed: 0.5}"); },
                                           {"tools.max_speed", "<= 0.25"});
}

TEST(Safety, AccelerationIsLimitedBetweenPeriods) {
  SafetyOptions o;
  o.max_acceleration = 0.5;  // 15 mm/s per 30 ms period
  SafetyFilter f(o, kClock, 1);
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0.04, 0, 0);
  double v = 0;
  for (int k = 0; k < 2; ++k) {
    const SafetyOutcome out = f.filter(&u, fresh(k * 0.03));
    EXPECT_TRUE(out.accel_limited) << k;
    EXPECT_NEAR(out.command(0, 0) - v, 0.015, 1e-12);
    v = out.command(0, 0);
  }
  const SafetyOutcome last = f.filter(&u, fresh(0.06));  // 0.03 -> 0.04: within the limit
  EXPECT_FALSE(last.accel_limited);
  EXPECT_EQ(last.command, u);
}

TEST(Safety, WatchdogHaltsAfterThreePeriodsWithoutAFreshStampAndResumesFromZero) {
  SafetyFilter f({}, kClock, 1);
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0.01, 0, 0);
  EXPECT_FALSE(f.filter(&u, fresh(0)).held);
  // A frozen camera: the same stamp again and again, the data still "valid".
  bool halted = false;
  int k = 1;
  for (; k < 6 && !halted; ++k) {
    SafetyInput in = fresh(k * 0.03);
    in.stamp = 0;
    const SafetyOutcome o = f.filter(&u, in);
    halted = o.halted;
    if (halted) EXPECT_EQ(o.command.norm(), 0.0);
  }
  EXPECT_TRUE(halted);
  EXPECT_EQ(k - 1, 3);  // halted in the third period without a fresh measurement
  const SafetyOutcome back = f.filter(&u, fresh(k * 0.03));
  EXPECT_TRUE(back.resumed);
  EXPECT_EQ(back.command.norm(), 0.0);  // no jump on resume
  EXPECT_EQ(f.filter(&u, fresh((k + 1) * 0.03)).command, u);
}

TEST(Safety, ObjectProtectionSlowsDownAboveTheSoftLimitAndStopsAtTheHard) {
  SafetyOptions o;
  o.force_soft = 1.0;
  o.force_hard = 2.0;
  SafetyFilter f(o, kClock, 1);
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0.01, 0, 0);
  SafetyInput in = fresh(0);
  in.tool_forces = Eigen::Vector3d(0, 1.5, 0);
  SafetyOutcome out = f.filter(&u, in);
  EXPECT_DOUBLE_EQ(out.slowdown, 0.5);
  EXPECT_NEAR(out.command(0, 0), 0.005, 1e-15);
  EXPECT_TRUE(out.stop.empty());
  in.tool_forces = Eigen::Vector3d(0, 2.5, 0);
  out = f.filter(&u, in);
  EXPECT_EQ(out.command.norm(), 0.0);
  EXPECT_THAT(out.stop, ::testing::HasSubstr("safety.force_hard"));
  // The twin's stretch, in the cell: a hard limit below the rest stretch stops at once.
  CellConfig c = test::small_cell_config();
  c.safety.stretch_soft = 0.5;
  c.safety.stretch_hard = 0.9;
  const RunSummary s = test::run_cell(c);
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("safety.stretch_hard"));
  EXPECT_EQ(s.periods, 1);
  expect_throw_with<std::invalid_argument>([] { parse_config("safety: {force_soft: 3, force_hard: 2}"); },
                                           {"safety.force_soft", "below"});
}

TEST(Safety, OverrunsAreCountedAndHaltAfterNInARow) {
  CellConfig c = test::small_cell_config();
  c.safety.max_overruns = 4;
  Cell cell = build_cell(c);
  double now = 0;
  // A fake wall clock: every reading advances 40 ms, so every period is computed late.
  const WallClock slow = [&] { return now += 0.04; };
  const RunSummary s =
      run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), nullptr, "", nullptr, slow);
  EXPECT_EQ(s.overruns, 4);
  EXPECT_THAT(s.end_reason, ::testing::HasSubstr("safety.max_overruns"));
  EXPECT_EQ(s.periods, 4);
}

TEST(Safety, AnIllConditionedFeatureHoldsTheToolsWhileItLasts) {
  SafetyOptions o;
  o.min_feature_condition = 0.2;
  SafetyFilter f(o, kClock, 1);
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0.01, 0, 0);
  SafetyInput in = fresh(0);
  in.feature_condition = 0.5;
  SafetyOutcome out = f.filter(&u, in);
  EXPECT_FALSE(out.held || out.ill_conditioned);
  EXPECT_EQ(out.command, u);
  in = fresh(0.03);
  in.feature_condition = 0.1;
  out = f.filter(&u, in);
  EXPECT_TRUE(out.held && out.ill_conditioned);
  EXPECT_EQ(out.command.norm(), 0.0);
  in = fresh(0.06);  // measured but not known: not trusted either
  out = f.filter(&u, in);
  EXPECT_TRUE(out.ill_conditioned);
  EXPECT_EQ(f.counters().ill_conditioned, 2);
  expect_throw_with<std::invalid_argument>([] { parse_config("safety: {min_feature_condition: 1.5}"); },
                                           {"safety.min_feature_condition"});
}

TEST(Safety, TheArmSideChecksSlowThenStop) {
  SafetyFilter f({}, kClock,
                 2);  // the defaults: joint margin 0.1 / 0.02 rad, condition 17 / 30, clearance 0.1 / 0.03 m
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 2, 0.01);
  const auto chain = [](double y) {  // a straight arm along x at height 0.5, offset y
    Eigen::Matrix3Xd c(3, 2);
    c << 0, 1, y, y, 0.5, 0.5;
    return c;
  };
  SafetyInput in = fresh(0);
  in.arms.resize(2);
  in.arms[0].chain = chain(0);
  in.arms[1].chain = chain(0.5);
  SafetyOutcome out = f.filter(&u, in);  // far from everything: unchanged
  EXPECT_EQ(out.slowdown, 1);
  EXPECT_EQ(out.command, u);
  in.arms[1].joint_margin = 0.06;  // halfway into the joint margin band
  EXPECT_NEAR(f.filter(&u, in).slowdown, 0.5, 1e-12);
  in.arms[1].joint_margin = 0.01;
  out = f.filter(&u, in);
  EXPECT_THAT(out.stop, ::testing::HasSubstr("arm 1's joint is 0.01"));
  EXPECT_THAT(out.stop, ::testing::HasSubstr("safety.joint_margin_hard"));
  EXPECT_EQ(out.command.norm(), 0.0);
  in.arms[1].joint_margin = 1;
  in.arms[0].condition = 23.5;  // halfway from 17 to 30
  EXPECT_NEAR(f.filter(&u, in).slowdown, 0.5, 1e-12);
  in.arms[0].condition = 31;
  EXPECT_THAT(f.filter(&u, in).stop, ::testing::HasSubstr("arm 0 is near a singularity"));
  in.arms[0].condition = 1;
  in.arms[1].chain = chain(0.17);  // capsules of 0.06 m: 0.05 m apart
  EXPECT_NEAR(f.filter(&u, in).slowdown, (0.05 - 0.03) / (0.10 - 0.03), 1e-12);
  in.arms[1].chain = chain(0.14);
  EXPECT_THAT(f.filter(&u, in).stop, ::testing::HasSubstr("arms 0 and 1 are 0.02"));
  in.arms.clear();
  // The workspace box, for any robots: slow within the margin of a face, stop outside.
  SafetyOptions w;
  w.workspace.resize(3, 2);
  w.workspace << -0.1, 0.2, -0.1, 0.2, 0.0, 0.3;
  SafetyFilter g(w, kClock, 2);
  in.tool_points = Eigen::Matrix3Xd::Constant(3, 2, 0.05);
  EXPECT_EQ(g.filter(&u, in).slowdown, 1);
  in.tool_points(0, 1) = 0.19;  // 1 cm from the face, margin 2 cm
  EXPECT_NEAR(g.filter(&u, in).slowdown, 0.5, 1e-9);
  in.tool_points(0, 1) = 0.23;
  EXPECT_THAT(g.filter(&u, in).stop, ::testing::HasSubstr("tool 1 left the workspace box by 0.03"));
  expect_throw_with<std::invalid_argument>([] { parse_config("safety: {condition_soft: 40, condition_hard: 30}"); },
                                           {"safety.condition_soft", "below"});
  expect_throw_with<std::invalid_argument>([] { parse_config("safety: {joint_margin_soft: 0.01}"); },
                                           {"safety.joint_margin_soft", "above"});
  expect_throw_with<std::invalid_argument>([] { parse_config("safety: {workspace: [[0, 0, 0], [0, 1, 1]]}"); },
                                           {"safety.workspace", "min < max"});
  EXPECT_EQ(parse_config("safety: {workspace: [[0, 0, 0], [1, 1, 1]]}").safety.workspace.cols(), 2);
}

TEST(Safety, AnArmIsSlowedOnlyWhenItsToolMovesTowardTheLimit) {
  // With a known direction, a command along it is slowed; one away from it passes whole, so an
  // arm brought to a standstill in the band can always back out (MoveIt Servo's rule).
  SafetyFilter f({}, kClock, 2);
  SafetyInput in = fresh(0);
  in.arms.resize(2);
  in.arms[1].joint_margin = 0.06;  // halfway into the band
  in.arms[1].toward_joint_limit = Eigen::Vector3d::UnitX();
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 2);
  u(0, 1) = 0.01;  // tool 1 toward its arm's limit
  EXPECT_NEAR(f.filter(&u, in).slowdown, 0.5, 1e-12);
  u(0, 1) = -0.01;  // away from it
  SafetyOutcome out = f.filter(&u, in);
  EXPECT_EQ(out.slowdown, 1);
  EXPECT_EQ(out.command, u);
  u.col(1) = Eigen::Vector3d(0, 0.01, 0);  // across it: no component toward the limit
  EXPECT_EQ(f.filter(&u, in).slowdown, 1);
  u(0, 0) = 0.01;  // the other tool's motion is not its arm's
  EXPECT_EQ(f.filter(&u, in).slowdown, 1);
  in.arms[1].joint_margin = 1;
  in.arms[0].condition = 23.5;
  in.arms[0].toward_singularity = Eigen::Vector3d::UnitZ();
  u.setZero();
  u(2, 0) = 0.01;
  EXPECT_NEAR(f.filter(&u, in).slowdown, 0.5, 1e-12);
  u(2, 0) = -0.01;
  EXPECT_EQ(f.filter(&u, in).slowdown, 1);
}

TEST(Safety, PolylineDistanceOfKnownSegments) {
  Eigen::Matrix3Xd a(3, 2), b(3, 2);
  a << 0, 1, 0, 0, 0, 0;           // along x
  b << 0.5, 0.5, -1, 1, 0.3, 0.3;  // along y, crossing above at 0.3
  EXPECT_NEAR(polyline_distance(a, b), 0.3, 1e-15);
  b.row(0).setConstant(2);  // beyond a's end: to the end point (1, 0, 0)
  EXPECT_NEAR(polyline_distance(a, b), std::hypot(1.0, 0.3), 1e-15);
  Eigen::Matrix3Xd c(3, 3);
  c << 3, 0.5, 0.5, 0, 1, 0.2, 0, 0, 0;  // its last segment comes down toward a, to 0.2 of it
  EXPECT_NEAR(polyline_distance(a, c), 0.2, 1e-15);
}

/// A feature whose condition falls below the limit for periods [from, to) (counted by the
/// loop's track() calls): a fake of an ill-conditioned descriptor around the cell's feature.
struct FadingFeature : Feature {
  std::shared_ptr<Feature> inner;
  int from, to;
  mutable int k = -1;
  FadingFeature(std::shared_ptr<Feature> f, int a, int b) : inner(std::move(f)), from(a), to(b) {}
  std::string name() const override { return "fading"; }
  int dimension() const override { return inner->dimension(); }
  int coords() const override { return inner->coords(); }
  const std::vector<int>& nodes() const override { return inner->nodes(); }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override { return inner->value(x); }
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override { return inner->jacobian(x); }
  Eigen::VectorXd measure(const Percept& p) const override { return inner->measure(p); }
  void track(const Eigen::Ref<const Eigen::Matrix3Xd>&) override { ++k; }
  double condition(const Eigen::Ref<const Eigen::Matrix3Xd>&) const override {
    return k >= from && k < to ? 0.05 : 1.0;
  }
};

TEST(Safety, TheLoopHoldsTheToolsOnAnIllConditionedFeatureAndResumes) {
  CellConfig c = test::small_cell_config();
  c.safety.min_feature_condition = 0.1;
  c.run.duration = 0.6;
  Cell cell = build_cell(c);
  cell.stages.feature = std::make_shared<FadingFeature>(cell.stages.feature, 5, 9);
  test::MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
  ASSERT_EQ(log.records.size(), 20u);
  for (const PeriodRecord& r : log.records) {
    const bool ill = r.period >= 5 && r.period < 9;
    EXPECT_EQ(r.command.norm() == 0.0, ill) << "period " << r.period;
    EXPECT_EQ((r.safety & kSafetyHeld) != 0, ill) << "period " << r.period;
  }
  EXPECT_EQ(s.ill_conditioned_periods, 4);
  EXPECT_EQ(s.held_periods, 4);
  EXPECT_DOUBLE_EQ(s.min_feature_condition, 0.05);
}

/// A robot that records what it was sent (a fake of the robots' stage).
struct RecordingRobot : Robot {
  int M;
  std::vector<Eigen::Matrix3Xd> sent;
  explicit RecordingRobot(int m) : M(m) {}
  int num_tools() const override { return M; }
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>& u, double) override { sent.emplace_back(u); }
  Eigen::Matrix3Xd tool_poses() const override { return Eigen::Matrix3Xd::Zero(3, M); }
};

/// A controller that throws at a given period.
struct ThrowingController : Controller {
  std::shared_ptr<Controller> inner;
  int at, k = 0;
  ThrowingController(std::shared_ptr<Controller> c, int a) : inner(std::move(c)), at(a) {}
  std::string name() const override { return "throwing"; }
  int num_tools() const override { return inner->num_tools(); }
  int dimension() const override { return inner->dimension(); }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& ss,
                          const ModelTwin& twin, double t) override {
    if (k++ == at) throw std::runtime_error("camera driver lost");
    return inner->update(s, ss, twin, t);
  }
};

TEST(Safety, AnExceptionAnywhereStopsTheToolsAndKeepsEveryFinishedPeriod) {
  CellConfig c = test::small_cell_config();
  Cell cell = build_cell(c);
  auto robot = std::make_shared<RecordingRobot>(3);
  cell.stages.robot = robot;
  cell.stages.controller = std::make_shared<ThrowingController>(cell.stages.controller, 7);
  test::MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
  EXPECT_EQ(s.end_reason, "error: camera driver lost");
  EXPECT_EQ(log.records.size(), 7u);                // periods 0..6, finished
  EXPECT_EQ(log.summary.end_reason, s.end_reason);  // the logger got the summary
  ASSERT_EQ(robot->sent.size(), 8u);                // 7 commands, then the stop
  EXPECT_EQ(robot->sent.back().norm(), 0.0);
}

TEST(Safety, TheRobotIsStoppedOnceWhenARunEndsByItself) {
  // Velocity-controlled arms keep their last twist: a run that converges or reaches its time
  // limit must leave them at rest.
  CellConfig c = test::small_cell_config();
  c.run.duration = 0.3;  // 10 periods, the time limit
  Cell cell = build_cell(c);
  auto robot = std::make_shared<RecordingRobot>(3);
  cell.stages.robot = robot;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get());
  EXPECT_EQ(s.end_reason, "time_limit");
  ASSERT_EQ(robot->sent.size(), 11u);  // 10 periods, then one stop
  EXPECT_GT(robot->sent[9].norm(), 0.0);
  EXPECT_EQ(robot->sent.back().norm(), 0.0);
}

TEST(Safety, AnInterruptStopsTheToolsWithinOnePeriod) {
  CellConfig c = test::small_cell_config();
  Cell cell = build_cell(c);
  auto robot = std::make_shared<RecordingRobot>(3);
  cell.stages.robot = robot;
  std::atomic<bool> stop{true};
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), nullptr, "", &stop);
  EXPECT_EQ(s.end_reason, "interrupted");
  EXPECT_EQ(s.periods, 0);
  ASSERT_EQ(robot->sent.size(), 1u);
  EXPECT_EQ(robot->sent.back().norm(), 0.0);
}

}  // namespace
}  // namespace msm
