// Building a simulated cell from a config: meshes, the clock, the world, and every stage
// through its registry.
#include <algorithm>
#include <cmath>

#include "build_steps.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/cell/registries.hpp"
#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"
#include "msm/features/shape.hpp"
#include "msm/sensor/frame_loss.hpp"

namespace msm {

using namespace detail;

namespace {

/// Arms that start closer than safety.clearance_hard would stop the run at its first period:
/// bad input, named by the arms' keys.
void check_arms_apart(const Robot& robot, const SafetyOptions& o) {
  if (o.clearance_hard <= 0) return;
  const std::vector<ArmStatus> arms = robot.arm_status();
  for (size_t a = 0; a < arms.size(); ++a)
    for (size_t b = a + 1; b < arms.size(); ++b) {
      if (arms[a].chain.cols() < 2 || arms[b].chain.cols() < 2) continue;
      const double gap = polyline_distance(arms[a].chain, arms[b].chain) - 2 * o.link_radius;
      MSM_CHECK_ARG(
          gap > o.clearance_hard, "robots.arms[", a, "] and robots.arms[", b, "] start ", gap,
          " m apart (their links, less safety.link_radius), within safety.clearance_hard = ", o.clearance_hard,
          " m: the run would stop at its first period (move their bases: "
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

}  // namespace

std::shared_ptr<Sensor> with_frame_loss(std::shared_ptr<Sensor> sensor, const CellConfig& c) {
  if (c.sensor.dropout == 0 && c.sensor.latency == 0) return sensor;
  return std::make_shared<FrameLoss>(std::move(sensor), c.sensor.dropout, c.sensor.latency, c.sensor.seed);
}

namespace {

/// run.real_cell: what only the simulated world has is refused.
void check_real_cell(const CellConfig& c, const std::shared_ptr<Plant>& plant) {
  MSM_CHECK_ARG(!plant, "run.real_cell: a simulated plant was given (the real object is the plant)");
  MSM_CHECK_ARG(c.target.mode != "teach",
                "target.mode teach: teaching by showing moves the simulated plant; on a "
                "real cell (run.real_cell) give target.offsets, target.positions or target.file");
  MSM_CHECK_ARG(!c.identify.enabled,
                "identify.enabled: the excitation runs on the simulated plant; on a real cell "
                "(run.real_cell) identify online (identify.online) or estimate offline (msm_estimate)");
  MSM_CHECK_ARG(c.perturbations.empty(),
                "perturbations: they push the simulated plant; a real cell (run.real_cell) "
                "has none to push");
}

/// The simulated plant of plant.physics (FEM or MSM), settled under gravity (the phase
/// "settle"); its errors are named plant:.
std::shared_ptr<Plant> make_plant(const Cell& cell, const CellConfig& c) {
  const ControlClock& clock = cell.clock;
  try {
    return in_phase("settle", [&]() -> std::shared_ptr<Plant> {
      if (c.plant.physics == "fem") {
        FemParams fp;
        fp.material = c.plant.material;
        fp.dt = clock.plant_dt();
        fp.gravity = c.plant.params.gravity;
        fp.table = c.plant.params.table;
        fp.settle = c.plant.params.gravity.squaredNorm() > 0 ? c.plant.settle : 0.0;
        fp.threads = c.plant.threads;
        fp.inversion = c.plant.inversion == "recover" ? FemInversion::kRecover : FemInversion::kFault;
        return std::make_shared<FemPlant>(cell.plant_mesh, fp, cell.plant_tools, cell.plant_features, c.perturbations,
                                          cell.plant_fixed);
      }
      ModelParams plant_params = scaled(c.plant);
      plant_params.dt = clock.plant_dt();
      return std::make_shared<SimulatedPlant>(cell.plant_mesh, plant_params, cell.plant_tools, cell.plant_features,
                                              c.perturbations, cell.plant_fixed);
    });
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("plant: ") + e.what());
  }
}

/// The twin's model at the clock's model step; its errors are named model:.
std::shared_ptr<const Model> make_model(const Cell& cell, const CellConfig& c) {
  ModelParams params = scaled(c.model);
  params.dt = cell.clock.model_dt();
  try {
    return std::make_shared<const Model>(cell.model_mesh, params, cell.model_tools, cell.model_fixed);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("model: ") + e.what());
  }
}

/// Every stage of the loop from its registry, each after those it is built on.
void build_stages(Cell& cell, const CellConfig& c, StageContext& ctx) {
  Stages& st = cell.stages;
  st.twin = ctx.twin;
  st.feature = make_feature(c.features, ctx);
  ctx.feature = st.feature;
  st.controller = controller_registry().make(c.controller.type, controller_section(c), ctx);
  const SensorConfig sensor = sensor_section(c);
  st.sensor = sensor_registry().make(c.sensor.type, sensor, ctx);
  if (!c.sensor.record.empty()) {  // the frames written as they are taken (msm::pcl registers "record")
    MSM_CHECK_ARG(sensor_registry().has("record"),
                  "sensor.record: writing depth frames needs msm::pcl (PCL), not built");
    ctx.sensor = st.sensor;
    st.sensor = sensor_registry().make("record", sensor, ctx);
  }
  if (c.sensor.type != "markers") st.sensor = with_frame_loss(st.sensor, c);  // markers: in MarkerNoise
  st.perception = make_perception(c.perception, ctx);
  st.robot = robot_registry().make(c.robots.type, c.robots, ctx);
  check_arms_apart(*st.robot, c.safety);
  st.safety = std::make_shared<SafetyFilter>(c.safety, cell.clock, ctx.num_tools);
  if (c.identify.online) {
    OnlineIdentifyOptions o = c.identify.online_options;
    o.fit = c.identify.options;
    st.identifier = std::make_shared<OnlineIdentifier>(ctx.model, cell.model_features, cell.clock.model_steps(), o);
  }
}

/// cell.target by target.mode, from the feature points at rest `rest`: offsets from them,
/// positions, a file, or taught on the plant (the phase "teach"); refused when the loop would
/// end as diverged at its first period.
void set_target(Cell& cell, const CellConfig& c, Plant* plant, const Eigen::Matrix3Xd& rest) {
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
    cell.target = in_phase("teach", [&] {
      return teach_by_showing(*plant, c.target.motions, c.target.settle, cell.clock.period(),
                              c.target.min_displacement);
    });
    cell.world->reset();
    cell.phase_wall_s["teach"] = steady_seconds() - teach_start;
  }
  if (cell.plant_mesh.dim == 2) {  // a planar object moves in its plane: a target off it is out of reach
    // Points given as positions (a measured shape, `msmpy shape`) carry the sensor's noise in z:
    // within 1 mm they are put on the plane.
    const bool measured = c.target.mode == "positions" || c.target.mode == "file";
    const std::string key = c.target.mode == "offset"      ? "target.offsets (their z must be 0)"
                            : c.target.mode == "positions" ? "target.positions"
                            : c.target.mode == "file"      ? "target.file '" + c.target.file + "'"
                                                           : "target (taught)";
    for (Eigen::Index q = 0; q < cell.target.cols(); ++q) {
      const double dz = cell.target(2, q) - rest(2, q);
      if (measured && std::abs(dz) <= 1e-3) cell.target(2, q) = rest(2, q);
      MSM_CHECK_ARG(std::abs(cell.target(2, q) - rest(2, q)) <= 1e-9, key, ": feature point ", q, " is ", 1e3 * dz,
                    " mm off the plane of the planar object (", c.object.shape, ", z = ", rest(2, q),
                    " m): it moves in that plane only", measured ? " (within 1 mm a point is put on it)" : "");
    }
  }
  const double start_error = (cell.target - rest).norm();  // the loop's error norm at its first period
  MSM_CHECK_ARG(start_error <= c.run.diverge_error, "target: ", start_error,
                " m from the object's rest shape (the "
                "error norm over the feature points), beyond run.diverge_error = ",
                c.run.diverge_error, " m: the run would end as diverged at its first period");
}

/// identify.enabled: the fit on `cell`, then the cell built again with the fitted model on the
/// same plant, brought back to rest; the phases' wall times of both builds added up.
Cell rebuilt_with_identification(Cell& cell, const CellConfig& c, std::shared_ptr<Plant> plant, double build_start) {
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

}  // namespace

Cell build_cell(const CellConfig& c, std::shared_ptr<Plant> plant) {
  const double build_start = steady_seconds();
  check_before_building(c);
  MSM_CHECK_ARG(c.tools.points.cols() >= 1, "tools.points: at least one tool is needed");
  if (c.features.select == "surface") return build_cell(with_surface_features(c), std::move(plant));
  MSM_CHECK_ARG(c.features.points.cols() >= 1, "features.points: at least one feature point is needed");
  const bool real = c.run.real_cell;  // no simulated world: the sensor and the robots are real
  if (real) check_real_cell(c, plant);
  Cell cell;
  lay_out(cell, c);
  cell.clock = make_clock(c, cell.model_mesh, cell.plant_mesh);
  if (!plant && !real) {
    cell.plant_cost_s = plant_cost_estimate(c, cell.plant_mesh, cell.clock);
    check_plant_cost(c, cell.plant_cost_s, cell.plant_mesh, cell.clock);
    plant = make_plant(cell, c);
  } else if (plant) {
    MSM_CHECK_ARG(plant->num_tools() == c.tools.points.cols() && plant->num_features() == c.features.points.cols(),
                  "the plant given has ", plant->num_tools(), " tools and ", plant->num_features(),
                  " features; the config has ", c.tools.points.cols(), " and ", c.features.points.cols());
  }
  const std::shared_ptr<const Model> model = make_model(cell, c);
  if (!real) {
    cell.world = std::make_shared<SimWorld>(plant, cell.clock, c.tools.points);
    if (cell.plant_mesh.dim == 3)
      cell.world->set_scene(cell.plant_mesh.triangles, c.plant.params.table, cell.plant_features);
  }
  StageContext ctx{cell.clock,
                   model,
                   std::make_shared<ModelTwin>(model, cell.clock),
                   cell.model_features,
                   nullptr,
                   cell.world,
                   static_cast<int>(c.tools.points.cols()),
                   static_cast<int>(c.features.points.cols()),
                   real ? c.features.points : plant->features(),
                   c.tools.points,
                   nullptr,
                   &c};
  // Under gravity the twin starts, like the plant, from its settled state.
  if (model->params().gravity.squaredNorm() > 0) in_phase("model settle", [&] { ctx.twin->settle(c.plant.settle); });
  build_stages(cell, c, ctx);
  // The feature points at rest: the plant's, or on a real cell the model's (its rest shape is
  // the object's as the cell was set up).
  const Eigen::Matrix3Xd rest = real ? ctx.twin->positions(cell.model_features) : plant->features();
  set_target(cell, c, plant.get(), rest);
  if (c.identify.enabled) return rebuilt_with_identification(cell, c, plant, build_start);
  cell.phase_wall_s["build"] = build_time(build_start, cell.phase_wall_s);
  return cell;
}

}  // namespace msm
