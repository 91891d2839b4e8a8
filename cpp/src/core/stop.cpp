#include "msm/core/stop.hpp"

namespace msm {
namespace {
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free && std::atomic<int>::is_always_lock_free,
              "the stop flag is set from a signal handler");
}  // namespace

const std::atomic<bool>& stop_flag() { return g_stop; }
void request_stop(int signal) {
  g_signal.store(signal);
  g_stop.store(true);
}
int stop_signal() { return g_signal.load(); }
void clear_stop() {
  g_stop.store(false);
  g_signal.store(0);
}
}  // namespace msm
