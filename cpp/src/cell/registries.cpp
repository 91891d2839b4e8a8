// The stage registries and their built-in types: every controller, feature, sensor,
// perception and robot a config can name (plugins such as msm::visp and msm::pcl add theirs).
#include <algorithm>
#include <cmath>

#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"
#include "msm/features/shape.hpp"
#include "msm/sensor/frame_loss.hpp"

namespace msm {

namespace {

/// The registry of `what` with its built-in types, made once (thread-safe as a function-local
/// static).
template <typename R, void (*Add)(R&)>
R& built_in(const char* what) {
  static R r = [what] {
    R made(what);
    Add(made);
    return made;
  }();
  return r;
}

void add_controllers(ControllerRegistry& r) {
  const auto pa = [](bool feedforward_allowed, bool fd) {
    return [=](const ControllerConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
      PAOptions o = c.pa;
      o.feedforward = c.pa.feedforward && feedforward_allowed;
      o.finite_difference = fd;
      return std::make_shared<ProposedController>(ctx.model, ctx.feature, ctx.clock, o);
    };
  };
  r.add("pa", pa(true, false), "the proposed approach (3.70): A and b of the twin (tangent rollout)");
  r.add("pa_no_b", pa(false, false), "the PA without the feed-forward term b (Fig. 3.24's ablation)");
  r.add("pa_fd", pa(true, true), "the PA with A and b by finite differences of the twin");
  r.add(
      "mpc",
      [](const ControllerConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
        MpcOptions o = c.mpc;  // its bounds: safety.*'s (controller_section)
        o.gain = c.pa.gain;
        o.feedforward = c.pa.feedforward;
        o.locality = c.pa.locality;
        o.quasi_static = c.pa.quasi_static;
        o.table_contact = c.pa.table_contact;
        o.energy_weight = c.pa.energy_weight;
        return std::make_shared<MpcController>(ctx.model, ctx.feature, ctx.clock, o);
      },
      "receding horizon over the twin (thesis 6.2.1.3): a QP over H periods of its step response, with speed, "
      "acceleration, workspace, stretch and force bounds (proxsuite)");
  const auto estimator = [](EstimatorKind kind) {
    return [=](const ControllerConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
      EstimatorOptions est = c.estimator;
      est.kind = kind;
      est.gain = c.pa.gain;
      est.period = ctx.clock.period();
      est.dim = ctx.model->dim();
      est.pinv_damping = c.pa.pinv_damping;
      return std::make_shared<EstimatedJacobianController>(ctx.num_tools, ctx.num_points, est);
    };
  };
  r.add("broyden", estimator(EstimatorKind::kBroyden), "Broyden update of an explored Jacobian (Navarro-Alarcon 2013)");
  r.add("local_ls", estimator(EstimatorKind::kLocalLS), "local least squares over a window (Zhu 2018)");
  r.add("wls", estimator(EstimatorKind::kWLS), "weighted least squares with a confidence criterion (Lagneau 2020)");
  r.add(
      "pid",
      [](const ControllerConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
        PidOptions pid = c.pid;
        pid.period = ctx.clock.period();
        pid.dim = ctx.model->dim();
        try {
          return std::make_shared<PidController>(ctx.num_tools, ctx.num_points, pid);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(std::string("controller: ") + e.what());
        }
      },
      "tool l driven by the error of feature point l, (4.8)");
  r.add(
      "nearest_p",
      [](const ControllerConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
        PidOptions p;
        p.kp = c.pid.kp;
        p.period = ctx.clock.period();
        p.dim = ctx.model->dim();
        const Mesh& mesh = ctx.model->mesh();
        Eigen::Matrix3Xd tools(3, ctx.num_tools), features(3, ctx.num_points);
        for (int l = 0; l < ctx.num_tools; ++l) tools.col(l) = mesh.nodes.col(ctx.model->manipulated()[l]);
        for (int q = 0; q < ctx.num_points; ++q) features.col(q) = mesh.nodes.col(ctx.model_features[q]);
        return std::make_shared<PidController>(ctx.num_tools, ctx.num_points, p, nearest_features(tools, features));
      },
      "naive P law: each tool moves along the error of the feature point nearest to it (gain controller.kp)");
}

void add_features(FeatureRegistry& r) {
  r.add(
      "points",
      [](const FeaturesConfig&, const StageContext& ctx) -> std::shared_ptr<Feature> {
        return std::make_shared<PointFeature>(ctx.model->dim(), ctx.model_features);
      },
      "feature points: s = stacked positions (3.2)");
  // A shape feature of a `dim`-D object; its construction errors name the section.
  const auto shape = [&r](const char* type, int dim, const char* object, auto make, const char* doc) {
    r.add(
        type,
        [=](const FeaturesConfig& c, const StageContext& ctx) -> std::shared_ptr<Feature> {
          MSM_CHECK_ARG(ctx.model->dim() == dim, "features.type ", type, ": the object must be ", object);
          try {
            return make(c, ctx);
          } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("features: ") + e.what());
          }
        },
        doc);
  };
  shape(
      "contour_fourier", 2, "planar (object.shape disc)",
      [](const FeaturesConfig& c, const StageContext& ctx) {
        return std::make_shared<ContourFourierFeature>(ctx.model_features, c.harmonics);
      },
      "2D contour Fourier descriptors (5.13): centroid and p_c harmonics of rho(theta), features.select surface");
  shape(
      "spherical_fourier", 3, "volumetric",
      [](const FeaturesConfig& c, const StageContext& ctx) {
        return std::make_shared<SphericalFourierFeature>(ctx.model_features, c.harmonics, c.harmonics_phi);
      },
      "3D spherical Fourier descriptors (5.4): centroid and the harmonics p, q of rho(theta, phi); features.select "
      "surface");
  shape(
      "moments", 3, "volumetric",
      [](const FeaturesConfig&, const StageContext& ctx) {
        return std::make_shared<MomentsFeature>(ctx.model_features);
      },
      "3D moments (5.25): centroid, r1, r2, principal axis lengths, theta-u of R R*^T; features.select surface");
}

/// sensor.type external's placeholder until the caller's sensor replaces it.
class ExternalSensor : public Sensor {
 public:
  std::string name() const override { return "external"; }
  Measurement acquire(double) override {
    throw std::invalid_argument("sensor.type external: no sensor was given to the run (msmpy.run(..., sensor=...))");
  }
};

void add_sensors(SensorRegistry& r) {
  r.add(
      "markers",
      [](const SensorConfig& c, const StageContext& ctx) -> std::shared_ptr<Sensor> {
        MSM_CHECK_ARG(ctx.world != nullptr,
                      "sensor.type markers: the simulated camera needs the simulated world "
                      "(run.real_cell builds none)");
        return std::make_shared<MarkerCamera>(ctx.world, c);
      },
      "simulated marker tracker: true positions + noise, dropouts, latency");
  // The simulated cameras of sensor.type depth and rgbd (colour: rgbd's).
  const auto cameras = [](const char* type, bool colour) {
    return [type, colour](const SensorConfig& c, const StageContext& ctx) -> std::shared_ptr<Sensor> {
      MSM_CHECK_ARG(ctx.world != nullptr, "sensor.type ", type,
                    ": the simulated camera needs the simulated world "
                    "(run.real_cell builds none)");
      DepthCameraOptions o = c.depth;  // its markers' look: perception.image_markers' (sensor_section)
      o.seed = c.seed;
      o.colour = colour;
      o.cameras.clear();
      for (const CameraConfig& cam : c.cameras) o.cameras.push_back(cam.camera());
      return std::make_shared<DepthCamera>(ctx.world, o);
    };
  };
  r.add(
      "external",
      [](const SensorConfig&, const StageContext&) -> std::shared_ptr<Sensor> {
        return std::make_shared<ExternalSensor>();
      },
      "the caller's sensor (msmpy.run(config, out, sensor=...), run_experiment's sensor): a real camera's driver, "
      "e.g. msmpy.realsense.RealSenseSensor; a run without one refuses to start");
  r.add("depth", cameras("depth", false),
        "simulated depth cameras: the plant's surface, table and tools in depth images (noise c z^2, dropouts); no "
        "markers (perception.type cloud)");
  r.add("rgbd", cameras("rgbd", true),
        "simulated RGB-D cameras: depth as type depth, and a colour image registered with it (the object textured, "
        "its markers painted at the feature points, lit; perception.type image_markers or cloud)");
}

void add_perceptions(PerceptionRegistry& r) {
  r.add(
      "markers",
      [](const PerceptionConfig& c, const StageContext& ctx) -> std::shared_ptr<Perception> {
        check_held_correction_gain(c.correction.gain, ctx);
        return std::make_shared<MarkerPerception>(ctx.num_points, ctx.model_features, c.correction);
      },
      "marker q is feature point q; perception.gain > 0 pulls the twin onto the markers (4.7)");
}

void add_robots(RobotRegistry& r) {
  r.add(
      "kinematic",
      [](const RobotsConfig&, const StageContext& ctx) -> std::shared_ptr<Robot> {
        MSM_CHECK_ARG(ctx.world != nullptr,
                      "robots.type kinematic: the simulated tools need the simulated world "
                      "(run.real_cell builds none)");
        return std::make_shared<KinematicTools>(ctx.world);
      },
      "simulated kinematic tools holding the plant");
}

}  // namespace

ControllerConfig controller_section(const CellConfig& c) {
  ControllerConfig out = c.controller;
  MpcOptions& o = out.mpc;
  const SafetyOptions& safety = c.safety;
  o.max_speed = safety.max_speed;
  o.max_acceleration = safety.max_acceleration;
  o.workspace = safety.workspace;  // less the margin where the safety layer slows the tools
  if (o.workspace.cols() == 2 && (o.workspace.col(1) - o.workspace.col(0)).minCoeff() > 2 * safety.workspace_margin) {
    o.workspace.col(0).array() += safety.workspace_margin;
    o.workspace.col(1).array() -= safety.workspace_margin;
  }
  if (o.max_stretch == 0) o.max_stretch = safety.stretch_soft;
  if (o.max_force == 0) o.max_force = safety.force_soft;
  return out;
}

SensorConfig sensor_section(const CellConfig& c) {
  SensorConfig out = c.sensor;
  out.depth.marker_colour = c.perception.image_markers.colour;
  out.depth.marker_radius = c.perception.image_markers.marker_radius;
  return out;
}

std::shared_ptr<Feature> make_feature(const FeaturesConfig& c, const StageContext& ctx) {
  const std::vector<std::string> parts = feature_parts(c.type);
  if (parts.size() == 1) return feature_registry().make(c.type, c, ctx);
  std::vector<std::shared_ptr<Feature>> made;
  const auto first = ctx.model_features.begin();
  for (const std::string& type : parts) {
    StageContext part = ctx;
    if (c.stacked_points >= 0)
      part.model_features = type == "points" ? std::vector<int>(first, first + c.stacked_points)
                                             : std::vector<int>(first + c.stacked_points, ctx.model_features.end());
    made.push_back(feature_registry().make(type, c, part));
  }
  return std::make_shared<StackedFeature>(std::move(made));
}

std::shared_ptr<Perception> make_perception(const PerceptionConfig& c, const StageContext& ctx) {
  const std::vector<std::string> parts = feature_parts(c.type);
  if (parts.size() == 1) return perception_registry().make(c.type, c, ctx);
  MSM_CHECK_ARG(parts.size() == 2, "perception.type '", c.type, "': one type, or two joined by '+'");
  PerceptionConfig seen = c;
  seen.correction.gain = seen.correction.projection = 0;  // the twin is the second part's
  return std::make_shared<SplitPerception>(perception_registry().make(parts[0], seen, ctx),
                                           perception_registry().make(parts[1], c, ctx));
}

void check_held_correction_gain(double gain, const StageContext& ctx) {
  const double bound = 2 * ctx.model->params().damping / ctx.clock.period();
  MSM_CHECK_ARG(gain < bound, "perception.gain = ", gain, " N/m: a correction held over the ", ctx.clock.period(),
                " s period is unstable from 2 D_v / T = ", bound,
                " N/m (the twin's D_v = ", ctx.model->params().damping, " N s/m)");
}

std::vector<std::string> feature_parts(const std::string& type) {
  std::vector<std::string> parts;
  size_t from = 0;
  for (size_t plus; (plus = type.find('+', from)) != std::string::npos; from = plus + 1)
    parts.push_back(type.substr(from, plus - from));
  parts.push_back(type.substr(from));
  return parts;
}

ControllerRegistry& controller_registry() { return built_in<ControllerRegistry, &add_controllers>("controller.type"); }
FeatureRegistry& feature_registry() { return built_in<FeatureRegistry, &add_features>("features.type"); }
SensorRegistry& sensor_registry() { return built_in<SensorRegistry, &add_sensors>("sensor.type"); }
PerceptionRegistry& perception_registry() { return built_in<PerceptionRegistry, &add_perceptions>("perception.type"); }
RobotRegistry& robot_registry() { return built_in<RobotRegistry, &add_robots>("robots.type"); }

}  // namespace msm
