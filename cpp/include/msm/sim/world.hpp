#pragma once
/// @file The simulated world around a plant: the kinematic tools that hold it (a Robot) and
/// the camera that observes its markers (a Sensor). The cell advances the world by one
/// control period after the robots received their command, as time passes on a real cell.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "msm/core/clock.hpp"
#include "msm/robots/robot.hpp"
#include "msm/sensor/marker_noise.hpp"
#include "msm/sim/plant.hpp"

namespace msm {

class SimWorld {
 public:
  /// `tool_points`: where the tools hold the object at rest (3 x M, m).
  SimWorld(std::shared_ptr<Plant> plant, const ControlClock& clock, Eigen::Matrix3Xd tool_points);
  Plant& plant() { return *plant_; }
  const Plant& plant() const { return *plant_; }
  const ControlClock& clock() const { return clock_; }
  int num_tools() const { return plant_->num_tools(); }
  /// The true marker (feature) positions now, 3 x Q, m (evaluation and the simulated camera).
  const Eigen::Matrix3Xd& markers() const { return markers_; }
  /// The tools' velocities from now on (3 x M, m/s): what the kinematic tools were sent.
  void command(const Eigen::Ref<const Eigen::Matrix3Xd>& u);
  const Eigen::Matrix3Xd& commanded() const { return command_; }
  /// Tool points (3 x M, m): the rest points moved by the commands integrated so far.
  const Eigen::Matrix3Xd& tool_points() const { return tools_; }
  /// One control period of the plant under the current command. Throws DivergenceError
  /// from the plant (the world is then as before the period).
  void advance();
  double time() const { return time_; }
  /// The plant back to rest, the tools to their rest points, time 0.
  void reset();
  /// What a camera sees besides the tools: the plant's surface triangles (3 x F, indices of
  /// Plant::nodes(), outward), the table it lies on, if any, and the nodes of Plant::nodes()
  /// its markers are stuck on (feature point q's marker on node marker_nodes[q]; empty: none
  /// to draw).
  void set_scene(Eigen::Matrix3Xi surface, std::optional<TablePlane> table, std::vector<int> marker_nodes = {}) {
    surface_ = std::move(surface);
    table_ = table;
    marker_nodes_ = std::move(marker_nodes);
  }
  const Eigen::Matrix3Xi& surface() const { return surface_; }
  const std::optional<TablePlane>& table() const { return table_; }
  const std::vector<int>& marker_nodes() const { return marker_nodes_; }

 private:
  void restart();  ///< the world's own state from the plant as it is
  std::shared_ptr<Plant> plant_;
  ControlClock clock_;
  Eigen::Matrix3Xd rest_tools_, tools_, command_, markers_;
  double time_ = 0;
  Eigen::Matrix3Xi surface_;
  std::optional<TablePlane> table_;
  std::vector<int> marker_nodes_;
};

/// The tools of the simulated world as a Robot: send() commands the world's tools, which
/// move when the world advances; tool_forces() is the plant's reaction at each tool.
class KinematicTools : public Robot {
 public:
  explicit KinematicTools(std::shared_ptr<SimWorld> world, RobotLimits limits = {});
  std::string name() const override { return "kinematic"; }
  int num_tools() const override { return world_->num_tools(); }
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double t) override;
  Eigen::Matrix3Xd tool_poses() const override { return world_->tool_points(); }
  Eigen::Matrix3Xd tool_forces() const override;
  RobotLimits limits() const override { return limits_; }

 private:
  std::shared_ptr<SimWorld> world_;
  RobotLimits limits_;
};

/// A camera tracking the object's markers: the true positions with MarkerNoise's noise,
/// dropouts and latency.
class MarkerCamera : public Sensor {
 public:
  MarkerCamera(std::shared_ptr<const SimWorld> world, SensorOptions options);
  std::string name() const override { return "markers"; }
  void reset() override { noise_.reset(); }
  Measurement acquire(double t) override { return noise_.apply(world_->markers(), t); }

 private:
  std::shared_ptr<const SimWorld> world_;
  MarkerNoise noise_;
};

/// A scripted tool motion: velocities (3 x M, m/s) held for `duration` s.
struct ToolMotion {
  double duration = 1.0;
  Eigen::Matrix3Xd velocities;
};

/// Teaching by showing (3.2.3.1): apply the motions to the plant, let it settle for
/// `settle` s with the tools still, record the feature positions, reset the plant. With
/// `min_displacement` > 0 (m; target.min_displacement): while the farthest feature moved less
/// than that from its rest, the motions are scaled up (4x at most in all, 4 times at most)
/// and taught again from rest.
Eigen::Matrix3Xd teach_by_showing(Plant& plant, const std::vector<ToolMotion>& motions, double settle, double period,
                                  double min_displacement = 0);

}  // namespace msm
