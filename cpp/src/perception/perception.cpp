#include "msm/perception/perception.hpp"

#include <cmath>
#include <limits>

#include "msm/core/check.hpp"

namespace msm {

const char* status_name(PerceptionStatus s) {
  switch (s) {
    case PerceptionStatus::kOk: return "ok";
    case PerceptionStatus::kNoData: return "no data";
    default: return "non-finite measurement";
  }
}

MarkerPerception::MarkerPerception(int num_points, std::vector<int> nodes, MarkerCorrection correction)
    : Q_(num_points), nodes_(std::move(nodes)), correction_(correction) {
  MSM_CHECK_ARG(Q_ >= 1, "perception: needs at least one marker, got ", Q_);
  MSM_CHECK_ARG(nodes_.empty() || static_cast<int>(nodes_.size()) == Q_, "perception: ", nodes_.size(),
                " twin nodes for ", Q_, " markers");
  MSM_CHECK_ARG(correction_.gain >= 0 && std::isfinite(correction_.gain), "perception.gain must be >= 0 N/m, got ",
                correction_.gain);
  MSM_CHECK_ARG(correction_.max_force >= 0 && std::isfinite(correction_.max_force),
                "perception.max_force must be >= 0 N (0: no limit), got ", correction_.max_force);
  MSM_CHECK_ARG(correction_.gain == 0 || !nodes_.empty(), "perception.gain: the correction needs the markers' twin nodes");
}

PerceptionStatus MarkerPerception::update(const Measurement& m, ModelTwin& twin) {
  percept_.stamp = m.stamp;
  percept_.valid = false;
  percept_.twin_error = std::numeric_limits<double>::quiet_NaN();
  if (!m.valid) return PerceptionStatus::kNoData;
  MSM_CHECK_SIZE("perception: measurement.markers", m.markers.rows(), m.markers.cols(), 3, Q_);
  if (!m.markers.allFinite()) return PerceptionStatus::kNonFinite;
  percept_.points = m.markers;
  percept_.valid = true;
  if (nodes_.empty()) return PerceptionStatus::kOk;
  const Eigen::Matrix3Xd x = twin.positions(nodes_);
  const Eigen::Matrix3Xd gap = m.markers - x;  // p_hat - x of (4.7)
  percept_.twin_error = gap.colwise().norm().maxCoeff();
  if (correction_.gain > 0) {
    if (f_.cols() != twin.model().num_nodes()) f_ = Eigen::Matrix3Xd::Zero(3, twin.model().num_nodes());
    f_.setZero();
    for (int q = 0; q < Q_; ++q) {
      Eigen::Vector3d f = correction_.gain * gap.col(q);  // (4.7), K = gain I
      if (twin.model().dim() == 2) f.z() = 0;
      const double n = f.norm();
      if (correction_.max_force > 0 && n > correction_.max_force) f *= correction_.max_force / n;
      f_.col(nodes_[q]) += f;
    }
    twin.set_constraint_forces(f_);  // held until the next measurement
  }
  return PerceptionStatus::kOk;
}

}  // namespace msm
