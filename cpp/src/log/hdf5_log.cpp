#include "msm/log/hdf5_log.hpp"

#include "msm/controller/controller.hpp"
#include "msm/perception/perception.hpp"

#include <hdf5.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

namespace msm {

namespace {
hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw std::runtime_error("HDF5 log: " + what + " failed");
  return id;
}
void check_status(herr_t s, const std::string& what) {
  // errno holds the OS reason when the failure was a write (ENOSPC, EFBIG, EIO).
  if (s < 0)
    throw std::runtime_error("HDF5 log: " + what + " failed" +
                             (errno ? std::string(" (") + std::strerror(errno) + ")" : ""));
}
}  // namespace

/// One extendable dataset: rows of shape `row` (e.g. {M, 3}).
struct Series {
  hid_t dset = -1;
  hid_t type = -1;
  std::vector<hsize_t> row;
};

struct Hdf5RunLog::Impl {
  std::string path;
  hid_t file = -1, group = -1;
  std::map<std::string, Series> series;
  hsize_t rows = 0, node_rows = 0, twin_rows = 0, cloud_rows = 0, cloud_points = 0;
  int M = 0, Q = 0, N = 0, NT = 0;
  RobotLogLayout robot;
  bool finished = false;

  void create(const std::string& name, std::vector<hsize_t> row, hid_t type) {
    std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{32};
    for (hsize_t d : row) {
      dims.push_back(d);
      maxdims.push_back(d);
      chunk.push_back(d);
    }
    if (name == "nodes" || name == "twin_nodes") chunk[0] = 1;
    if (name == "cloud_xyz") chunk[0] = 4096;
    const hid_t space =
        check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), "dataspace");
    const hid_t dcpl = check(H5Pcreate(H5P_DATASET_CREATE), "property list");
    check_status(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), "chunking of " + name);
    Series s;
    s.dset = check(H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), "dataset " + name);
    s.type = type;
    s.row = row;
    H5Pclose(dcpl);
    H5Sclose(space);
    series[name] = s;
  }

  /// Writes `rows` rows at row `at`, extending the dataset.
  /// A string attribute on a series (its bits' or values' names).
  void attribute(const std::string& series_name, const char* name, const std::string& text) {
    const hid_t aspace = check(H5Screate(H5S_SCALAR), "attribute space");
    const hid_t atype = check(H5Tcopy(H5T_C_S1), "attribute type");
    H5Tset_size(atype, std::max<size_t>(1, text.size()));
    const hid_t attr = check(H5Acreate2(series.at(series_name).dset, name, atype, aspace, H5P_DEFAULT, H5P_DEFAULT),
                             std::string("attribute ") + name);
    check_status(H5Awrite(attr, atype, text.empty() ? " " : text.data()), std::string("writing attribute ") + name);
    H5Aclose(attr);
    H5Tclose(atype);
    H5Sclose(aspace);
  }
  void append(const std::string& name, hsize_t at, const void* data, hsize_t rows = 1) {
    errno = 0;
    Series& s = series.at(name);
    std::vector<hsize_t> dims{at + rows}, start{at}, count{rows};
    for (hsize_t d : s.row) {
      dims.push_back(d);
      start.push_back(0);
      count.push_back(d);
    }
    check_status(H5Dset_extent(s.dset, dims.data()), "extending " + name);
    const hid_t fspace = check(H5Dget_space(s.dset), "dataspace of " + name);
    check_status(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
                 "selection");
    const hid_t mspace = check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr), "memory space");
    check_status(H5Dwrite(s.dset, s.type, mspace, fspace, H5P_DEFAULT, data), "writing " + name);
    H5Sclose(mspace);
    H5Sclose(fspace);
  }

  /// A snapshot of `count` nodes (positions 3 x count) at row `rows` of `series`, its time in
  /// `times` last (a reader sees it when its time is there); nothing for a log without them.
  void snapshot(const char* series_name, const char* times, int count, hsize_t& rows, double time,
                const Eigen::Matrix3Xd& positions, const char* what) {
    if (file < 0) throw std::runtime_error("HDF5 log: '" + path + "' was closed after a failed write");
    if (count == 0 || positions.cols() != count) return;
    try {
      append(series_name, rows, positions.data());
      append(times, rows, &time);
      errno = 0;
      check_status(H5Fflush(file, H5F_SCOPE_GLOBAL), "flushing '" + path + "'");
    } catch (const std::runtime_error& e) {
      for (const char* name : {series_name, times}) cut(series.at(name), rows);
      close();
      throw std::runtime_error(std::string(e.what()) + " while writing " + what + " to '" + path + "'");
    }
    ++rows;
  }

  /// Series `name` cut back to `rows_kept` rows (a failed write leaves no partial row).
  void cut(const Series& sr, hsize_t rows_kept) {
    std::vector<hsize_t> dims{rows_kept};
    for (hsize_t r : sr.row) dims.push_back(r);
    H5Dset_extent(sr.dset, dims.data());
  }
  /// Every per-period series back to `rows_kept` rows.
  void truncate(hsize_t rows_kept) {
    static const std::set<std::string> not_per_period{"nodes",       "nodes_time",      "summary",        "surface",
                                                      "twin_nodes",  "twin_nodes_time", "twin_triangles", "cloud_xyz",
                                                      "cloud_start", "cloud_time"};
    for (auto& kv : series)
      if (!not_per_period.count(kv.first)) cut(kv.second, rows_kept);
  }
  void close() {
    for (auto& kv : series) H5Dclose(kv.second.dset);
    series.clear();
    if (group >= 0) H5Gclose(group);
    if (file >= 0) H5Fclose(file);
    group = file = -1;
  }

  // The constructor's steps: every per-period series (with the names of its codes), the
  // robot's, the plant's nodes, and the config as text.
  void create_period_series();
  void create_robot_series(const RobotLogLayout& layout);
  void create_node_series();
  void write_config(const std::string& config_yaml);
};

void Hdf5RunLog::Impl::create_period_series() {
  const hid_t f64 = H5T_NATIVE_DOUBLE, i32 = H5T_NATIVE_INT32, u8 = H5T_NATIVE_UINT8;
  const hsize_t M = this->M, Q = this->Q;
  create("time", {}, f64);
  create("command", {M, 3}, f64);
  create("measured", {}, u8);
  create("measurement", {Q, 3}, f64);
  create("truth", {Q, 3}, f64);
  create("target", {Q, 3}, f64);
  create("error", {}, f64);
  create("error_measured", {}, f64);
  create("rank", {}, i32);
  create("sigma_min", {}, f64);
  create("gain", {}, f64);
  create("stability_margin", {}, f64);
  create("reaction", {M, 3}, f64);
  create("max_stretch", {}, f64);
  create("saturated", {}, u8);
  create("safety", {}, u8);
  create("slowdown", {}, f64);
  create("twin_error", {}, f64);
  create("measured_motion", {}, f64);
  create("prediction_error", {}, f64);
  create("feature_error", {}, f64);
  create("hausdorff", {}, f64);
  create("feature_condition", {}, f64);
  create("tools", {M, 3}, f64);
  create("perception_status", {}, u8);
  {
    std::string names;
    for (int k = 0; k < kNumPerceptionStatus; ++k)
      names += (k ? "," : "") + std::string(status_name(static_cast<PerceptionStatus>(k)));
    attribute("perception_status", "names", names);
  }
  create("point_state", {Q}, u8);
  {
    std::string names;
    for (int k = 0; k < kNumMarkerStates; ++k)
      names += (k ? "," : "") + std::string(marker_state_name(static_cast<MarkerState>(k)));
    attribute("point_state", "names", names + " (255: not reported)");
  }
  create("qp_status", {}, i32);
  {
    std::string names;
    for (int k = 0; k < 6; ++k) names += (k ? "," : "") + std::string(qp_status_name(k));
    attribute("qp_status", "names", names + " (-1: no QP)");
  }
  create("qp_iterations", {}, i32);
  create("qp_active", {}, i32);
  create("qp_time", {}, f64);
  create("qp_slack", {3}, f64);
  attribute("qp_slack", "names", kQpSlackNames);
  create("cloud_points", {}, i32);
  create("correspondences", {}, i32);
  create("texture_points", {}, i32);
  create("icp_rms", {}, f64);
  create("cloud_distance_mean", {}, f64);
  create("cloud_distance_max", {}, f64);
}

void Hdf5RunLog::Impl::create_robot_series(const RobotLogLayout& layout) {
  const hid_t f64 = H5T_NATIVE_DOUBLE, u8 = H5T_NATIVE_UINT8;
  robot = layout;
  if (layout.arms > 0 && layout.chain_points > 0)
    create("arm_links", {static_cast<hsize_t>(layout.arms), static_cast<hsize_t>(layout.chain_points), 3}, f64);
  if (!layout.events.empty()) {
    create("robot_events", {}, u8);
    std::string names;
    for (const std::string& e : layout.events) names += (names.empty() ? "" : ",") + e;
    attribute("robot_events", "bits", names);
  }
}

void Hdf5RunLog::Impl::create_node_series() {
  const hid_t f64 = H5T_NATIVE_DOUBLE, i32 = H5T_NATIVE_INT32;
  if (this->N > 0) {
    const hsize_t N = this->N;
    create("nodes", {N, 3}, f64);
    create("nodes_time", {}, f64);
    create("surface", {}, i32);
  }
  if (this->NT > 0) {
    create("twin_nodes", {static_cast<hsize_t>(NT), 3}, f64);
    create("twin_nodes_time", {}, f64);
    create("twin_triangles", {3}, i32);
  }
  create("cloud_xyz", {3}, H5T_NATIVE_FLOAT);  // empty without depth cameras
  create("cloud_start", {}, H5T_NATIVE_INT64);
  create("cloud_time", {}, f64);
}

/// The config, as text (objects cannot be created once SWMR writing has started).
void Hdf5RunLog::Impl::write_config(const std::string& config_yaml) {
  const hid_t str = H5Tcopy(H5T_C_S1);
  H5Tset_size(str, std::max<size_t>(1, config_yaml.size()));
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const hid_t ds = check(H5Dcreate2(group, "config", str, scalar, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "config");
  check_status(H5Dwrite(ds, str, H5S_ALL, H5S_ALL, H5P_DEFAULT, config_yaml.empty() ? " " : config_yaml.data()),
               "writing config");
  H5Dclose(ds);
  H5Sclose(scalar);
  H5Tclose(str);
}

Hdf5RunLog::Hdf5RunLog(const std::string& path, const std::string& run, int num_tools, int num_features, int num_nodes,
                       const std::string& config_yaml, const RobotLogLayout& robot, int twin_nodes,
                       const Eigen::Matrix3Xi& twin_triangles)
    : impl_(std::make_unique<Impl>()) {
  if (robot.events.size() > 8)  // checked before the file exists
    throw std::invalid_argument("HDF5 log: a robot with " + std::to_string(robot.events.size()) +
                                " kinds of events (at most 8, a bit each)");
  // No clean-up at exit: a file whose close failed (a full disk) would crash HDF5 1.10's
  // atexit handler; every log is closed explicitly, and what was flushed stays on disk.
  // Must precede any other HDF5 call in the process (later calls are no-ops).
  static const bool no_atexit = (H5dont_atexit(), true);
  (void)no_atexit;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported by the exceptions below
  Impl& d = *impl_;
  d.path = path;
  d.M = num_tools;
  d.Q = num_features;
  d.N = num_nodes;
  const hid_t fapl = check(H5Pcreate(H5P_FILE_ACCESS), "file access list");
  check_status(H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "library version bounds");
  d.file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (d.file < 0) throw std::runtime_error("HDF5 log: cannot create '" + path + "'");
  d.group = check(H5Gcreate2(d.file, run.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group " + run);
  d.create_period_series();
  d.create_robot_series(robot);
  for (Eigen::Index f = 0; f < twin_triangles.cols(); ++f)
    for (int k = 0; k < 3; ++k)
      if (twin_triangles(k, f) < 0 || twin_triangles(k, f) >= twin_nodes)
        throw std::invalid_argument("HDF5 log: twin triangle " + std::to_string(f) + " has node " +
                                    std::to_string(twin_triangles(k, f)) + ", out of the twin's " +
                                    std::to_string(twin_nodes));
  d.NT = twin_triangles.cols() > 0 ? twin_nodes : 0;
  d.create_node_series();
  if (d.NT > 0) {                                                      // written before SWMR starts: it never changes
    const Eigen::Matrix<int, 3, Eigen::Dynamic> tri = twin_triangles;  // column-major: row f is (a, b, c)
    d.append("twin_triangles", 0, tri.data(), static_cast<hsize_t>(tri.cols()));
  }
  d.create("summary", {}, H5T_NATIVE_UINT8);  // JSON bytes, appended at the end
  d.write_config(config_yaml);
  check_status(H5Fstart_swmr_write(d.file), "starting SWMR write mode");
}

Hdf5RunLog::~Hdf5RunLog() { impl_->close(); }

void Hdf5RunLog::record(const PeriodRecord& r) {
  Impl& d = *impl_;
  if (d.file < 0) throw std::runtime_error("HDF5 log: '" + d.path + "' was closed after a failed write");
  const hsize_t at = d.rows;
  // An empty matrix is unknown (no world, no forces): NaN. One of another size is a caller's
  // error, never written as NaN (it once hid a log of 3 points for 32).
  const auto or_nan = [&](const Eigen::Matrix3Xd& m, int cols, const char* name) {
    if (m.cols() != 0 && m.cols() != cols)
      throw std::invalid_argument("log '" + d.path + "': period " + std::to_string(r.period) + ": " + name + " has " +
                                  std::to_string(m.cols()) + " columns, the log was opened for " +
                                  std::to_string(cols));
    return m.cols() == cols ? m : Eigen::Matrix3Xd::Constant(3, cols, std::nan(""));
  };
  const unsigned char measured = r.measured, saturated = r.saturated;
  // Checked before anything is appended: a period is written whole or not at all.
  const Eigen::Matrix3Xd command = or_nan(r.command, d.M, "command"),
                         measurement = or_nan(r.measurement, d.Q, "measurement"), truth = or_nan(r.truth, d.Q, "truth"),
                         target = or_nan(r.target, d.Q, "target"), reaction = or_nan(r.reaction, d.M, "reaction"),
                         tools = or_nan(r.tools, d.M, "tools");
  std::vector<unsigned char> point_states(static_cast<size_t>(d.Q), 255);
  if (!r.point_states.empty()) {
    if (r.point_states.size() != static_cast<size_t>(d.Q))
      throw std::invalid_argument("log: point_states has " + std::to_string(r.point_states.size()) + " values for " +
                                  std::to_string(d.Q) + " feature points");
    point_states = r.point_states;
  }
  const int chain = d.robot.arms * d.robot.chain_points;
  const Eigen::Matrix3Xd arm_links = chain > 0 ? or_nan(r.arm_links, chain, "arm_links") : Eigen::Matrix3Xd();
  try {
    const int rank = r.rank;
    d.append("command", at, command.data());
    d.append("measured", at, &measured);
    d.append("measurement", at, measurement.data());
    d.append("truth", at, truth.data());
    d.append("target", at, target.data());
    d.append("error", at, &r.error);
    d.append("error_measured", at, &r.error_measured);
    d.append("rank", at, &rank);
    d.append("sigma_min", at, &r.sigma_min);
    d.append("gain", at, &r.gain);
    d.append("stability_margin", at, &r.stability_margin);
    d.append("reaction", at, reaction.data());
    d.append("max_stretch", at, &r.max_stretch);
    d.append("saturated", at, &saturated);
    d.append("safety", at, &r.safety);
    d.append("slowdown", at, &r.slowdown);
    d.append("twin_error", at, &r.twin_error);
    d.append("measured_motion", at, &r.measured_motion);
    d.append("prediction_error", at, &r.prediction_error);
    d.append("feature_error", at, &r.feature_error);
    d.append("hausdorff", at, &r.hausdorff);
    d.append("feature_condition", at, &r.feature_condition);
    d.append("qp_status", at, &r.qp_status);
    d.append("qp_iterations", at, &r.qp_iterations);
    d.append("qp_active", at, &r.qp_active);
    d.append("qp_time", at, &r.qp_time);
    d.append("qp_slack", at, r.qp_slack.data());
    d.append("tools", at, tools.data());
    if (chain > 0) d.append("arm_links", at, arm_links.data());
    if (!d.robot.events.empty()) d.append("robot_events", at, &r.robot_events);
    d.append("perception_status", at, &r.perception_status);
    d.append("point_state", at, point_states.data());
    d.append("cloud_points", at, &r.cloud_points);
    d.append("correspondences", at, &r.correspondences);
    d.append("texture_points", at, &r.texture_points);
    d.append("icp_rms", at, &r.icp_rms);
    d.append("cloud_distance_mean", at, &r.cloud_distance_mean);
    d.append("cloud_distance_max", at, &r.cloud_distance_max);
    d.append("time", at, &r.time);  // last: a period is in the log when its time is
    errno = 0;
    check_status(H5Fflush(d.file, H5F_SCOPE_GLOBAL), "flushing '" + d.path + "'");
    d.rows = at + 1;
  } catch (const std::runtime_error& e) {
    d.truncate(at);  // readers see only complete periods
    H5Fflush(d.file, H5F_SCOPE_GLOBAL);
    d.close();  // nothing more goes into a log that failed
    throw std::runtime_error(std::string(e.what()) + " while writing period " + std::to_string(r.period) + " to '" +
                             d.path + "'");
  }
}

void Hdf5RunLog::nodes(double time, const Eigen::Matrix3Xd& positions) {
  impl_->snapshot("nodes", "nodes_time", impl_->N, impl_->node_rows, time, positions, "a node snapshot");
}

void Hdf5RunLog::twin_nodes(double time, const Eigen::Matrix3Xd& positions) {
  impl_->snapshot("twin_nodes", "twin_nodes_time", impl_->NT, impl_->twin_rows, time, positions, "a twin snapshot");
}

void Hdf5RunLog::cloud(double time, const Eigen::Matrix3Xf& points) {
  Impl& d = *impl_;
  if (d.file < 0) throw std::runtime_error("HDF5 log: '" + d.path + "' was closed after a failed write");
  const auto start = static_cast<std::int64_t>(d.cloud_points);
  const auto K = static_cast<hsize_t>(points.cols());
  try {
    d.append("cloud_start", d.cloud_rows, &start);  // first: a reader ends the last cloud at the next's start
    if (K > 0) d.append("cloud_xyz", d.cloud_points, points.data(), K);
    d.append("cloud_time", d.cloud_rows, &time);
    errno = 0;
    check_status(H5Fflush(d.file, H5F_SCOPE_GLOBAL), "flushing '" + d.path + "'");
  } catch (const std::runtime_error& e) {
    d.cut(d.series.at("cloud_xyz"), d.cloud_points);
    for (const char* name : {"cloud_start", "cloud_time"}) d.cut(d.series.at(name), d.cloud_rows);
    d.close();
    throw std::runtime_error(std::string(e.what()) + " while writing a cloud to '" + d.path + "'");
  }
  d.cloud_points += K;
  ++d.cloud_rows;
}

void Hdf5RunLog::surface(const std::vector<int>& nodes) {
  Impl& d = *impl_;
  if (d.file < 0 || d.N == 0 || nodes.empty()) return;
  for (int n : nodes)
    if (n < 0 || n >= d.N)
      throw std::invalid_argument("log '" + d.path + "': surface node " + std::to_string(n) + " out of range (" +
                                  std::to_string(d.N) + " nodes)");
  d.append("surface", 0, nodes.data(), nodes.size());
  check_status(H5Fflush(d.file, H5F_SCOPE_GLOBAL), "flushing '" + d.path + "'");
}

void Hdf5RunLog::finish(const RunSummary& s) {
  Impl& d = *impl_;
  if (d.file < 0) return;  // closed after a failed write: summary.json still has the summary
  const std::string json = summary_json(s);
  d.append("summary", 0, json.data(), json.size());
  check_status(H5Fflush(d.file, H5F_SCOPE_GLOBAL), "flushing '" + d.path + "'");
  d.close();
}

namespace {
constexpr const char* kEndReasonNames[] = {"time_limit", "converged", "diverged", "interrupted",
                                           "fault",      "safety",    "error"};
}

const char* end_reason_name(EndReason r) { return kEndReasonNames[static_cast<int>(r)]; }

EndReason parse_end_reason(const std::string& text) {
  for (int i = 0; i < static_cast<int>(std::size(kEndReasonNames)); ++i) {
    const std::string name = kEndReasonNames[i];
    if (text == name || text.rfind(name + ":", 0) == 0) return static_cast<EndReason>(i);
  }
  throw std::invalid_argument("end_reason: '" + text +
                              "' is not one of time_limit, converged, diverged, interrupted, "
                              "fault: ..., safety: ..., error: ...");
}

void set_end(RunSummary& s, EndReason reason, const std::string& detail) {
  s.end = reason;
  s.end_reason =
      detail.empty() ? std::string(end_reason_name(reason)) : std::string(end_reason_name(reason)) + ": " + detail;
  s.converged = reason == EndReason::kConverged;
}

std::string summary_json(const RunSummary& s) {
  const auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["scenario"] = s.scenario;
  j["controller"] = s.controller;
  j["converged"] = s.converged;
  j["end_reason"] = s.end_reason;
  j["end_phase"] = s.end_phase;
  j["time_to_converge_s"] = num(s.time_to_converge_s);
  j["initial_error_m"] = num(s.initial_error_m);
  j["final_error_m"] = num(s.final_error_m);
  j["max_tool_speed_mps"] = num(s.max_tool_speed_mps);
  j["max_reaction_force_N"] = num(s.max_reaction_force_N);
  j["max_stretch_ratio"] = num(s.max_stretch_ratio);
  j["final_stretch_ratio"] = num(s.final_stretch_ratio);
  j["periods"] = s.periods;
  j["lost_measurements"] = s.lost_measurements;
  j["saturated_periods"] = s.saturated_periods;
  j["held_periods"] = s.held_periods;
  j["halted_periods"] = s.halted_periods;
  j["non_finite_periods"] = s.non_finite_periods;
  j["overruns"] = s.overruns;
  j["ill_conditioned_periods"] = s.ill_conditioned_periods;
  j["gain_held_periods"] = s.gain_held_periods;
  j["max_twin_error_m"] = num(s.max_twin_error_m);
  j["final_twin_error_m"] = num(s.final_twin_error_m);
  j["mean_prediction_error_m"] = num(s.mean_prediction_error_m);
  j["feature"] = s.feature;
  j["feature_dimension"] = s.feature_dimension;
  j["initial_feature_error"] = num(s.initial_feature_error);
  j["final_feature_error"] = num(s.final_feature_error);
  j["initial_hausdorff_m"] = num(s.initial_hausdorff_m);
  j["final_hausdorff_m"] = num(s.final_hausdorff_m);
  j["min_feature_condition"] = num(s.min_feature_condition);
  j["min_rank"] = s.min_rank;
  j["max_rank"] = s.max_rank;
  j["tool_dof"] = s.tool_dof;
  if (!s.robot_events.empty()) j["robot_events"] = s.robot_events;
  if (!s.perception_statuses.empty()) j["perception_statuses"] = s.perception_statuses;
  if (!s.qp_statuses.empty()) j["qp_statuses"] = s.qp_statuses;
  if (!s.qp_slack_periods.empty()) j["qp_slack_periods"] = s.qp_slack_periods;
  if (std::isfinite(s.max_qp_time_s)) j["max_qp_time_s"] = s.max_qp_time_s;
  if (s.plant_inversions > 0) j["plant_inversions"] = s.plant_inversions;
  j["quasi_static_factorisations"] = s.quasi_static_factorisations;
  j["quasi_static_linearised"] = s.quasi_static_linearised;
  j["wall_time_s"] = num(s.wall_time_s);
  j["realtime_factor"] = num(s.realtime_factor);
  const auto seconds_by_name = [&](const char* key, const std::map<std::string, double>& times) {
    if (times.empty()) return;
    nlohmann::json p = nlohmann::json::object();
    for (const auto& [name, seconds] : times) p[name] = num(seconds);
    j[key] = p;
  };
  seconds_by_name("phase_wall_s", s.phase_wall_s);
  seconds_by_name("stage_wall_s", s.stage_wall_s);
  if (s.identified) {
    j["identified"] = true;
    j["identify_one_period_before_m"] = num(s.identify_one_period_before_m);
    j["identify_one_period_after_m"] = num(s.identify_one_period_after_m);
    j["identify_trajectory_before_m"] = num(s.identify_trajectory_before_m);
    j["identify_trajectory_after_m"] = num(s.identify_trajectory_after_m);
    j["identified_stiffness"] = num(s.identified_stiffness);
    j["identified_damping"] = num(s.identified_damping);
    j["identified_spring_damping"] = num(s.identified_spring_damping);
    j["identify_excitation_s"] = num(s.identify_excitation_s);
    j["identify_condition"] = num(s.identify_condition);
  }
  if (s.online_identified) {
    j["online_identified"] = true;
    j["online_updates"] = s.online_updates;
    j["online_stiffness"] = num(s.online_stiffness);
    j["online_damping"] = num(s.online_damping);
    j["online_spring_damping"] = num(s.online_spring_damping);
    j["online_window_error_m"] = num(s.online_window_error_m);
    j["online_window_error_start_m"] = num(s.online_window_error_start_m);
  }
  return j.dump(2);
}

}  // namespace msm
