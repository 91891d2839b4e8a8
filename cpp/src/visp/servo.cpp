#include "msm/visp/servo.hpp"
#include "msm/visp/driver.hpp"

#include <visp3/vs/vpServo.h>

#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"
#include "msm/visp/arms.hpp"
#include "msm/visp/feature.hpp"
#include "msm/visp/image_markers.hpp"
#include "msm/visp/texture_tracker.hpp"

namespace msm {

void VispFeature::update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::MatrixXd>& L) {
  MSM_CHECK_SIZE("VispFeature s", s.size(), 1, static_cast<Eigen::Index>(getDimension()), 1);
  vpColVector v(static_cast<unsigned int>(s.size()));
  for (Eigen::Index i = 0; i < s.size(); ++i) v[static_cast<unsigned int>(i)] = s[i];
  set_s(v);
  if (L.size() == 0) return;
  MSM_CHECK_SIZE("VispFeature interaction matrix", L.rows(), L.cols(), s.size(), 6);
  vpMatrix m(static_cast<unsigned int>(L.rows()), 6);
  for (Eigen::Index i = 0; i < L.rows(); ++i)
    for (Eigen::Index j = 0; j < 6; ++j) m[static_cast<unsigned int>(i)][static_cast<unsigned int>(j)] = L(i, j);
  setInteractionMatrix(m);
}

struct VispServoController::Task {
  VispFeature s, s_star;
  vpServo servo;
  explicit Task(unsigned int n) : s(n), s_star(n) {}
};

VispServoController::VispServoController(std::shared_ptr<const Model> model, std::shared_ptr<const Feature> feature,
                                         const ControlClock& clock, PAOptions options)
    : pa_(model, feature, clock, options) {
  const int dof = model->dim() * model->num_manipulated();
  MSM_CHECK_ARG(dof == 6, "controller.type visp_servo: vpServo's velocity has 6 components; the tools have ", dof,
                " DOF (", model->num_manipulated(), " tools in ", model->dim(),
                "D): use two tools in 3D or three on "
                "a planar object, or controller.type pa");
  MSM_CHECK_ARG(!options.feedforward,
                "controller.type visp_servo: vpServo has no feed-forward term A_s^+ b_s; set "
                "controller.feedforward: false");
  MSM_CHECK_ARG(options.pinv_damping == 0,
                "controller.type visp_servo: vpServo inverts L by the Moore-Penrose "
                "pseudo-inverse; set controller.pinv_damping: 0 (got ",
                options.pinv_damping, ")");
  task_ = std::make_unique<Task>(static_cast<unsigned int>(feature->dimension()));
  task_->servo.setServo(vpServo::EYEINHAND_CAMERA);
  task_->servo.setInteractionMatrixType(vpServo::CURRENT, vpServo::PSEUDO_INVERSE);
  task_->servo.setPseudoInverseThreshold(options.pinv_rel_tol);
  task_->servo.setLambda(options.gain);
  task_->servo.addFeature(task_->s, task_->s_star);
}

VispServoController::~VispServoController() = default;

Eigen::Matrix3Xd VispServoController::update(const Eigen::Ref<const Eigen::VectorXd>& s,
                                             const Eigen::Ref<const Eigen::VectorXd>& s_star, const ModelTwin& twin,
                                             double t) {
  pa_.update(s, s_star, twin, t);  // A_s at the twin's state
  task_->s.update(s, interaction());
  task_->s_star.update(s_star);
  const vpColVector v = task_->servo.computeControlLaw();
  const int dim = twin.model().dim(), M = num_tools();
  MSM_CHECK_ARG(v.size() == 6, "visp_servo: vpServo returned ", v.size(), " velocities, expected 6");
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, M);
  for (int l = 0; l < M; ++l)
    for (int k = 0; k < dim; ++k) u(k, l) = v[static_cast<unsigned int>(dim * l + k)];
  return u;
}

namespace {
/// The tools' points, still: what the arms' precheck holds (the world is not built yet).
class ToolPoints : public Robot {
 public:
  explicit ToolPoints(Eigen::Matrix3Xd points) : points_(std::move(points)) {}
  int num_tools() const override { return static_cast<int>(points_.cols()); }
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>&, double) override {}
  Eigen::Matrix3Xd tool_poses() const override { return points_; }

 private:
  Eigen::Matrix3Xd points_;
};
}  // namespace

void register_visp_stages() {
  surface_tracker_registry().add(
      "klt",
      [](const CloudTrackingOptions& o) -> std::shared_ptr<SurfaceTracker> {
        return std::make_shared<KltSurfaceTracker>(o.texture_points);
      },
      "corners of the object's texture followed by ViSP's vpKltOpencv in the colour images, lifted by the depth");
  perception_registry().add(
      "image_markers",
      [](const PerceptionConfig& c, const StageContext& ctx) -> std::shared_ptr<Perception> {
        check_held_correction_gain(c.correction.gain, ctx);
        return std::make_shared<ImageMarkers>(ctx.model_features, c.image_markers, c.correction);
      },
      "markers found in the RGB-D cameras' colour images (vpDot2, seeded at the twin's prediction), lifted by their "
      "depth, fused over the cameras; a marker lost holds the tools; the twin corrected as markers' (sensor.type "
      "rgbd)");
  controller_registry().add(
      "visp_servo",
      [](const ControllerConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
        return std::make_shared<VispServoController>(ctx.model, ctx.feature, ctx.clock, c.pa);
      },
      "the PA's A_s handed to ViSP's vpServo as a vpGenericFeature (6 tool DOF, feedforward false, pinv_damping 0)");
  // Before anything is built: each arm's base, stick and reach to its tool's point (the
  // arms solved on the tools' points as given; the simulated world comes later).
  const auto arms_reach = [](const RobotsConfig& c, const StageContext& given) {
    MSM_CHECK_ARG(!c.arms.empty(), "robots.type ", c.type, ": robots.arms is needed (one arm per tool)");
    if (c.type == "viper")
      ViperArms(std::make_shared<ToolPoints>(given.tool_points), c.arms, given.tool_points, 1.0, c.max_joint_speed);
  };
  robot_registry().add(
      "viper",
      [](const RobotsConfig& c, const StageContext& ctx) -> std::shared_ptr<Robot> {
        MSM_CHECK_ARG(!c.arms.empty(), "robots.type viper: robots.arms is needed (one arm per tool)");
        // In the simulated cell the arms move its kinematic tools with the tips' real motion.
        return std::make_shared<ViperArms>(robot_registry().make("kinematic", c, ctx), c.arms, ctx.tool_points,
                                           ctx.clock.period(), c.max_joint_speed);
      },
      "simulated ViSP arms (Viper 850 / 650, robots.arms) holding the tools: camera-frame tip velocities through "
      "cMf and the arm Jacobian, joint speed and position limits",
      arms_reach);
  robot_registry().add(
      "viper_hw",
      [](const RobotsConfig& c, const StageContext& ctx) -> std::shared_ptr<Robot> {
        MSM_CHECK_ARG(!c.arms.empty(), "robots.type viper_hw: robots.arms is needed (one arm per tool)");
        // The real arms move the object themselves: no simulated tools behind them.
        return std::make_shared<ViperArms>(
            nullptr, c.arms, ctx.tool_points, ctx.clock.period(), c.max_joint_speed,
            [](const ArmConfig& a, const std::string& key) { return open_viper_driver(a, key); });
      },
      "the real Viper 850 / 650 through ViSP's vpRobotViper850 / 650, as viper (drivers in this build: " +
          viper_drivers() + ")",
      arms_reach);
}

}  // namespace msm
