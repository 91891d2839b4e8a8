// 3D moments as a shape feature, (5.16)-(5.25) and appendix 7.1.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "msm/core/check.hpp"
#include "msm/features/shape.hpp"

namespace msm {

namespace {

/// The exponents of r_1 (5.23) and r_2 (5.24) as the thesis writes them.
constexpr int kR1[3][3] = {{3, 0, 0}, {0, 3, 0}, {0, 0, 3}};
constexpr int kR2[3][3] = {{1, 4, 0}, {0, 1, 4}, {4, 0, 1}};

double ipow(double v, int e) {
  double r = 1;
  for (int i = 0; i < e; ++i) r *= v;
  return r;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// The inverse of the left Jacobian of SO(3) at phi = theta u: d(theta u) = J_l^-1 omega
/// for a perturbation R~ -> exp([omega]x) R~.
Eigen::Matrix3d left_jacobian_inverse(const Eigen::Vector3d& phi) {
  const double t = phi.norm();
  const Eigen::Matrix3d S = skew(phi);
  const double c = t < 1e-4 ? 1.0 / 12 + t * t / 720 : 1 / (t * t) - (1 + std::cos(t)) / (2 * t * std::sin(t));
  return Eigen::Matrix3d::Identity() - 0.5 * S + c * S * S;
}

struct Decomposition {
  Eigen::Vector3d g;
  Eigen::Matrix3Xd c;
  Eigen::Matrix3d R;       ///< unit eigenvectors of M, ordered and signed to the reference
  Eigen::Vector3d lambda;  ///< their eigenvalues
  double gap = 0;
};

Decomposition decompose(const Eigen::Ref<const Eigen::Matrix3Xd>& x, const Eigen::Matrix3d& ref) {
  MSM_CHECK_ARG(x.allFinite(), "moments: a surface point is not finite");
  Decomposition d;
  d.g = x.rowwise().mean();
  d.c = x.colwise() - d.g;
  const Eigen::Matrix3d C = d.c * d.c.transpose();
  const Eigen::Matrix3d M = C.trace() * Eigen::Matrix3d::Identity() - C;  // (5.16)
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
  const Eigen::Vector3d ev = es.eigenvalues();
  const Eigen::Matrix3d V = es.eigenvectors();
  // A collinear (or single) point set has a zero-spread direction pair: C of rank < 2. C's
  // eigenvalues are tr C - M's, in the reverse order.
  const double c_middle = C.trace() - ev[1], c_largest = C.trace() - ev[0];
  MSM_CHECK_ARG(c_middle > 1e-12 * std::max(1.0, c_largest) && c_middle > 0,
                "moments: the surface points are collinear (their "
                "second moments have rank < 2): the principal axes are undefined");
  // The permutation of the eigenvectors closest to the reference's axes.
  static const std::array<std::array<int, 3>, 6> perms{
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  const Eigen::Matrix3d overlap = (ref.transpose() * V).cwiseAbs();  // (axis of ref, eigenvector)
  int best = 0;
  double best_score = -1;
  for (int p = 0; p < 6; ++p) {
    double score = 0;
    for (int a = 0; a < 3; ++a) score += overlap(a, perms[p][a]);
    if (score > best_score + 1e-12) {
      best_score = score;
      best = p;
    }
  }
  for (int a = 0; a < 3; ++a) {
    d.R.col(a) = V.col(perms[best][a]);
    d.lambda[a] = ev[perms[best][a]];
  }
  for (int a = 0; a < 2; ++a)
    if (d.R.col(a).dot(ref.col(a)) < 0) d.R.col(a) = -d.R.col(a);
  d.R.col(2) = d.R.col(0).cross(d.R.col(1));
  const double top = ev.cwiseAbs().maxCoeff();
  d.gap = std::min({std::abs(ev[1] - ev[0]), std::abs(ev[2] - ev[1])}) / top;
  return d;
}

/// d mu_ijk / d x_l (3-vector) for the centred point c_l (x, y, z) and the set's moments.
Eigen::Vector3d moment_gradient(const Eigen::Ref<const Eigen::Matrix3Xd>& centred, const Eigen::Vector3d& cl,
                                const int e[3], const Eigen::Vector3d& lower) {
  const double w = static_cast<double>(centred.cols());
  Eigen::Vector3d grad;
  for (int a = 0; a < 3; ++a) {
    if (e[a] == 0) {
      grad[a] = 0;
      continue;
    }
    double prod = e[a];
    for (int b = 0; b < 3; ++b) prod *= ipow(cl[b], b == a ? e[b] - 1 : e[b]);
    grad[a] = prod - e[a] * lower[a] / w;  // the centroid's share: d x_g / d x_l = 1 / w
  }
  return grad;
}

/// mu with exponent e[a] lowered by one, for each axis a (0 where e[a] = 0).
Eigen::Vector3d lowered_moments(const Eigen::Ref<const Eigen::Matrix3Xd>& centred, const int e[3]) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    if (e[a] == 0) continue;
    for (Eigen::Index l = 0; l < centred.cols(); ++l) {
      double prod = 1;
      for (int b = 0; b < 3; ++b) prod *= ipow(centred(b, l), b == a ? e[b] - 1 : e[b]);
      out[a] += prod;
    }
  }
  return out;
}

double moment_of_centred(const Eigen::Ref<const Eigen::Matrix3Xd>& c, const int e[3]) {
  double sum = 0;
  for (Eigen::Index l = 0; l < c.cols(); ++l) sum += ipow(c(0, l), e[0]) * ipow(c(1, l), e[1]) * ipow(c(2, l), e[2]);
  return sum;
}

}  // namespace

double central_moment(const Eigen::Ref<const Eigen::Matrix3Xd>& x, int i, int j, int k) {
  MSM_CHECK_ARG(x.cols() > 0 && i >= 0 && j >= 0 && k >= 0, "central_moment: needs points and exponents >= 0");
  const int e[3] = {i, j, k};
  const Eigen::Matrix3Xd c = x.colwise() - Eigen::Vector3d(x.rowwise().mean());
  return moment_of_centred(c, e);
}

MomentsFeature::MomentsFeature(std::vector<int> nodes) : nodes_(std::move(nodes)) {
  MSM_CHECK_ARG(nodes_.size() >= 4, "moments: ", nodes_.size(),
                " surface points cannot define an ellipsoid (at least 4, "
                "not coplanar in a line)");
  for (size_t i = 0; i < nodes_.size(); ++i)
    MSM_CHECK_ARG(nodes_[i] >= 0, "moments: node ", nodes_[i], " of surface point ", i, " is negative");
}

MomentsFeature::Ellipsoid MomentsFeature::ellipsoid(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  MSM_CHECK_SIZE("moments x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(nodes_.size()));
  const Decomposition d = decompose(x, R_ref_);
  Ellipsoid e;
  e.centroid = d.g;
  e.axes = d.R;
  e.eigenvalues = d.lambda;
  e.lengths = (d.lambda.array().max(0.0) / static_cast<double>(x.cols())).sqrt();
  e.eigen_gap = d.gap;
  return e;
}

Eigen::VectorXd MomentsFeature::value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  const Ellipsoid e = ellipsoid(x);
  const Eigen::Matrix3Xd c = x.colwise() - e.centroid;
  const double w2 = static_cast<double>(x.cols()) * static_cast<double>(x.cols());
  double r1 = 0, r2 = 0;
  for (int m = 0; m < 3; ++m) {
    r1 += moment_of_centred(c, kR1[m]);
    r2 += moment_of_centred(c, kR2[m]);
  }
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(e.axes * R_star_.transpose()));
  Eigen::VectorXd s(11);
  s << e.centroid, r1 / w2, r2 / w2, e.lengths, aa.angle() * aa.axis();
  return s;
}

FeatureJacobian MomentsFeature::jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  MSM_CHECK_SIZE("moments.jacobian x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(nodes_.size()));
  const Decomposition d = decompose(x, R_ref_);
  const Eigen::Index w = x.cols();
  const double wd = static_cast<double>(w), w2 = wd * wd;
  const Eigen::Vector3d l = (d.lambda.array().max(0.0) / wd).sqrt();
  for (int a = 0; a < 3; ++a)
    MSM_CHECK_ARG(l[a] > 0, "moments: principal axis ", a,
                  " has zero length (flat point set): its derivative is undefined");
  std::array<Eigen::Vector3d, 3> low1, low2;
  for (int m = 0; m < 3; ++m) {
    low1[m] = lowered_moments(d.c, kR1[m]);
    low2[m] = lowered_moments(d.c, kR2[m]);
  }
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(d.R * R_star_.transpose()));
  const Eigen::Matrix3d Jl_inv = left_jacobian_inverse(aa.angle() * aa.axis());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(11, 3 * w);
  const Eigen::Matrix3d& R = d.R;
  for (Eigen::Index k = 0; k < w; ++k) {
    const Eigen::Vector3d cl = d.c.col(k);
    J.block<3, 3>(0, 3 * k) = Eigen::Matrix3d::Identity() / wd;
    Eigen::Vector3d g1 = Eigen::Vector3d::Zero(), g2 = Eigen::Vector3d::Zero();
    for (int m = 0; m < 3; ++m) {
      g1 += moment_gradient(d.c, cl, kR1[m], low1[m]);
      g2 += moment_gradient(d.c, cl, kR2[m], low2[m]);
    }
    J.block<1, 3>(3, 3 * k) = g1.transpose() / w2;
    J.block<1, 3>(4, 3 * k) = g2.transpose() / w2;
    // dM for point k moving along axis a: 2 c_a I - (e_a c^T + c e_a^T) (the centroid's
    // share vanishes: sum of c = 0). v_j^T dM v_i = 2 c_a delta_ij - (v_j[a] p_i + p_j v_i[a]).
    const Eigen::Vector3d p = R.transpose() * cl;  // p_i = c . v_i
    for (int a = 0; a < 3; ++a) {
      const auto vdv = [&](int j, int i) { return 2 * cl[a] * (i == j) - (R(a, j) * p[i] + p[j] * R(a, i)); };
      for (int i = 0; i < 3; ++i) J(5 + i, 3 * k + a) = vdv(i, i) / (2 * wd * l[i]);  // l = sqrt(lambda / w)
      // omega with [omega]x = dR R^T: sum over i < j of c_ij (v_i x v_j), c_ij = v_j^T dM v_i / (lambda_i - lambda_j).
      const auto cij = [&](int i, int j) { return vdv(j, i) / (d.lambda[i] - d.lambda[j]); };
      const Eigen::Vector3d omega = cij(0, 1) * R.col(2) - cij(0, 2) * R.col(1) + cij(1, 2) * R.col(0);
      J.block<3, 1>(8, 3 * k + a) = Jl_inv * omega;
    }
  }
  return J.sparseView();
}

Eigen::VectorXd MomentsFeature::measure(const Percept& p) const {
  MSM_CHECK_ARG(p.valid, "moments.measure: the percept is not valid");
  return value(p.points);
}

Eigen::VectorXd MomentsFeature::target(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  MSM_CHECK_SIZE("moments target", points.rows(), points.cols(), 3, static_cast<Eigen::Index>(nodes_.size()));
  // The target's own axes, by ascending eigenvalue, right-handed.
  const Eigen::Matrix3d C = [&] {
    const Eigen::Matrix3Xd c = points.colwise() - Eigen::Vector3d(points.rowwise().mean());
    return Eigen::Matrix3d(c * c.transpose());
  }();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C.trace() * Eigen::Matrix3d::Identity() - C);
  Eigen::Matrix3d R = es.eigenvectors();
  R.col(2) = R.col(0).cross(R.col(1));
  set_desired_rotation(R);
  return value(points);
}

void MomentsFeature::track(const Eigen::Ref<const Eigen::Matrix3Xd>& points) {
  if (points.allFinite()) R_ref_ = ellipsoid(points).axes;
}

void MomentsFeature::set_desired_rotation(const Eigen::Matrix3d& R) {
  MSM_CHECK_ARG(R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0,
                "moments: the desired orientation is not a rotation (orthonormal, det +1)");
  R_star_ = R;
  R_ref_ = R;
}

}  // namespace msm
