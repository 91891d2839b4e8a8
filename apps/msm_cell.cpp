// msm_cell CONFIG --out DIR [--overwrite] [--quiet]: runs a cell experiment from a YAML config
// (simulated cell by default), writing DIR/log.h5 (crash-safe), DIR/summary.json and
// DIR/config.yaml.
#include <cstdio>
#include <string>

#include "command_line.hpp"

#include "msm/cell/config_io.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/log/hdf5_log.hpp"
#ifdef MSM_HAVE_VISP
#include "msm/visp/servo.hpp"
#endif
#ifdef MSM_HAVE_PCL
#include "msm/pcl/cloud_tracking.hpp"
#endif

namespace {
void usage(FILE* f) {
  std::fprintf(f,
               "usage: msm_cell CONFIG.yaml --out DIR [--overwrite] [--quiet]\n"
               "  Runs the experiment described by CONFIG (see examples/) and writes\n"
               "  DIR/log.h5, DIR/summary.json and DIR/config.yaml. DIR must be new or empty\n"
               "  unless --overwrite (the old run's files are removed once the new cell is built).\n"
               "  SIGINT / SIGTERM stop the tools, finish the log and the summary (interrupted), in\n"
               "  every phase (settling, teaching, identification, servoing); another 2 s later exits at once.\n"
               "  Exit status: 0 converged, 1 not converged (time limit, diverged), 2 bad usage or\n"
               "  input, 3 a fault during the run or a phase before it (fault, safety stop, error, a\n"
               "  file that cannot be written), 130 / 143 interrupted by SIGINT / SIGTERM.\n");
}
}  // namespace

int main(int argc, char** argv) {
  return msm::app::run("msm_cell", argc, argv, usage, [](msm::app::CommandLine& a) {
    const bool quiet = a.flag("--quiet", "-q"), overwrite = a.flag("--overwrite");
    const std::string out = a.text("--out");
    const std::string config = a.positional();
    a.done();
    if (config.empty()) throw msm::app::UsageError("CONFIG.yaml is required");
#ifdef MSM_HAVE_VISP
    msm::register_visp_stages();  // controller.type visp_servo
#endif
#ifdef MSM_HAVE_PCL
    msm::register_pcl_stages();  // perception.type cloud
#endif
    const msm::CellConfig cfg = msm::load_config(config);
    const msm::RunSummary s = msm::run_experiment(cfg, out, quiet, nullptr, nullptr, overwrite);
    if (!quiet) std::printf("%s\n", msm::summary_json(s).c_str());
    if (s.end_phase != "servo")
      std::fprintf(stderr, "msm_cell: %s (during %s, before servoing)\n", s.end_reason.c_str(), s.end_phase.c_str());
    return msm::exit_code(s);
  });
}
