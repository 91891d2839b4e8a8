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

/// When the first signal of this run came (CLOCK_MONOTONIC ns; clock_gettime is
/// async-signal-safe); 0: none yet (a stop asked by code, request_stop, is not one).
std::atomic<long long> g_first_stop_ns{0};
static_assert(std::atomic<long long>::is_always_lock_free, "read and written in a signal handler");

long long monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<long long>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}

extern "C" void on_stop_signal(int sig) {
  const long long now = monotonic_ns(), first = g_first_stop_ns.load();
  if (first == 0) {
    g_first_stop_ns.store(now);
    request_stop(sig);
  } else if (now - first >= 2000000000LL) {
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
  g_first_stop_ns.store(0);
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
