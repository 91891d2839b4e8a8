#pragma once
/// @file Running a config into a run folder (log, summary, config), and its exit status.
#include <memory>
#include <string>

#include "msm/cell/config.hpp"
#include "msm/cell/loop.hpp"

namespace msm {
/// Runs a config: builds the cell (with `plant` / `sensor` replacing the simulated ones if
/// given), writes `out_dir`/log.h5 (crash-safe), summary.json and config.yaml.
/// The run folder must be new or empty unless `overwrite` (then the old run's files are
/// removed first); it is locked (an OS lock on `out_dir`/.lock) for the run's lifetime, so a
/// second run into it refuses. Every file write is checked (the error names the file and the
/// OS reason). SIGINT / SIGTERM during the run stop the tools at the next period and end it
/// with end_reason "interrupted".
RunSummary run_experiment(const CellConfig& config, const std::string& out_dir, bool quiet,
                          std::shared_ptr<Plant> plant = nullptr, std::shared_ptr<Sensor> sensor = nullptr,
                          bool overwrite = false);

/// The exit status of a run: 0 converged, 1 not converged (time limit, diverged), 3 a fault
/// (fault:, error:, safety: end reasons), 130 / 143 interrupted by SIGINT / SIGTERM. (2 is a
/// bad input, before the run.)
int exit_code(const RunSummary& summary);

/// Writes `text` to `path`, checked: std::runtime_error("cannot write '<path>': <OS reason>").
void write_text_file(const std::string& path, const std::string& text);

}  // namespace msm
