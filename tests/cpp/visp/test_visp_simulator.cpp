// ViSP's own vpSimulatorViper850 as a cross-check of the simulated arms (msm/visp/arms.hpp):
// the same joints give the same tip, and the joint velocities our arm computes for a tip
// command, stepped by ViSP's simulator at constant sampling time (one step of the control
// period per setVelocity), move its joints and its tip as they move ours. The only file that
// includes the simulator's header.
#include <gtest/gtest.h>
#include <visp3/core/vpTime.h>
#include <visp3/robot/vpSimulatorViper850.h>

#include <Eigen/Core>

#include "msm/cell/config.hpp"
#include "msm/robots/robot.hpp"
#include "msm/visp/arms.hpp"

namespace msm {
namespace {

/// What the simulated arms drive: here nothing (the cross-check is between the arms).
struct NullTools : Robot {
  int num_tools() const override { return 1; }
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>&, double) override {}
  Eigen::Matrix3Xd tool_poses() const override { return Eigen::Matrix3Xd::Zero(3, 1); }
};

Eigen::VectorXd joints_of(vpSimulatorViper850& s) {
  vpColVector q;
  s.getPosition(vpRobot::ARTICULAR_FRAME, q);
  Eigen::VectorXd out(6);
  for (unsigned j = 0; j < 6; ++j) out[j] = q[j];
  return out;
}

Eigen::Vector3d tip_of(vpSimulatorViper850& s) {
  vpPoseVector p;
  s.getPosition(vpRobot::REFERENCE_FRAME, p);
  return {p[0], p[1], p[2]};
}

TEST(VispSimulator, ViSPsViper850SimulatorMovesAsOurArmAtConstantSamplingTime) {
  const double T = 0.03, stick = 0.2;
  vpSimulatorViper850 sim(false);  // no display
  sim.setVerbose(false);
  sim.setSamplingTime(T);
  sim.setConstantSamplingTimeMode(true);  // each setVelocity: one step of T, whatever the wall clock
  sim.init(vpViper850::TOOL_CUSTOM);
  vpHomogeneousMatrix eMc;
  eMc[2][3] = stick;
  sim.set_eMc(eMc);
  const Eigen::VectorXd q0 = joints_of(sim);  // the simulator's rest pose, inside its (narrower) limits

  // Our arm at the same joints, its base the simulator's reference frame, its tip where the
  // simulator's is (the constructor refuses a tip more than 1 mm off).
  ArmConfig a;
  a.model = "viper850";
  a.stick = stick;
  a.joints = q0;
  ViperArms ours(std::make_shared<NullTools>(), {a}, Eigen::Matrix3Xd(tip_of(sim)), T, 1.0);
  EXPECT_LT((ours.tip(0, q0) - tip_of(sim)).norm(), 1e-9);

  sim.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  const Eigen::Vector3d u(0.02, -0.01, 0.03);  // m/s, the tip's velocity asked
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = ours.joints(0);
    ASSERT_LT((joints_of(sim) - q).norm(), 1e-9) << "period " << k;
    const Eigen::Vector3d tip_before = tip_of(sim);
    ours.send(Eigen::Matrix3Xd(u), k * T);
    const Eigen::VectorXd qdot = (ours.joints(0) - q) / T;  // what our arm commanded its joints
    vpColVector v(6);
    for (unsigned j = 0; j < 6; ++j) v[j] = qdot[j];
    sim.setVelocity(vpRobot::ARTICULAR_FRAME, v);
    // The simulator's thread takes the step when it next runs: wait for it (the result is
    // the same however long that takes; only a simulator that never steps fails here).
    const double t0 = vpTime::measureTimeMs();
    while ((joints_of(sim) - q).norm() == 0 && vpTime::measureTimeMs() - t0 < 10000) vpTime::wait(1);
    ASSERT_LT((joints_of(sim) - ours.joints(0)).norm(), 1e-9) << "period " << k;  // one step of T, as ours
    // ... and its tip moved as ours did, at the velocity asked (to the curvature of one period).
    EXPECT_LT((tip_of(sim) - ours.tip(0, ours.joints(0))).norm(), 1e-9) << "period " << k;
    EXPECT_LT(((tip_of(sim) - tip_before) / T - u).norm(), 5e-3 * u.norm()) << "period " << k;  // 0.15 % here
  }
  sim.setRobotState(vpRobot::STATE_STOP);
}

}  // namespace
}  // namespace msm
