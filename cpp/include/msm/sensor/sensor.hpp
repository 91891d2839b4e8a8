#pragma once
/// @file What a sensor gives at the start of a control period, and the sensor interface.
#include <Eigen/Core>
#include <limits>
#include <string>

namespace msm {

/// One acquisition: a time stamp, a validity flag and the payload. Marker points today; the
/// perception issue adds RGB-D frames and point clouds beside them.
struct Measurement {
  double stamp = std::numeric_limits<double>::quiet_NaN();  ///< when the data was taken, s
  bool valid = false;         ///< false: nothing arrived (lost frame, occlusion, dropout)
  Eigen::Matrix3Xd markers;   ///< 3 x K marker positions, m, control (camera) frame
};

/// A sensor of the cell (a camera and its marker detector, a depth camera). acquire(t) is
/// called once per control period at its start time t (s); a measurement taken earlier
/// (latency) keeps its own stamp.
class Sensor {
 public:
  virtual ~Sensor() = default;
  virtual std::string name() const { return "sensor"; }
  virtual void reset() {}
  virtual Measurement acquire(double t) = 0;
};

}  // namespace msm
