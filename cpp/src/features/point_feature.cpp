#include <algorithm>
#include <cmath>
#include <limits>

#include "msm/core/check.hpp"
#include "msm/features/feature.hpp"

namespace msm {

Eigen::VectorXd stack_points(const Eigen::Ref<const Eigen::Matrix3Xd>& p, int dim) {
  Eigen::VectorXd s(dim * p.cols());
  for (Eigen::Index q = 0; q < p.cols(); ++q) s.segment(dim * q, dim) = p.col(q).head(dim);
  return s;
}

Eigen::Matrix3Xd unstack_points(const Eigen::Ref<const Eigen::VectorXd>& v, int dim) {
  MSM_CHECK_ARG(dim >= 1 && dim <= 3 && v.size() % dim == 0, "unstack_points: a vector of ", v.size(),
                " values is not a whole number of ", dim, "-D points");
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, v.size() / dim);
  for (Eigen::Index q = 0; q < p.cols(); ++q) p.col(q).head(dim) = v.segment(dim * q, dim);
  return p;
}

double hausdorff_distance(const Eigen::Ref<const Eigen::Matrix3Xd>& a, const Eigen::Ref<const Eigen::Matrix3Xd>& b) {
  const auto directed = [](const Eigen::Ref<const Eigen::Matrix3Xd>& from,
                           const Eigen::Ref<const Eigen::Matrix3Xd>& to) {
    double worst = 0;
    bool any = false;
    for (Eigen::Index i = 0; i < from.cols(); ++i) {
      if (!from.col(i).allFinite()) continue;
      double nearest = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < to.cols(); ++j)
        if (to.col(j).allFinite()) nearest = std::min(nearest, (from.col(i) - to.col(j)).squaredNorm());
      if (std::isfinite(nearest)) {
        worst = std::max(worst, nearest);
        any = true;
      }
    }
    return any ? std::sqrt(worst) : std::numeric_limits<double>::quiet_NaN();
  };
  return std::max(directed(a, b), directed(b, a));
}

PointFeature::PointFeature(int dim, std::vector<int> nodes) : dim_(dim), nodes_(std::move(nodes)) {
  MSM_CHECK_ARG(dim_ == 2 || dim_ == 3, "PointFeature: dim must be 2 or 3, got ", dim_);
  MSM_CHECK_ARG(!nodes_.empty(), "PointFeature: no feature node (features.points is empty)");
  for (size_t q = 0; q < nodes_.size(); ++q)
    MSM_CHECK_ARG(nodes_[q] >= 0, "PointFeature: node ", nodes_[q], " of feature point ", q, " is negative");
}

Eigen::VectorXd PointFeature::value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  MSM_CHECK_SIZE("PointFeature.value x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(nodes_.size()));
  return stack_points(x, dim_);
}

FeatureJacobian PointFeature::jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  MSM_CHECK_SIZE("PointFeature.jacobian x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(nodes_.size()));
  FeatureJacobian J(dimension(), dimension());
  J.setIdentity();
  return J;
}

Eigen::VectorXd PointFeature::measure(const Percept& p) const {
  MSM_CHECK_ARG(p.valid, "PointFeature.measure: the percept is not valid");
  MSM_CHECK_SIZE("PointFeature.measure percept.points", p.points.rows(), p.points.cols(), 3,
                 static_cast<Eigen::Index>(nodes_.size()));
  return stack_points(p.points, dim_);
}

}  // namespace msm
