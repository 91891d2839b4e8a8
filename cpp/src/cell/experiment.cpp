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
  Cell cell = build_cell(config, plant);  // a bad config fails here, before anything moves
  if (sensor) cell.stages.sensor = std::move(sensor);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  MSM_CHECK_ARG(!ec, "--out: cannot create '", out_dir, "': ", ec.message());
  CellConfig recorded = config;
  if (config.object.shape == "mesh" && config.object.mesh && config.object.mesh->tetrahedra.cols() > 0) {
    // The mesh given in code goes beside the log, so that config.yaml reloads the run.
    const std::string stem = std::filesystem::absolute(out_dir + "/object").string();
    write_tetgen(*config.object.mesh, stem);
    recorded.object.shape = "file";
    recorded.object.file = stem;
    recorded.object.mesh = nullptr;
  }
  const std::string yaml = to_yaml(recorded);
  std::ofstream(out_dir + "/config.yaml") << yaml;
  RunOptions run = config.run;
  if (quiet) run.progress_every = 0;
  else if (run.progress_every == 0) run.progress_every = 1.0;
  const Controller& controller = *cell.stages.controller;
  if (!quiet) {
    const auto* sim = dynamic_cast<const SimulatedPlant*>(&cell.world->plant());
    std::printf("msm_cell: %s: plant %s, model %d nodes, M = %d, Q = %d, controller %s, %.3g s\n",
                config.scenario.c_str(),
                sim ? (std::to_string(sim->model().num_nodes()) + " nodes (dt " + std::to_string(1e3 * sim->model().dt()) +
                       " ms)").c_str()
                    : "external",
                cell.model_mesh.num_nodes(), controller.num_tools(), static_cast<int>(config.features.cols()),
                controller.name().c_str(), run.duration);
    std::fflush(stdout);
  }
  const Eigen::Matrix3Xd nodes = cell.world->plant().nodes();
  Hdf5RunLog log(out_dir + "/log.h5", "run", controller.num_tools(), static_cast<int>(config.features.cols()),
                 static_cast<int>(nodes.cols()), yaml);
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, run, cell.world.get(), &log, config.scenario);
  std::ofstream(out_dir + "/summary.json") << summary_json(s) << "\n";
  return s;
}

}  // namespace msm
