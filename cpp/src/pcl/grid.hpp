#pragma once
// A uniform grid for the nearest-item queries of the tracking: items (points or triangles)
// bucketed by the cells their bounding boxes overlap, queries searched ring by ring out to
// a reach. Written here because PCL's KdTreeFLANN costs about 3.7 us per 3D query on this
// machine (3000 queries of 4 neighbours in 11 ms; FLANN itself 1.2 us), three times the whole
// frame budget for the two correspondence passes; this grid answers them in about 1 ms.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace msm::detail {

class Grid {
 public:
  /// `lo`, `hi`: item boxes (3 x I, m, I >= 1); `cell`: the cell side, m (larger when the
  /// items span more than 128 cells along an axis: the searches stay exact, the memory bounded).
  Grid(const Eigen::Matrix3Xd& lo, const Eigen::Matrix3Xd& hi, double cell) : h_(cell), stamp_(lo.cols(), -1) {
    origin_ = lo.rowwise().minCoeff();
    const Eigen::Vector3d top = hi.rowwise().maxCoeff();
    h_ = std::max(h_, (top - origin_).maxCoeff() / 128);
    for (int a = 0; a < 3; ++a) n_[a] = std::max(1, static_cast<int>(std::floor((top(a) - origin_(a)) / h_)) + 1);
    start_.assign(static_cast<size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {  // count, then fill (counting sort)
      if (pass == 1) {
        for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
        items_.resize(start_.back());
      }
      std::vector<int> fill(pass == 1 ? start_.begin() : start_.end(), start_.end() - (pass == 1 ? 1 : 0));
      for (Eigen::Index i = 0; i < lo.cols(); ++i) {
        const Eigen::Array3i a = clamp(lo.col(i)), b = clamp(hi.col(i));
        for (int z = a(2); z <= b(2); ++z)
          for (int y = a(1); y <= b(1); ++y)
            for (int x = a(0); x <= b(0); ++x) {
              const size_t c = index(x, y, z);
              if (pass == 0)
                ++start_[c + 1];
              else
                items_[static_cast<size_t>(fill[c]++)] = static_cast<int>(i);
            }
      }
    }
  }

  /// The item nearest to `p` by `dist(item)` (a distance, m) if within `reach`; -1 otherwise.
  template <class Dist>
  int nearest(const Eigen::Vector3d& p, double reach, Dist&& dist, double& best) {
    ++query_;
    best = std::numeric_limits<double>::infinity();
    int found = -1;
    const Eigen::Array3i c = cell_of(p);
    // How far p is inside its cell: ring k's block of cells holds every item nearer than k h + margin.
    const Eigen::Array3d in = (p - origin_).array() / h_ - c.cast<double>();
    const double margin = h_ * std::min(in.min(1 - in).minCoeff(), 0.5);
    const int rings = static_cast<int>(std::ceil(reach / h_)) + 1;
    for (int k = 0; k <= rings; ++k) {
      for (int z = c(2) - k; z <= c(2) + k; ++z)
        for (int y = c(1) - k; y <= c(1) + k; ++y)
          for (int x = c(0) - k; x <= c(0) + k; ++x) {
            if (std::max({std::abs(x - c(0)), std::abs(y - c(1)), std::abs(z - c(2))}) != k) continue;  // the ring only
            if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2]) continue;
            const size_t cc = index(x, y, z);
            for (int j = start_[cc]; j < start_[cc + 1]; ++j) {
              const int i = items_[static_cast<size_t>(j)];
              if (stamp_[static_cast<size_t>(i)] == query_) continue;
              stamp_[static_cast<size_t>(i)] = query_;
              const double d = dist(i);
              if (d < best) best = d, found = i;
            }
          }
      if (best <= k * h_ + margin) break;  // nothing outside ring k is nearer
    }
    if (best > reach) return -1;
    return found;
  }

 private:
  Eigen::Array3i cell_of(const Eigen::Vector3d& p) const { return ((p - origin_) / h_).array().floor().cast<int>(); }
  Eigen::Array3i clamp(const Eigen::Vector3d& p) const {
    return cell_of(p).max(0).min(Eigen::Array3i(n_[0] - 1, n_[1] - 1, n_[2] - 1));
  }
  size_t index(int x, int y, int z) const { return (static_cast<size_t>(z) * n_[1] + y) * n_[0] + x; }

  double h_;
  Eigen::Vector3d origin_;
  int n_[3] = {1, 1, 1};
  std::vector<int> start_, items_;
  std::vector<long> stamp_;
  long query_ = 0;
};

}  // namespace msm::detail
