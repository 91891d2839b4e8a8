#pragma once
/// @file The one configuration schema of a cell experiment (YAML), its validation, and
/// building and running a cell from it. Errors name the key path and what was expected,
/// e.g. "config 'a.yaml': plant.params.stiffness: expected a number > 0, got 'soft'".
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "msm/cell/cell.hpp"
#include "msm/cell/plant.hpp"
#include "msm/controller/baselines.hpp"
#include "msm/controller/controller.hpp"
#include "msm/model/model.hpp"

namespace msm {

/// The object's geometry (shared by plant and model; each meshes it at its own resolution).
struct ObjectConfig {
  std::string shape = "block";  ///< block | disc | chain | hemisphere | file
  Eigen::Vector3d size = Eigen::Vector3d(0.125, 0.125, 0.0625);  ///< block, m
  double radius = 0.1;          ///< disc and hemisphere, m
  double length = 0.2;          ///< chain, m
  std::string file;             ///< TetGen stem for shape = file
};

/// One MSM of the object: the plant's (truth) or the controller's.
struct MsmConfig {
  int nodes = 1542;
  ModelParams params;              ///< params.dt: 0 = automatic (plant: the largest stable sub-step)
  double stiffness_factor = 1.0;   ///< multiplies the stiffness (robustness studies)
  double damping_factor = 1.0;     ///< multiplies the damping
};

struct TargetConfig {
  std::string mode = "offset";     ///< offset | positions | teach
  Eigen::Matrix3Xd values;         ///< offsets from rest or positions, 3 x Q, m
  std::vector<ToolMotion> motions; ///< teach: scripted tool motions
  double settle = 3.0;             ///< teach: settling time, s
};

struct CellConfig {
  std::string scenario = "default";
  std::uint64_t seed = 1;
  ObjectConfig object;
  MsmConfig plant;                 ///< defaults: the thesis's dense block (7710 nodes)
  MsmConfig model;                 ///< defaults: the thesis's sparse block (1542 nodes)
  Eigen::Matrix3Xd tools;          ///< tool points on the rest shape, 3 x M, m
  double grasp_radius = 0.0;       ///< plant nodes within this of a tool point move with it, m
  /// Nodes inside this box (min corner, max corner; m) never move, in plant and model (the
  /// object held on one side, as in the thesis's experiments). Empty: nothing fixed.
  Eigen::Matrix<double, 3, Eigen::Dynamic> fixed_box;
  Eigen::Matrix3Xd features;       ///< feature points on the rest shape, 3 x Q, m
  std::vector<Perturbation> perturbations;
  TargetConfig target;
  std::string controller = "pa";   ///< pa | pa_no_b | pa_fd | broyden | local_ls | wls | pid
  PAOptions pa;                    ///< gain and options of the model-based controllers
  EstimatorOptions estimator;      ///< broyden, local_ls, wls (gain: pa.gain)
  PidOptions pid;
  SensorOptions sensor;
  RunOptions run;

  /// The thesis's default scenario (Fig. 3.8): 3D block, M = Q = 3, dense plant, sparse model.
  static CellConfig thesis_default();
};

/// Parses and validates YAML text; `source` names it in errors. Keys not in the schema are
/// errors (a typo must not pass silently).
CellConfig parse_config(const std::string& yaml, const std::string& source = "<string>");
CellConfig load_config(const std::string& path);
/// The config as YAML (every key, with its value), loadable by parse_config.
std::string to_yaml(const CellConfig& config);

/// The parts of a simulated cell built from a config.
struct Cell {
  std::shared_ptr<Plant> plant;
  std::shared_ptr<Sensor> sensor;
  std::shared_ptr<Controller> controller;
  Eigen::Matrix3Xd target;  ///< 3 x Q, m
  Mesh plant_mesh, model_mesh;
  std::vector<std::vector<int>> plant_tools;  ///< nodes each tool holds in the plant
  std::vector<int> plant_features, model_tools, model_features;
};

/// Builds plant, sensor, controller and target (teaching runs on the plant). Throws
/// std::invalid_argument naming the config key on an impossible setup.
Cell build_cell(const CellConfig& config);

/// Runs a config: builds the cell (with `plant` / `sensor` replacing the simulated ones if
/// given), writes `out_dir`/log.h5 (crash-safe), summary.json and config.yaml.
RunSummary run_experiment(const CellConfig& config, const std::string& out_dir, bool quiet,
                          std::shared_ptr<Plant> plant = nullptr, std::shared_ptr<Sensor> sensor = nullptr);

}  // namespace msm
