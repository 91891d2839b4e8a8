#include "msm/sensor/marker_noise.hpp"

#include <string>
#include <utility>

#include "msm/core/check.hpp"

namespace msm {

const char* noise_name(NoiseType t) {
  return t == NoiseType::kNone ? "none" : t == NoiseType::kUniform ? "uniform" : "gaussian";
}

NoiseType noise_type(const std::string& v) {
  MSM_CHECK_ARG(v == "none" || v == "uniform" || v == "gaussian",
                "sensor.noise: expected none | uniform | gaussian, got '", v, "'");
  return v == "none" ? NoiseType::kNone : v == "uniform" ? NoiseType::kUniform : NoiseType::kGaussian;
}

namespace {
SensorOptions checked(SensorOptions o) {
  MSM_CHECK_ARG(o.amplitude >= 0, "sensor.amplitude must be >= 0 m, got ", o.amplitude);
  return o;
}
}  // namespace

MarkerNoise::MarkerNoise(SensorOptions options)
    : options_(checked(options)), delivery_(options_.dropout, options_.latency) {
  reset();
}

void MarkerNoise::reset() {
  rng_.seed(options_.seed);
  delivery_.reset();
}

Measurement MarkerNoise::apply(const Eigen::Matrix3Xd& truth, double t) {
  Measurement m;
  m.stamp = t;
  m.markers = truth;
  m.valid = true;
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (Eigen::Index i = 0; i < m.markers.size(); ++i) {
    if (options_.noise == NoiseType::kUniform) m.markers.data()[i] += options_.amplitude * uni(rng_);
    if (options_.noise == NoiseType::kGaussian) m.markers.data()[i] += options_.amplitude * gauss(rng_);
  }
  return delivery_.deliver(std::move(m), rng_);
}

}  // namespace msm
