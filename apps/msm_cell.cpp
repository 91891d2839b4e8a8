// msm_cell CONFIG --out DIR [--overwrite] [--quiet]: runs a cell experiment from a YAML config
// (simulated cell by default), writing DIR/log.h5 (crash-safe), DIR/summary.json and
// DIR/config.yaml.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "msm/cell/config.hpp"
#include "msm/log/hdf5_log.hpp"
#ifdef MSM_HAVE_VISP
#include "msm/visp/servo.hpp"
#endif
#ifdef MSM_HAVE_PCL
#include "msm/pcl/cloud_tracking.hpp"
#endif

namespace {
int usage(FILE* f) {
  std::fprintf(f,
               "usage: msm_cell CONFIG.yaml --out DIR [--overwrite] [--quiet]\n"
               "  Runs the experiment described by CONFIG (see examples/) and writes\n"
               "  DIR/log.h5, DIR/summary.json and DIR/config.yaml. DIR must be new or empty\n"
               "  unless --overwrite (the old run's files are then removed first).\n"
               "  SIGINT / SIGTERM stop the tools, finish the log and the summary (interrupted).\n"
               "  Exit status: 0 converged, 1 not converged (time limit, diverged), 2 bad usage or\n"
               "  input, 3 a fault during the run (fault, safety stop, error, a file that cannot be\n"
               "  written), 130 / 143 interrupted by SIGINT / SIGTERM.\n");
  return f == stdout ? 0 : 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string config, out;
  bool quiet = false, overwrite = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") return usage(stdout);
    if (a == "--quiet" || a == "-q") {
      quiet = true;
    } else if (a == "--overwrite") {
      overwrite = true;
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (!a.empty() && a[0] != '-' && config.empty()) {
      config = a;
    } else {
      std::fprintf(stderr, "msm_cell: unexpected argument '%s'\n", a.c_str());
      return usage(stderr);
    }
  }
  if (config.empty() || out.empty()) return usage(stderr);
  try {
#ifdef MSM_HAVE_VISP
    msm::register_visp_stages();  // controller.type visp_servo
#endif
#ifdef MSM_HAVE_PCL
    msm::register_pcl_stages();  // perception.type cloud
#endif
    const msm::CellConfig cfg = msm::load_config(config);
    const msm::RunSummary s = msm::run_experiment(cfg, out, quiet, nullptr, nullptr, overwrite);
    if (!quiet) std::printf("%s\n", msm::summary_json(s).c_str());
    return msm::exit_code(s);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "msm_cell: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "msm_cell: error: %s\n", e.what());
    return 3;
  }
}
