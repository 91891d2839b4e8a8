// Running a config end to end: the run folder (locked, never silently overwritten), log,
// progress, summary; the signals in stop_signals.cpp.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"
#include "msm/log/hdf5_log.hpp"
#include "stop_signals.hpp"

namespace msm {

namespace {

/// An exclusive OS lock on DIR/.lock for the run's lifetime: a second run into the same
/// folder refuses instead of corrupting the log.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir) : path_(dir + "/.lock") {
    fd_ = ::open(path_.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    MSM_CHECK_ARG(fd_ >= 0, "--out: cannot create '", path_, "': ", std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      MSM_CHECK_ARG(false, "--out: another run is writing into '", dir, "' (it holds ", path_, ")");
    }
  }
  ~FolderLock() {
    if (fd_ >= 0) {
      ::unlink(path_.c_str());
      ::close(fd_);  // releases the lock
    }
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

/// The files a run writes into its folder (removed first by an overwrite).
const char* const kRunFiles[] = {"log.h5",     "summary.json", "config.yaml", "error.png", "axes.png",
                                 "points.png", "twin.png",     "object.node", "object.ele"};

/// A run folder that is not empty is refused unless `overwrite` (judged before any work).
void check_folder(const std::string& dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::vector<std::string> present;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.path().filename() != ".lock") present.push_back(e.path().filename().string());
  MSM_CHECK_ARG(present.empty() || overwrite, "--out: '", dir, "' is not empty (it holds ", present.front(),
                present.size() > 1 ? " and " + std::to_string(present.size() - 1) + " more" : std::string(),
                "): give an empty or new folder, or --overwrite to replace the run in it");
}

/// --overwrite: the old run's files removed (once the new run is built: a config that fails
/// to build leaves the old run as it was).
void clear_run_files(const std::string& dir) {
  namespace fs = std::filesystem;
  for (const char* f : kRunFiles) {
    std::error_code ec;
    fs::remove(fs::path(dir) / f, ec);
    MSM_CHECK_ARG(!ec, "--overwrite: cannot remove '", (fs::path(dir) / f).string(), "': ", ec.message());
  }
}

}  // namespace

void write_text_file(const std::string& path, const std::string& text) {
  errno = 0;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
  const size_t n = std::fwrite(text.data(), 1, text.size(), f);
  const int flushed = std::fflush(f);
  const int err = errno;
  const int closed = std::fclose(f);
  if (n != text.size() || flushed != 0 || closed != 0)
    throw std::runtime_error("cannot write '" + path + "': " + std::strerror(err ? err : errno));
}

int exit_code(const RunSummary& s) {
  switch (s.end) {
    case EndReason::kConverged:
      return 0;
    case EndReason::kTimeLimit:
    case EndReason::kDiverged:
      return 1;
    case EndReason::kInterrupted:
      return stop_signal() == SIGTERM ? 143 : 130;
    case EndReason::kFault:
    case EndReason::kSafety:
    case EndReason::kError:
      return 3;
  }
  return 3;
}

namespace {
/// The config as the run folder keeps it: a mesh given in code written beside the log (as
/// TetGen files) so that config.yaml reloads the run.
std::string recorded_yaml(const CellConfig& config, const std::string& out_dir) {
  CellConfig recorded = config;
  if (config.object.shape == "mesh" && config.object.mesh && config.object.mesh->tetrahedra.cols() > 0) {
    const std::string stem = std::filesystem::absolute(out_dir + "/object").string();
    write_tetgen(*config.object.mesh, stem);
    recorded.object.shape = "file";
    recorded.object.file = stem;
    recorded.object.mesh = nullptr;
  }
  return to_yaml(recorded);
}

/// A run that ended before its loop (a stop, or a fault in a phase before it):
/// the run folder gets config.yaml and a summary of no period saying where and why.
RunSummary ended_before_loop(const CellConfig& config, const std::string& out_dir, bool overwrite, EndReason reason,
                             const std::string& detail, const std::string& phase) {
  if (overwrite) clear_run_files(out_dir);
  RunSummary s;
  s.scenario = config.scenario;
  s.controller = config.controller.type;
  s.feature = config.features.type;
  set_end(s, reason, detail);
  s.end_phase = phase;
  write_text_file(out_dir + "/config.yaml", recorded_yaml(config, out_dir));
  write_text_file(out_dir + "/summary.json", summary_json(s) + "\n");
  return s;
}
}  // namespace

namespace {

/// The run's first lines on stdout: what runs, and the identification's fit if any (no program
/// name: msm_cell and msmpy run print the same).
void print_header(const CellConfig& config, const Cell& cell, const Controller& controller, double duration) {
  const auto* sim = cell.world ? dynamic_cast<const SimulatedPlant*>(&cell.world->plant()) : nullptr;
  std::printf("%s: plant %s, model %d nodes, M = %d, Q = %d, controller %s, %.3g s\n", config.scenario.c_str(),
              sim ? (std::to_string(sim->model().num_nodes()) + " nodes (dt " +
                     std::to_string(1e3 * sim->model().dt()) + " ms)")
                        .c_str()
              : cell.plant_cost_s > 0
                  ? (std::to_string(cell.plant_mesh.num_nodes()) + " nodes (at most ~" +
                     std::to_string(static_cast<int>(std::ceil(cell.plant_cost_s))) + " s of plant over the run)")
                        .c_str()
              : cell.world ? "external"
                           : "real (run.real_cell)",
              cell.model_mesh.num_nodes(), controller.num_tools(), static_cast<int>(cell.target.cols()),
              controller.name().c_str(), duration);
  if (cell.identification) {
    const IdentificationResult& r = *cell.identification;
    std::printf(
        "identified k = %.4g N/m, D = %.4g N s/m, c = %.4g N s/m (%d rollouts): one-period "
        "error %.3f -> %.3f mm, trajectory %.3f -> %.3f mm\n",
        r.params.stiffness.maxCoeff(), r.params.damping, r.params.spring_damping, r.evaluations,
        1e3 * r.one_period_before, 1e3 * r.one_period_after, 1e3 * r.trajectory_before, 1e3 * r.trajectory_after);
    if (r.condition > 1e3)
      std::fprintf(stderr,
                   "warning: the identification is poorly conditioned (%.3g): some combination of "
                   "the fitted parameters is barely seen by the excitation (raise identify.speed or "
                   "identify.periods, or fit fewer: identify.fit_*)\n",
                   r.condition);
  }
  std::fflush(stdout);
}

/// The identification's figures in the summary.
void add_identification(RunSummary& s, const Cell& cell) {
  const IdentificationResult& r = *cell.identification;
  s.identified = true;
  s.identify_excitation_s = cell.identify_excitation_s;
  s.identify_one_period_before_m = r.one_period_before;
  s.identify_one_period_after_m = r.one_period_after;
  s.identify_trajectory_before_m = r.trajectory_before;
  s.identify_trajectory_after_m = r.trajectory_after;
  s.identified_stiffness = r.params.stiffness.maxCoeff();
  s.identified_damping = r.params.damping;
  s.identified_spring_damping = r.params.spring_damping;
  s.identify_condition = r.condition;
}

}  // namespace

RunSummary run_experiment(const CellConfig& config, const std::string& out_dir, bool quiet,
                          std::shared_ptr<Plant> plant, std::shared_ptr<Sensor> sensor, bool overwrite) {
  const detail::StopSignals signals;  // SIGINT / SIGTERM from here on: the loop stops the tools, ends "interrupted"
  MSM_CHECK_ARG(sensor || config.sensor.type != "external",
                "sensor.type external: no sensor was given to the run "
                "(msmpy.run(config, out, sensor=...))");
  // The run folder first (in the first second, not after the settling, teaching and
  // identification the build runs): a folder that cannot be used refuses before any work.
  std::error_code ec;
  const bool existed = std::filesystem::exists(out_dir, ec);
  std::filesystem::create_directories(out_dir, ec);
  MSM_CHECK_ARG(!ec, "--out: cannot create '", out_dir, "': ", ec.message());
  MSM_CHECK_ARG(std::filesystem::is_directory(out_dir), "--out: '", out_dir, "' is not a folder");
  std::optional<FolderLock> lock(std::in_place, out_dir);  // before looking inside: no concurrent run interleaves
  check_folder(out_dir, overwrite);
  Cell cell;
  try {
    cell = build_cell(config, plant);  // a bad config fails here, before anything moves
  } catch (const Interrupted& e) {     // SIGINT / SIGTERM while settling, teaching, identifying
    return ended_before_loop(config, out_dir, overwrite, EndReason::kInterrupted, "", e.phase());
  } catch (const PhaseFault& e) {  // e.g. an element inverted by the identification's excitation
    return ended_before_loop(config, out_dir, overwrite, EndReason::kFault, e.what(), e.phase());
  } catch (...) {  // bad input, or a Python plant's type error: raised to the caller as it was
    lock.reset();
    if (!existed) std::filesystem::remove(out_dir, ec);  // the folder made for the run, left empty: not kept
    throw;
  }
  if (sensor) cell.stages.sensor = with_frame_loss(std::move(sensor), config);
  if (overwrite) clear_run_files(out_dir);
  const std::string yaml = recorded_yaml(config, out_dir);
  write_text_file(out_dir + "/config.yaml", yaml);
  RunOptions run = config.run;
  if (quiet)
    run.progress_every = 0;
  else if (run.progress_every == 0)
    run.progress_every = 1.0;
  const Controller& controller = *cell.stages.controller;
  if (!quiet) print_header(config, cell, controller, run.duration);
  const Eigen::Matrix3Xd nodes = cell.world ? cell.world->plant().nodes() : Eigen::Matrix3Xd(3, 0);
  const int twin_nodes = static_cast<int>(cell.stages.twin->data().x.cols());
  const bool twin_surface = twin_nodes == cell.model_mesh.num_nodes();  // the twin's surface, for drawing it
  Hdf5RunLog log(out_dir + "/log.h5", "run", controller.num_tools(), static_cast<int>(cell.target.cols()),
                 static_cast<int>(nodes.cols()), yaml, robot_log_layout(*cell.stages.robot), twin_nodes,
                 twin_surface ? cell.model_mesh.triangles : Eigen::Matrix3Xi(3, 0));
  if (nodes.cols() == cell.plant_mesh.num_nodes()) log.surface(cell.plant_mesh.surface_nodes);
  RunSummary s = run_loop(cell.stages, cell.target, cell.clock, run, cell.world.get(), &log, config.scenario,
                          &stop_flag(), {}, cell.phase_wall_s);
  if (cell.identification) add_identification(s, cell);
  write_text_file(out_dir + "/summary.json", summary_json(s) + "\n");
  return s;
}

}  // namespace msm
