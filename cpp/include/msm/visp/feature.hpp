#pragma once
/// @file A msm feature as ViSP sees one: a vpGenericFeature holding s and its interaction
/// matrix L = A_s with respect to the tools' velocities (servo.hpp). Include it where
/// ViSP's vpServo is used directly; it pulls in ViSP's headers.
#include <visp3/visual_features/vpGenericFeature.h>

#include <Eigen/Core>

namespace msm {

class VispFeature : public vpGenericFeature {
 public:
  explicit VispFeature(unsigned int dimension) : vpGenericFeature(dimension) {}
  /// s (dimension values) and, for the current feature, its interaction matrix
  /// (dimension x 6: vpServo's velocity has 6 components).
  void update(const Eigen::Ref<const Eigen::VectorXd>& s,
              const Eigen::Ref<const Eigen::MatrixXd>& L = Eigen::MatrixXd());
};

}  // namespace msm
