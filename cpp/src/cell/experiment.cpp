// Running a config end to end: output folder, log, progress, summary.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "msm/cell/config.hpp"
#include "msm/core/check.hpp"
#include "msm/log/hdf5_log.hpp"

namespace msm {

RunSummary run_experiment(const CellConfig& config, const std::string& out_dir, bool quiet,
                          std::shared_ptr<Plant> plant, std::shared_ptr<Sensor> sensor) {
  Cell cell = build_cell(config);  // a bad config fails here, before anything moves
  if (plant) {
    MSM_CHECK_ARG(plant->num_tools() == cell.controller->num_tools() &&
                      plant->num_features() == cell.controller->num_features(),
                  "the plant given has ", plant->num_tools(), " tools and ", plant->num_features(),
                  " features; the config has ", cell.controller->num_tools(), " and ", cell.controller->num_features());
    cell.plant = std::move(plant);
    if (config.target.mode == "offset") cell.target = cell.plant->features() + config.target.values;
    if (config.target.mode == "teach")
      cell.target = teach_by_showing(*cell.plant, config.target.motions, config.target.settle, config.run.period);
  }
  if (sensor) cell.sensor = std::move(sensor);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  MSM_CHECK_ARG(!ec, "--out: cannot create '", out_dir, "': ", ec.message());
  const std::string yaml = to_yaml(config);
  std::ofstream(out_dir + "/config.yaml") << yaml;
  RunOptions run = config.run;
  if (quiet) run.progress_every = 0;
  else if (run.progress_every == 0) run.progress_every = 1.0;
  if (!quiet) {
    const auto* sim = dynamic_cast<const SimulatedPlant*>(cell.plant.get());
    std::printf("msm_cell: %s: plant %s, model %d nodes, M = %d, Q = %d, controller %s, %.3g s\n",
                config.scenario.c_str(),
                sim ? (std::to_string(sim->model().num_nodes()) + " nodes (dt " + std::to_string(1e3 * sim->model().dt()) +
                       " ms)").c_str()
                    : "external",
                cell.model_mesh.num_nodes(), cell.controller->num_tools(), cell.controller->num_features(),
                cell.controller->name().c_str(), run.duration);
    std::fflush(stdout);
  }
  const Eigen::Matrix3Xd nodes = cell.plant->nodes();
  Hdf5RunLog log(out_dir + "/log.h5", "run", cell.controller->num_tools(), cell.controller->num_features(),
                 static_cast<int>(nodes.cols()), yaml);
  const RunSummary s = run_loop(*cell.plant, *cell.sensor, *cell.controller, cell.target, run, &log, config.scenario);
  std::ofstream(out_dir + "/summary.json") << summary_json(s) << "\n";
  return s;
}

}  // namespace msm
