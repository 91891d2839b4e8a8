#include "msm/sim/world.hpp"

#include <cmath>

#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"

namespace msm {

SimWorld::SimWorld(std::shared_ptr<Plant> plant, const ControlClock& clock, Eigen::Matrix3Xd tool_points)
    : plant_(detail::not_null(std::move(plant), "SimWorld: no plant")),
      clock_(clock),
      rest_tools_(std::move(tool_points)) {
  MSM_CHECK_SIZE("SimWorld tool points", rest_tools_.rows(), rest_tools_.cols(), 3, plant_->num_tools());
  restart();
}

void SimWorld::reset() {
  plant_->reset();
  restart();
}

void SimWorld::restart() {
  tools_ = rest_tools_;
  command_ = Eigen::Matrix3Xd::Zero(3, plant_->num_tools());
  markers_ = plant_->features();
  time_ = 0;
}

void SimWorld::command(const Eigen::Ref<const Eigen::Matrix3Xd>& u) {
  MSM_CHECK_SIZE("SimWorld command", u.rows(), u.cols(), 3, num_tools());
  command_ = u;
}

void SimWorld::advance() {
  const double T = clock_.period();
  const Eigen::Matrix3Xd next = plant_->step(command_, T);
  for (Eigen::Index q = 0; q < next.cols(); ++q)
    if (!next.col(q).allFinite())
      throw PlantFault("the plant's step returned a non-finite position of feature point " + std::to_string(q));
  markers_ = next;
  tools_ += command_ * T;
  time_ += T;
}

KinematicTools::KinematicTools(std::shared_ptr<SimWorld> world, RobotLimits limits)
    : world_(detail::not_null(std::move(world), "KinematicTools: no world")), limits_(limits) {}

void KinematicTools::send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double /*t*/) {
  MSM_CHECK_ARG(twists.allFinite(), "KinematicTools.send: non-finite twist refused");
  world_->command(twists);
}

Eigen::Matrix3Xd KinematicTools::tool_forces() const { return world_->plant().metrics().reaction_forces; }

MarkerCamera::MarkerCamera(std::shared_ptr<const SimWorld> world, SensorOptions options)
    : world_(detail::not_null(std::move(world), "MarkerCamera: no world")), noise_(options) {}

namespace {

Eigen::Matrix3Xd taught_once(Plant& plant, const std::vector<ToolMotion>& motions, double settle, double period) {
  plant.reset();
  for (size_t k = 0; k < motions.size(); ++k) {
    MSM_CHECK_SIZE("target.teach.motions[" + std::to_string(k) + "].velocities", motions[k].velocities.rows(),
                   motions[k].velocities.cols(), 3, plant.num_tools());
    const int n = static_cast<int>(std::lround(motions[k].duration / period));
    for (int i = 0; i < n; ++i) {
      throw_if_stopped("teach");
      plant.step(motions[k].velocities, period);
    }
  }
  const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, plant.num_tools());
  for (int i = 0; i < static_cast<int>(std::lround(settle / period)); ++i) {
    throw_if_stopped("teach");
    plant.step(still, period);
  }
  const Eigen::Matrix3Xd taught = plant.features();
  plant.reset();
  return taught;
}

}  // namespace

Eigen::Matrix3Xd teach_by_showing(Plant& plant, const std::vector<ToolMotion>& motions, double settle, double period,
                                  double min_displacement) {
  MSM_CHECK_ARG(settle >= 0, "target.teach.settle must be >= 0 s, got ", settle);
  MSM_CHECK_ARG(min_displacement >= 0, "target.min_displacement must be >= 0 m, got ", min_displacement);
  std::vector<ToolMotion> scaled = motions;
  Eigen::Matrix3Xd taught = taught_once(plant, scaled, settle, period);
  const Eigen::Matrix3Xd rest = plant.features();  // taught_once leaves the plant at rest
  double total = 1;                                // the scale so far: at most 4
  for (int k = 0; k < 4 && min_displacement > 0; ++k) {
    const double moved = (taught - rest).colwise().norm().maxCoeff();
    if (moved >= min_displacement || total >= 4) break;
    const double scale = std::min(4 / total, 1.1 * min_displacement / std::max(moved, 1e-9));
    total *= scale;
    for (ToolMotion& m : scaled) m.velocities *= scale;
    taught = taught_once(plant, scaled, settle, period);
  }
  return taught;
}

}  // namespace msm
