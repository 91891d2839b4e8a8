#pragma once
/// @file The real arms' drivers: the Viper 850 / 650 through ViSP's vpRobotViper850 /
/// vpRobotViper650, compiled only where ViSP was built with their drivers (VISP_HAVE_VIPER850,
/// VISP_HAVE_VIPER650: Irisa's cell; Debian's ViSP has neither). Without them this file's
/// functions still exist: viper_drivers() says "none" and open_viper_driver() refuses, naming
/// the arm and the missing driver, so robots.type viper_hw compiles away cleanly.
/// Free of ViSP's headers.
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

namespace msm {

/// One arm's joint-velocity interface (ViSP's ARTICULAR_FRAME velocity control).
class ArmDriver {
 public:
  virtual ~ArmDriver() = default;
  /// The measured joints, rad (6).
  virtual Eigen::VectorXd joints() const = 0;
  /// Joint velocities (6, rad/s), held by the arm until the next call or stop().
  virtual void joint_velocity(const Eigen::VectorXd& qdot) = 0;
  /// Velocity control off, the brakes on (vpRobot::STATE_STOP); idempotent.
  virtual void stop() = 0;
};

/// A simulated arm behind the driver interface: each joint_velocity() moves the joints by
/// `period` times it (the motion a real arm makes until the next command), held within
/// [qmin, qmax] (empty: unlimited); stop() counts. The arm of a simulated calibration
/// session (msm_calibrate --simulate --images) and of the tests.
class KinematicArmDriver : public ArmDriver {
 public:
  KinematicArmDriver(Eigen::VectorXd q0, double period, Eigen::VectorXd qmin = {}, Eigen::VectorXd qmax = {});
  Eigen::VectorXd joints() const override { return q_; }
  void joint_velocity(const Eigen::VectorXd& qdot) override;
  void stop() override { ++stops_; }
  int commands() const { return commands_; }
  int stops() const { return stops_; }

 private:
  Eigen::VectorXd q_, qmin_, qmax_;
  double period_;
  int commands_ = 0, stops_ = 0;
};

struct ArmConfig;

/// Opens the driver of one arm (its config, its key robots.arms[i] for messages).
using ArmDriverFactory = std::function<std::unique_ptr<ArmDriver>(const ArmConfig&, const std::string& key)>;

/// The arm drivers this build has: "viper850, viper650", one of them, or "none".
std::string viper_drivers();

/// Opens arm `model`'s driver (viper850 | viper650) with a stick of `stick` m along the
/// flange's z as its tool (eMc), powered on, in velocity control. `key` names the arm in
/// messages (robots.arms[i]). Throws std::invalid_argument when this build has no driver for
/// it, std::runtime_error when the arm does not answer.
std::unique_ptr<ArmDriver> open_viper_driver(const std::string& model, double stick, const std::string& key);
/// open_viper_driver as an ArmDriverFactory (robots.type viper_hw).
std::unique_ptr<ArmDriver> open_viper_driver(const ArmConfig& arm, const std::string& key);

}  // namespace msm
