#include "msm/sensor/marker_noise.hpp"

#include <string>

#include "msm/core/check.hpp"

namespace msm {

const char* noise_name(NoiseType t) {
  return t == NoiseType::kNone ? "none" : t == NoiseType::kUniform ? "uniform" : "gaussian";
}

NoiseType noise_type(const std::string& v) {
  MSM_CHECK_ARG(v == "none" || v == "uniform" || v == "gaussian", "sensor.noise: expected none | uniform | gaussian, got '",
                v, "'");
  return v == "none" ? NoiseType::kNone : v == "uniform" ? NoiseType::kUniform : NoiseType::kGaussian;
}

MarkerNoise::MarkerNoise(SensorOptions options) : options_(options) {
  MSM_CHECK_ARG(options_.amplitude >= 0, "sensor.amplitude must be >= 0 m, got ", options_.amplitude);
  MSM_CHECK_ARG(options_.dropout >= 0 && options_.dropout < 1, "sensor.dropout must be in [0, 1), got ",
                options_.dropout);
  MSM_CHECK_ARG(options_.latency >= 0, "sensor.latency must be >= 0 periods, got ", options_.latency);
  reset();
}

void MarkerNoise::reset() {
  rng_.seed(options_.seed);
  queue_.clear();
}

Measurement MarkerNoise::apply(const Eigen::Matrix3Xd& truth, double t) {
  Measurement m;
  m.stamp = t;
  m.markers = truth;
  std::uniform_real_distribution<double> uni(-1.0, 1.0), coin(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (Eigen::Index i = 0; i < m.markers.size(); ++i) {
    if (options_.noise == NoiseType::kUniform) m.markers.data()[i] += options_.amplitude * uni(rng_);
    if (options_.noise == NoiseType::kGaussian) m.markers.data()[i] += options_.amplitude * gauss(rng_);
  }
  m.valid = !(options_.dropout > 0 && coin(rng_) < options_.dropout);
  if (options_.latency == 0) return m;
  queue_.push_back(m);
  if (static_cast<int>(queue_.size()) <= options_.latency) return Measurement{};  // nothing arrived yet
  Measurement delayed = queue_.front();
  queue_.pop_front();
  return delayed;
}

}  // namespace msm
