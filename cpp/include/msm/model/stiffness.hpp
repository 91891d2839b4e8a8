#pragma once
/// @file The stiffness matrix of the mass-spring model: the Hessian of its elastic energy.
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "msm/model/model.hpp"

namespace msm {

/// K = d^2 E / dx^2 (3N x 3N, N/m, node-major: row 3 n + axis) of elastic_energy() at
/// positions x (3 x N): each spring (i, j) of mean stiffness k adds H = k (a I + b d d^T)
/// (d = x_j - x_i, a and b of (3.32)) to the blocks ii and jj and -H to ij and ji, so that
/// K = -df/dx for isotropic springs. With `psd`, a compressed spring's a is taken as 0 (its
/// axial part only), which makes K positive semi-definite at any state. Damping is not in K.
Eigen::SparseMatrix<double> stiffness_matrix(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                             bool psd = false);

}  // namespace msm
