#pragma once
/// @file The simulated object (the plant): the truth of the simulated world. Only sim/, the
/// cell's wiring, the logger's evaluation fields, the apps, the bindings and the tests see
/// it; the controller, the features and perception see measurements.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <vector>

#include "msm/model/model.hpp"

namespace msm {

/// The simulated object failed (a non-finite state, an inverted element): the run ends
/// with end_reason "fault: plant: <message>".
class PlantFault : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a plant can report besides its feature positions (NaN / empty when unknown).
struct PlantMetrics {
  Eigen::Matrix3Xd reaction_forces;                               ///< 3 x M force of the object on each tool, N
  double max_stretch = std::numeric_limits<double>::quiet_NaN();  ///< largest L / l0
  long inversions = 0;  ///< element steps found inverted and recovered so far (fem, plant.inversion recover)
};

/// The object under control. step() applies the tool velocities u (3 x M, m/s) for
/// `duration` seconds and returns the true feature positions (3 x Q, m) at its end.
class Plant {
 public:
  virtual ~Plant() = default;
  virtual int num_tools() const = 0;
  virtual int num_features() const = 0;
  virtual void reset() = 0;
  virtual Eigen::Matrix3Xd features() const = 0;
  virtual Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) = 0;
  virtual PlantMetrics metrics() const { return {}; }
  /// All node positions (3 x N, m) for the log, if the plant has nodes.
  virtual Eigen::Matrix3Xd nodes() const { return {}; }
  /// The plant's own A over a period of `duration` (simulation only; empty if unknown).
  virtual Eigen::MatrixXd true_jacobian(double /*duration*/) { return {}; }
};

/// A point of the object moved periodically, x(t) = x0 + amplitude sin(2 pi (t - start) / period),
/// from time `start` until time `until` (s), then released (Figs. 3.20-3.21); a push by hand
/// (Figs. 4.13-4.14) is half a period: until = start + period / 2.
struct Perturbation {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< rest position, m
  Eigen::Vector3d amplitude = Eigen::Vector3d::Zero();  ///< m
  double period = 2.0;                                  ///< s
  double until = 30.0;                                  ///< s
  double start = 0.0;                                   ///< s
};

/// Nodes of `mesh` a tool at `point` holds: the nearest node and every node within
/// `radius` (m) of the point (a gripper of finite size).
std::vector<int> grasped_nodes(const Mesh& mesh, const Eigen::Vector3d& point, double radius);

/// The nodes a plant's tools hold, its feature nodes and its perturbation points, checked
/// once (shared by the plants): a node held by two tools, a feature held by a tool, an
/// index out of range or a perturbation on a tool node is an error naming them.
struct PlantNodes {
  PlantNodes(const Mesh& mesh, std::vector<std::vector<int>> tools, std::vector<int> features,
             const std::vector<Perturbation>& perturbations);
  std::vector<std::vector<int>> tools;  ///< nodes of each tool
  std::vector<int> held, held_by;       ///< every held node, in tool order, and its tool
  std::vector<int> features;            ///< feature nodes
  std::vector<int> perturbers;          ///< node of each perturbation
  std::vector<Perturbation> perturbations;
  /// s: the perturbation points are held from the first start to the last until (each moving
  /// in its own window, still outside it), free before and after.
  double perturbed_from = std::numeric_limits<double>::infinity();
  double perturbed_until = 0;

  int num_tools() const { return static_cast<int>(tools.size()); }
  /// The velocity of each held node (3 x H) from the tools' (3 x M).
  Eigen::Matrix3Xd node_velocities(const Eigen::Matrix3Xd& u) const;
  /// Sums per-held-node columns (3 x H) per tool (3 x M).
  Eigen::Matrix3Xd per_tool(const Eigen::Matrix3Xd& per_node) const;
  /// The feature columns of `x` (3 x N -> 3 x Q).
  Eigen::Matrix3Xd gather_features(const Eigen::Matrix3Xd& x) const;
  /// The velocity of perturbation p over the step [t, t + dt] (zero after its `until`):
  /// the position then follows amplitude * sin(2 pi t / period) exactly at step ends.
  Eigen::Vector3d perturbation_velocity(size_t p, double t, double dt) const;
};

/// The number of steps of `dt` in `duration`; an error unless it is whole and >= 1.
int whole_steps(double duration, double dt);

/// A simulated object: its own MSM (the "truth", typically denser than the controller's and
/// with other parameters). Each tool holds a set of nodes that move with it rigidly in
/// translation; features are nodes of its mesh.
class SimulatedPlant : public Plant {
 public:
  /// `fixed`: nodes that never move (the object held or resting against a support).
  SimulatedPlant(const Mesh& mesh, const ModelParams& params, std::vector<std::vector<int>> tools,
                 std::vector<int> features, const std::vector<Perturbation>& perturbations = {},
                 std::vector<int> fixed = {});
  int num_tools() const override { return layout_.num_tools(); }
  int num_features() const override { return static_cast<int>(layout_.features.size()); }
  void reset() override;
  Eigen::Matrix3Xd features() const override;
  Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) override;
  PlantMetrics metrics() const override;
  Eigen::Matrix3Xd nodes() const override { return data_.x; }
  Eigen::MatrixXd true_jacobian(double duration) override;
  const Model& model() const { return *free_; }
  double time() const { return data_.time; }

 private:
  PlantNodes layout_;              ///< held nodes are the model's manipulated ones
  std::shared_ptr<Model> driven_;  ///< tools + perturbation points kinematic
  std::shared_ptr<Model> free_;    ///< tools only (after the perturbations end)
  Data data_;
  Eigen::Matrix3Xd u_all_;
};

}  // namespace msm
