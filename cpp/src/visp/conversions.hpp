#pragma once
/// @file Eigen's and ViSP's matrices, one into the other (internal to msm::visp).
#include <visp3/core/vpHomogeneousMatrix.h>

#include <Eigen/Core>

namespace msm::detail {

inline vpHomogeneousMatrix to_visp(const Eigen::Matrix4d& m) {
  vpHomogeneousMatrix M;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) M[i][j] = m(i, j);
  return M;
}

inline Eigen::Matrix4d to_eigen(const vpHomogeneousMatrix& M) {
  Eigen::Matrix4d m;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) m(i, j) = M[i][j];
  return m;
}

}  // namespace msm::detail
