#pragma once
/// @file The spring of the MSM, (3.2), and its derivative, (3.32): the one place the model's
/// force, the tangent Jacobian and the propagation recursion take them from.
///
/// With d = x_j - x_i, L = |d|, rest length l0 and K = diag(kx, ky, kz):
///   a = 1 - l0 / L,   b = l0 / L^3
///   force on i:      f_i = K a d                                                   (3.2)
///   derivative:      df_i/dx_j w = K (a w + b d (d . w)),  df_i/dx_j = K (a I + b d d^T)   (3.32)
/// (df_i/dx_i = -df_i/dx_j; the matrix depends on d d^T and |d| only, so both orientations
/// of a spring share it.)
#include <Eigen/Core>

namespace msm {

/// The per-spring scalars a and b at length L (m) for rest length l0 (m), from 1 / L.
struct SpringCoefficients {
  double a;  ///< 1 - l0 / L, exactly 0 at rest
  double b;  ///< l0 / L^3, 1/m^2
};
inline SpringCoefficients spring_coefficients(double L, double l0, double inv_L) {
  return {(L - l0) * inv_L, l0 * inv_L * inv_L * inv_L};
}
inline SpringCoefficients spring_coefficients(double L, double l0) { return spring_coefficients(L, l0, 1.0 / L); }

/// The derivative's action (3.32) before K: g = a w + b d (d . w), per axis.
inline void spring_derivative_action(double a, double b, double dx, double dy, double dz, double wx, double wy,
                                     double wz, double& gx, double& gy, double& gz) {
  const double bs = b * (dx * wx + dy * wy + dz * wz);
  gx = a * wx + bs * dx;
  gy = a * wy + bs * dy;
  gz = a * wz + bs * dz;
}

/// df_i/dx_j of (3.32) as a 3 x 3 matrix, N/m: K (a I + b d d^T).
inline Eigen::Matrix3d spring_derivative(const Eigen::Vector3d& d, double l0, const Eigen::Vector3d& k) {
  const SpringCoefficients c = spring_coefficients(d.norm(), l0);
  return k.asDiagonal() * (c.a * Eigen::Matrix3d::Identity() + c.b * d * d.transpose());
}

}  // namespace msm
