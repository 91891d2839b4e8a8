#pragma once
// The one finite-difference checker of the tests: any map f: R^n -> R^m against its
// analytic Jacobian (m x n), by central differences. Features, and later derivatives,
// reuse it (Pinocchio's *-derivatives tests).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>

#include "msm/features/feature.hpp"

namespace msm::test {

/// Central differences of f at x with step eps: m x n.
inline Eigen::MatrixXd finite_difference_jacobian(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                                  const Eigen::VectorXd& x, double eps = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index c = 0; c < x.size(); ++c) {
    Eigen::VectorXd xp = x, xm = x;
    xp[c] += eps;
    xm[c] -= eps;
    J.col(c) = (f(xp) - f(xm)) / (2 * eps);
  }
  return J;
}

/// Expects |J_analytic - J_fd| <= tol (1 + |J_fd|) entry-wise.
inline void expect_jacobian_matches(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& fd, double tol,
                                    const std::string& what) {
  ASSERT_EQ(analytic.rows(), fd.rows()) << what;
  ASSERT_EQ(analytic.cols(), fd.cols()) << what;
  const double worst = ((analytic - fd).array().abs() / (1 + fd.array().abs())).maxCoeff();
  EXPECT_LE(worst, tol) << what << ": analytic\n" << analytic << "\nfinite differences\n" << fd;
}

/// A feature's ds/dx at the node positions x (3 x K) against finite differences of its
/// value over the coords() first coordinates of each node.
inline void expect_feature_jacobian_matches_fd(const Feature& feature, const Eigen::Matrix3Xd& x, double tol = 1e-7,
                                               double eps = 1e-6) {
  const int d = feature.coords(), K = static_cast<int>(x.cols());
  Eigen::VectorXd flat(d * K);
  for (int k = 0; k < K; ++k) flat.segment(d * k, d) = x.col(k).head(d);
  const auto f = [&](const Eigen::VectorXd& v) {
    Eigen::Matrix3Xd p = x;
    for (int k = 0; k < K; ++k) p.col(k).head(d) = v.segment(d * k, d);
    return Eigen::VectorXd(feature.value(p));
  };
  expect_jacobian_matches(Eigen::MatrixXd(feature.jacobian(x)), finite_difference_jacobian(f, flat, eps), tol,
                          "feature '" + feature.name() + "'");
}

}  // namespace msm::test
