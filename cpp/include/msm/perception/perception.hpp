#pragma once
/// @file Perception: turns a measurement into what the features read (the percept) and into
/// corrections of the model twin (constraint forces f_c of (4.6)-(4.7)).
#include <Eigen/Core>
#include <limits>
#include <string>

#include "msm/model/twin.hpp"
#include "msm/sensor/sensor.hpp"

namespace msm {

/// What the features read: observed points of the object in the control frame.
struct Percept {
  double stamp = std::numeric_limits<double>::quiet_NaN();  ///< time of the measurement, s
  bool valid = false;       ///< false: nothing usable this period
  Eigen::Matrix3Xd points;  ///< 3 x Q observed feature points, m (NaN where unseen)
};

/// Outcome of one update.
enum class PerceptionStatus {
  kOk,         ///< a fresh, finite percept
  kNoData,     ///< the measurement was missing (not valid)
  kNonFinite,  ///< the measurement held a non-finite value (not used)
};
const char* status_name(PerceptionStatus s);

class Perception {
 public:
  virtual ~Perception() = default;
  virtual std::string name() const { return "perception"; }
  virtual void reset() {}
  /// Reads `measurement`; may write constraint forces into `twin`. The percept of the last
  /// update is percept().
  virtual PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) = 0;
  virtual const Percept& percept() const = 0;
};

/// Markers are the feature points: marker q is feature point q. Without a correction gain
/// the twin runs open loop beside the object (the thesis's simulations, 3.2).
class MarkerPerception : public Perception {
 public:
  /// `num_points`: markers expected in each measurement (Q).
  explicit MarkerPerception(int num_points);
  std::string name() const override { return "markers"; }
  void reset() override { percept_ = Percept{}; }
  PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) override;
  const Percept& percept() const override { return percept_; }

 private:
  int Q_;
  Percept percept_;
};

}  // namespace msm
