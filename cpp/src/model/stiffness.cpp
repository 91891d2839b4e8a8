#include "msm/model/stiffness.hpp"

#include <algorithm>
#include <vector>

#include "msm/core/check.hpp"
#include "msm/model/spring.hpp"

namespace msm {

Eigen::SparseMatrix<double> stiffness_matrix(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x, bool psd) {
  MSM_CHECK_SIZE("stiffness_matrix x", x.rows(), x.cols(), 3, model.num_nodes());
  MSM_CHECK_ARG(x.allFinite(), "stiffness_matrix: non-finite positions");
  const int N = model.num_nodes(), S = model.num_springs();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(S) * 36);
  for (int s = 0; s < S; ++s) {
    const int i = model.spring_i()[s], j = model.spring_j()[s];
    const Eigen::Vector3d d = x.col(j) - x.col(i);
    const double L = d.norm();
    MSM_CHECK_ARG(L > 0, "stiffness_matrix: spring ", model.spring_mesh_index()[s], " (nodes ", i, ", ", j,
                  ") has zero length");
    SpringCoefficients c = spring_coefficients(L, model.rest_length()[s]);
    if (psd) c.a = std::max(c.a, 0.0);
    const Eigen::Matrix3d H =
        model.spring_stiffness().col(s).mean() * (c.a * Eigen::Matrix3d::Identity() + c.b * d * d.transpose());
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) {
        const double h = H(r, q);
        t.emplace_back(3 * i + r, 3 * i + q, h);
        t.emplace_back(3 * j + r, 3 * j + q, h);
        t.emplace_back(3 * i + r, 3 * j + q, -h);
        t.emplace_back(3 * j + r, 3 * i + q, -h);
      }
  }
  Eigen::SparseMatrix<double> K(3 * N, 3 * N);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

}  // namespace msm
