#pragma once
/// @file Perception: turns a measurement into what the features read (the percept) and into
/// corrections of the model twin (constraint forces f_c of (4.6)-(4.7)).
#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "msm/model/twin.hpp"
#include "msm/sensor/sensor.hpp"

namespace msm {

/// What the features read: observed points of the object in the control frame.
struct Percept {
  double stamp = std::numeric_limits<double>::quiet_NaN();  ///< time of the measurement, s
  bool valid = false;       ///< false: nothing usable this period
  Eigen::Matrix3Xd points;  ///< 3 x Q observed feature points, m (NaN where unseen)
  /// Largest distance between an observed point and the twin's node for it, before this
  /// update's correction, m (NaN: not known): how far the twin has drifted from the object.
  double twin_error = std::numeric_limits<double>::quiet_NaN();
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

/// Options of the marker perception's twin correction, (4.7): f_c = K (p_hat - x) at each
/// marker's twin node, held until the next measurement (the thesis's 30 Hz camera against a
/// 600 Hz model).
struct MarkerCorrection {
  double gain = 0.0;       ///< K of (4.7), N/m (0: no correction, the twin runs open loop)
  double max_force = 0.0;  ///< saturation of |f_c| per node, N (0: none)
};

/// Markers are the feature points: marker q is feature point q, seen at twin node
/// `nodes[q]`. With a correction gain the twin is pulled toward the measured markers by
/// the constraint forces (4.7); without, it runs open loop beside the object (the thesis's
/// simulations, 3.2).
class MarkerPerception : public Perception {
 public:
  /// `nodes`: the twin's node of each marker (may be empty without correction: then
  /// twin_error is not computed).
  explicit MarkerPerception(int num_points, std::vector<int> nodes = {}, MarkerCorrection correction = {});
  std::string name() const override { return "markers"; }
  void reset() override { percept_ = Percept{}; }
  PerceptionStatus update(const Measurement& measurement, ModelTwin& twin) override;
  const Percept& percept() const override { return percept_; }
  const MarkerCorrection& correction() const { return correction_; }

 private:
  int Q_;
  std::vector<int> nodes_;
  MarkerCorrection correction_;
  Percept percept_;
  Eigen::Matrix3Xd f_;  ///< constraint forces written into the twin (3 x N)
};

}  // namespace msm
