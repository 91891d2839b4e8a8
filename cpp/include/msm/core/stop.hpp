#pragma once
/// @file The process's stop request: what SIGINT / SIGTERM ask of every long phase.
///
/// A run installs StopSignals (cell/experiment.cpp); its handler only sets a flag here. Every
/// phase that can take longer than a control period polls it: the loop at each period (it
/// stops the tools and ends "interrupted"), and the phases before the loop (the plant's
/// settling, teaching, the identification's excitation and fit, the model's building) call
/// throw_if_stopped, which unwinds to the run with Interrupted naming the phase.
#include <atomic>
#include <stdexcept>
#include <string>

namespace msm {

/// A phase stopped on request (SIGINT / SIGTERM, or request_stop()).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(std::string phase)
      : std::runtime_error("interrupted during " + phase), phase_(std::move(phase)) {}
  /// "settle", "teach", "identification", "model building", ...
  const std::string& phase() const { return phase_; }

 private:
  std::string phase_;
};

/// The flag the loop polls each period (also what run_loop's `stop` argument points to).
const std::atomic<bool>& stop_flag();
/// Asks every phase to stop; async-signal-safe (a signal handler calls it with its signal).
void request_stop(int signal = 0);
/// The signal that asked (0: none, or asked from code).
int stop_signal();
/// Clears the request (a new run starts).
void clear_stop();
inline bool stop_requested() { return stop_flag().load(std::memory_order_relaxed); }
/// Throws Interrupted(`phase`) when a stop was asked.
inline void throw_if_stopped(const char* phase) {
  if (stop_requested()) throw Interrupted(phase);
}

}  // namespace msm
