#include "msm/perception/perception.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "msm/core/check.hpp"
#include "msm/model/stiffness.hpp"

namespace msm {

static_assert(static_cast<int>(PerceptionStatus::kMarkerLost) + 1 == kNumPerceptionStatus,
              "kNumPerceptionStatus must count every PerceptionStatus (the log names them in order)");

SurfaceTrackerRegistry& surface_tracker_registry() {
  static SurfaceTrackerRegistry r("perception.texture_points' tracker");
  return r;
}

namespace {
// The names of PerceptionStatus and MarkerState, in the enums' order (the log names them so).
constexpr const char* kStatusNames[] = {"ok",
                                        "no data",
                                        "non-finite measurement",
                                        "empty cloud",
                                        "degenerate cloud",
                                        "object not in view",
                                        "ICP did not converge",
                                        "cloud far from the twin",
                                        "marker lost"};
static_assert(std::size(kStatusNames) == static_cast<size_t>(PerceptionStatus::kMarkerLost) + 1,
              "a name for every PerceptionStatus");
constexpr const char* kMarkerStateNames[] = {"seen", "out of view", "hidden", "not found", "no depth", "ambiguous"};
static_assert(std::size(kMarkerStateNames) == kNumMarkerStates &&
                  static_cast<int>(MarkerState::kAmbiguous) + 1 == kNumMarkerStates,
              "kNumMarkerStates must count every MarkerState, each with its name");
}  // namespace

const char* status_name(PerceptionStatus s) { return kStatusNames[static_cast<size_t>(s)]; }

const char* marker_state_name(MarkerState s) { return kMarkerStateNames[static_cast<size_t>(s)]; }

SplitPerception::SplitPerception(std::shared_ptr<Perception> seen, std::shared_ptr<Perception> corrector)
    : seen_(detail::not_null(std::move(seen), "SplitPerception: no perception for the features")),
      corrector_(detail::not_null(std::move(corrector), "SplitPerception: no perception for the twin")) {}

PerceptionStatus SplitPerception::update(const Measurement& m, ModelTwin& twin) {
  corrector_status_ = corrector_->update(m, twin);  // the twin first: the features' twin_error after it
  const PerceptionStatus s = seen_->update(m, twin);
  percept_ = seen_->percept();
  copy_cloud_figures(corrector_->percept(), percept_);
  return s;
}

MarkerPerception::MarkerPerception(int num_points, std::vector<int> nodes, MarkerCorrection correction)
    : Q_(num_points), nodes_(std::move(nodes)), correction_(correction) {
  MSM_CHECK_ARG(Q_ >= 1, "perception: needs at least one marker, got ", Q_);
  MSM_CHECK_ARG(nodes_.empty() || static_cast<int>(nodes_.size()) == Q_, "perception: ", nodes_.size(),
                " twin nodes for ", Q_, " markers");
  check_keys(correction_, "MarkerCorrection");
  MSM_CHECK_ARG(correction_.gain == 0 || !nodes_.empty(),
                "MarkerCorrection: gain: the correction needs the markers' twin nodes");
  MSM_CHECK_ARG(correction_.projection == 0 || !nodes_.empty(),
                "MarkerCorrection: projection: the correction needs the markers' twin nodes");
}

void MarkerPerception::build_projection(const ModelTwin& twin) {
  const Model& model = twin.model();
  const int N = model.num_nodes();
  for (int n : nodes_) MSM_CHECK_ARG(n >= 0 && n < N, "perception: marker node ", n, " out of range [0, ", N, ")");
  // Each node: -1 held (a tool's or fixed), -2 free, else its slot among the shifted nodes.
  std::vector<int> slot(N, -2);
  for (int n = 0; n < N; ++n)
    if (model.kind()[n] != NodeKind::kFree) slot[n] = -1;
  shift_nodes_.clear();
  shift_markers_.clear();
  for (int q = 0; q < Q_; ++q) {
    const int n = nodes_[q];
    if (slot[n] == -1) continue;  // a marker on a held node: the node is where the tool puts it
    if (slot[n] == -2) {
      slot[n] = static_cast<int>(shift_nodes_.size());
      shift_nodes_.push_back(n);
      shift_markers_.emplace_back();
    }
    shift_markers_[slot[n]].push_back(q);
  }
  const int C = static_cast<int>(shift_nodes_.size());
  projection_built_ = true;
  hold_ = Eigen::Matrix3Xd::Zero(3, C);
  // Minimum elastic energy with the shifted nodes moved and the held ones still.
  QuasiStaticResponse r = twin.quasi_static().response(model, twin.data().x, shift_nodes_, {}, "perception.projection");
  free_nodes_ = std::move(r.free_nodes);
  influence_ = std::move(r.influence);
  schur_ = std::move(r.schur);  // the stiffness the shifted nodes feel, the free ones at rest
}

void MarkerPerception::project(const Eigen::Matrix3Xd& gap, ModelTwin& twin) {
  if (!projection_built_) build_projection(twin);
  const Model& model = twin.model();
  const int C = static_cast<int>(shift_nodes_.size());
  if (C == 0) return;
  Eigen::VectorXd dc(3 * C);
  for (int c = 0; c < C; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int q : shift_markers_[c]) d += gap.col(q);
    d *= correction_.projection / static_cast<double>(shift_markers_[c].size());
    if (model.dim() == 2) d.z() = 0;
    const double n = d.norm();
    if (correction_.max_shift > 0 && n > correction_.max_shift) d *= correction_.max_shift / n;
    dc.segment<3>(3 * c) = d;
  }
  const Eigen::VectorXd df = influence_ * dc;
  hold_ += Eigen::Map<const Eigen::Matrix3Xd>(Eigen::VectorXd(schur_ * dc).data(), 3, C);
  Eigen::Matrix3Xd x = twin.data().x, x_prev = twin.data().x_prev;
  const auto shift = [&](int n, const Eigen::Vector3d& d) {
    x.col(n) += d;
    x_prev.col(n) += d;  // the velocity kept
    if (model.params().table && x(2, n) < model.params().table->height) {
      const double lift = model.params().table->height - x(2, n);
      x(2, n) += lift;
      x_prev(2, n) += lift;
    }
  };
  for (int c = 0; c < C; ++c) shift(shift_nodes_[c], dc.segment<3>(3 * c));
  for (size_t f = 0; f < free_nodes_.size(); ++f) shift(free_nodes_[f], df.segment<3>(3 * f));
  twin.set_state(x, x_prev);
}

PerceptionStatus MarkerPerception::update(const Measurement& m, ModelTwin& twin) {
  percept_.stamp = m.stamp;
  percept_.valid = false;
  percept_.twin_error = std::numeric_limits<double>::quiet_NaN();
  if (!m.valid) return PerceptionStatus::kNoData;
  MSM_CHECK_ARG(m.markers.cols() > 0 || m.frames.empty(),
                "perception.type markers: the sensor gives depth frames, "
                "no markers (use perception.type cloud)");
  MSM_CHECK_SIZE("perception: measurement.markers", m.markers.rows(), m.markers.cols(), 3, Q_);
  if (!m.markers.allFinite()) return PerceptionStatus::kNonFinite;
  percept_.points = m.markers;
  percept_.valid = true;
  if (nodes_.empty()) return PerceptionStatus::kOk;
  const Eigen::Matrix3Xd x = twin.positions(nodes_);
  const Eigen::Matrix3Xd gap = m.markers - x;  // p_hat - x of (4.7)
  percept_.twin_error = gap.colwise().norm().maxCoeff();
  if (correction_.gain == 0 && correction_.projection == 0) return PerceptionStatus::kOk;
  if (f_.cols() != twin.model().num_nodes()) f_ = Eigen::Matrix3Xd::Zero(3, twin.model().num_nodes());
  f_.setZero();
  if (correction_.gain > 0)
    for (int q = 0; q < Q_; ++q) f_.col(nodes_[q]) += correction_.gain * gap.col(q);  // (4.7), K = gain I
  if (correction_.projection > 0) {
    project(gap, twin);
    for (size_t c = 0; c < shift_nodes_.size(); ++c) f_.col(shift_nodes_[c]) += hold_.col(c);
  }
  for (int q = 0; q < Q_; ++q) {
    auto f = f_.col(nodes_[q]);
    if (twin.model().dim() == 2) f.z() = 0;
    const double n = f.norm();
    if (correction_.max_force > 0 && n > correction_.max_force) f *= correction_.max_force / n;
  }
  twin.set_constraint_forces(f_);  // held until the next measurement
  return PerceptionStatus::kOk;
}

}  // namespace msm
