#pragma once
/// @file The stiffness matrix of the mass-spring model: the Hessian of its elastic energy.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "msm/model/model.hpp"

namespace msm {

/// K = d^2 E / dx^2 (3N x 3N, N/m, node-major: row 3 n + axis) of elastic_energy() at
/// positions x (3 x N): each spring (i, j) of mean stiffness k adds H = k (a I + b d d^T)
/// (d = x_j - x_i, a and b of (3.32)) to the blocks ii and jj and -H to ij and ji, so that
/// K = -df/dx for isotropic springs. With `psd`, a compressed spring's a is taken as 0 (its
/// axial part only), which makes K positive semi-definite at any state. Damping is not in K.
Eigen::SparseMatrix<double> stiffness_matrix(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                             bool psd = false);


/// The model's quasi-static response to displacing some nodes: with the `driven` nodes moved
/// by dx_d and every other non-free node (tools, fixed) still, the free nodes at the minimum
/// of the elastic energy move by dx_f = G dx_d with
///   K_ff G = -K_fd,   and the driven nodes then feel the force -S dx_d, S = K_dd + K_df G,
/// K the stiffness_matrix at x (3 rows and columns per node; positive semi-definite with
/// `psd`, the default, which keeps the response bounded at any state; without it, the
/// exact linearisation, which needs K_ff positive definite: a stable equilibrium). A
/// free node flagged `on_plane` (a table contact) keeps its z (its z row of G is 0) and
/// slides freely along the plane: the static limit of the twin's table, whose friction is
/// viscous (it slows sliding, it holds no force). A tiny diagonal, 1e-9 of K's largest,
/// keeps a part that no held node reaches (or a 2-D model's z) where it is.
///
/// G is also the limit of the deformation Jacobian A over a long prediction: with the tools
/// moving at constant velocities u, the damped model's free nodes settle to velocities G u
/// (every force that depends on velocity is then constant and drops out of K v = 0).
struct QuasiStaticResponse {
  std::vector<int> free_nodes;  ///< the free nodes (free kind, not driven), the row blocks of G
  std::vector<int> free_index;  ///< node -> its index in free_nodes, -1 for a driven or held node
  Eigen::MatrixXd influence;    ///< G, 3F x 3D (dimensionless)
  Eigen::MatrixXd schur;        ///< S, 3D x 3D, N/m
};

/// `driven`: distinct nodes of any kind; `on_plane`: empty or one flag per node. `who` names
/// the caller in errors (a config key). Throws std::invalid_argument for bad nodes and
/// std::runtime_error when K_ff cannot be factorised or G is not finite.
QuasiStaticResponse quasi_static_response(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                          const std::vector<int>& driven,
                                          const std::vector<unsigned char>& on_plane = {},
                                          const char* who = "quasi_static_response", bool psd = true);

}  // namespace msm
