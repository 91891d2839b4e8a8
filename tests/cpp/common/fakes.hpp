#pragma once
// Small fakes of a stage's neighbours, shared by the stages' tests.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "common/helpers.hpp"
#include "msm/features/feature.hpp"
#include "msm/model/twin.hpp"

namespace msm::test {

/// The smallest twin: a 50-node block with one tool.
inline std::shared_ptr<ModelTwin> small_twin() {
  return std::make_shared<ModelTwin>(std::make_shared<const Model>(small_block(50), ModelParams(), std::vector<int>{0}),
                                     ControlClock());
}

/// A fake feature of another kind: the centroid of K nodes scaled by their spread,
/// s = c |x_0 - c|, nonlinear, to exercise ds/dx != I through the PA.
struct CentroidFeature : Feature {
  std::vector<int> n;
  explicit CentroidFeature(std::vector<int> nodes) : n(std::move(nodes)) {}
  std::string name() const override { return "centroid"; }
  int dimension() const override { return 3; }
  int coords() const override { return 3; }
  const std::vector<int>& nodes() const override { return n; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    const Eigen::Vector3d c = x.rowwise().mean();
    return c * (x.col(0) - c).norm();
  }
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    const int K = static_cast<int>(x.cols());
    const Eigen::Vector3d c = x.rowwise().mean(), d = x.col(0) - c;
    const double r = d.norm();
    Eigen::MatrixXd J(3, 3 * K);
    for (int k = 0; k < K; ++k) {
      // ds/dx_k = (r / K) I + c dr/dx_k^T, dr/dx_k = (delta_k0 - 1/K) d / r
      const double w = (k == 0 ? 1.0 : 0.0) - 1.0 / K;
      J.middleCols(3 * k, 3) = (r / K) * Eigen::Matrix3d::Identity() + c * (w * d / r).transpose();
    }
    return J.sparseView();
  }
  Eigen::VectorXd measure(const Percept& p) const override { return value(p.points); }
};

}  // namespace msm::test
