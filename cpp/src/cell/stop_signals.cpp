// SIGINT / SIGTERM during a run (stop_signals.hpp).
#include "stop_signals.hpp"

#include <time.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <mutex>

#include "msm/core/stop.hpp"

namespace msm::detail {

namespace {

/// When the first stop was asked (CLOCK_MONOTONIC ns; clock_gettime is async-signal-safe).
std::atomic<long long> g_first_stop_ns{0};

long long monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

extern "C" void on_stop_signal(int sig) {
  if (!stop_requested()) {
    g_first_stop_ns.store(monotonic_ns());
    request_stop(sig);
  } else if (monotonic_ns() - g_first_stop_ns.load() >= 2000000000LL) {
    ::_exit(128 + sig);
  }
}

std::mutex g_mutex;
int g_depth = 0;
struct sigaction g_old_int {
}, g_old_term{};

}  // namespace

StopSignals::StopSignals() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (g_depth++ > 0) return;
  clear_stop();
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopSignals::~StopSignals() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (--g_depth > 0) return;
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

}  // namespace msm::detail
