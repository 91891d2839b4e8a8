// identify.enabled: the identification's excitation run on the cell (its robot, its world,
// its sensor) and the fit of the twin's model to what the sensor measured.
#include <algorithm>
#include <cmath>
#include <string>

#include "build_steps.hpp"
#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"

namespace msm {
namespace detail {

/// identify.enabled: the excitation through the cell's robot and sensor (as on a real cell),
/// then the fit of the twin's model to the measured markers.
IdentificationResult identify_on_cell(Cell& cell, const CellConfig& c) {
  const ControlClock& clock = cell.clock;
  const Model& model = cell.stages.twin->model();
  const std::vector<Eigen::Matrix3Xd> u =
      excitation_commands(model.num_manipulated(), c.identify.speed, c.identify.periods, c.identify.settle_periods,
                          clock.period(), model.dim());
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
  IdentificationResult fit =
      identify_dynamics(model.mesh(), model.params(), model.manipulated(), model.fixed(), cell.model_features,
                        clock.period(), clock.model_steps(), u, measured, o);
  cell.phase_wall_s["identify_fit"] = steady_seconds() - fit_start;
  return fit;
}

}  // namespace detail
}  // namespace msm
