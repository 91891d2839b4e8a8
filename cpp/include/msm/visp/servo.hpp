#pragma once
/// @file The PA's interaction matrix handed to ViSP's vpServo. ViSP writes a servo task as
/// s, s* and an interaction matrix L with ds/dt = L v; here v is the tools' velocities
/// (dim x M) and L = A_s = (ds/dx) A from the model twin (controller.hpp), so vpServo's
/// control law v = -lambda L^+ (s - s*) is the PA (3.70) without its feed-forward term and
/// with the Moore-Penrose inverse. vpServo's velocity has 6 components: the tools must have
/// 6 DOF in all (two tools in 3D, three on a planar object).
///
/// This header stays free of ViSP's: the feature seen by vpServo is msm/visp/feature.hpp.
#include <memory>

#include "msm/controller/controller.hpp"

namespace msm {

/// A controller that builds A_s as the PA does (its options: quasi_static, the prediction,
/// the locality) and lets vpServo (EYEINHAND_CAMERA, the current interaction matrix, the
/// pseudo-inverse) compute the command. Refuses what vpServo cannot do: a tool DOF count
/// other than 6, the feed-forward term b, a damped inverse.
class VispServoController : public Controller {
 public:
  VispServoController(std::shared_ptr<const Model> model, std::shared_ptr<const Feature> feature,
                      const ControlClock& clock, PAOptions options);
  ~VispServoController() override;
  std::string name() const override { return "visp_servo"; }
  int num_tools() const override { return pa_.num_tools(); }
  int dimension() const override { return pa_.dimension(); }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override;
  ControllerDiagnostics diagnostics() const override { return pa_.diagnostics(); }
  /// A_s of the last update (what vpServo received as L).
  const Eigen::MatrixXd& interaction() const { return pa_.feature_jacobian().A; }

 private:
  ProposedController pa_;  ///< builds A_s (its own command is not used)
  struct Task;             ///< vpServo and its two vpGenericFeatures
  std::unique_ptr<Task> task_;
};

/// Registers the ViSP stages in the cell's registries: controller.type visp_servo (the
/// cell's PA options; needs feedforward: false and pinv_damping: 0), robots.type viper
/// (ViperArms, arms.hpp) and perception.type image_markers (ImageMarkers, image_markers.hpp). Called by msm_cell and
/// msmpy when built with ViSP; calling it again does nothing new.
void register_visp_stages();

}  // namespace msm
