// Building a simulated cell from a config: meshes, the clock, the world, and every stage
// through its registry.
#include <algorithm>
#include <cmath>

#include "msm/cell/cell.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"
#include "msm/features/shape.hpp"
#include "msm/sensor/frame_loss.hpp"

namespace msm {

namespace {

Mesh make_mesh(const ObjectConfig& o, int nodes, const char* which) {
  if (o.shape == "mesh") {
    MSM_CHECK_ARG(o.mesh != nullptr, "object.shape is mesh but object.mesh is not set");
    return *o.mesh;
  }
  try {
    if (o.shape == "block") return make_block(o.size, nodes);
    if (o.shape == "disc") return make_disc(o.radius, nodes);
    if (o.shape == "chain") return make_chain(nodes, o.length);
    if (o.shape == "hemisphere") return make_hemisphere(o.radius, nodes);
    return read_tetgen(o.file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(which) + ".nodes / object: " + e.what());
  }
}

/// The mesh's mean spring length at rest, m: how far a point may lie from every node.
double resolution(const Mesh& mesh) {
  double sum = 0;
  for (Eigen::Index s = 0; s < mesh.springs.cols(); ++s)
    sum += (mesh.nodes.col(mesh.springs(1, s)) - mesh.nodes.col(mesh.springs(0, s))).norm();
  return sum / static_cast<double>(std::max<Eigen::Index>(1, mesh.springs.cols()));
}

/// The nearest node of each point; a point farther than the mesh's resolution from every
/// node is off the object: an error naming the key, the point and the distance.
std::vector<int> map_points(const Mesh& mesh, const Eigen::Matrix3Xd& points, const std::string& key = "",
                            const char* which = "") {
  std::vector<int> nodes;
  const double tol = key.empty() ? 0.0 : resolution(mesh);
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const int n = nearest_node(mesh, points.col(i));
    const double d = (mesh.nodes.col(n) - points.col(i)).norm();
    MSM_CHECK_ARG(key.empty() || d <= tol, key, "[", i, "] = (", points.col(i).transpose(), ") is off the object: ", 1e3 * d,
                  " mm from the nearest node of the ", which, " mesh (tolerance ", 1e3 * tol,
                  " mm, its mean spring length)");
    nodes.push_back(n);
  }
  return nodes;
}

void check_distinct(const std::vector<int>& tools, const std::vector<int>& features, const char* mesh) {
  for (size_t a = 0; a < tools.size(); ++a) {
    for (size_t b = a + 1; b < tools.size(); ++b)
      MSM_CHECK_ARG(tools[a] != tools[b], "tools.points[", a, "] and [", b, "] map to the same ", mesh, " node ",
                    tools[a], ": move them apart or refine the mesh");
    for (size_t q = 0; q < features.size(); ++q)
      MSM_CHECK_ARG(tools[a] != features[q], "tools.points[", a, "] and features.points[", q, "] map to the same ",
                    mesh, " node ", tools[a]);
  }
}

ModelParams scaled(const MsmConfig& m) {
  ModelParams p = m.params;
  p.stiffness *= m.stiffness_factor;
  p.damping *= m.damping_factor;
  p.spring_damping *= m.damping_factor;
  p.spring_dampings *= m.damping_factor;
  return p;
}

/// A registry with its built-in types (initialised once, thread-safe as a function-local static).
template <typename R>
R with(const char* what, void (*add)(R&)) {
  R r(what);
  add(r);
  return r;
}

void add_controllers(ControllerRegistry& r) {
  const auto pa = [](bool feedforward_allowed, bool fd) {
    return [=](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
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
      [](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
        MpcOptions o = c.mpc;
        o.gain = c.pa.gain;
        o.feedforward = c.pa.feedforward;
        o.locality = c.pa.locality;
        o.max_speed = c.safety.max_speed;
        o.max_acceleration = c.safety.max_acceleration;
        o.workspace = c.safety.workspace;  // less the margin where the safety layer slows the tools
        if (o.workspace.cols() == 2 &&
            (o.workspace.col(1) - o.workspace.col(0)).minCoeff() > 2 * c.safety.workspace_margin) {
          o.workspace.col(0).array() += c.safety.workspace_margin;
          o.workspace.col(1).array() -= c.safety.workspace_margin;
        }
        if (o.max_stretch == 0) o.max_stretch = c.safety.stretch_soft;
        if (o.max_force == 0) o.max_force = c.safety.force_soft;
        return std::make_shared<MpcController>(ctx.model, ctx.feature, ctx.clock, o);
      },
      "receding horizon over the twin (thesis 6.2.1.3): a QP over H periods of its step response, with speed, "
      "acceleration, workspace, stretch and force bounds (proxsuite)");
  const auto estimator = [](EstimatorKind kind) {
    return [=](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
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
      [](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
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
      [](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Controller> {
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
      [](const CellConfig&, const StageContext& ctx) -> std::shared_ptr<Feature> {
        return std::make_shared<PointFeature>(ctx.model->dim(), ctx.model_features);
      },
      "feature points: s = stacked positions (3.2)");
  // A shape feature of a `dim`-D object; its construction errors name the section.
  const auto shape = [&r](const char* type, int dim, const char* object, auto make, const char* doc) {
    r.add(
        type,
        [=](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Feature> {
          MSM_CHECK_ARG(ctx.model->dim() == dim, "features.type ", type, ": the object must be ", object);
          try {
            return make(c, ctx);
          } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("features: ") + e.what());
          }
        },
        doc);
  };
  shape("contour_fourier", 2, "planar (object.shape disc)",
        [](const CellConfig& c, const StageContext& ctx) {
          return std::make_shared<ContourFourierFeature>(ctx.model_features, c.harmonics);
        },
        "2D contour Fourier descriptors (5.13): centroid and p_c harmonics of rho(theta), features.select surface");
  shape("spherical_fourier", 3, "volumetric",
        [](const CellConfig& c, const StageContext& ctx) {
          return std::make_shared<SphericalFourierFeature>(ctx.model_features, c.harmonics, c.harmonics_phi);
        },
        "3D spherical Fourier descriptors (5.4): centroid and the harmonics p, q of rho(theta, phi); features.select "
        "surface");
  shape("moments", 3, "volumetric",
        [](const CellConfig&, const StageContext& ctx) { return std::make_shared<MomentsFeature>(ctx.model_features); },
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
      [](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Sensor> {
        MSM_CHECK_ARG(ctx.world != nullptr, "sensor.type markers: the simulated camera needs the simulated world "
                      "(run.real_cell builds none)");
        return std::make_shared<MarkerCamera>(ctx.world, c.sensor);
      },
      "simulated marker tracker: true positions + noise, dropouts, latency");
  // The simulated cameras of sensor.type depth and rgbd (colour: rgbd's).
  const auto cameras = [](const char* type, bool colour) {
    return [type, colour](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Sensor> {
      MSM_CHECK_ARG(ctx.world != nullptr, "sensor.type ", type, ": the simulated camera needs the simulated world "
                    "(run.real_cell builds none)");
      DepthCameraOptions o = c.depth;
      o.seed = c.sensor.seed;
      o.colour = colour;
      o.marker_colour = c.image_markers.colour;
      o.marker_radius = c.image_markers.marker_radius;
      o.cameras.clear();
      for (const CameraConfig& cam : c.cameras) o.cameras.push_back(cam.camera());
      return std::make_shared<DepthCamera>(ctx.world, o);
    };
  };
  r.add(
      "external",
      [](const CellConfig&, const StageContext&) -> std::shared_ptr<Sensor> { return std::make_shared<ExternalSensor>(); },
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
      [](const CellConfig& c, const StageContext& ctx) -> std::shared_ptr<Perception> {
        check_held_correction_gain(c.correction.gain, ctx);
        return std::make_shared<MarkerPerception>(ctx.num_points, ctx.model_features, c.correction);
      },
      "marker q is feature point q; perception.gain > 0 pulls the twin onto the markers (4.7)");
}

void add_robots(RobotRegistry& r) {
  r.add(
      "kinematic",
      [](const CellConfig&, const StageContext& ctx) -> std::shared_ptr<Robot> {
        MSM_CHECK_ARG(ctx.world != nullptr, "robots.type kinematic: the simulated tools need the simulated world "
                      "(run.real_cell builds none)");
        return std::make_shared<KinematicTools>(ctx.world);
      },
      "simulated kinematic tools holding the plant");
}

/// target.mode file: the feature points' desired positions from `path`, either the Q points
/// in order or every node of the plant mesh (then read at the feature nodes).
Eigen::Matrix3Xd desired_shape(const std::string& path, const std::vector<int>& features, int plant_nodes) {
  Eigen::Matrix3Xd points;
  try {
    points = read_points(path);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("target.file: ") + e.what());
  }
  const Eigen::Index Q = static_cast<Eigen::Index>(features.size());
  MSM_CHECK_ARG(points.allFinite(), "target.file '", path, "': a non-finite coordinate");
  if (points.cols() == Q) return points;
  MSM_CHECK_ARG(points.cols() == plant_nodes, "target.file '", path, "': ", points.cols(), " points, but the features "
                "have ", Q, " (or give every node of the plant mesh, ", plant_nodes, ")");
  Eigen::Matrix3Xd target(3, Q);
  for (Eigen::Index q = 0; q < Q; ++q) target.col(q) = points.col(features[static_cast<size_t>(q)]);
  return target;
}

/// The cell's feature: one registered type, or a mixed vector of several (StackedFeature),
/// each part on its share of the feature points (CellConfig::stacked_points).
std::shared_ptr<Feature> make_feature(const CellConfig& c, const StageContext& ctx) {
  const std::vector<std::string> parts = feature_parts(c.feature);
  if (parts.size() == 1) return feature_registry().make(c.feature, c, ctx);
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

/// The cell's perception: one registered type, or A+B (SplitPerception): A, built with its
/// own twin correction off, gives the features; B corrects the twin.
std::shared_ptr<Perception> make_perception(const CellConfig& c, const StageContext& ctx) {
  const std::vector<std::string> parts = feature_parts(c.perception);
  if (parts.size() == 1) return perception_registry().make(c.perception, c, ctx);
  MSM_CHECK_ARG(parts.size() == 2, "perception.type '", c.perception, "': one type, or two joined by '+'");
  CellConfig seen = c;
  seen.correction.gain = seen.correction.projection = 0;  // the twin is the second part's
  return std::make_shared<SplitPerception>(perception_registry().make(parts[0], seen, ctx),
                                           perception_registry().make(parts[1], c, ctx));
}

}  // namespace

PinholeCamera CameraConfig::camera() const {
  PinholeCamera c = look_at ? camera_looking_at(position, *look_at) : PinholeCamera{};
  if (!look_at) {
    c.pose.linear() = rotation.norm() > 0 ? Eigen::AngleAxisd(rotation.norm(), rotation.normalized()).toRotationMatrix()
                                          : Eigen::Matrix3d::Identity();
    c.pose.translation() = position;
  }
  c.width = width, c.height = height, c.px = px, c.py = py, c.u0 = u0, c.v0 = v0;
  return c;
}

void check_held_correction_gain(double gain, const StageContext& ctx) {
  const double bound = 2 * ctx.model->params().damping / ctx.clock.period();
  MSM_CHECK_ARG(gain < bound, "perception.gain = ", gain, " N/m: a correction held over the ", ctx.clock.period(),
                " s period is unstable from 2 D_v / T = ", bound, " N/m (the twin's D_v = ", ctx.model->params().damping,
                " N s/m)");
}

std::vector<std::string> feature_parts(const std::string& type) {
  std::vector<std::string> parts;
  size_t from = 0;
  for (size_t plus; (plus = type.find('+', from)) != std::string::npos; from = plus + 1) parts.push_back(type.substr(from, plus - from));
  parts.push_back(type.substr(from));
  return parts;
}

ControllerRegistry& controller_registry() {
  static ControllerRegistry r = with<ControllerRegistry>("controller.type", &add_controllers);
  return r;
}
FeatureRegistry& feature_registry() {
  static FeatureRegistry r = with<FeatureRegistry>("features.type", &add_features);
  return r;
}
SensorRegistry& sensor_registry() {
  static SensorRegistry r = with<SensorRegistry>("sensor.type", &add_sensors);
  return r;
}
PerceptionRegistry& perception_registry() {
  static PerceptionRegistry r = with<PerceptionRegistry>("perception.type", &add_perceptions);
  return r;
}
RobotRegistry& robot_registry() {
  static RobotRegistry r = with<RobotRegistry>("robots.type", &add_robots);
  return r;
}

ControlClock make_clock(const CellConfig& c, const Mesh& model_mesh, const Mesh& plant_mesh) {
  const double dt = c.clock.dt;
  MSM_CHECK_ARG(std::isfinite(dt) && dt > 0, "controller.dt must be > 0 s, got ", dt);
  // The controller's model sub-steps when its parameters are unstable at controller.dt (a
  // stiff or light model): its steps per period grow by the same factor, the period stays.
  const int model_sub = stable_substeps(model_mesh, scaled(c.model), dt);
  // The plant: automatic (the largest stable sub-step dividing dt) or plant.dt.
  int plant_sub = 1;
  const bool fem = c.plant.physics == "fem";
  if (c.plant.params.dt == 0) {
    try {
      plant_sub = fem ? fem_stable_substeps(plant_mesh, c.plant.material, dt)
                      : stable_substeps(plant_mesh, scaled(c.plant), dt);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("plant: ") + e.what());
    }
  } else {
    const double sub = dt / c.plant.params.dt;
    MSM_CHECK_ARG(std::abs(sub - std::round(sub)) < 1e-9 && std::round(sub) >= 1, "plant.dt = ", c.plant.params.dt,
                  " s must divide controller.dt = ", dt, " s");
    plant_sub = static_cast<int>(std::round(sub));
  }
  return ControlClock(dt, c.clock.rho, model_sub, plant_sub);
}

namespace {

/// What can be refused before any mesh is built: the robot's inputs (its registered
/// precheck: the arms' reach), meshes too large to build (run.max_nodes) and an
/// identification that cannot identify.
void check_before_building(const CellConfig& c) {
  robot_registry().precheck(c.robot, c);  // e.g. an arm that cannot reach its tool
  const bool meshed = c.object.shape != "file" && c.object.shape != "mesh";
  for (const auto& [key, nodes, used] : {std::tuple{"plant.nodes", c.plant.nodes, meshed},
                                         std::tuple{"model.nodes", c.model.nodes, meshed && c.model.file.empty()}})
    MSM_CHECK_ARG(!used || nodes <= c.run.max_nodes, key, " = ", nodes, " is above run.max_nodes = ", c.run.max_nodes,
                  ": a mesh that large takes many minutes and gigabytes to build (raise run.max_nodes to build it "
                  "anyway)");
  if (!c.identify.enabled) return;
  const IdentifyOptions& f = c.identify.options;
  MSM_CHECK_ARG(f.fit_stiffness || f.fit_damping || f.fit_spring_damping, "identify.enabled: nothing to fit "
                "(identify.fit_stiffness, identify.fit_damping and identify.fit_spring_damping are all false)");
  MSM_CHECK_ARG(c.sensor.dropout == 0, "identify.enabled: sensor.dropout = ", c.sensor.dropout,
                " loses measurements; the excitation needs every period's (sensor.dropout 0, or identify online: "
                "identify.online)");
  MSM_CHECK_ARG(c.identify.speed <= c.safety.max_speed, "identify.speed = ", c.identify.speed,
                " m/s exceeds tools.max_speed = ", c.safety.max_speed, " m/s");
  // Tool l's axis a moves as a sine of (dim l + a + 1) cycles over the excitation: the
  // highest, dim M, needs more than two periods a cycle to be seen at all.
  const int dim = c.object.shape == "chain" ? 1 : c.object.shape == "disc" ? 2 : 3;  // the meshes' dimension
  const int sines = dim * static_cast<int>(c.tools.cols()), needed = 2 * sines + 1;
  MSM_CHECK_ARG(c.identify.periods >= needed, "identify.periods = ", c.identify.periods, " is too short for ",
                c.tools.cols(), " tools: each tool axis moves as its own sine, up to ", sines,
                " cycles over the excitation, which needs at least ", needed, " periods to be measured");
}

}  // namespace

double plant_cost_estimate(const CellConfig& c, const Mesh& plant_mesh, const ControlClock& clock) {
  double simulated = c.run.duration;
  if (c.plant.params.gravity.squaredNorm() > 0) simulated += c.plant.settle;
  if (c.target.mode == "teach") {
    simulated += c.target.settle;
    for (const ToolMotion& m : c.target.motions) simulated += m.duration;
  }
  if (c.identify.enabled) simulated += (c.identify.periods + c.identify.settle_periods) * clock.period();
  const double rate = c.plant.physics == "fem" ? 1.5e6 : 1e7;
  return simulated / clock.plant_dt() * plant_mesh.num_nodes() / rate;
}

namespace {

void check_plant_cost(const CellConfig& c, double cost, const Mesh& plant_mesh, const ControlClock& clock) {
  MSM_CHECK_ARG(cost <= c.run.max_plant_cost, "the simulated plant would take about ", cost / 60,
                " min (", plant_mesh.num_nodes(), " nodes, a step of ", clock.plant_dt(), " s = controller.dt / ",
                clock.plant_substeps(), " over the run's settling, teaching, identification and run.duration), above "
                "run.max_plant_cost = ", c.run.max_plant_cost, " s: a stiffer or less compressible material "
                "(plant.young, plant.poisson) needs smaller steps; raise run.max_plant_cost to run it anyway");
}

/// Arms that start closer than safety.clearance_hard would stop the run at its first period:
/// bad input, named by the arms' keys.
void check_arms_apart(const Robot& robot, const SafetyOptions& o) {
  if (o.clearance_hard <= 0) return;
  const std::vector<ArmStatus> arms = robot.arm_status();
  for (size_t a = 0; a < arms.size(); ++a)
    for (size_t b = a + 1; b < arms.size(); ++b) {
      if (arms[a].chain.cols() < 2 || arms[b].chain.cols() < 2) continue;
      const double gap = polyline_distance(arms[a].chain, arms[b].chain) - 2 * o.link_radius;
      MSM_CHECK_ARG(gap > o.clearance_hard, "robots.arms[", a, "] and robots.arms[", b, "] start ", gap,
                    " m apart (their links, less safety.link_radius), within safety.clearance_hard = ",
                    o.clearance_hard, " m: the run would stop at its first period (move their bases: "
                    "robots.arms[].position, or their first joints: robots.arms[].joints)");
    }
}

/// `f()` run as the phase `phase` before the loop: a fault in it (not bad input, not a stop)
/// becomes a PhaseFault naming the phase.
template <typename F>
auto in_phase(const char* phase, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const Interrupted&) {
    throw;
  } catch (const PhaseFault&) {
    throw;
  } catch (const std::exception& e) {
    throw PhaseFault(phase, e.what());
  }
}

/// "build": the wall time since `start` less the phases already recorded in `phases`.
double build_time(double start, const std::map<std::string, double>& phases) {
  double others = 0;
  for (const auto& [name, seconds] : phases) others += seconds;
  return steady_seconds() - start - others;
}

/// identify.enabled: the excitation through the cell's robot and sensor (as on a real cell),
/// then the fit of the twin's model to the measured markers.
IdentificationResult identify_on_cell(Cell& cell, const CellConfig& c) {
  const ControlClock& clock = cell.clock;
  const Model& model = cell.stages.twin->model();
  const std::vector<Eigen::Matrix3Xd> u = excitation_commands(
      model.num_manipulated(), c.identify.speed, c.identify.periods, c.identify.settle_periods, clock.period(),
      model.dim());
  Robot& robot = *cell.stages.robot;
  Sensor& sensor = *cell.stages.sensor;
  const double excitation_start = steady_seconds();
  std::vector<Eigen::Matrix3Xd> measured;
  double t = 0;
  const auto measure = [&](size_t k) {
    const Measurement m = sensor.acquire(t);
    MSM_CHECK_ARG(m.valid && m.markers.allFinite(), "identify: the measurement of period ", k,
                  " was lost; the excitation needs every period (sensor.dropout 0 during it)");
    measured.push_back(m.markers);
  };
  measure(0);
  for (size_t k = 0; k < u.size(); ++k) {
    throw_if_stopped("identification");
    robot.send(u[k], t);
    cell.world->advance();
    t += clock.period();
    measure(k + 1);
  }
  robot.send(Eigen::Matrix3Xd::Zero(3, model.num_manipulated()), t);
  cell.identify_excitation_s = t;
  // The features' RMS displacement from the start over the excitation, against what the
  // sensor's noise alone gives (the difference of two noisy measurements: sigma sqrt(6) in 3D).
  double sum = 0;
  for (const Eigen::Matrix3Xd& m : measured) sum += (m - measured.front()).colwise().squaredNorm().sum();
  const double moved = std::sqrt(sum / static_cast<double>(measured.size() * measured.front().cols()));
  const double sigma = c.sensor.noise == NoiseType::kNone      ? 0.0
                       : c.sensor.noise == NoiseType::kUniform ? c.sensor.amplitude / std::sqrt(3.0)
                                                               : c.sensor.amplitude;
  const double noise = sigma * std::sqrt(6.0);
  if (moved < std::max(1e-4, 1.5 * noise))
    throw PhaseFault("identification", "the feature points moved " + std::to_string(1e3 * moved) +
                                           " mm (RMS) during the excitation, against " + std::to_string(1e3 * noise) +
                                           " mm of sensor noise alone: nothing to fit (are they held by fixed.*, or "
                                           "is identify.speed too small?)");
  const double fit_start = steady_seconds();
  cell.phase_wall_s["identify_excitation"] = fit_start - excitation_start;
  IdentifyOptions o = c.identify.options;
  o.settle = model.params().gravity.squaredNorm() > 0 ? c.plant.settle : 0.0;
  IdentificationResult fit = identify_dynamics(model.mesh(), model.params(), model.manipulated(), model.fixed(),
                                               cell.model_features, clock.period(), clock.model_steps(), u, measured, o);
  cell.phase_wall_s["identify_fit"] = steady_seconds() - fit_start;
  return fit;
}

}  // namespace

std::shared_ptr<Sensor> with_frame_loss(std::shared_ptr<Sensor> sensor, const CellConfig& c) {
  if (c.sensor.dropout == 0 && c.sensor.latency == 0) return sensor;
  return std::make_shared<FrameLoss>(std::move(sensor), c.sensor.dropout, c.sensor.latency, c.sensor.seed);
}

Cell build_cell(const CellConfig& c, std::shared_ptr<Plant> plant) {
  const double build_start = steady_seconds();
  check_before_building(c);
  MSM_CHECK_ARG(c.tools.cols() >= 1, "tools.points: at least one tool is needed");
  if (c.feature_select == "surface") {  // the points are the plant mesh's contour or surface nodes
    MSM_CHECK_ARG(c.target.mode == "teach" || c.target.mode == "file", "target.mode: teach or file is needed with "
                  "features.select: surface (the points are chosen here), got ", c.target.mode);
    const Mesh mesh = make_mesh(c.object, c.plant.nodes, "plant");
    std::vector<int> exclude;
    for (Eigen::Index l = 0; l < c.tools.cols(); ++l)
      for (int n : grasped_nodes(mesh, c.tools.col(l), c.grasp_radius)) exclude.push_back(n);
    // A mixed type with points: features.points first, then the surface but those nodes.
    const std::vector<std::string> parts = feature_parts(c.feature);
    const bool stacked = parts.size() > 1 && parts.front() == "points";
    Eigen::Matrix3Xd points(3, 0);
    if (stacked) {
      MSM_CHECK_ARG(c.features.cols() >= 1, "features.points: features.type ", c.feature,
                    " stacks feature points before the descriptor of the surface; none given");
      points = c.features;
      for (int n : map_points(mesh, points, "features.points", "plant")) exclude.push_back(n);
    }
    const double polar_margin = c.polar_margin * 3.14159265358979323846 / 180;
    const std::vector<int> nodes = surface_nodes(mesh, c.feature_count, exclude, polar_margin);
    CellConfig resolved = c;
    resolved.feature_select = "points";
    resolved.stacked_points = stacked ? static_cast<int>(points.cols()) : -1;
    resolved.features.resize(3, points.cols() + static_cast<Eigen::Index>(nodes.size()));
    resolved.features.leftCols(points.cols()) = points;
    for (size_t q = 0; q < nodes.size(); ++q)
      resolved.features.col(points.cols() + static_cast<Eigen::Index>(q)) = mesh.nodes.col(nodes[q]);
    return build_cell(resolved, std::move(plant));
  }
  MSM_CHECK_ARG(c.features.cols() >= 1, "features.points: at least one feature point is needed");
  const bool real = c.run.real_cell;  // no simulated world: the sensor and the robots are real
  if (real) {
    MSM_CHECK_ARG(!plant, "run.real_cell: a simulated plant was given (the real object is the plant)");
    MSM_CHECK_ARG(c.target.mode != "teach", "target.mode teach: teaching by showing moves the simulated plant; on a "
                  "real cell (run.real_cell) give target.offsets, target.positions or target.file");
    MSM_CHECK_ARG(!c.identify.enabled, "identify.enabled: the excitation runs on the simulated plant; on a real cell "
                  "(run.real_cell) identify online (identify.online) or estimate offline (msm_estimate)");
    MSM_CHECK_ARG(c.perturbations.empty(), "perturbations: they push the simulated plant; a real cell (run.real_cell) "
                  "has none to push");
  }
  Cell cell;
  cell.plant_mesh = make_mesh(c.object, c.plant.nodes, "plant");
  if (c.model.file.empty()) {
    cell.model_mesh = make_mesh(c.object, c.model.nodes, "model");
  } else {
    try {
      cell.model_mesh = read_tetgen(c.model.file);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("model.file: ") + e.what());
    }
  }
  cell.plant_features = map_points(cell.plant_mesh, c.features, "features.points", "plant");
  cell.model_tools = map_points(cell.model_mesh, c.tools, "tools.points", "model");
  cell.model_features = map_points(cell.model_mesh, c.features, "features.points", "model");
  check_distinct(map_points(cell.plant_mesh, c.tools, "tools.points", "plant"), cell.plant_features, "plant");
  for (const Perturbation& p : c.perturbations) map_points(cell.plant_mesh, p.point, "perturbations.point", "plant");
  check_distinct(cell.model_tools, cell.model_features, "model");
  for (Eigen::Index l = 0; l < c.tools.cols(); ++l)
    cell.plant_tools.push_back(grasped_nodes(cell.plant_mesh, c.tools.col(l), c.grasp_radius));
  // Fixed nodes: inside any box, or nearest to a fixed point; each box must hold a node of
  // both meshes.
  std::vector<std::pair<std::string, Eigen::Matrix3Xd>> boxes;
  if (c.fixed_box.cols() == 2) boxes.emplace_back("fixed.box", c.fixed_box);
  for (size_t i = 0; i < c.fixed_boxes.size(); ++i)
    boxes.emplace_back("fixed.boxes[" + std::to_string(i) + "]", c.fixed_boxes[i]);
  const auto fixed_nodes = [&](const Mesh& mesh, const char* which) {
    std::vector<unsigned char> is_fixed(static_cast<size_t>(mesh.num_nodes()), 0);
    for (const auto& [key, box] : boxes) {
      int count = 0;
      for (int n = 0; n < mesh.num_nodes(); ++n)
        if ((mesh.nodes.col(n).array() >= box.col(0).array()).all() &&
            (mesh.nodes.col(n).array() <= box.col(1).array()).all()) {
          is_fixed[n] = 1;
          ++count;
        }
      MSM_CHECK_ARG(count > 0, key, ": contains no node of the ", which, " mesh");
    }
    for (int n : map_points(mesh, c.fixed_points, "fixed.points", which)) is_fixed[n] = 1;
    std::vector<int> nodes;
    for (int n = 0; n < mesh.num_nodes(); ++n)
      if (is_fixed[n]) nodes.push_back(n);
    return nodes;
  };
  const std::vector<int> plant_fixed = fixed_nodes(cell.plant_mesh, "plant"),
                         model_fixed = fixed_nodes(cell.model_mesh, "model");
  cell.plant_fixed = plant_fixed;
  cell.model_fixed = model_fixed;

  cell.clock = make_clock(c, cell.model_mesh, cell.plant_mesh);
  const ControlClock& clock = cell.clock;
  if (!plant && !real) {
    cell.plant_cost_s = plant_cost_estimate(c, cell.plant_mesh, clock);
    check_plant_cost(c, cell.plant_cost_s, cell.plant_mesh, clock);
  }
  ModelParams model_params = scaled(c.model);
  model_params.dt = clock.model_dt();
  if (!plant && !real) {
    try {
      in_phase("settle", [&] {
      if (c.plant.physics == "fem") {
        FemParams fp;
        fp.material = c.plant.material;
        fp.dt = clock.plant_dt();
        fp.gravity = c.plant.params.gravity;
        fp.table = c.plant.params.table;
        fp.settle = c.plant.params.gravity.squaredNorm() > 0 ? c.plant.settle : 0.0;
        fp.threads = c.plant.threads;
        plant = std::make_shared<FemPlant>(cell.plant_mesh, fp, cell.plant_tools, cell.plant_features,
                                           c.perturbations, plant_fixed);
      } else {
        ModelParams plant_params = scaled(c.plant);
        plant_params.dt = clock.plant_dt();
        plant = std::make_shared<SimulatedPlant>(cell.plant_mesh, plant_params, cell.plant_tools, cell.plant_features,
                                                 c.perturbations, plant_fixed);
      }
      });
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("plant: ") + e.what());
    }
  } else if (plant) {
    MSM_CHECK_ARG(plant->num_tools() == c.tools.cols() && plant->num_features() == c.features.cols(),
                  "the plant given has ", plant->num_tools(), " tools and ", plant->num_features(),
                  " features; the config has ", c.tools.cols(), " and ", c.features.cols());
  }
  std::shared_ptr<const Model> model;
  try {
    model = std::make_shared<const Model>(cell.model_mesh, model_params, cell.model_tools, model_fixed);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("model: ") + e.what());
  }
  if (!real) {
    cell.world = std::make_shared<SimWorld>(plant, clock, c.tools);
    if (cell.plant_mesh.dim == 3)
      cell.world->set_scene(cell.plant_mesh.triangles, c.plant.params.table, cell.plant_features);
  }
  StageContext ctx{clock, model, std::make_shared<ModelTwin>(model, clock), cell.model_features, nullptr, cell.world,
                   static_cast<int>(c.tools.cols()), static_cast<int>(c.features.cols()), nullptr};
  // Under gravity the twin starts, like the plant, from its settled state.
  if (model_params.gravity.squaredNorm() > 0) in_phase("model settle", [&] { ctx.twin->settle(c.plant.settle); });
  Stages& st = cell.stages;
  st.twin = ctx.twin;
  st.feature = make_feature(c, ctx);
  ctx.feature = st.feature;
  st.controller = controller_registry().make(c.controller, c, ctx);
  st.sensor = sensor_registry().make(c.sensor_type, c, ctx);
  if (!c.record.empty()) {  // the frames written as they are taken (msm::pcl registers "record")
    MSM_CHECK_ARG(sensor_registry().has("record"), "sensor.record: writing depth frames needs msm::pcl (PCL), not built");
    ctx.sensor = st.sensor;
    st.sensor = sensor_registry().make("record", c, ctx);
  }
  if (c.sensor_type != "markers") st.sensor = with_frame_loss(st.sensor, c);  // markers: in MarkerNoise
  st.perception = make_perception(c, ctx);
  st.robot = robot_registry().make(c.robot, c, ctx);
  check_arms_apart(*st.robot, c.safety);
  st.safety = std::make_shared<SafetyFilter>(c.safety, clock, ctx.num_tools);
  if (c.identify.online) {
    OnlineIdentifyOptions o = c.identify.online_options;
    o.fit = c.identify.options;
    st.identifier = std::make_shared<OnlineIdentifier>(model, cell.model_features, clock.model_steps(), o);
  }

  // The feature points at rest: the plant's, or on a real cell the model's (its rest shape is
  // the object's as the cell was set up).
  const Eigen::Matrix3Xd rest = real ? ctx.twin->positions(cell.model_features) : plant->features();
  if (c.target.mode == "offset") {
    MSM_CHECK_ARG(c.target.values.cols() == rest.cols(), "target.offsets: expected ", rest.cols(), " offsets, got ",
                  c.target.values.cols());
    cell.target = rest + c.target.values;
  } else if (c.target.mode == "positions") {
    MSM_CHECK_ARG(c.target.values.cols() == rest.cols(), "target.positions: expected ", rest.cols(), ", got ",
                  c.target.values.cols());
    cell.target = c.target.values;
  } else if (c.target.mode == "file") {
    cell.target = desired_shape(c.target.file, cell.plant_features, cell.plant_mesh.num_nodes());
  } else {
    const double teach_start = steady_seconds();
    cell.target = in_phase("teach", [&] { return teach_by_showing(*plant, c.target.motions, c.target.settle, clock.period()); });
    cell.world->reset();
    cell.phase_wall_s["teach"] = steady_seconds() - teach_start;
  }
  const double start_error = (cell.target - rest).norm();  // the loop's error norm at its first period
  MSM_CHECK_ARG(start_error <= c.run.diverge_error, "target: ", start_error, " m from the object's rest shape (the "
                "error norm over the feature points), beyond run.diverge_error = ", c.run.diverge_error,
                " m: the run would end as diverged at its first period");
  if (c.identify.enabled) {
    const IdentificationResult fit = in_phase("identification", [&] { return identify_on_cell(cell, c); });
    CellConfig identified = c;
    identified.identify.enabled = false;
    identified.model.params = fit.params;
    identified.model.stiffness_factor = identified.model.damping_factor = 1.0;
    plant->reset();  // the excitation brought every tool back; the object back to its rest
    std::map<std::string, double> phases = cell.phase_wall_s;
    phases["build"] = build_time(build_start, cell.phase_wall_s);
    Cell out = build_cell(identified, plant);
    out.identification = fit;
    out.identify_excitation_s = cell.identify_excitation_s;
    for (const auto& [name, seconds] : out.phase_wall_s) phases[name] += seconds;  // the rebuild's, added
    out.phase_wall_s = std::move(phases);
    return out;
  }
  cell.phase_wall_s["build"] = build_time(build_start, cell.phase_wall_s);
  return cell;
}

}  // namespace msm
