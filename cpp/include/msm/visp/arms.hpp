#pragma once
/// @file Two (or more) ViSP arms holding the tools, thesis 4.2.1: Viper 850 and Viper 650 with
/// stick tools whose tips grasp the object. The controller's tool velocities are in the
/// control (camera) frame c; each goes to its arm's base frame f through cMf, to joint
/// velocities through the tip's Jacobian (ViSP's fJe and the stick), is limited in joint
/// speed and by the joint limits, and is integrated over the period: what reaches the
/// object is the tip's real motion, so the object sees exactly what the arms do.
///
/// Simulated, stepped by the control clock (each send() is one period), deterministic.
/// Free of ViSP's headers (pimpl).
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "msm/cell/config.hpp"
#include "msm/robots/robot.hpp"
#include "msm/visp/driver.hpp"

namespace msm {

/// What the arms' limits did, counted over the run.
struct ArmEvents {
  int speed_limited = 0;  ///< periods whose joint velocities were scaled to robots.max_joint_speed
  int joint_limited = 0;  ///< periods in which a joint stopped at its limit
};

/// A Viper's kinematics alone, for a calibration session on an arm that ViperArms does not
/// drive (a real arm behind an ArmDriver): `model` viper850 | viper650 (anything else refused,
/// naming it). The flange's pose fMe (4 x 4, the arm's base frame) at joints q (6, rad).
Eigen::Matrix4d viper_flange_pose(const std::string& model, const Eigen::VectorXd& q);

/// The joint configurations of an eye-to-hand calibration motion about q0 (6, rad): `poses`
/// of them, each q0 plus a uniform offset of up to 0.15 rad on the first three joints and
/// 0.5 rad on the wrist's, within the model's joint limits (`seed`: the draw). What
/// ViperArms::calibration_session moves the simulated arm through, and what
/// capture_calibration (calibration.hpp) moves a real one through.
std::vector<Eigen::VectorXd> calibration_joint_poses(const std::string& model, const Eigen::VectorXd& q0, int poses,
                                                     unsigned seed = 1);

class ViperArms : public Robot {
 public:
  /// `tools`: what the tips move (in the simulated cell its kinematic tools, robots.type
  /// kinematic: each period they receive the tips' real velocities); `arms`: one per tool;
  /// `grasp`: the tools' points at rest (3 x M, control frame), where
  /// each tip must start; `period`: the control period, s. Refuses (naming robots.arms[i])
  /// an arm that cannot reach its point, first joints off it or outside the joint limits, a
  /// base_file that is not a rigid transform. `drivers`: the real arms (robots.type viper_hw:
  /// open_viper_driver, msm/visp/driver.hpp; a fake in the tests): the joint velocities go to
  /// each arm's driver, its joints are read back every period, its tip must already be within
  /// 5 mm of its point; `tools`, if given, receive the tips' velocities (J qdot).
  ViperArms(std::shared_ptr<Robot> tools, std::vector<ArmConfig> arms, const Eigen::Matrix3Xd& grasp, double period,
            double max_joint_speed, const ArmDriverFactory& drivers = nullptr);
  /// Stops every real arm (the one handler for all of them).
  ~ViperArms() override;
  std::string name() const override { return "viper"; }
  int num_tools() const override;
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double t) override;
  /// The tips by forward kinematics (3 x M, control frame).
  Eigen::Matrix3Xd tool_poses() const override;
  Eigen::Matrix3Xd tool_forces() const override;
  void reset() override;
  /// The real arms: every driver stopped at once (velocity control off, brakes on); the
  /// simulated ones receive a zero twist. The loop calls it on every way out of a run.
  void stop(double t) override;
  bool hardware() const;

  /// Arm i's joints (6, rad) and its tip's Jacobian in the control frame (linear rows,
  /// 3 x 6, m/rad) at joints q.
  Eigen::VectorXd joints(int i) const;
  Eigen::Matrix<double, 3, 6> tip_jacobian(int i, const Eigen::VectorXd& q) const;
  Eigen::Vector3d tip(int i, const Eigen::VectorXd& q) const;
  const ArmEvents& arm_events() const { return events_; }
  /// Arm i's flange pose fMe (4 x 4) at joints q, and its base cMf.
  Eigen::Matrix4d flange_pose(int i, const Eigen::VectorXd& q) const;
  const Eigen::Matrix4d& base(int i) const;
  /// A simulated eye-to-hand calibration session (calibration.hpp): arm i moved through
  /// `poses` joint configurations about its first one (joint offsets up to 0.15 rad on the
  /// first three joints, 0.5 rad on the wrist's, within the limits), the camera seeing a
  /// marker at eMo on the effector: the pairs (fMe_i, cMo_i), cMo with Gaussian noise of
  /// `noise_m` (m, per axis) and `noise_rad` (rad, per axis of a small rotation).
  void calibration_session(int i, const Eigen::Matrix4d& eMo, int poses, double noise_m, double noise_rad,
                           unsigned seed, std::vector<Eigen::Matrix4d>& fMe, std::vector<Eigen::Matrix4d>& cMo) const;
  /// joint_speed_limited and joint_limited periods (the run's summary: robot_events).
  /// Per arm: its joints' margin to their limits, its tip Jacobian's condition number, its
  /// link chain (base, shoulder, elbow, wrist, flange; not the stick) in the control frame.
  std::vector<ArmStatus> arm_status() const override;
  std::map<std::string, int> events() const override {
    return {{"joint_speed_limited", events_.speed_limited}, {"joint_limited", events_.joint_limited}};
  }

 private:
  struct Arm;
  std::shared_ptr<Robot> tools_;
  void stop_drivers();
  std::vector<std::unique_ptr<Arm>> arms_;
  double period_, max_joint_speed_;
  ArmEvents events_;
};

}  // namespace msm
