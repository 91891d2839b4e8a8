#pragma once
/// @file What is lost or late between a sensor and the loop: sensor.dropout and
/// sensor.latency, the same rule for every sensor (the marker tracker applies it after its
/// noise, FrameLoss around any other sensor). Seeded and deterministic.
#include <deque>
#include <memory>
#include <random>
#include <string>

#include "msm/sensor/sensor.hpp"

namespace msm {

/// A dropout draw, then `latency` periods of delay (a measurement keeps its stamp: the time
/// its data was taken). The draw uses the caller's generator, so a sensor keeps one stream.
class FrameDelivery {
 public:
  /// Checks the options (the message names sensor.dropout / sensor.latency).
  FrameDelivery(double dropout, int latency);
  void reset() { queue_.clear(); }
  /// What arrives this period when `m` was taken: `m` (valid unless dropped), or an older
  /// one under latency, or nothing yet (an invalid Measurement) while the delay fills.
  Measurement deliver(Measurement m, std::mt19937_64& rng);
  bool active() const { return dropout_ > 0 || latency_ > 0; }

 private:
  double dropout_;
  int latency_;
  std::deque<Measurement> queue_;
};

/// Any sensor with sensor.dropout and sensor.latency applied to what it gives.
class FrameLoss : public Sensor {
 public:
  FrameLoss(std::shared_ptr<Sensor> inner, double dropout, int latency, std::uint64_t seed);
  std::string name() const override { return inner_->name(); }
  void reset() override;
  Measurement acquire(double t) override { return delivery_.deliver(inner_->acquire(t), rng_); }

 private:
  std::shared_ptr<Sensor> inner_;
  FrameDelivery delivery_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;
};

}  // namespace msm
