#pragma once
/// @file The one configuration schema of a cell experiment: its sections as C++ structs,
/// with their defaults. Reading, writing and validating it: msm/cell/config_io.hpp.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "msm/cell/loop.hpp"
#include "msm/controller/baselines.hpp"
#include "msm/controller/controller.hpp"
#include "msm/controller/mpc.hpp"
#include "msm/estimation/identification.hpp"
#include "msm/model/model.hpp"
#include "msm/sensor/marker_noise.hpp"
#include "msm/sim/depth_camera.hpp"
#include "msm/sim/fem_plant.hpp"
#include "msm/sim/plant.hpp"
#include "msm/sim/world.hpp"

namespace msm {

/// The object's geometry (shared by plant and model; each meshes it at its own resolution).
struct ObjectConfig {
  std::string shape = "block";  ///< block | disc | chain | hemisphere | file | mesh (in code only)
  Eigen::Vector3d size = Eigen::Vector3d(0.125, 0.125, 0.0625);  ///< block, m
  double radius = 0.1;                                           ///< disc and hemisphere, m
  double length = 0.2;                                           ///< chain, m
  std::string file;                                              ///< TetGen stem for shape = file
  /// shape = mesh: a mesh given in code (from another simulator, say), used for plant and
  /// model alike (plant.nodes and model.nodes are then not read). A run writes it beside its
  /// log as TetGen files (tetrahedral meshes) so that the run's config.yaml reloads.
  std::shared_ptr<const Mesh> mesh;
};

/// One MSM of the object: the plant's (truth) or the controller's.
struct MsmConfig {
  int nodes = 1542;
  /// params.dt: the plant's step (0 = automatic: the largest stable sub-step of
  /// controller.dt); the model's step is always the clock's (controller.dt, sub-stepped when
  /// unstable), params.dt of the model is not read.
  ModelParams params;
  double stiffness_factor = 1.0;  ///< multiplies the stiffness (robustness studies)
  double damping_factor = 1.0;    ///< multiplies the damping
  // The model only:
  std::string file;  ///< model.file: its own mesh (TetGen stem, e.g. msm_build_model's); empty: the object's
  // The plant only:
  std::string physics = "msm";      ///< msm (params above) | fem (material below)
  FemMaterial material;             ///< physics fem: the object's material
  double settle = 1.5;              ///< physics fem: s settled under gravity before the run (its rest)
  int threads = 1;                  ///< physics fem: threads of the force pass
  std::string inversion = "fault";  ///< physics fem: an inverted element is a plant fault | recovered (FemInversion)
};

/// Identification of the model's dynamics before servoing (estimation/identification.hpp).
struct IdentifyConfig {
  bool enabled = false;
  double speed = 0.02;                   ///< m/s, peak of each tool axis's excitation
  int periods = 60;                      ///< periods of excitation
  int settle_periods = 30;               ///< still periods after it (the relaxation is measured too)
  IdentifyOptions options;               ///< what is fitted, iterations, weights
  bool online = false;                   ///< refine the model during servoing too (OnlineIdentifier)
  OnlineIdentifyOptions online_options;  ///< its options (`fit` taken from `options`)
};

struct TargetConfig {
  std::string mode = "offset";      ///< offset | positions | teach | file
  Eigen::Matrix3Xd values;          ///< offsets from rest or positions, 3 x Q, m
  std::vector<ToolMotion> motions;  ///< teach: scripted tool motions
  double settle = 3.0;              ///< teach: settling time, s
  double min_displacement = 0;      ///< teach: the motions scaled up until a feature moves this far, m (0: as given)
  std::string file;                 ///< file: the desired shape's points (read_points), resolved path
};

/// One arm holding a tool (robots.type viper, thesis 4.2.1): its model, where its base is in
/// the control frame (cMf), the stick from its flange to the tool tip, its first joints.
struct ArmConfig {
  std::string model = "viper850";  ///< viper850 | viper650
  /// cMf: the base frame f in the control (camera) frame c, from position and theta-u (or
  /// base_file: a 4 x 4 matrix, read and validated when the cell is built).
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();  ///< theta-u of cRf, rad
  std::string base_file;
  double stick = 0.2;  ///< flange to tool tip along the flange's z, m
  /// The stick's lean from the vertical, its flange back toward the arm's base, deg (the
  /// first pose when joints are solved).
  double tilt = 45;
  /// The first joint configuration (6 values, rad); empty: solved so that the tip is at the
  /// tool's grasp point with the stick pointing down (-z of the control frame) leaning by tilt.
  Eigen::VectorXd joints;
};

/// One RGB-D camera of sensor.cameras, as written: at `position` looking at `look_at`, or
/// oriented by the theta-u `rotation` of wRc; vpCameraParameters' intrinsics.
struct CameraConfig {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m
  std::optional<Eigen::Vector3d> look_at;              ///< m
  Eigen::Vector3d rotation = Eigen::Vector3d::Zero();  ///< rad (without look_at)
  int width = 640, height = 480;
  double px = 600, py = 600;
  double u0 = 319.5, v0 = 239.5;
  PinholeCamera camera() const;
};

/// controller.dt and controller.rho: the one source of the cell's ControlClock.
struct ClockConfig {
  double dt = 1.5e-3;  ///< the controller model's time step, s
  int rho = 20;        ///< model steps per control period
};

/// tools: the tool points on the rest shape and the grasp (tools.max_speed is the safety
/// filter's limit: `CellConfig::safety.max_speed`).
struct ToolsConfig {
  Eigen::Matrix3Xd points;    ///< 3 x M, m
  double grasp_radius = 0.0;  ///< plant nodes within this of a tool point move with it, m
};

/// features: what is servoed.
struct FeaturesConfig {
  std::string type = "points";  ///< registry: feature_registry()
  Eigen::Matrix3Xd points;      ///< feature points on the rest shape, 3 x Q, m
  /// "points" (the points above) or "surface" (the plant mesh's contour, 2D, or surface, 3D,
  /// nodes but the tools', `count` of them, 0: all; chapter 5).
  std::string select = "points";
  int count = 0;
  int harmonics = 8;        ///< p_c of contour_fourier (5.12), p of spherical_fourier (5.3)
  int harmonics_phi = 3;    ///< q of spherical_fourier (5.3)
  double polar_margin = 0;  ///< nodes this near the polar axis left out, deg
  /// Not a key (resolved by build_cell): a mixed type's `points` part reads the first this
  /// many feature points and the shape parts the rest (features.points before the selected
  /// surface); -1: every part reads all of them.
  int stacked_points = -1;
};

/// fixed: nodes that never move, in plant and model (the object held on one side, as in the
/// thesis's experiments).
struct FixedConfig {
  Eigen::Matrix<double, 3, Eigen::Dynamic> box;  ///< min corner, max corner, m; empty: none
  std::vector<Eigen::Matrix3Xd> boxes;           ///< more boxes (3 x 2 each), m
  Eigen::Matrix3Xd points;                       ///< points whose nearest node never moves (3 x K), m
};

/// controller: the law, the clock and every law's options.
struct ControllerConfig {
  std::string type = "pa";  ///< pa | pa_no_b | pa_fd | mpc | broyden | local_ls | wls | pid | ...
  ClockConfig clock;        ///< controller.dt, controller.rho
  PAOptions pa;             ///< gain and options of the model-based controllers
  /// controller.mpc_*; its gain, feed-forward, locality, quasi-static prediction, table
  /// contacts and energy weight are controller.gain, .feedforward, .locality, .quasi_static,
  /// .table_contacts and .energy_weight, its bounds the safety layer's (tools.max_speed, safety.max_acceleration,
  /// safety.workspace; stretch and force: mpc_max_* or else safety.stretch_soft and
  /// safety.force_soft).
  MpcOptions mpc;
  EstimatorOptions estimator;  ///< broyden, local_ls, wls (gain: pa.gain)
  PidOptions pid;
};

/// sensor: the SensorOptions every sensor reads (noise, dropout, latency, seed), its type,
/// and the cameras' options.
struct SensorConfig : SensorOptions {
  std::string type = "markers";  ///< registry: sensor_registry()
  /// Types depth and rgbd (seed: `seed`; cameras: `cameras`; markers: perception.image_markers).
  DepthCameraOptions depth;
  std::vector<CameraConfig> cameras;
  std::string record;  ///< folder the depth frames are written to (empty: none)
  std::string replay;  ///< folder of recorded frames (type depth_replay)
};

/// perception: from measurements to what the features read, and the twin's corrections.
struct PerceptionConfig {
  std::string type = "markers";  ///< registry: perception_registry(), or two joined by '+'
  MarkerCorrection correction;   ///< gain, max_force, projection, max_shift (markers and cloud)
  CloudTrackingOptions cloud;    ///< type cloud (gain, max_force: `correction`'s)
  /// Type image_markers; its colour and marker_radius are also the markers the simulated
  /// RGB-D camera (sensor.type rgbd) paints on the object.
  ImageMarkerOptions image_markers;
};

/// robots: what moves the tools.
struct RobotsConfig {
  std::string type = "kinematic";  ///< registry: robot_registry()
  std::vector<ArmConfig> arms;     ///< one per tool (type viper)
  double max_joint_speed = 1.0;    ///< every joint's, rad/s (type viper)
};

/// A cell experiment: one struct per section of the YAML file, named as it (c.features.harmonics
/// is features.harmonics).
struct CellConfig {
  std::string scenario = "default";
  std::uint64_t seed = 1;
  ObjectConfig object;
  MsmConfig plant;  ///< defaults: the thesis's dense block (7710 nodes)
  MsmConfig model;  ///< defaults: the thesis's sparse block (1542 nodes)
  ToolsConfig tools;
  FeaturesConfig features;
  FixedConfig fixed;
  std::vector<Perturbation> perturbations;
  TargetConfig target;
  ControllerConfig controller;
  SensorConfig sensor;
  PerceptionConfig perception;
  RobotsConfig robots;
  SafetyOptions safety;  ///< safety.* and tools.max_speed
  IdentifyConfig identify;
  RunOptions run;

  /// What a config does not set (parse_config starts here): the scene of the thesis's
  /// Fig. 3.8 (3D block, M = Q = 3, dense plant, sparse model) with the controller that won
  /// the robustness zoo (twin projected on the markers, quasi-static A, damped inverse
  /// mu = 0.05, no feed-forward; docs/comparison.md).
  static CellConfig defaults();
  /// The thesis's default scenario (Fig. 3.8) with its own law (3.70): defaults() with the
  /// one-period A and b, the Moore-Penrose inverse and the twin open loop.
  static CellConfig thesis_default();
};

}  // namespace msm
