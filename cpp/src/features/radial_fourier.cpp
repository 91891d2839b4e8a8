// Fourier descriptors of a shape's radial distance about its centroid: the 2D contour's
// rho(theta) (5.11)-(5.15) and the 3D surface's rho(theta, phi) (5.2)-(5.10). Both are one
// least-squares fit, shared here: the centroid, each point's distance and angles about it,
// the coefficients, and the exact derivative of all of it.
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <functional>

#include "msm/core/check.hpp"
#include "msm/features/shape.hpp"

namespace msm {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A basis of the radial function: its row Phi(angles) and d Phi / d angle_a for each angle.
struct Basis {
  int angles = 1;  ///< 1: theta (2D); 2: theta, phi (3D)
  int size = 0;    ///< number of coefficients
  std::function<void(const double* angle, Eigen::Ref<Eigen::RowVectorXd> row, Eigen::Ref<Eigen::MatrixXd> drow)> eval;
};

/// The contour's basis (5.12): [1, cos t, sin t, ..., cos p t, sin p t].
Basis contour_basis(int p) {
  Basis b;
  b.angles = 1;
  b.size = 2 * p + 1;
  b.eval = [p](const double* a, Eigen::Ref<Eigen::RowVectorXd> row, Eigen::Ref<Eigen::MatrixXd> d) {
    const double t = a[0];
    row[0] = 1;
    d(0, 0) = 0;
    for (int l = 1; l <= p; ++l) {
      row[2 * l - 1] = std::cos(l * t);
      row[2 * l] = std::sin(l * t);
      d(0, 2 * l - 1) = -l * std::sin(l * t);
      d(0, 2 * l) = l * std::cos(l * t);
    }
  };
  return b;
}

/// The surface's basis (5.3) without the terms that vanish identically (sin 0 = 0), in the
/// order of (5.4): every a_lj, then b_lj (j >= 1), c_lj (l >= 1), d_lj (l, j >= 1).
Basis sphere_basis(int p, int q) {
  Basis b;
  b.angles = 2;
  b.size = (p + 1) * (q + 1) + (p + 1) * q + p * (q + 1) + p * q;
  b.eval = [p, q](const double* a, Eigen::Ref<Eigen::RowVectorXd> row, Eigen::Ref<Eigen::MatrixXd> d) {
    const double th = a[0], ph = a[1];
    int k = 0;
    const auto put = [&](double f, double df_th, double df_ph) {
      row[k] = f;
      d(0, k) = df_th;
      d(1, k) = df_ph;
      ++k;
    };
    for (int l = 0; l <= p; ++l)
      for (int j = 0; j <= q; ++j)
        put(std::cos(l * th) * std::cos(j * ph), -l * std::sin(l * th) * std::cos(j * ph),
            -j * std::cos(l * th) * std::sin(j * ph));
    for (int l = 0; l <= p; ++l)
      for (int j = 1; j <= q; ++j)
        put(std::cos(l * th) * std::sin(j * ph), -l * std::sin(l * th) * std::sin(j * ph),
            j * std::cos(l * th) * std::cos(j * ph));
    for (int l = 1; l <= p; ++l)
      for (int j = 0; j <= q; ++j)
        put(std::sin(l * th) * std::cos(j * ph), l * std::cos(l * th) * std::cos(j * ph),
            -j * std::sin(l * th) * std::sin(j * ph));
    for (int l = 1; l <= p; ++l)
      for (int j = 1; j <= q; ++j)
        put(std::sin(l * th) * std::sin(j * ph), l * std::cos(l * th) * std::sin(j * ph),
            j * std::sin(l * th) * std::cos(j * ph));
  };
  return b;
}

/// The fit of a point set (3 x w; the first `dim` coordinates) about its centroid.
struct RadialFit {
  int dim = 2;
  Eigen::VectorXd g;                  ///< centroid (dim)
  Eigen::MatrixXd c;                  ///< dim x w centred points
  Eigen::VectorXd rho;                ///< distances
  Eigen::MatrixXd angle;              ///< angles x w: theta (and phi)
  Eigen::MatrixXd Phi;                ///< w x k
  std::vector<Eigen::MatrixXd> dPhi;  ///< per angle: w x k
  Eigen::LDLT<Eigen::MatrixXd> normal;
  Eigen::VectorXd q;
  double condition = 0;  ///< smallest over largest singular value of Phi
  /// d angle_a / d c_i: dim x angles for point i.
  Eigen::MatrixXd angle_gradient(Eigen::Index i) const {
    Eigen::MatrixXd T(dim, angle.rows());
    if (dim == 2) {
      T.col(0) = Eigen::Vector2d(-c(1, i), c(0, i)) / (rho[i] * rho[i]);
    } else {
      const double x = c(0, i), y = c(1, i), z = c(2, i), rxy2 = x * x + y * y, rxy = std::sqrt(rxy2),
                   r2 = rho[i] * rho[i];
      T.col(0) = Eigen::Vector3d(z * x / (rxy * r2), z * y / (rxy * r2), -rxy / r2);  // theta = atan2(rxy, z)
      T.col(1) = Eigen::Vector3d(-y / rxy2, x / rxy2, 0);                             // phi = atan2(y, x)
    }
    return T;
  }
};

RadialFit radial_fit(const Eigen::Ref<const Eigen::Matrix3Xd>& x, const Basis& basis, const char* who) {
  const Eigen::Index w = x.cols();
  MSM_CHECK_ARG(x.allFinite(), who, ": a point is not finite");
  RadialFit F;
  F.dim = basis.angles + 1;
  F.g = x.topRows(F.dim).rowwise().mean();
  F.c = x.topRows(F.dim).colwise() - F.g;
  F.rho.resize(w);
  F.angle.resize(basis.angles, w);
  for (Eigen::Index i = 0; i < w; ++i) {
    F.rho[i] = F.c.col(i).norm();
    MSM_CHECK_ARG(F.rho[i] > 0, who, ": point ", i, " is at the centroid: its angles are undefined");
    if (F.dim == 2) {
      F.angle(0, i) = std::atan2(F.c(1, i), F.c(0, i));
    } else {
      const double rxy = F.c.col(i).head<2>().norm();
      MSM_CHECK_ARG(rxy > 1e-9 * F.rho[i], who, ": point ", i,
                    " is on the polar axis through the centroid: its "
                    "azimuth is undefined (features.polar_margin leaves such nodes out)");
      F.angle(0, i) = std::atan2(rxy, F.c(2, i));
      F.angle(1, i) = std::atan2(F.c(1, i), F.c(0, i));
    }
  }
  F.Phi.resize(w, basis.size);
  F.dPhi.assign(static_cast<size_t>(basis.angles), Eigen::MatrixXd(w, basis.size));
  Eigen::RowVectorXd row(basis.size);
  Eigen::MatrixXd drow(basis.angles, basis.size);
  for (Eigen::Index i = 0; i < w; ++i) {
    basis.eval(F.angle.col(i).data(), row, drow);
    F.Phi.row(i) = row;
    for (int a = 0; a < basis.angles; ++a) F.dPhi[static_cast<size_t>(a)].row(i) = drow.row(a);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(F.Phi);
  const double cond = svd.singularValues()[basis.size - 1] / svd.singularValues()[0];
  F.condition = cond;
  MSM_CHECK_ARG(cond > 1e-8, who, ": the ", w, " points do not determine the ", basis.size,
                " coefficients (least squares rank deficient, condition ", cond,
                "): use fewer harmonics or more points");
  F.normal.compute(F.Phi.transpose() * F.Phi);
  F.q = F.normal.solve(F.Phi.transpose() * F.rho);
  return F;
}

/// s = (g, q) and its exact derivative: q = N^-1 Phi^T rho, so
///   dq = N^-1 sum_i [Phi_i^T drho_i + sum_a (dPhi_ai^T r_i - Phi_i^T (dPhi_ai q)) dangle_ai]
/// with r the residual, drho_i = u_i^T dc_i, dangle_ai = T_ai^T dc_i, and dc_i = dx_i - dg
/// (every point moves the centroid by 1/w).
Eigen::MatrixXd radial_jacobian(const RadialFit& F) {
  const Eigen::Index w = F.c.cols();
  const int d = F.dim, k = static_cast<int>(F.q.size()), A = static_cast<int>(F.angle.rows());
  const Eigen::VectorXd r = F.rho - F.Phi * F.q;
  const Eigen::MatrixXd H = F.normal.solve(F.Phi.transpose());  // k x w
  Eigen::MatrixXd dq(k, d * w);
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(k, d);
  for (Eigen::Index i = 0; i < w; ++i) {
    Eigen::MatrixXd block = H.col(i) * (F.c.col(i) / F.rho[i]).transpose();
    const Eigen::MatrixXd T = F.angle_gradient(i);
    for (int a = 0; a < A; ++a) {
      const Eigen::MatrixXd& dP = F.dPhi[static_cast<size_t>(a)];
      const Eigen::VectorXd G =
          F.normal.solve(dP.row(i).transpose() * r[i] - F.Phi.row(i).transpose() * dP.row(i).dot(F.q));
      block += G * T.col(a).transpose();
    }
    dq.middleCols(d * i, d) = block;
    mean += block;
  }
  mean /= static_cast<double>(w);
  Eigen::MatrixXd J(d + k, d * w);
  for (Eigen::Index i = 0; i < w; ++i) {
    J.block(0, d * i, d, d) = Eigen::MatrixXd::Identity(d, d) / static_cast<double>(w);
    J.block(d, d * i, k, d) = dq.middleCols(d * i, d) - mean;
  }
  return J;
}

/// The thesis's closed form (5.9) / (5.14): each point's row [alpha beta (sigma)] eliminates
/// its angular motion, C = [alpha beta (sigma) nu drho/dq], ds = C^+ D dx.
Eigen::MatrixXd radial_thesis_jacobian(const RadialFit& F) {
  const Eigen::Index w = F.c.cols();
  const int d = F.dim, k = static_cast<int>(F.q.size());
  Eigen::MatrixXd C(w, d + k), D = Eigen::MatrixXd::Zero(w, d * w);
  for (Eigen::Index i = 0; i < w; ++i) {
    const double rho = F.Phi.row(i).dot(F.q);  // of the series
    Eigen::VectorXd e(d);                      // the row that eliminates the angles, and nu
    double nu;
    if (d == 2) {
      const double t = F.angle(0, i), drho = F.dPhi[0].row(i).dot(F.q);
      e << rho * std::cos(t) + drho * std::sin(t), rho * std::sin(t) - drho * std::cos(t);  // alpha, beta (5.14)
      nu = e[0] * std::cos(t) + e[1] * std::sin(t);
    } else {
      const double th = F.angle(0, i), ph = F.angle(1, i);
      const double dth = F.dPhi[0].row(i).dot(F.q), dph = F.dPhi[1].row(i).dot(F.q);
      // d x / d theta (a1, b1, c1) and d x / d phi (a2, b2, c2) of (5.2), as (5.7).
      const Eigen::Vector3d t1((dth * std::sin(th) + rho * std::cos(th)) * std::cos(ph),
                               (dth * std::sin(th) + rho * std::cos(th)) * std::sin(ph),
                               dth * std::cos(th) - rho * std::sin(th));
      const Eigen::Vector3d t2((dph * std::cos(ph) - rho * std::sin(ph)) * std::sin(th),
                               (dph * std::sin(ph) + rho * std::cos(ph)) * std::sin(th), dph * std::cos(th));
      e = t1.cross(t2);  // (alpha, beta, sigma) = (b1 c2 - b2 c1, a2 c1 - a1 c2, a1 b2 - a2 b1)
      nu = e.dot(Eigen::Vector3d(std::cos(ph) * std::sin(th), std::sin(ph) * std::sin(th), std::cos(th)));
    }
    C.row(i).head(d) = e.transpose();
    C.row(i).tail(k) = nu * F.Phi.row(i);
    D.block(i, d * i, 1, d) = e.transpose();
  }
  return C.completeOrthogonalDecomposition().pseudoInverse() * D;
}

/// rho(theta) of a contour is a function only if the contour turns once, monotonically,
/// about its centroid.
void check_star_shaped(const RadialFit& F, const char* who) {
  const Eigen::Index w = F.c.cols();
  double turn = 0;
  int sign = 0;
  for (Eigen::Index i = 0; i < w; ++i) {
    double dt = F.angle(0, (i + 1) % w) - F.angle(0, i);
    dt -= 2 * kPi * std::round(dt / (2 * kPi));
    const int s = dt > 0 ? 1 : dt < 0 ? -1 : 0;
    MSM_CHECK_ARG(s != 0 && (sign == 0 || s == sign), who,
                  ": the contour is not star-shaped about its centroid at point ", (i + 1) % w,
                  " (its polar angle turns back: a self-intersecting or folded contour), so rho(theta) "
                  "is not a function");
    sign = s;
    turn += dt;
  }
  MSM_CHECK_ARG(std::abs(std::abs(turn) - 2 * kPi) < 1e-6, who, ": the contour turns ", turn / (2 * kPi),
                " times about its centroid, not once");
}

void check_nodes(const std::vector<int>& nodes, const char* who) {
  for (size_t i = 0; i < nodes.size(); ++i)
    MSM_CHECK_ARG(nodes[i] >= 0, who, ": node ", nodes[i], " of point ", i, " is negative");
}

}  // namespace

// ---------------------------------------------------------------------------------------

ContourFourierFeature::ContourFourierFeature(std::vector<int> nodes, int harmonics)
    : nodes_(std::move(nodes)), p_(harmonics) {
  MSM_CHECK_ARG(p_ >= 1, "contour_fourier: features.harmonics must be >= 1, got ", p_);
  MSM_CHECK_ARG(static_cast<int>(nodes_.size()) >= 2 * p_ + 2, "contour_fourier: ", nodes_.size(),
                " contour points cannot determine the ", 2 * p_ + 1, " coefficients of ", p_,
                " harmonics with a residual (at least ", 2 * p_ + 2, " needed): use fewer harmonics or more points");
  check_nodes(nodes_, "contour_fourier");
}

namespace {
RadialFit contour_fit(const Eigen::Ref<const Eigen::Matrix3Xd>& x, int p, size_t w) {
  MSM_CHECK_SIZE("contour_fourier x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(w));
  RadialFit F = radial_fit(x, contour_basis(p), "contour_fourier");
  check_star_shaped(F, "contour_fourier");
  return F;
}
}  // namespace

Eigen::VectorXd ContourFourierFeature::value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  const RadialFit F = contour_fit(x, p_, nodes_.size());
  Eigen::VectorXd s(dimension());
  s << F.g, F.q;
  return s;
}

FeatureJacobian ContourFourierFeature::jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  return radial_jacobian(contour_fit(x, p_, nodes_.size())).sparseView();
}

Eigen::VectorXd ContourFourierFeature::measure(const Percept& p) const {
  MSM_CHECK_ARG(p.valid, "contour_fourier.measure: the percept is not valid");
  return value(p.points);
}

double ContourFourierFeature::condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  return contour_fit(x, p_, nodes_.size()).condition;
}

Eigen::Matrix3Xd ContourFourierFeature::reconstruct(const Eigen::Ref<const Eigen::VectorXd>& s,
                                                    const Eigen::Ref<const Eigen::VectorXd>& theta) const {
  MSM_CHECK_ARG(s.size() == dimension(), "contour_fourier.reconstruct: s has ", s.size(), " values, expected ",
                dimension());
  const Basis b = contour_basis(p_);
  Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, theta.size());
  Eigen::RowVectorXd row(b.size);
  Eigen::MatrixXd drow(1, b.size);
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double t = theta[i];
    b.eval(&t, row, drow);
    out.col(i).head<2>() =
        s.head<2>() + row.dot(s.tail(b.size)) * Eigen::Vector2d(std::cos(theta[i]), std::sin(theta[i]));
  }
  return out;
}

Eigen::MatrixXd contour_fourier_thesis_jacobian(const ContourFourierFeature& f,
                                                const Eigen::Ref<const Eigen::Matrix3Xd>& x) {
  return radial_thesis_jacobian(contour_fit(x, f.harmonics(), f.nodes().size()));
}

// ---------------------------------------------------------------------------------------

SphericalFourierFeature::SphericalFourierFeature(std::vector<int> nodes, int p, int q)
    : nodes_(std::move(nodes)), p_(p), q_(q) {
  MSM_CHECK_ARG(p_ >= 0 && q_ >= 0 && p_ + q_ >= 1,
                "spherical_fourier: features.harmonics_theta and harmonics_phi must "
                "be >= 0, not both 0, got ",
                p_, " and ", q_);
  const int k = dimension() - 3;
  MSM_CHECK_ARG(static_cast<int>(nodes_.size()) >= k + 1, "spherical_fourier: ", nodes_.size(),
                " surface points cannot determine the ", k, " coefficients of p = ", p_, ", q = ", q_,
                " harmonics with a residual (at least ", k + 1, " needed): use fewer harmonics or more points");
  check_nodes(nodes_, "spherical_fourier");
}

namespace {
RadialFit sphere_fit(const Eigen::Ref<const Eigen::Matrix3Xd>& x, int p, int q, size_t w) {
  MSM_CHECK_SIZE("spherical_fourier x", x.rows(), x.cols(), 3, static_cast<Eigen::Index>(w));
  return radial_fit(x, sphere_basis(p, q), "spherical_fourier");
}
}  // namespace

Eigen::VectorXd SphericalFourierFeature::value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  const RadialFit F = sphere_fit(x, p_, q_, nodes_.size());
  Eigen::VectorXd s(dimension());
  s << F.g, F.q;
  return s;
}

FeatureJacobian SphericalFourierFeature::jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  return radial_jacobian(sphere_fit(x, p_, q_, nodes_.size())).sparseView();
}

Eigen::VectorXd SphericalFourierFeature::measure(const Percept& p) const {
  MSM_CHECK_ARG(p.valid, "spherical_fourier.measure: the percept is not valid");
  return value(p.points);
}

double SphericalFourierFeature::condition(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const {
  return sphere_fit(x, p_, q_, nodes_.size()).condition;
}

Eigen::MatrixXd spherical_fourier_thesis_jacobian(const SphericalFourierFeature& f,
                                                  const Eigen::Ref<const Eigen::Matrix3Xd>& x) {
  return radial_thesis_jacobian(sphere_fit(x, f.harmonics_theta(), f.harmonics_phi(), f.nodes().size()));
}

}  // namespace msm
