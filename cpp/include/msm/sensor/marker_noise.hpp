#pragma once
/// @file The imperfections of a marker tracker: noise, dropouts, latency. Applied by the
/// simulated camera (sim/) to the true marker positions; seeded and deterministic.
#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "msm/core/keys.hpp"
#include "msm/sensor/frame_loss.hpp"
#include "msm/sensor/sensor.hpp"

namespace msm {

enum class NoiseType { kNone, kUniform, kGaussian };

struct SensorOptions {
  NoiseType noise = NoiseType::kNone;
  double amplitude = 0.0;  ///< uniform: max |noise| per axis; gaussian: sigma per axis, m
  double dropout = 0.0;    ///< probability that a measurement is missing
  int latency = 0;         ///< periods of delay
  std::uint64_t seed = 1;

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.custom("noise", "string", "", "none | uniform | gaussian", "noise on every coordinate");
    v.number("amplitude", &SensorOptions::amplitude, kNonNegative, "m",
             "uniform: max |noise| per axis; gaussian: sigma");
    v.number("dropout", &SensorOptions::dropout, {0, 0.999, false}, "",
             "probability that a measurement is lost (any sensor.type)");
    v.integer("latency", &SensorOptions::latency, 0, 1000,
              "periods of delay, any sensor.type (a measurement keeps its stamp)");
    v.custom("seed", "integer", "", ">= 0", "the sensor's seed (default: the top-level seed)");
  }
};

/// "none" | "uniform" | "gaussian" and back; an unknown name is an error naming sensor.noise.
const char* noise_name(NoiseType t);
NoiseType noise_type(const std::string& name);

class MarkerNoise {
 public:
  /// Checks the options (the message names the sensor.* key).
  explicit MarkerNoise(SensorOptions options);
  void reset();
  /// The measurement a tracker gives at time t of markers truly at `truth` (3 x K, m): noise
  /// on every coordinate, then the dropout draw and the latency of FrameDelivery (the stamp
  /// is the time the data was taken).
  Measurement apply(const Eigen::Matrix3Xd& truth, double t);
  const SensorOptions& options() const { return options_; }

 private:
  SensorOptions options_;
  std::mt19937_64 rng_;
  FrameDelivery delivery_;
};

}  // namespace msm
