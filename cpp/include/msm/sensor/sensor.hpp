#pragma once
/// @file What a sensor gives at the start of a control period, and the sensor interface.
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "msm/sensor/depth.hpp"

namespace msm {

/// One acquisition: a time stamp, a validity flag and the payload: marker points (a marker
/// tracker) or depth frames (RGB-D cameras), or both.
struct Measurement {
  double stamp = std::numeric_limits<double>::quiet_NaN();  ///< when the data was taken, s
  bool valid = false;                                       ///< false: nothing arrived (lost frame, occlusion, dropout)
  Eigen::Matrix3Xd markers;                                 ///< 3 x K marker positions, m, control (camera) frame
  std::vector<DepthFrame> frames;                           ///< one per depth camera (empty for a marker tracker)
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
