#include "msm/perception/perception.hpp"

#include "msm/core/check.hpp"

namespace msm {

const char* status_name(PerceptionStatus s) {
  switch (s) {
    case PerceptionStatus::kOk: return "ok";
    case PerceptionStatus::kNoData: return "no data";
    default: return "non-finite measurement";
  }
}

MarkerPerception::MarkerPerception(int num_points) : Q_(num_points) {
  MSM_CHECK_ARG(Q_ >= 1, "perception: needs at least one marker, got ", Q_);
}

PerceptionStatus MarkerPerception::update(const Measurement& m, ModelTwin& /*twin*/) {
  percept_.stamp = m.stamp;
  percept_.valid = false;
  if (!m.valid) return PerceptionStatus::kNoData;
  MSM_CHECK_SIZE("perception: measurement.markers", m.markers.rows(), m.markers.cols(), 3, Q_);
  if (!m.markers.allFinite()) return PerceptionStatus::kNonFinite;
  percept_.points = m.markers;
  percept_.valid = true;
  return PerceptionStatus::kOk;
}

}  // namespace msm
