#pragma once
/// @file The registries the cell builds its stages from (one per stage kind, keyed by each
/// section's `type`) and what a stage's factory is given besides the config.
#include <memory>
#include <string>
#include <vector>

#include "msm/cell/config.hpp"
#include "msm/core/registry.hpp"

namespace msm {
/// What a stage's factory gets besides its own section of the config: the clock, what the
/// cell built before it, and the few facts of other sections a stage needs (the cell reads
/// them once; a factory reads no section but its own).
struct StageContext {
  ControlClock clock;
  std::shared_ptr<const Model> model;  ///< the twin's model
  std::shared_ptr<ModelTwin> twin;
  std::vector<int> model_features;         ///< the twin's nodes of the feature points
  std::shared_ptr<const Feature> feature;  ///< built before the controller
  std::shared_ptr<SimWorld> world;         ///< the simulated world (sensors and robots of sim/)
  int num_tools = 0, num_points = 0;
  /// The feature points at rest (3 x Q, m): in a simulated cell the plant's (its markers'
  /// nodes, where the truth is), on a real cell features.points.
  Eigen::Matrix3Xd feature_rest;
  Eigen::Matrix3Xd tool_points;    ///< tools.points (3 x M, m): where each tool holds the object
  std::shared_ptr<Sensor> sensor;  ///< sensor.record's recorder: the sensor it records
  /// The whole config, for the factories written in Python alone (msmpy.register_*: their
  /// factory(config, ...) predates the sections); a C++ factory reads its section.
  const CellConfig* config = nullptr;
};

/// A correction held over a control period T pulls a free node (overdamped, velocity f / D_v)
/// K T / D_v times its gap per period: unstable from 2 D_v / T. Throws naming perception.gain.
void check_held_correction_gain(double gain, const StageContext& ctx);

/// The registries the cell builds its stages from, keyed by each section's `type`. A new
/// implementation registers a factory (from C++ or Python) and touches nothing else; an
/// unknown type is an error listing the registered ones.
/// A factory gets its section (controller.*, features.*, ...) as the cell resolved it (what a
/// section borrows from another is copied in first: controller_section(), sensor_section())
/// and the StageContext.
using ControllerRegistry = Registry<Controller, const ControllerConfig&, const StageContext&>;
using FeatureRegistry = Registry<Feature, const FeaturesConfig&, const StageContext&>;
using SensorRegistry = Registry<Sensor, const SensorConfig&, const StageContext&>;
using PerceptionRegistry = Registry<Perception, const PerceptionConfig&, const StageContext&>;
using RobotRegistry = Registry<Robot, const RobotsConfig&, const StageContext&>;
ControllerRegistry& controller_registry();
FeatureRegistry& feature_registry();
/// The parts of a features.type: "points+moments" -> {"points", "moments"}; one type -> itself.
std::vector<std::string> feature_parts(const std::string& type);
SensorRegistry& sensor_registry();
PerceptionRegistry& perception_registry();
RobotRegistry& robot_registry();

/// controller.* as its factories get it: the MPC's bounds (speed, acceleration, workspace less
/// the margin where the safety layer slows the tools, and where it sets none, stretch and
/// force) from safety.*.
ControllerConfig controller_section(const CellConfig& config);
/// sensor.* as its factories get it: the simulated colour camera paints the markers as
/// perception.image_markers looks for them (colour, radius).
SensorConfig sensor_section(const CellConfig& config);

/// The cell's feature: one registered type, or a mixed vector of several (StackedFeature),
/// each part on its share of the feature points (FeaturesConfig::stacked_points).
std::shared_ptr<Feature> make_feature(const FeaturesConfig& features, const StageContext& ctx);
/// The cell's perception: one registered type, or A+B (SplitPerception): A, built with its
/// own twin correction off, gives the features; B corrects the twin.
std::shared_ptr<Perception> make_perception(const PerceptionConfig& perception, const StageContext& ctx);

}  // namespace msm
