#include <algorithm>
#include <unordered_map>

#include "msm/core/check.hpp"
#include "msm/features/feature.hpp"

namespace msm {

StackedFeature::StackedFeature(std::vector<std::shared_ptr<Feature>> parts) : parts_(std::move(parts)) {
  MSM_CHECK_ARG(parts_.size() >= 2, "StackedFeature: a mixed vector needs at least two parts, got ", parts_.size());
  std::unordered_map<int, int> place;
  for (size_t i = 0; i < parts_.size(); ++i) {
    MSM_CHECK_ARG(parts_[i] != nullptr, "StackedFeature: part ", i, " is missing");
    const Feature& f = *parts_[i];
    MSM_CHECK_ARG(f.coords() == parts_.front()->coords(), "StackedFeature: part ", i, " (", f.name(), ") reads ",
                  f.coords(), " coordinates per node, part 0 (", parts_.front()->name(), ") ",
                  parts_.front()->coords());
    name_ += (i ? "+" : "") + f.name();
    offsets_.push_back(dimension_);
    dimension_ += f.dimension();
    std::vector<int> index;
    for (int n : f.nodes()) {
      const auto [it, added] = place.emplace(n, static_cast<int>(nodes_.size()));
      if (added) nodes_.push_back(n);
      index.push_back(it->second);
    }
    index_.push_back(std::move(index));
  }
}

Eigen::Matrix3Xd StackedFeature::columns(size_t i, const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  MSM_CHECK_SIZE("StackedFeature (" + name_ + ") x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(nodes_.size()));
  const std::vector<int>& index = index_[i];
  Eigen::Matrix3Xd xi(3, static_cast<Eigen::Index>(index.size()));
  for (size_t j = 0; j < index.size(); ++j) xi.col(static_cast<Eigen::Index>(j)) = x.col(index[j]);
  return xi;
}

Eigen::VectorXd StackedFeature::value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  Eigen::VectorXd s(dimension_);
  for (size_t i = 0; i < parts_.size(); ++i)
    s.segment(offsets_[i], parts_[i]->dimension()) = parts_[i]->value(columns(i, x));
  return s;
}

FeatureJacobian StackedFeature::jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  const int d = coords();
  std::vector<Eigen::Triplet<double>> t;
  for (size_t i = 0; i < parts_.size(); ++i) {
    const FeatureJacobian Ji = parts_[i]->jacobian(columns(i, x));
    for (int r = 0; r < Ji.outerSize(); ++r)
      for (FeatureJacobian::InnerIterator it(Ji, r); it; ++it) {
        const Eigen::Index c = it.col();
        t.emplace_back(offsets_[i] + r, d * index_[i][static_cast<size_t>(c / d)] + c % d, it.value());
      }
  }
  FeatureJacobian J(dimension_, d * static_cast<Eigen::Index>(nodes_.size()));
  J.setFromTriplets(t.begin(), t.end());
  return J;
}

Eigen::VectorXd StackedFeature::measure(const Percept& percept) const {
  MSM_CHECK_ARG(percept.valid, "StackedFeature.measure: the percept is not valid");
  Eigen::VectorXd s(dimension_);
  Percept part = percept;
  for (size_t i = 0; i < parts_.size(); ++i) {
    part.points = columns(i, percept.points);
    s.segment(offsets_[i], parts_[i]->dimension()) = parts_[i]->measure(part);
  }
  return s;
}

Eigen::VectorXd StackedFeature::target(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  Eigen::VectorXd s(dimension_);
  for (size_t i = 0; i < parts_.size(); ++i)
    s.segment(offsets_[i], parts_[i]->dimension()) = parts_[i]->target(columns(i, points));
  return s;
}

void StackedFeature::track(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  for (size_t i = 0; i < parts_.size(); ++i) parts_[i]->track(columns(i, points));
}

double StackedFeature::condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  double worst = 1.0;
  for (size_t i = 0; i < parts_.size(); ++i) {
    const double c = parts_[i]->condition(columns(i, x));
    if (!(c >= worst)) worst = c;  // NaN (not known) is kept
  }
  return worst;
}

}  // namespace msm
