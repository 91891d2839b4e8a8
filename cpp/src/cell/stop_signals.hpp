#pragma once
// SIGINT / SIGTERM during a run (internal to cpp/src/cell): run_experiment holds a StopSignals.

namespace msm::detail {

/// While one lives, SIGINT and SIGTERM ask every phase of a run in progress to stop
/// (msm/core/stop.hpp: the loop at its next period, the phases before it at their next step);
/// another signal 2 s or more after the first, the stop not done yet, ends the process at once
/// with the shell's status for that signal (a phase inside a library, e.g. TetGen meshing
/// millions of nodes, cannot poll the flag; the log keeps what was flushed); a double press of
/// Ctrl-C is one request. Nested ones share the handlers; the previous handlers, Python's
/// included, come back when the last one goes.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};

}  // namespace msm::detail
