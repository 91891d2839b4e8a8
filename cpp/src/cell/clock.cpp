// The cell's clock (controller.dt and rho, with the model's and the plant's sub-steps), the
// plant's estimated cost over a run, and the cameras a config places.
#include <algorithm>
#include <cmath>

#include "build_steps.hpp"
#include "msm/core/check.hpp"

namespace msm {
namespace detail {

ModelParams scaled(const MsmConfig& m) {
  ModelParams p = m.params;
  p.stiffness *= m.stiffness_factor;
  p.damping *= m.damping_factor;
  p.spring_damping *= m.damping_factor;
  p.spring_dampings *= m.damping_factor;
  return p;
}

void check_plant_cost(const CellConfig& c, double cost, const Mesh& plant_mesh, const ControlClock& clock) {
  MSM_CHECK_ARG(cost <= c.run.max_plant_cost, "the simulated plant would take about ", cost / 60, " min (",
                plant_mesh.num_nodes(), " nodes, a step of ", clock.plant_dt(), " s = controller.dt / ",
                clock.plant_substeps(),
                " over the run's settling, teaching, identification and run.duration), above "
                "run.max_plant_cost = ",
                c.run.max_plant_cost,
                " s: a stiffer or less compressible material "
                "(plant.young, plant.poisson) needs smaller steps; raise run.max_plant_cost to run it anyway");
}

}  // namespace detail

using detail::scaled;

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

ControlClock make_clock(const CellConfig& c, const Mesh& model_mesh, const Mesh& plant_mesh) {
  const double dt = c.controller.clock.dt;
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
  return ControlClock(dt, c.controller.clock.rho, model_sub, plant_sub);
}

double plant_cost_estimate(const CellConfig& c, const Mesh& plant_mesh, const ControlClock& clock) {
  double simulated = c.run.duration;
  if (c.plant.params.gravity.squaredNorm() > 0) simulated += c.plant.settle;
  if (c.target.mode == "teach") {
    simulated += c.target.settle;
    for (const ToolMotion& m : c.target.motions) simulated += m.duration;
  }
  if (c.identify.enabled) simulated += (c.identify.periods + c.identify.settle_periods) * clock.period();
  const double rate = c.plant.physics == "fem" ? 6e6 : 1e7;  // FEM: ~1e7 measured (2026-12-24), a margin kept
  return simulated / clock.plant_dt() * plant_mesh.num_nodes() / rate;
}

}  // namespace msm
