#pragma once
/// @file The registries the cell builds its stages from (one per stage kind, keyed by each
/// section's `type`) and what a stage's factory is given besides the config.
#include <memory>
#include <string>
#include <vector>

#include "msm/cell/config.hpp"
#include "msm/core/registry.hpp"

namespace msm {
/// What a stage's factory gets besides the config: the clock and what was built before it.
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
  std::shared_ptr<Sensor> sensor;  ///< sensor.record's recorder: the sensor it records
};

/// A correction held over a control period T pulls a free node (overdamped, velocity f / D_v)
/// K T / D_v times its gap per period: unstable from 2 D_v / T. Throws naming perception.gain.
void check_held_correction_gain(double gain, const StageContext& ctx);

/// The registries the cell builds its stages from, keyed by each section's `type`. A new
/// implementation registers a factory (from C++ or Python) and touches nothing else; an
/// unknown type is an error listing the registered ones.
using ControllerRegistry = Registry<Controller, const CellConfig&, const StageContext&>;
using FeatureRegistry = Registry<Feature, const CellConfig&, const StageContext&>;
using SensorRegistry = Registry<Sensor, const CellConfig&, const StageContext&>;
using PerceptionRegistry = Registry<Perception, const CellConfig&, const StageContext&>;
using RobotRegistry = Registry<Robot, const CellConfig&, const StageContext&>;
ControllerRegistry& controller_registry();
FeatureRegistry& feature_registry();
/// The parts of a features.type: "points+moments" -> {"points", "moments"}; one type -> itself.
std::vector<std::string> feature_parts(const std::string& type);
SensorRegistry& sensor_registry();
PerceptionRegistry& perception_registry();
RobotRegistry& robot_registry();

/// The cell's feature: one registered type, or a mixed vector of several (StackedFeature),
/// each part on its share of the feature points (CellConfig::stacked_points).
std::shared_ptr<Feature> make_feature(const CellConfig& config, const StageContext& ctx);
/// The cell's perception: one registered type, or A+B (SplitPerception): A, built with its
/// own twin correction off, gives the features; B corrects the twin.
std::shared_ptr<Perception> make_perception(const CellConfig& config, const StageContext& ctx);

}  // namespace msm
