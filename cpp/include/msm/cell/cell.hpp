#pragma once
/// @file A simulated cell built from a config: its clock, its world and every stage of the loop.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "msm/cell/config.hpp"
#include "msm/cell/loop.hpp"

namespace msm {
/// The clock a config defines: controller.dt and .rho, with the model's sub-steps (when the
/// model is unstable at dt) and the plant's (automatic or plant.dt).
ControlClock make_clock(const CellConfig& config, const Mesh& model_mesh, const Mesh& plant_mesh);

/// A simulated cell built from a config: the world (plant, kinematic tools, camera) and
/// every stage of the loop.
struct Cell {
  ControlClock clock;
  std::shared_ptr<SimWorld> world;
  Stages stages;
  Eigen::Matrix3Xd target;  ///< 3 x Q, m
  Mesh plant_mesh, model_mesh;
  std::vector<std::vector<int>> plant_tools;  ///< nodes each tool holds in the plant
  std::vector<int> plant_features, model_tools, model_features;
  std::vector<int> plant_fixed, model_fixed;  ///< the nodes fixed.* holds in each mesh
  /// With identify.enabled: the excitation's fit, the model (twin, controller) built with it.
  std::optional<IdentificationResult> identification;
  /// Wall time of the phases before servoing, s (RunSummary::phase_wall_s's build, teach,
  /// identify_excitation, identify_fit), and the excitation's own duration (identify.enabled).
  std::map<std::string, double> phase_wall_s;
  double identify_excitation_s = 0;
  /// The simulated plant's estimated wall time over the run, s (plant_cost_estimate; 0: none).
  double plant_cost_s = 0;
};

/// The simulated plant's estimated wall time over the whole run (its settling, teaching, the
/// identification's excitation, run.duration), s: its node steps at the reference machine's
/// rate on one thread (docs/benchmarks.md: the FEM plant ~6e6 node-steps/s, the MSM plant
/// ~1e7). build_cell refuses a run above run.max_plant_cost before building the plant.
double plant_cost_estimate(const CellConfig& config, const Mesh& plant_mesh, const ControlClock& clock);

/// Builds plant, world, stages and target (teaching runs on the plant). `plant`, if given,
/// replaces the simulated MSM plant (its tools and features must match the config). Throws
/// std::invalid_argument naming the config key on an impossible setup.
Cell build_cell(const CellConfig& config, std::shared_ptr<Plant> plant = nullptr);

/// `sensor` with sensor.dropout and sensor.latency applied (FrameLoss), or itself when both
/// are 0. The simulated marker tracker applies them itself (after its noise); every other
/// sensor, a user's own included, gets them here.
std::shared_ptr<Sensor> with_frame_loss(std::shared_ptr<Sensor> sensor, const CellConfig& config);

}  // namespace msm
