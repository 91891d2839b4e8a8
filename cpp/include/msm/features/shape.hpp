#pragma once
/// @file Shape features of chapter 5: the whole contour (2D) or surface (3D) of the object
/// summarised by a low-dimensional s, whose interaction matrix the controller forms as
/// A_s = (ds/dx) A from the twin's A of the contour or surface nodes (feature.hpp).
///
/// - ContourFourierFeature: 2D contour Fourier descriptors (5.11)-(5.13).
/// - SphericalFourierFeature: 3D spherical Fourier descriptors (5.2)-(5.4).
/// - MomentsFeature: 3D moments (5.16)-(5.25): centroid, r1, r2, the principal axis lengths
///   and the orientation as theta-u of R R*^T.
///
/// Both Jacobians are exact derivatives of value() (checked against finite differences);
/// the thesis's closed forms (5.14) and (5.9) are contour_fourier_thesis_jacobian() and
/// spherical_fourier_thesis_jacobian(), equal to the exact ones where the points lie on
/// their own Fourier series.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "msm/features/feature.hpp"
#include "msm/model/mesh.hpp"

namespace msm {

/// 2D contour Fourier descriptors (5.13): s_c = (x_g, y_g, a_0, a_1, b_1, ..., a_p, b_p),
/// dim 2 p + 3. The centroid is the mean of the w contour points; each point's radial
/// distance rho_i and polar angle theta_i about it give the coefficients by least squares
/// over all w points, rho(theta) = a_0 + sum_l a_l cos(l theta) + b_l sin(l theta) (5.12).
/// The contour's nodes are given in their order along it; it must be star-shaped about its
/// centroid (theta strictly monotonic along it, one turn), or rho(theta) is not a function.
class ContourFourierFeature : public Feature {
 public:
  /// `nodes`: the contour's nodes in order along it (w >= 2 p + 2); `harmonics`: p >= 1.
  ContourFourierFeature(std::vector<int> nodes, int harmonics);
  std::string name() const override { return "contour_fourier"; }
  int dimension() const override { return 2 * p_ + 3; }
  int coords() const override { return 2; }
  const std::vector<int>& nodes() const override { return nodes_; }
  int harmonics() const { return p_; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  Eigen::VectorXd measure(const Percept& percept) const override;
  double condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  /// The contour rho(theta) of the coefficients `s` at angles `theta` (the reconstruction
  /// of Fig. 5.1), as 3 x n points (z = 0).
  Eigen::Matrix3Xd reconstruct(const Eigen::Ref<const Eigen::VectorXd>& s,
                               const Eigen::Ref<const Eigen::VectorXd>& theta) const;

 private:
  std::vector<int> nodes_;
  int p_;
};

/// The thesis's interaction of the contour descriptors, (5.14): ds_c = C_c^+ D dx with D
/// the w x 2w block diagonal of the rows [alpha_i beta_i] (which eliminate each point's
/// angular motion) and C_c = [alpha_i beta_i nu_i drho/dq] at x, so that A_s = C_c^+ L_c
/// with L_c = D A. Returned as the (2 p + 3) x 2w matrix C_c^+ D, to compare with the exact
/// ds/dx: they agree where the points lie on their fitted series (zero residual). nu_i is
/// alpha_i cos(theta_i) + beta_i sin(theta_i) (= rho_i), the coefficient of drho/dq.
Eigen::MatrixXd contour_fourier_thesis_jacobian(const ContourFourierFeature& feature,
                                                const Eigen::Ref<const Eigen::Matrix3Xd>& x);

/// 3D spherical Fourier descriptors (5.4): s = (x_g, y_g, z_g, a_00, ..., a_pq, b_01, ...,
/// b_pq, c_10, ..., c_pq, d_11, ..., d_pq), dim 4 (p + 1)(q + 1) - 2 (p + q), the coefficients
/// of rho(theta, phi) (5.3) fitted by least squares over the w surface points, theta the polar
/// angle and phi the azimuth of each point about the centroid (5.2); the terms that vanish
/// identically (sin 0) are left out. The surface must be star-shaped about its centroid.
class SphericalFourierFeature : public Feature {
 public:
  /// `nodes`: the surface nodes; `p`, `q`: the harmonics in theta and phi.
  SphericalFourierFeature(std::vector<int> nodes, int p, int q);
  std::string name() const override { return "spherical_fourier"; }
  int dimension() const override { return 4 * (p_ + 1) * (q_ + 1) - 2 * (p_ + q_); }
  int coords() const override { return 3; }
  const std::vector<int>& nodes() const override { return nodes_; }
  int harmonics_theta() const { return p_; }
  int harmonics_phi() const { return q_; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  Eigen::VectorXd measure(const Percept& percept) const override;
  double condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;

 private:
  std::vector<int> nodes_;
  int p_, q_;
};

/// The thesis's closed form (5.9): A_s = C_o^+ L_o with L_o = D A, D the rows [alpha_i beta_i
/// sigma_i] of (5.7) (the normal of the fitted surface at the point, which eliminates its
/// angular motion); returned as C_o^+ D, (dim s) x 3w. nu_i is that row dotted with the
/// radial direction, the coefficient of drho/dq.
Eigen::MatrixXd spherical_fourier_thesis_jacobian(const SphericalFourierFeature& feature,
                                                  const Eigen::Ref<const Eigen::Matrix3Xd>& x);

/// 3D moments (5.25): s = (x_g, y_g, z_g, r_1, r_2, l_1, l_2, l_3, thetau(R R*^T)), dim 11,
/// of the w surface points: centroid (5.19), r_1 = (mu_300 + mu_030 + mu_003) / w^2 (5.23),
/// r_2 = (mu_140 + mu_014 + mu_401) / w^2 (5.24, as written), l_i = sqrt(lambda_i / w) from
/// the eigenvalues of the inertia matrix M (5.16), R its unit eigenvectors (5.18).
///
/// The eigen-decomposition is numerical (Eigen's self-adjoint solver) rather than the
/// closed form (5.26)-(5.29), which divides by off-diagonal terms that vanish on symmetric
/// shapes. The eigenvectors are ordered and signed to follow a reference frame: the
/// target's R* at target(), then the last tracked R (track(), once per period), so that the
/// order does not swap where two eigenvalues come close (a hemisphere has two nearly equal
/// ones) and the axes keep their signs (v_3 = v_1 x v_2, det R = +1). Their derivatives,
/// dv_i = sum_j v_j v_j^T dM v_i / (lambda_i - lambda_j), grow as 1 / gap:
/// eigen_gap() reports the smallest relative gap for the loop's log.
class MomentsFeature : public Feature {
 public:
  /// `nodes`: the surface nodes (w >= 4).
  explicit MomentsFeature(std::vector<int> nodes);
  std::string name() const override { return "moments"; }
  int dimension() const override { return 11; }
  int coords() const override { return 3; }
  const std::vector<int>& nodes() const override { return nodes_; }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override;
  Eigen::VectorXd measure(const Percept& percept) const override;
  /// Sets R* (and the tracked frame) from the target points; returns s* (theta-u = 0).
  Eigen::VectorXd target(const Eigen::Ref<const Eigen::Matrix3Xd>& points) override;
  /// Follows the principal axes of the measured points (order and signs).
  void track(const Eigen::Ref<const Eigen::Matrix3Xd>& points) override;
  /// The smallest relative eigenvalue gap (the axes' derivatives grow as its inverse).
  double condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override { return ellipsoid(x).eigen_gap; }

  /// The ellipsoid of x: centroid, principal axes (columns of R, ordered and signed as
  /// value() does), their lengths l_i, and the smallest relative eigenvalue gap
  /// min |lambda_i - lambda_j| / max lambda.
  struct Ellipsoid {
    Eigen::Vector3d centroid;
    Eigen::Matrix3d axes;
    Eigen::Vector3d lengths;
    Eigen::Vector3d eigenvalues;  ///< of M, in the order of the axes
    double eigen_gap = 0;
  };
  Ellipsoid ellipsoid(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const;
  const Eigen::Matrix3d& desired_rotation() const { return R_star_; }
  const Eigen::Matrix3d& reference() const { return R_ref_; }
  /// Sets R* directly (a desired orientation known otherwise); the tracked frame too.
  void set_desired_rotation(const Eigen::Matrix3d& R_star);

 private:
  std::vector<int> nodes_;
  Eigen::Matrix3d R_star_ = Eigen::Matrix3d::Identity(), R_ref_ = Eigen::Matrix3d::Identity();
};

/// The central moment mu_ijk (5.17) of the points (3 x w) about their centroid.
double central_moment(const Eigen::Ref<const Eigen::Matrix3Xd>& x, int i, int j, int k);

/// The nodes of a planar mesh's contour in order along it (counter-clockwise about the
/// rest centroid), `count` of them spread evenly by arc length (0: all), skipping `exclude`
/// (the tools' nodes).
std::vector<int> contour_nodes(const Mesh& mesh, int count, const std::vector<int>& exclude = {});
/// The surface nodes of a 3D mesh (or contour nodes of a 2D one, in order), `count` of them
/// chosen by farthest-point sampling from the first (0: all), skipping `exclude` and, with
/// `polar_margin` > 0 (rad), the nodes within that angle of the polar axis (z) through the
/// centroid of the rest (the spherical descriptors' azimuth is undefined on it).
std::vector<int> surface_nodes(const Mesh& mesh, int count, const std::vector<int>& exclude = {},
                               double polar_margin = 0);

}  // namespace msm
