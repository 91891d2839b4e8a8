// The simulated ViSP arms behind the Robot interface: the tip's Jacobian against finite
// differences, the first placement (solved or given, refused when out of reach), one period's
// command against the tip's real motion, the joint speed and position limits, a base_file
// that is not a rigid transform, and a closed loop through the arms.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>

#define MSM_TEST_CELL
#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/loop.hpp"
#include "msm/cell/registries.hpp"
#include "msm/controller/controller.hpp"
#include "msm/core/stop.hpp"
#include "msm/safety/safety_filter.hpp"
#include "msm/sim/world.hpp"
#include "msm/visp/arms.hpp"
#include "msm/visp/calibration.hpp"
#include "msm/visp/driver.hpp"
#include "msm/visp/servo.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// The small block held by a Viper 850 on its left and a Viper 650 on its right (the
/// thesis's cell, 4.2.1), two feature points.
CellConfig arms_config() {
  CellConfig c = test::two_tool_cell_config();
  ArmConfig left, right;
  left.model = "viper850";
  left.position = Eigen::Vector3d(-0.65, 0.03, 0);
  right.model = "viper650";
  right.position = Eigen::Vector3d(0.75, 0.095, 0);
  right.rotation = Eigen::Vector3d(0, 0, 3.14159265358979323846);  // facing the block
  c.robots.arms = {left, right};
  return c;
}

std::shared_ptr<ViperArms> make_arms(const CellConfig& c, const Cell& cell) {
  return std::make_shared<ViperArms>(std::make_shared<KinematicTools>(cell.world), c.robots.arms, c.tools.points,
                                     cell.clock.period(), c.robots.max_joint_speed);
}

TEST(ViperArms, TheTipJacobianMatchesFiniteDifferencesOfTheKinematics) {
  const CellConfig c = arms_config();
  const Cell cell = build_cell(c);
  const auto arms = make_arms(c, cell);
  for (int i = 0; i < 2; ++i) {
    Eigen::VectorXd q = arms->joints(i);
    q += Eigen::VectorXd::LinSpaced(6, -0.1, 0.15);  // away from the first pose
    const auto f = [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(arms->tip(i, x)); };
    test::expect_jacobian_matches(Eigen::MatrixXd(arms->tip_jacobian(i, q)), test::finite_difference_jacobian(f, q),
                                  1e-6, "arm " + std::to_string(i));
  }
}

TEST(ViperArms, TheTipsStartOnTheToolsPointsOrTheArmIsRefused) {
  CellConfig c = arms_config();
  const Cell cell = build_cell(c);
  const auto arms = make_arms(c, cell);
  EXPECT_LT((arms->tool_poses() - c.tools.points).norm(), 1e-6);
  // The solved joints given back: the same place.
  CellConfig given = c;
  given.robots.arms[0].joints = arms->joints(0);
  EXPECT_LT((make_arms(given, cell)->tool_poses() - c.tools.points).norm(), 1e-6);
  given.robots.arms[0].joints[1] += 0.1;
  expect_throw_with<std::invalid_argument>([&] { make_arms(given, cell); },
                                           {"robots.arms[0].joints", "mm from tool 0"});
  given.robots.arms[0].joints[1] = 5;
  expect_throw_with<std::invalid_argument>([&] { make_arms(given, cell); }, {"robots.arms[0].joints[1]", "limits"});
  CellConfig far = c;
  far.robots.arms[1].position = Eigen::Vector3d(3, 0.095, 0);
  expect_throw_with<std::invalid_argument>(
      [&] { make_arms(far, cell); },
      {"robots.arms[1]", "Viper 650", "cannot reach", "degrees from the vertical", "mm short"});
}

TEST(ViperArms, ACommandBecomesTheTipsRealMotionWithinTheJointLimits) {
  CellConfig c = arms_config();
  const Cell cell = build_cell(c);
  const auto arms = make_arms(c, cell);
  Eigen::Matrix3Xd u(3, 2);
  u << 0.01, -0.005, 0.004, 0.008, -0.006, 0.01;
  arms->send(u, 0);
  EXPECT_LT((cell.world->commanded() - u).norm(),
            5e-3 * u.norm());  // the tips move as asked (to the path's curvature over a period)
  EXPECT_EQ(arms->arm_events().speed_limited, 0);
  // Faster than the joints allow: scaled, its direction kept.
  arms->send(100 * u, 0.03);
  EXPECT_EQ(arms->arm_events().speed_limited, 1);
  const Eigen::Matrix3Xd real = cell.world->commanded();
  EXPECT_LT(real.norm(), 100 * u.norm());
  for (int i = 0; i < 2; ++i) EXPECT_GT(real.col(i).normalized().dot(u.col(i).normalized()), 0.99) << "tool " << i;
  // Driven down and back toward its base: a joint stops at its limit, the tip goes only
  // where the arm takes it.
  Eigen::Matrix3Xd up = Eigen::Matrix3Xd::Zero(3, 2);
  up(0, 0) = -0.15;
  up(2, 0) = -0.1;
  int periods = 0;
  for (; periods < 1000 && arms->arm_events().joint_limited == 0; ++periods) arms->send(up, 0.06 + 0.03 * periods);
  EXPECT_GT(arms->arm_events().joint_limited, 0) << "no joint limit reached in 1000 periods";
  for (int j = 0; j < 6; ++j) EXPECT_TRUE(std::isfinite(arms->joints(0)[j]));
  EXPECT_LT(cell.world->commanded().col(0).norm(), up.col(0).norm());  // the limit costs speed, never adds it
  arms->send(up, 40.0);                                                // further into the limit: the arm cannot go on
  EXPECT_LT(cell.world->commanded().col(0).norm(), 1e-9);
}

TEST(ViperArms, ABaseFileMustBeARigidTransform) {
  CellConfig c = arms_config();
  const Cell cell = build_cell(c);
  const std::string path = test::fresh_temp_dir("arms") + "_cMf.txt";
  {
    std::ofstream f(path);
    f << "# cMf\n2 0 0 -0.65\n0 1 0 0.03\n0 0 1 0\n0 0 0 1\n";
  }
  c.robots.arms[0].base_file = path;
  expect_throw_with<std::invalid_argument>([&] { make_arms(c, cell); },
                                           {"robots.arms[0].base_file", "_cMf.txt", "orthonormal"});
  {
    std::ofstream f(path);
    f << "# cMf\n1 0 0 -0.65\n0 1 0 0.03\n0 0 1 0\n0 0 0 1\n";
  }
  EXPECT_LT((make_arms(c, cell)->tool_poses() - c.tools.points).norm(),
            1e-6);  // the same base as position: [-0.65, 0.03, 0]
}

TEST(ViperArms, TheLoopThroughTheArmsConvergesAsWithKinematicTools) {
  register_visp_stages();
  CellConfig c = arms_config();
  const RunSummary kinematic = test::run_cell(c);
  c.robots.type = "viper";
  test::MemoryLog log;
  const RunSummary arms = test::run_cell(c, &log);
  EXPECT_TRUE(kinematic.converged) << kinematic.end_reason;
  EXPECT_TRUE(arms.converged) << arms.end_reason;
  EXPECT_NEAR(arms.time_to_converge_s, kinematic.time_to_converge_s, 0.1);
  EXPECT_TRUE(kinematic.robot_events.empty());
  EXPECT_EQ(arms.robot_events.at("joint_limited"), 0);  // 4 mm up: far from the limits
  EXPECT_EQ(arms.robot_events.count("joint_speed_limited"), 1u);
  // From YAML: the arms section, its round trip and its count check.
  const CellConfig parsed = parse_config(to_yaml(c));
  ASSERT_EQ(parsed.robots.arms.size(), 2u);
  EXPECT_EQ(parsed.robots.arms[1].model, "viper650");
  EXPECT_EQ(to_yaml(parsed), to_yaml(c));
  expect_throw_with<std::invalid_argument>([] { parse_config("robots: {type: viper, arms: [{model: viper850}]}"); },
                                           {"robots.arms", "one arm per tool (3)"});
  expect_throw_with<std::invalid_argument>([] { parse_config("robots: {arms: [{model: ur5}, {}, {}]}"); },
                                           {"robots.arms[0].model", "viper850"});
}

/// A driver standing for a real arm: joint velocities integrated over one control period when
/// they are sent (the motion the arm makes until the next period), its stops counted.
struct FakeDriver : ArmDriver {
  Eigen::VectorXd q;
  double period;
  int commands = 0, stops = 0;
  std::vector<int>* stop_order;  // every driver's index, in the order they were stopped
  int index;
  FakeDriver(Eigen::VectorXd q0, double T, std::vector<int>* order, int i)
      : q(std::move(q0)), period(T), stop_order(order), index(i) {}
  Eigen::VectorXd joints() const override { return q; }
  void joint_velocity(const Eigen::VectorXd& qdot) override {
    q += period * qdot;
    ++commands;
  }
  void stop() override {
    ++stops;
    stop_order->push_back(index);
  }
};

TEST(ViperArms, BehindDriversTheArmsAreCommandedInJointVelocityAndStopTogether) {
  register_visp_stages();
  CellConfig c = arms_config();
  Cell cell = build_cell(c);
  const auto simulated = make_arms(c, cell);  // where the arms' tips are on the tool points
  std::vector<FakeDriver*> fakes;
  std::vector<int> stopped;
  const ArmDriverFactory open = [&](const ArmConfig& a, const std::string& key) -> std::unique_ptr<ArmDriver> {
    const int i = key == "robots.arms[0]" ? 0 : 1;
    EXPECT_EQ(a.model, c.robots.arms[static_cast<size_t>(i)].model);
    auto d = std::make_unique<FakeDriver>(simulated->joints(i), cell.clock.period(), &stopped, i);
    fakes.push_back(d.get());
    return d;
  };
  {
    auto arms = std::make_shared<ViperArms>(std::make_shared<KinematicTools>(cell.world), c.robots.arms, c.tools.points,
                                            cell.clock.period(), c.robots.max_joint_speed, open);
    ASSERT_TRUE(arms->hardware());
    ASSERT_EQ(fakes.size(), 2u);
    EXPECT_LT((arms->tool_poses() - c.tools.points).norm(), 1e-6);  // the tips, from the measured joints
    cell.stages.robot = arms;
    test::MemoryLog log;
    const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
    EXPECT_TRUE(s.converged) << s.end_reason;  // the object followed the arms' joint motion
    EXPECT_EQ(fakes[0]->commands, s.periods);
    EXPECT_EQ(fakes[1]->commands, s.periods);
    EXPECT_GT((fakes[0]->q - simulated->joints(0)).norm(), 1e-3);  // the joints moved
    // The tips the loop logged are the measured arms' (forward kinematics of the driver's joints).
    EXPECT_LT((log.records.back().tools.col(0) - simulated->tip(0, fakes[0]->q)).norm(), 0.002);
    // The end of the run stopped both arms, once, together (not a zero velocity sent).
    EXPECT_EQ(stopped, (std::vector<int>{0, 1}));
    // A tip away from its tool's point is refused before anything moves.
    CellConfig off = c;
    off.tools.points(2, 1) += 0.01;
    expect_throw_with<std::invalid_argument>(
        [&] {
          ViperArms(nullptr, off.robots.arms, off.tools.points, cell.clock.period(), c.robots.max_joint_speed, open);
        },
        {"robots.arms[1]", "10", "mm from tool 1's point", "grasp the object there first"});
    stopped.clear();
    cell.stages.robot.reset();
  }  // destruction: both arms stopped again, at once
  EXPECT_EQ(stopped, (std::vector<int>{0, 1}));
}

TEST(ViperArms, TheRealArmsCompileAwayAndARunAskingForThemIsRefusedNamingTheDriver) {
  register_visp_stages();
  CellConfig c = arms_config();
  c.robots.type = "viper_hw";
  EXPECT_EQ(robot_registry().has("viper_hw"), true);
  if (viper_drivers() == "none") {  // Debian's ViSP: no driver in the build
    expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                             {"robots.arms[0]", "no driver for the viper850", "VISP_HAVE_VIPER850",
                                              "drivers in this build: none", "robots.type viper simulates"});
  } else {  // a ViSP with the Irisa drivers: they are named (nothing here talks to an arm)
    EXPECT_THAT(viper_drivers(), ::testing::AnyOf(::testing::HasSubstr("viper850"), ::testing::HasSubstr("viper650")));
  }
}

/// A controller that asks tool 0 to rise at 5 cm/s, whatever the feature (a fault injection:
/// a command that drives its arm toward the end of its reach).
struct RisingController : Controller {
  int M;
  double speed = 0.05;  ///< m/s, up (negative: down)
  explicit RisingController(int m, double v = 0.05) : M(m), speed(v) {}
  std::string name() const override { return "rising"; }
  int num_tools() const override { return M; }
  int dimension() const override { return 6; }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>&, const Eigen::Ref<const Eigen::VectorXd>&,
                          const ModelTwin&, double) override {
    Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, M);
    u(2, 0) = speed;
    return u;
  }
};

TEST(ViperArms, TheArmSideSafetyStopsAnArmBeforeItsLimitOrASingularity) {
  register_visp_stages();
  CellConfig c = arms_config();
  c.robots.type = "viper";
  c.run.duration = 20;
  c.safety.error_growth = 0;  // the rising tools leave the target on purpose: the arm-side checks are tested
  c.safety.opposite_periods = 0;
  Cell cell = build_cell(c);
  cell.stages.controller = std::make_shared<RisingController>(2);
  const std::vector<ArmStatus> start = cell.stages.robot->arm_status();
  ASSERT_EQ(start.size(), 2u);
  EXPECT_GT(start[0].joint_margin, 0.1);
  EXPECT_LT(start[0].condition, 17);
  ASSERT_EQ(start[0].chain.cols(), 5);  // base, shoulder, elbow, wrist, flange
  EXPECT_NEAR((start[0].chain.col(4) - c.tools.points.col(0)).norm(), c.robots.arms[0].stick,
              1e-6);                                                                  // the chain ends at the flange
  EXPECT_NEAR((start[0].chain.col(0) - c.robots.arms[0].position).norm(), 0, 1e-12);  // ... and starts at the base
  EXPECT_GT(polyline_distance(start[0].chain, start[1].chain), 0.25);                 // the sticks lean apart
  test::MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log);
  // The protection slows the tool to a standstill inside the band (linearly to zero at the
  // hard limit, which is then not crossed): no joint reached its limit, the last commands
  // are a fraction of the 5 cm/s asked.
  EXPECT_EQ(s.robot_events.at("joint_limited"), 0) << s.end_reason;
  ASSERT_GT(log.records.size(), 3u);
  EXPECT_LT(log.records.back().slowdown, 0.2) << s.end_reason;
  EXPECT_LT(log.records.back().command.col(0).norm(), 0.01);
  const std::vector<ArmStatus> end = cell.stages.robot->arm_status();
  // The links are rigid: the arm has moved (its wrist by centimetres), its segments' lengths
  // have not (the elbow, computed beside ViSP's wrist, follows the same kinematics).
  EXPECT_GT((end[0].chain.col(3) - start[0].chain.col(3)).norm(), 0.02);
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR((end[0].chain.col(k + 1) - end[0].chain.col(k)).norm(),
                (start[0].chain.col(k + 1) - start[0].chain.col(k)).norm(), 1e-9)
        << "segment " << k;
  EXPECT_TRUE(end[0].joint_margin < 0.1 || end[0].condition > 17);   // inside a band
  EXPECT_TRUE(end[0].joint_margin > 0.02 && end[0].condition < 30);  // not past its hard limit
  // The arm backs out of the band at once: a command away from the limit is not slowed.
  cell.stages.controller = std::make_shared<RisingController>(2, -0.05);
  RunOptions back = c.run;
  back.duration = 0.3;
  test::MemoryLog down;
  run_loop(cell.stages, cell.target, cell.clock, back, cell.world.get(), &down);
  ASSERT_FALSE(down.records.empty());
  EXPECT_EQ(down.records.front().slowdown, 1);
  EXPECT_NEAR(down.records.front().command.col(0).norm(), 0.05, 1e-12);
  // The directions the arm reports are the right ones: a tip step along them shrinks the
  // margin and grows the condition number, a step back undoes it.
  const auto arms = std::dynamic_pointer_cast<ViperArms>(cell.stages.robot);
  ASSERT_TRUE(arms);
  const auto step = [&](const Eigen::Vector3d& v) {
    Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 2);
    u.col(0) = v;
    arms->send(u, 0);
    return arms->arm_status()[0];
  };
  const ArmStatus here = arms->arm_status()[0];
  ASSERT_FALSE(here.toward_joint_limit.isZero());
  ASSERT_FALSE(here.toward_singularity.isZero());
  const ArmStatus nearer = step(0.01 * here.toward_joint_limit);
  EXPECT_LT(nearer.joint_margin, here.joint_margin);
  const ArmStatus back_out = step(-0.02 * here.toward_joint_limit);
  EXPECT_GT(back_out.joint_margin, here.joint_margin);
  const ArmStatus at = step(0.01 * here.toward_joint_limit);  // where it was
  const ArmStatus worse = step(0.01 * at.toward_singularity);
  EXPECT_GT(worse.condition, at.condition);
  // A hard limit crossed (here: set below the arm's present margin) stops the run.
  SafetyOptions strict = c.safety;
  strict.joint_margin_soft = 10;
  strict.joint_margin_hard = 5;
  cell.stages.safety = std::make_shared<SafetyFilter>(strict, cell.clock, 2);
  const RunSummary stopped = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get());
  EXPECT_THAT(stopped.end_reason, ::testing::HasSubstr("safety: arm 0's joint"));
  EXPECT_EQ(stopped.periods, 1);
}

TEST(ViperArms, AnArmThatCannotReachItsToolIsRefusedBeforeAnythingIsBuilt) {
  register_visp_stages();
  CellConfig c = arms_config();
  c.robots.type = "viper";
  c.robots.arms[1].position = Eigen::Vector3d(3.0, 0.095, 0);  // 3 m away: out of the Viper 650's reach
  c.plant.nodes = 5000000;  // meshing this would take minutes: the arm is refused first
  test::expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                                 {"robots.arms[1]", "cannot reach tool 1", "mm short"});
}

TEST(ViperArms, ArmsThatStartWithinTheHardClearanceAreBadInputNotARunFault) {
  register_visp_stages();
  CellConfig c = arms_config();
  c.robots.type = "viper";
  c.safety.clearance_soft = 3.0;  // the two arms, 1.4 m apart at their bases, start within it
  c.safety.clearance_hard = 2.0;
  test::expect_throw_with<std::invalid_argument>(
      [&] { build_cell(c); }, {"robots.arms[0] and robots.arms[1] start", "safety.clearance_hard = 2", "first period"});
  c.safety.clearance_soft = 0.1;
  c.safety.clearance_hard = 0.05;
  EXPECT_NO_THROW(build_cell(c));
}

/// Angle of the rotation between two transforms, rad, and the distance between their origins, m.
std::pair<double, double> transform_error(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return {Eigen::AngleAxisd(Eigen::Matrix3d(a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>())).angle(),
          (a.topRightCorner<3, 1>() - b.topRightCorner<3, 1>()).norm()};
}

TEST(EyeToHand, RecoversTheArmsBaseFromASimulatedSession) {
  const CellConfig c = arms_config();
  const Cell cell = build_cell(c);
  const auto arms = make_arms(c, cell);
  Eigen::Matrix4d eMo = Eigen::Matrix4d::Identity();
  eMo.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  eMo.topRightCorner<3, 1>() << 0.05, -0.02, 0.1;
  for (int i = 0; i < 2; ++i) {
    std::vector<Eigen::Matrix4d> fMe, cMo;
    arms->calibration_session(i, eMo, 12, 0, 0, 3, fMe, cMo);  // exact data: exact answer
    const EyeToHandResult exact = calibrate_eye_to_hand(fMe, cMo);
    EXPECT_LT(transform_error(exact.cMf, arms->base(i)).first, 1e-6) << "arm " << i;
    EXPECT_LT(transform_error(exact.cMf, arms->base(i)).second, 1e-6) << "arm " << i;
    EXPECT_LT(transform_error(exact.eMo, eMo).second, 1e-6);
    EXPECT_LT(exact.rms_position, 1e-6);
    // 0.5 mm and 0.1 degree of noise on the camera's marker poses, 20 poses: the base within
    // 3 mm and 0.5 degree, the residuals at the noise's level.
    arms->calibration_session(i, eMo, 20, 5e-4, 2e-3, 4, fMe, cMo);
    const EyeToHandResult noisy = calibrate_eye_to_hand(fMe, cMo);
    const auto [angle, offset] = transform_error(noisy.cMf, arms->base(i));
    EXPECT_LT(angle, 0.5 * 3.14159265358979 / 180) << "arm " << i;
    EXPECT_LT(offset, 3e-3) << "arm " << i;
    EXPECT_GT(noisy.rms_position, 2e-4);
    EXPECT_LT(noisy.rms_position, 3e-3);
    ASSERT_EQ(noisy.position_residuals.size(), 20u);
    EXPECT_TRUE(noisy.outliers.empty()) << "noise is no outlier";
    // Two poses measured wrong (a planar target's pose flipped, as a 4-dot image can give):
    // they are left out, said, and the base is as good as without them.
    std::vector<Eigen::Matrix4d> wrong = cMo;
    for (size_t k : {3u, 11u}) {
      wrong[k].topLeftCorner<3, 3>() =
          wrong[k].topLeftCorner<3, 3>() * Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX());
      wrong[k].topRightCorner<3, 1>() += Eigen::Vector3d(0.02, 0, -0.03);
    }
    const EyeToHandResult robust = calibrate_eye_to_hand(fMe, wrong);
    EXPECT_EQ(robust.outliers, (std::vector<int>{3, 11})) << "arm " << i;
    EXPECT_LT(transform_error(robust.cMf, arms->base(i)).second, 3e-3) << "arm " << i;
    ASSERT_EQ(robust.position_residuals.size(), 20u);
    EXPECT_GT(robust.position_residuals[3], 0.01) << "an outlier's residual is its error";
    EXPECT_LT(robust.rms_position, 3e-3) << "the rms is over the pairs kept";
  }
}

namespace {

/// A camera 0.65 m from the target, and the target tilted and turned before it.
PinholeCamera oblique_camera() { return camera_looking_at({0.25, -0.35, 0.55}, {0.0, 0.0, 0.05}); }
Eigen::Matrix4d oblique_target() {
  Eigen::Matrix4d wMo = Eigen::Matrix4d::Identity();
  wMo.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix() *
                              Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  wMo.topRightCorner<3, 1>() << 0.02, -0.01, 0.06;
  return wMo;
}

/// The target rendered at oblique_target() before oblique_camera() and measured in that image:
/// the pose within 1 mm and 0.5 degree of it, the reprojection under half a pixel. The image.
ColourImage expect_measured_where_rendered(const CalibrationTarget& target, const char* name) {
  const PinholeCamera cam = oblique_camera();
  const Eigen::Matrix4d wMo = oblique_target();
  double rms = -1;
  const ColourImage image = render_target(cam, wMo, target);
  const Eigen::Matrix4d camMo = measure_target_pose(image, cam, target, &rms);
  const auto [angle, offset] = transform_error(cam.pose.matrix() * camMo, wMo);
  EXPECT_LT(offset, 1e-3) << name;
  EXPECT_LT(angle, 0.5 * 3.14159265358979 / 180) << name;
  std::printf("%s: %.3f mm, %.3f deg, reprojection %.3f px\n", name, 1e3 * offset, angle * 180 / 3.14159265358979, rms);
  EXPECT_GE(rms, 0) << name;
  EXPECT_LT(rms, 0.5) << name;  // pixels
  return image;
}

/// The target turned over: its plain back toward the camera.
Eigen::Matrix4d turned_back(const Eigen::Matrix4d& wMo) {
  Eigen::Matrix4d back = wMo;
  back.topLeftCorner<3, 3>() =
      wMo.topLeftCorner<3, 3>() * Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX());
  return back;
}

}  // namespace

// The four-dot target measured in its own image: the pose within 1 mm and 0.5 degree of
// the one it was rendered at, from an oblique view; seen from behind (a plain plate) or with
// a dot out of view it is refused, saying what the image showed.
TEST(EyeToHand, TheTargetsPoseIsMeasuredInItsImage) {
  const DotTarget target;
  const PinholeCamera cam = oblique_camera();
  const Eigen::Matrix4d wMo = oblique_target();
  expect_measured_where_rendered(target, "dots");
  expect_throw_with<std::runtime_error>(
      [&] { measure_target_pose(render_target(cam, turned_back(wMo), target), cam, target); },
      {"0 blobs", "4 expected"});
  Eigen::Matrix4d edge = wMo;  // the plate half out of the image
  edge.topRightCorner<3, 1>() = cam.pose * cam.point(-10, 240, 0.6);
  expect_throw_with<std::runtime_error>([&] { measure_target_pose(render_target(cam, edge, target), cam, target); },
                                        {"blobs", "4 expected"});
}

// The AprilTag target measured in its own image (the tag drawn from libapriltag's picture of
// it, found by ViSP's detector): the pose within 1 mm and 0.5 degree of the one it was
// rendered at, from the oblique view above; from behind, or asked for another id, it is
// refused naming the ids the image shows; bad geometry is refused naming the key.
TEST(EyeToHand, AnAprilTagsPoseIsMeasuredInItsImage) {
  ASSERT_TRUE(have_apriltag()) << "scripts/setup.sh installs libapriltag-dev; the build must find it";
  TagTarget target;
  target.id = 7;
  const PinholeCamera cam = oblique_camera();
  const Eigen::Matrix4d wMo = oblique_target();
  const ColourImage image = expect_measured_where_rendered(target, "tag");
  TagTarget other = target;
  other.id = 3;
  expect_throw_with<std::runtime_error>([&] { measure_target_pose(image, cam, other); },
                                        {"tag36h11 id 3 not in the image", "ids found: 7"});
  expect_throw_with<std::runtime_error>(
      [&] { measure_target_pose(render_target(cam, turned_back(wMo), target), cam, target); },
      {"id 7 not in the image", "ids found: none"});
  TagTarget bad = target;
  bad.side = 0.09;  // under 1.25 x 0.08: no white border
  expect_throw_with<std::invalid_argument>([&] { render_target(cam, wMo, bad); }, {"TagTarget", "white border"});
  bad = target;
  bad.id = 900;
  expect_throw_with<std::invalid_argument>([&] { render_target(cam, wMo, bad); }, {"TagTarget", "id"});
  bad = target;
  bad.size = -0.08;
  expect_throw_with<std::invalid_argument>([&] { measure_target_pose(image, cam, bad); }, {"TagTarget", "size"});
}

namespace {

/// The target 10 cm along the flange, 5 cm out, facing back up it (toward a camera above).
Eigen::Matrix4d target_on_flange() {
  Eigen::Matrix4d eMo = Eigen::Matrix4d::Identity();
  eMo.topLeftCorner<3, 3>() = Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()).toRotationMatrix();
  eMo.topRightCorner<3, 1>() << 0.05, 0.0, 0.1;
  return eMo;
}

/// What a session on the two-arm cell sees: the target on the flange, a camera 0.9 m from it.
struct SessionCell {
  CellConfig c = arms_config();
  Cell cell = build_cell(c);
  std::shared_ptr<ViperArms> arms = make_arms(c, cell);
  Eigen::Matrix4d eMo = target_on_flange();
  PinholeCamera cam = camera_looking_at({0.06, -0.45, 0.75}, {0.06, 0.06, 0.1});
  FlangePose flange(int i) const {
    return [this, i](const Eigen::VectorXd& q) { return arms->flange_pose(i, q); };
  }
  /// The camera seeing the target where the joints `q()` put arm i's flange.
  TargetCamera camera(int i, std::function<Eigen::VectorXd()> q, CalibrationTarget target = DotTarget{}) const {
    return TargetCamera(cam, std::move(target),
                        [this, i, q] { return Eigen::Matrix4d(arms->base(i) * arms->flange_pose(i, q()) * eMo); });
  }
};

/// A sensor that loses the frames of the acquisitions listed (a camera dropping frames).
struct LosingSensor : Sensor {
  Sensor& inner;
  std::vector<int> lost;
  int calls = 0;
  LosingSensor(Sensor& s, std::vector<int> l) : inner(s), lost(std::move(l)) {}
  Measurement acquire(double t) override {
    const int k = calls++;
    if (std::find(lost.begin(), lost.end(), k) != lost.end()) return {};
    return inner.acquire(t);
  }
};

/// An arm that never moves (its brakes on), its stops counted.
struct StuckDriver : ArmDriver {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  int stops = 0;
  Eigen::VectorXd joints() const override { return q; }
  void joint_velocity(const Eigen::VectorXd&) override {}
  void stop() override { ++stops; }
};

}  // namespace

// Calibration data captured, not typed: each arm driven by joint velocities through 25 poses
// about its first one (calibration_joint_poses) with the target on its effector, held still,
// seen by the simulated camera at each pose, and the pairs calibrated: the base within 5 mm
// and 0.5 degree of the config's (over 10 draws of the poses each, 0.1-3.9 mm and 0.02-0.17
// degree from this camera 0.9 m from the target; docs/robot_cell.md). The session is the one
// a real arm runs (capture_calibration behind ArmDriver and Sensor).
TEST(EyeToHand, RecoversTheArmsBaseFromASessionCapturedOnTheArm) {
  const SessionCell s0;
  const CaptureOptions options;
  for (int i = 0; i < 2; ++i) {
    KinematicArmDriver driver(s0.arms->joints(i), options.period);
    const FlangePose flange = s0.flange(i);
    TargetCamera camera = s0.camera(i, [&] { return driver.joints(); });
    const std::vector<Eigen::VectorXd> poses =
        calibration_joint_poses(s0.c.robots.arms[static_cast<size_t>(i)].model, s0.arms->joints(i), 25, 7);
    double waited = 0;
    const CalibrationCapture s =
        capture_calibration(driver, flange, poses, camera, DotTarget{}, options, [&](double dt) { waited += dt; });
    ASSERT_EQ(s.kept.size() + s.skipped.size(), 25u);
    ASSERT_GE(s.kept.size(), 15u) << "most poses show the target";
    for (const std::string& why : s.skipped) EXPECT_NE(why.find("blobs"), std::string::npos) << why;
    EXPECT_EQ(driver.stops(), 1) << "stopped once, at the end";
    EXPECT_NEAR(s.seconds, waited, 1e-9) << "the session's time is the time it waited";
    EXPECT_GT(s.seconds, 25 * options.settle);
    // Each pair's fMe is the flange at the pose reached (joints within the tolerance).
    for (size_t k = 0; k < s.kept.size(); ++k) {
      const auto [angle, offset] = transform_error(s.fMe[k], flange(poses[static_cast<size_t>(s.kept[k])]));
      EXPECT_LT(offset, 1e-4);
      EXPECT_LT(angle, 1e-3);
    }
    const EyeToHandResult r = calibrate_eye_to_hand(s.fMe, s.cMo);
    const auto [angle, offset] = transform_error(r.cMf, s0.arms->base(i));
    EXPECT_LT(offset, 5e-3) << "arm " << i;
    EXPECT_LT(angle, 0.5 * 3.14159265358979 / 180) << "arm " << i;
    EXPECT_GT(r.rms_position, 0) << "measured, not the truth";
    std::printf("arm %d: %zu of 25 poses seen in %.1f s; base within %.3f mm, %.4f deg; residuals %.3f mm rms\n", i,
                s.kept.size(), s.seconds, 1e3 * offset, angle * 180 / 3.14159265358979, 1e3 * r.rms_position);
  }
}

// The same session on an AprilTag on the effector instead of the four dots (a real cell's
// lighting and clutter make colour blobs fragile; a tag is found by its code): the base within
// 5 mm and 0.5 degree for both arms, the poses it cannot see said by the ids the image showed.
TEST(EyeToHand, RecoversTheArmsBaseFromASessionOnAnAprilTag) {
  ASSERT_TRUE(have_apriltag());
  const SessionCell s0;
  const CaptureOptions options;
  const TagTarget tag;
  for (int i = 0; i < 2; ++i) {
    KinematicArmDriver driver(s0.arms->joints(i), options.period);
    TargetCamera camera = s0.camera(
        i, [&] { return driver.joints(); }, tag);
    const std::vector<Eigen::VectorXd> poses =
        calibration_joint_poses(s0.c.robots.arms[static_cast<size_t>(i)].model, s0.arms->joints(i), 25, 7);
    const CalibrationCapture s = capture_calibration(driver, s0.flange(i), poses, camera, tag, options, [](double) {});
    ASSERT_EQ(s.kept.size() + s.skipped.size(), 25u);
    ASSERT_GE(s.kept.size(), 15u) << "most poses show the tag";
    for (const std::string& why : s.skipped) EXPECT_NE(why.find("not in the image"), std::string::npos) << why;
    EXPECT_EQ(driver.stops(), 1);
    const EyeToHandResult r = calibrate_eye_to_hand(s.fMe, s.cMo);
    const auto [angle, offset] = transform_error(r.cMf, s0.arms->base(i));
    EXPECT_LT(offset, 5e-3) << "arm " << i;
    EXPECT_LT(angle, 0.5 * 3.14159265358979 / 180) << "arm " << i;
    std::printf(
        "arm %d on a tag: %zu of 25 poses seen; base within %.3f mm, %.4f deg; residuals %.3f mm rms, %zu "
        "outliers\n",
        i, s.kept.size(), 1e3 * offset, angle * 180 / 3.14159265358979, 1e3 * r.rms_position, r.outliers.size());
  }
}

// A session's ways out: a lost frame leaves its pose out, said; an arm that does not reach a
// pose ends the session naming the pose and the joint; a stop request ends it too; bad
// options are refused naming the key. The arm is stopped on every one of them.
TEST(EyeToHand, ACaptureSessionLeavesOutWhatItCannotSeeAndStopsTheArmOnEveryWayOut) {
  const SessionCell s0;
  const FlangePose flange = s0.flange(0);
  const std::vector<Eigen::VectorXd> poses = calibration_joint_poses("viper850", s0.arms->joints(0), 3, 7);
  const auto no_wait = [](double) {};
  {
    KinematicArmDriver driver(s0.arms->joints(0), 0.01);
    TargetCamera seen = s0.camera(0, [&] { return driver.joints(); });
    LosingSensor camera(seen, {1});
    const CalibrationCapture s = capture_calibration(driver, flange, poses, camera, DotTarget{}, {}, no_wait);
    ASSERT_EQ(s.skipped.size(), 1u);
    EXPECT_EQ(s.skipped[0], "pose 1: the sensor gave no frame");
    EXPECT_EQ(s.kept, (std::vector<int>{0, 2}));
    EXPECT_EQ(driver.stops(), 1);
  }
  TargetCamera camera = s0.camera(0, [&] { return poses[0]; });
  {
    StuckDriver stuck;
    CaptureOptions o;
    o.timeout = 2;
    expect_throw_with<std::runtime_error>(
        [&] { capture_calibration(stuck, flange, poses, camera, DotTarget{}, o, no_wait); },
        {"pose 0 not reached within 2 s", "rad off"});
    EXPECT_EQ(stuck.stops, 1);
  }
  {
    KinematicArmDriver driver(s0.arms->joints(0), 0.01);
    const test::StopGuard clears;
    request_stop();
    expect_throw_with<Interrupted>(
        [&] { capture_calibration(driver, flange, poses, camera, DotTarget{}, {}, no_wait); },
        {"interrupted during calibration capture"});
    clear_stop();
    EXPECT_EQ(driver.stops(), 1);
  }
  KinematicArmDriver driver(s0.arms->joints(0), 0.01);
  CaptureOptions bad;
  bad.gain = 0;
  expect_throw_with<std::invalid_argument>(
      [&] { capture_calibration(driver, flange, poses, camera, DotTarget{}, bad, no_wait); },
      {"CaptureOptions", "gain", "> 0"});
  expect_throw_with<std::invalid_argument>([&] { calibration_joint_poses("ur5", s0.arms->joints(0), 3); },
                                           {"calibration_joint_poses: model", "ur5"});
}

// A two-camera rig's extrinsics from the target both cameras see: camera 1 in camera 0's
// frame within 1 mm and 0.2 degree of the truth; mismatched counts are refused.
TEST(EyeToHand, TwoCamerasExtrinsicsFromATargetBothSee) {
  const PinholeCamera a = camera_looking_at({0.3, -0.3, 0.6}, {0, 0, 0.05});
  const PinholeCamera b = camera_looking_at({-0.35, -0.2, 0.55}, {0, 0, 0.05});
  int k = 0;  // the target moved by hand: a new place at every frame, held still at every other one
  const auto placed = [&] {
    const double j = k++ / 2;
    Eigen::Matrix4d wMo = Eigen::Matrix4d::Identity();
    wMo.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(0.3 * std::sin(j), Eigen::Vector3d(std::cos(j), std::sin(j), 0)).toRotationMatrix() *
        Eigen::AngleAxisd(0.8 * j, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    wMo.topRightCorner<3, 1>() << 0.03 * std::cos(2.0 * j), 0.03 * std::sin(2.0 * j), 0.05 + 0.005 * j;
    return wMo;
  };
  RigCaptureOptions o;
  o.poses = 16;
  RigCapture s;
  for (const CalibrationTarget& target : {CalibrationTarget{TagTarget{}}, CalibrationTarget{DotTarget{}}}) {
    const char* name = std::holds_alternative<TagTarget>(target) ? "tag" : "dots";
    k = 0;
    TargetCamera rig({a, b}, target, placed);
    s = capture_rig(rig, target, o, [](double) {});
    EXPECT_EQ(s.frames, 31) << name << ": a frame of the target held still adds no pair";
    EXPECT_EQ(s.seen_a, 31) << name;
    EXPECT_NEAR(s.seconds, 31 * o.period, 1e-9);
    const ExtrinsicsResult r = camera_extrinsics(s.aMo, s.bMo);
    const auto [angle, offset] = transform_error(r.aMb, (a.pose.inverse() * b.pose).matrix());
    EXPECT_LT(offset, 1e-3) << name;
    EXPECT_LT(angle, 0.2 * 3.14159265358979 / 180) << name;
    EXPECT_EQ(r.position_residuals.size(), 16u);
    EXPECT_LT(r.rms_position, 2e-3) << name;
    std::printf("extrinsics on the %s: %.3f mm, %.4f deg; residuals %.3f mm rms\n", name, 1e3 * offset,
                angle * 180 / 3.14159265358979, 1e3 * r.rms_position);
  }
  const DotTarget target;  // below, the four dots' capture (the last)
  TargetCamera rig({a, b}, target, placed);
  std::vector<Eigen::Matrix4d> fewer = s.bMo;
  fewer.pop_back();
  expect_throw_with<std::invalid_argument>([&] { camera_extrinsics(s.aMo, fewer); },
                                           {"16 target poses", "15 by camera b"});
  // Camera b never sees the target (facing away): the capture ends at its timeout saying so.
  TargetCamera away({a, camera_looking_at({-0.35, -0.2, 0.55}, {-1, -0.6, 1.2})}, target, placed);
  o.timeout = 2;
  expect_throw_with<std::runtime_error>([&] { capture_rig(away, target, o, [](double) {}); },
                                        {"0 of 16 poses within 2 s", "camera 0 saw the target in 20", "camera 1 in 0"});
  o.camera_b = 0;
  expect_throw_with<std::invalid_argument>([&] { capture_rig(rig, target, o); }, {"camera_a and camera_b are both 0"});
}

TEST(EyeToHand, DegenerateDataIsRefusedSayingWhy) {
  const CellConfig c = arms_config();
  const Cell cell = build_cell(c);
  const auto arms = make_arms(c, cell);
  std::vector<Eigen::Matrix4d> fMe, cMo;
  arms->calibration_session(0, Eigen::Matrix4d::Identity(), 3, 0, 0, 5, fMe, cMo);
  expect_throw_with<std::invalid_argument>([&] { calibrate_eye_to_hand(fMe, cMo); }, {"3 pairs", "at least 4"});
  // Poses that only translate: the offsets are not determined.
  std::vector<Eigen::Matrix4d> still(6, Eigen::Matrix4d::Identity()), seen(6, Eigen::Matrix4d::Identity());
  for (int k = 0; k < 6; ++k) still[static_cast<size_t>(k)](0, 3) = seen[static_cast<size_t>(k)](1, 3) = 0.01 * k;
  expect_throw_with<std::invalid_argument>([&] { calibrate_eye_to_hand(still, seen); },
                                           {"turn by at most 0", "degrees"});
  cMo.pop_back();
  expect_throw_with<std::invalid_argument>([&] { calibrate_eye_to_hand(fMe, cMo); }, {"3 arm poses", "2 marker poses"});
  fMe = still;
  fMe[2](0, 0) = 2;
  expect_throw_with<std::invalid_argument>([&] { calibrate_eye_to_hand(fMe, seen); }, {"pair 2's fMe", "orthonormal"});
  const std::string path = test::fresh_temp_dir("arms") + "_pairs.txt";
  {
    std::ofstream f(path);
    f << "# pairs\n1 0 0 0\n0 1 0 x\n";
  }
  expect_throw_with<std::invalid_argument>([&] { read_calibration_pairs(path, fMe, cMo); },
                                           {"_pairs.txt", ":3", "'x' is not a number"});
}

}  // namespace
}  // namespace msm
