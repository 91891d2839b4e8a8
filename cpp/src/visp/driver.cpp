// The arms behind ArmDriver (msm/visp/driver.hpp): the simulated KinematicArmDriver, and the
// real Vipers. Only the parts for the drivers ViSP was built with are compiled; without any,
// open_viper_driver() refuses.
#include "msm/visp/driver.hpp"

#include <visp3/core/vpConfig.h>

#include <cmath>
#include <stdexcept>

#include "msm/cell/config.hpp"
#include "msm/core/check.hpp"

#if defined(VISP_HAVE_VIPER850)
#include <visp3/robot/vpRobotViper850.h>
#endif
#if defined(VISP_HAVE_VIPER650)
#include <visp3/robot/vpRobotViper650.h>
#endif

namespace msm {

#if defined(VISP_HAVE_VIPER850) || defined(VISP_HAVE_VIPER650)
namespace {
/// vpRobotViper850 / vpRobotViper650: the same calls (both derive from vpViper and vpRobot).
template <typename R>
class ViperDriver : public ArmDriver {
 public:
  explicit ViperDriver(double stick) {
    vpHomogeneousMatrix eMc;
    eMc[2][3] = stick;
    robot_.init(R::TOOL_CUSTOM, eMc);
    robot_.powerOn();
    robot_.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
  }
  ~ViperDriver() override { stop(); }
  Eigen::VectorXd joints() const override {
    vpColVector q;
    robot_.getPosition(vpRobot::ARTICULAR_FRAME, q);
    Eigen::VectorXd out(6);
    for (unsigned j = 0; j < 6; ++j) out[j] = q[j];
    return out;
  }
  void joint_velocity(const Eigen::VectorXd& qdot) override {
    MSM_CHECK_ARG(qdot.size() == 6 && qdot.allFinite(), "Viper driver: 6 finite joint velocities are needed");
    vpColVector v(6);
    for (unsigned j = 0; j < 6; ++j) v[j] = qdot[j];
    if (robot_.getRobotState() != vpRobot::STATE_VELOCITY_CONTROL)
      robot_.setRobotState(vpRobot::STATE_VELOCITY_CONTROL);
    robot_.setVelocity(vpRobot::ARTICULAR_FRAME, v);
  }
  void stop() override {
    try {
      robot_.setRobotState(vpRobot::STATE_STOP);
    } catch (...) {  // a stop must not throw (destructors, signal paths)
    }
  }

 private:
  mutable R robot_;
};
}  // namespace
#endif

KinematicArmDriver::KinematicArmDriver(Eigen::VectorXd q0, double period, Eigen::VectorXd qmin, Eigen::VectorXd qmax)
    : q_(std::move(q0)), qmin_(std::move(qmin)), qmax_(std::move(qmax)), period_(period) {
  MSM_CHECK_ARG(q_.size() > 0 && q_.allFinite(), "KinematicArmDriver: finite joints are needed");
  MSM_CHECK_ARG(period > 0 && std::isfinite(period), "KinematicArmDriver: period must be > 0 s, got ", period);
  MSM_CHECK_ARG((qmin_.size() == 0 || qmin_.size() == q_.size()) && qmin_.size() == qmax_.size(),
                "KinematicArmDriver: joint limits of ", qmin_.size(), " and ", qmax_.size(), " for ", q_.size(),
                " joints");
}

void KinematicArmDriver::joint_velocity(const Eigen::VectorXd& qdot) {
  MSM_CHECK_ARG(qdot.size() == q_.size() && qdot.allFinite(), "KinematicArmDriver: ", q_.size(),
                " finite joint velocities are needed");
  q_ += period_ * qdot;
  if (qmin_.size() > 0) q_ = q_.cwiseMax(qmin_).cwiseMin(qmax_);
  ++commands_;
}

std::string viper_drivers() {
  std::string s;
#if defined(VISP_HAVE_VIPER850)
  s += "viper850";
#endif
#if defined(VISP_HAVE_VIPER650)
  s += s.empty() ? "viper650" : ", viper650";
#endif
  return s.empty() ? "none" : s;
}

std::unique_ptr<ArmDriver> open_viper_driver(const std::string& model, double stick, const std::string& key) {
  MSM_CHECK_ARG(model == "viper850" || model == "viper650", key, ".model: viper850 | viper650, got '", model, "'");
  MSM_CHECK_ARG(stick > 0, key, ".stick must be > 0 m, got ", stick);
#if defined(VISP_HAVE_VIPER850)
  if (model == "viper850") return std::make_unique<ViperDriver<vpRobotViper850>>(stick);
#endif
#if defined(VISP_HAVE_VIPER650)
  if (model == "viper650") return std::make_unique<ViperDriver<vpRobotViper650>>(stick);
#endif
  throw std::invalid_argument(key + ": robots.type viper_hw: this build has no driver for the " + model +
                              " (ViSP was built without VISP_HAVE_" +
                              (model == "viper850" ? std::string("VIPER850") : std::string("VIPER650")) +
                              "; drivers in this build: " + viper_drivers() + "); robots.type viper simulates the arm");
}

std::unique_ptr<ArmDriver> open_viper_driver(const ArmConfig& arm, const std::string& key) {
  return open_viper_driver(arm.model, arm.stick, key);
}

}  // namespace msm
