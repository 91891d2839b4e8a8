#include "msm/sensor/frame_loss.hpp"

#include <utility>

#include "msm/core/check.hpp"

namespace msm {

FrameDelivery::FrameDelivery(double dropout, int latency) : dropout_(dropout), latency_(latency) {
  MSM_CHECK_ARG(dropout_ >= 0 && dropout_ < 1, "sensor.dropout must be in [0, 1), got ", dropout_);
  MSM_CHECK_ARG(latency_ >= 0, "sensor.latency must be >= 0 periods, got ", latency_);
}

Measurement FrameDelivery::deliver(Measurement m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> coin(0.0, 1.0);
  if (dropout_ > 0 && coin(rng) < dropout_) m.valid = false;
  if (latency_ == 0) return m;
  queue_.push_back(std::move(m));
  if (static_cast<int>(queue_.size()) <= latency_) return Measurement{};  // nothing arrived yet
  Measurement delayed = std::move(queue_.front());
  queue_.pop_front();
  return delayed;
}

namespace {
// Its own stream beside the inner sensor's (seeded from the same sensor.seed).
constexpr std::uint64_t kStream = 0x9E3779B97F4A7C15ull;
}  // namespace

FrameLoss::FrameLoss(std::shared_ptr<Sensor> inner, double dropout, int latency, std::uint64_t seed)
    : inner_(std::move(inner)), delivery_(dropout, latency), seed_(seed), rng_(seed ^ kStream) {
  MSM_CHECK_ARG(inner_ != nullptr, "FrameLoss: no sensor to wrap");
}

void FrameLoss::reset() {
  inner_->reset();
  delivery_.reset();
  rng_.seed(seed_ ^ kStream);
}

}  // namespace msm
