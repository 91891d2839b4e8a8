#pragma once
/// @file Crash-safe HDF5 log of a run: one group per run, one row per control period.
///
/// Layout of group /<run>: time (T), command (T, M, 3) m/s, measured (T) 0/1,
/// measurement (T, Q, 3) m (NaN when lost), truth (T, Q, 3), target (T, Q, 3), error (T) m,
/// error_measured (T), rank (T), sigma_min (T), gain (T) 1/s (the PA's lambda, NaN for
/// others), stability_margin (T), reaction (T, M, 3) N,
/// max_stretch (T), saturated (T), safety (T) SafetyBits, slowdown (T), twin_error (T) m,
/// measured_motion (T), prediction_error (T), feature_error (T), hausdorff (T),
/// feature_condition (T), tools (T, M, 3) m, qp_status (T) (-1: no QP; attribute `names`),
/// qp_iterations (T), qp_active (T), qp_time (T) s, qp_slack (T, 3) (stretch m, force N,
/// workspace m; attribute `names`); with arms arm_links (T, A, L, 3) m; with robot
/// events robot_events (T) a bit each, its attribute `bits` naming them in order; nodes
/// (K, N, 3) m with nodes_time (K) and surface (S), the indices of the nodes on the object's
/// surface (for drawing it); with a twin's surface, twin_nodes (K', N', 3) m with
/// twin_nodes_time (K') at the same instants and twin_triangles (F, 3); config (YAML text);
/// summary (JSON text, at the end).
///
/// Crash safety: the file is written in SWMR mode (HDF5 >= 1.10), flushed after every
/// period, so a run killed at any moment leaves a file that h5py opens with
/// `h5py.File(path, "r", swmr=True)` and that holds every completed period.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "msm/log/run_log.hpp"

namespace msm {

class Hdf5RunLog : public RunLogger {
 public:
  /// `twin_triangles` (3 x F, indices into the twin's `twin_nodes` nodes): the twin's surface,
  /// written once, for drawing its snapshots (twin_nodes()); none: no twin series.
  Hdf5RunLog(const std::string& path, const std::string& run, int num_tools, int num_features, int num_nodes,
             const std::string& config_yaml, const RobotLogLayout& robot = {}, int twin_nodes = 0,
             const Eigen::Matrix3Xi& twin_triangles = Eigen::Matrix3Xi(3, 0));
  ~Hdf5RunLog() override;
  Hdf5RunLog(const Hdf5RunLog&) = delete;
  Hdf5RunLog& operator=(const Hdf5RunLog&) = delete;

  void record(const PeriodRecord& r) override;
  void nodes(double time, const Eigen::Matrix3Xd& positions) override;
  void twin_nodes(double time, const Eigen::Matrix3Xd& positions) override;
  /// Its first row in cloud_start, then its points appended to cloud_xyz (K x 3, float),
  /// its time in cloud_time last: a reader sees a cloud when its time is there, and it ends
  /// at the next cloud's start (or at the end of cloud_xyz when there is none yet).
  void cloud(double time, const Eigen::Matrix3Xf& points) override;
  /// The indices of the plant's surface nodes (once, before or between periods).
  void surface(const std::vector<int>& nodes);
  void finish(const RunSummary& summary) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The summary as a JSON object (the fields of summary.json).
std::string summary_json(const RunSummary& s);

}  // namespace msm
