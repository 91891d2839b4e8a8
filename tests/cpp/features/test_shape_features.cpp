// Chapter 5's shape features: values against closed forms, Jacobians against finite
// differences (the one shared helper), the thesis's closed form (5.14), the eigenvector
// order through a near-degenerate shape, bad input, and the node selections.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/features/shape.hpp"

namespace msm {
namespace {
using test::expect_throw_with;

constexpr double kPi = 3.14159265358979323846;

std::vector<int> iota(int n) {
  std::vector<int> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = i;
  return v;
}

/// w points of the contour with centroid g and coefficients q at evenly spaced angles.
Eigen::Matrix3Xd fourier_contour(const Eigen::Vector2d& g, const Eigen::VectorXd& q, int w, double phase = 0.1) {
  const int p = static_cast<int>(q.size() - 1) / 2;
  Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Zero(3, w);
  for (int i = 0; i < w; ++i) {
    const double t = phase + 2 * kPi * i / w - kPi;
    double rho = q[0];
    for (int l = 1; l <= p; ++l) rho += q[2 * l - 1] * std::cos(l * t) + q[2 * l] * std::sin(l * t);
    x.col(i).head<2>() = g + rho * Eigen::Vector2d(std::cos(t), std::sin(t));
  }
  return x;
}

/// A deformed disc contour: radius 0.1 m, random smooth radial bumps and point jitter.
Eigen::Matrix3Xd bumpy_contour(int w, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(9);
  q[0] = 0.1;
  for (int i = 3; i < 9; ++i) q[i] = 0.01 * n(rng);  // harmonics 2-4: keeps the centroid near g
  Eigen::Matrix3Xd x = fourier_contour({0.02, -0.01}, q, w);
  for (int i = 0; i < w; ++i) x.col(i).head<2>() += 1e-3 * Eigen::Vector2d(n(rng), n(rng));
  return x;
}

TEST(ContourFourier, RecoversTheCoefficientsOfItsOwnSeries) {
  Eigen::VectorXd q(7);
  q << 0.1, 0, 0, 0.01, -0.005, 0.003, 0.002;  // no first harmonic: the centroid is the pole
  const Eigen::Matrix3Xd x = fourier_contour({0.3, -0.2}, q, 32);
  const ContourFourierFeature f(iota(32), 3);
  const Eigen::VectorXd s = f.value(x);
  ASSERT_EQ(s.size(), 9);
  EXPECT_NEAR((s.head<2>() - Eigen::Vector2d(0.3, -0.2)).norm(), 0, 1e-12);
  EXPECT_LT((s.tail(7) - q).norm(), 1e-12);
  // The reconstruction passes through the points.
  Eigen::VectorXd theta(32);
  for (int i = 0; i < 32; ++i) theta[i] = std::atan2(x(1, i) - s[1], x(0, i) - s[0]);
  EXPECT_LT((f.reconstruct(s, theta) - x).norm(), 1e-12);
  // Even angles: the basis is orthogonal, the fit perfectly conditioned.
  EXPECT_NEAR(f.condition(x), std::sqrt(0.5), 1e-9);
  EXPECT_EQ(PointFeature(2, iota(32)).condition(x), 1.0);
}

TEST(ContourFourier, JacobianMatchesFiniteDifferencesAtDeformedStates) {
  for (int p : {2, 6, 8}) {
    const ContourFourierFeature f(iota(32), p);
    for (unsigned seed : {1u, 2u, 3u}) test::expect_feature_jacobian_matches_fd(f, bumpy_contour(32, seed), 1e-6);
  }
}

TEST(ContourFourier, TheThesisClosedFormAgreesWithTheChainRuleOnItsSeries) {
  // Points on their own series (no first harmonic, even angles) moved by a change ds of
  // the shape that keeps them so: both forms give ds back. Off the series they differ by
  // the residual's share, which the exact form keeps.
  Eigen::VectorXd q(13);
  q << 0.1, 0, 0, 0.01, -0.004, 0.003, 0.002, -0.002, 0.001, 0.0005, 0.0008, -0.0004, 0.0002;
  const Eigen::Vector2d g(0.05, 0.01);
  const int w = 32, p = 6;
  const ContourFourierFeature f(iota(w), p);
  const Eigen::Matrix3Xd x = fourier_contour(g, q, w);
  const Eigen::MatrixXd exact(f.jacobian(x)), thesis = contour_fourier_thesis_jacobian(f, x);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::VectorXd ds(2 * p + 3);
    for (int i = 0; i < ds.size(); ++i) ds[i] = 1e-3 * n(rng);
    ds[3] = ds[4] = 0;  // a first harmonic would move the centroid away from the pole
    const double h = 1e-6;
    Eigen::VectorXd qp = q + h * ds.tail(2 * p + 1);
    const Eigen::Matrix3Xd xp = fourier_contour(g + h * ds.head<2>(), qp, w);
    Eigen::VectorXd dx(2 * w);
    for (int i = 0; i < w; ++i) dx.segment<2>(2 * i) = (xp.col(i) - x.col(i)).head<2>() / h;
    EXPECT_LT((exact * dx - ds).norm(), 1e-6 * ds.norm()) << "trial " << trial;
    EXPECT_LT((thesis * dx - ds).norm(), 1e-6 * ds.norm()) << "trial " << trial;
  }
  // On a contour off its series the two differ: the closed form is an approximation.
  const Eigen::Matrix3Xd y = bumpy_contour(w, 4);
  const Eigen::MatrixXd e2(f.jacobian(y)), t2 = contour_fourier_thesis_jacobian(f, y);
  EXPECT_GT((e2 - t2).norm(), 1e-3 * e2.norm());
}

TEST(ContourFourier, BadInputNamesTheFeatureAndTheCause) {
  expect_throw_with<std::invalid_argument>([] { ContourFourierFeature(iota(10), 6); },
                                           {"contour_fourier", "10 contour points", "13 coefficients"});
  expect_throw_with<std::invalid_argument>([] { ContourFourierFeature(iota(32), 0); }, {"harmonics must be >= 1"});
  // A folded contour: two points swapped along it.
  Eigen::Matrix3Xd x = bumpy_contour(32, 1);
  x.col(5).swap(x.col(9));
  const ContourFourierFeature f(iota(32), 6);
  expect_throw_with<std::invalid_argument>([&] { f.value(x); }, {"contour_fourier", "not star-shaped", "point"});
  Eigen::Matrix3Xd bad = bumpy_contour(32, 1);
  bad(0, 3) = std::numeric_limits<double>::quiet_NaN();
  expect_throw_with<std::invalid_argument>([&] { f.value(bad); }, {"contour_fourier", "not finite"});
}

/// Points of the surface rho(theta, phi) = R + sum of `terms` (coefficient, l, j, which: 0 cos
/// cos, 1 cos sin, 2 sin cos, 3 sin sin) about g, on a latitude-longitude grid symmetric
/// about the equator (so that with harmonics j >= 2 only the centroid stays at g).
struct Term {
  double coefficient;
  int l, j, which;
};
double surface_rho(double th, double ph, double R, const std::vector<Term>& terms) {
  double rho = R;
  for (const Term& t : terms) {
    const double a = t.which < 2 ? std::cos(t.l * th) : std::sin(t.l * th);
    const double b = t.which % 2 == 0 ? std::cos(t.j * ph) : std::sin(t.j * ph);
    rho += t.coefficient * a * b;
  }
  return rho;
}
Eigen::Matrix3Xd fourier_surface(const Eigen::Vector3d& g, double R, const std::vector<Term>& terms, int n = 10) {
  Eigen::Matrix3Xd x(3, n * 2 * n);
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < 2 * n; ++j) {
      const double th = kPi * (i + 0.5) / n, ph = kPi * j / n + 0.05 - kPi;
      x.col(k++) = g + surface_rho(th, ph, R, terms) *
                           Eigen::Vector3d(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    }
  return x;
}
Eigen::Matrix3Xd bumpy_surface(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  Eigen::Matrix3Xd x =
      fourier_surface({0.01, 0.02, 0.05}, 0.06, {{0.004, 1, 2, 0}, {-0.003, 0, 3, 1}, {0.002, 1, 1, 3}}, 6);
  for (Eigen::Index i = 0; i < x.cols(); ++i) x.col(i) += 5e-4 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  return x;
}

TEST(SphericalFourier, DimensionRecoveryAndTheJacobianAgainstFiniteDifferences) {
  const Eigen::Matrix3Xd x =
      fourier_surface({0.1, -0.05, 0.2}, 0.06, {{0.004, 0, 2, 0}, {-0.003, 1, 3, 1}, {0.002, 1, 2, 2}});
  const SphericalFourierFeature f(iota(static_cast<int>(x.cols())), 1, 3);
  ASSERT_EQ(f.dimension(), 4 * 2 * 4 - 2 * 4);  // (5.4): 24
  const Eigen::VectorXd s = f.value(x);
  EXPECT_LT((s.head<3>() - Eigen::Vector3d(0.1, -0.05, 0.2)).norm(), 1e-12);
  // The coefficients in the order of (5.4): a_lj (8), b_lj j >= 1 (6), c_lj l >= 1 (4), d_lj (3).
  Eigen::VectorXd q = Eigen::VectorXd::Zero(21);
  q[0] = 0.06;            // a_00
  q[2] = 0.004;           // a_02
  q[8 + 3 + 2] = -0.003;  // b_13: row l = 1 of b starts at 3 + ... (j = 1..3): index 8 + 3 + (3 - 1)
  q[8 + 6 + 2] = 0.002;   // c_12
  EXPECT_LT((s.tail(21) - q).norm(), 1e-12);
  for (unsigned seed : {1u, 2u}) {
    test::expect_feature_jacobian_matches_fd(SphericalFourierFeature(iota(72), 1, 3), bumpy_surface(seed), 1e-6);
    test::expect_feature_jacobian_matches_fd(SphericalFourierFeature(iota(72), 2, 2), bumpy_surface(seed), 1e-6);
  }
}

TEST(SphericalFourier, TheThesisClosedFormAgreesWithTheChainRuleOnItsSeries) {
  // (5.9) against the exact ds/dx for a motion that keeps the points on their own series
  // (harmonics j >= 2 only, so that the centroid stays the pole): both give ds back.
  const std::vector<Term> terms{{0.004, 0, 2, 0}, {-0.003, 1, 3, 1}, {0.002, 1, 2, 2}};
  const std::vector<Term> moved{
      {0.004 + 1e-7, 0, 2, 0}, {-0.003 - 2e-7, 1, 3, 1}, {0.002 + 1e-7, 1, 2, 2}, {1e-7, 1, 3, 3}};
  const Eigen::Vector3d g(0.1, -0.05, 0.2), dg(1e-7, -2e-7, 3e-7);
  const Eigen::Matrix3Xd x = fourier_surface(g, 0.06, terms), xp = fourier_surface(g + dg, 0.06 + 1e-7, moved);
  const SphericalFourierFeature f(iota(static_cast<int>(x.cols())), 1, 3);
  const Eigen::VectorXd ds = f.value(xp) - f.value(x);
  Eigen::VectorXd dx(3 * x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) dx.segment<3>(3 * i) = xp.col(i) - x.col(i);
  const Eigen::MatrixXd exact(f.jacobian(x)), thesis = spherical_fourier_thesis_jacobian(f, x);
  EXPECT_LT((exact * dx - ds).norm(), 1e-3 * ds.norm());
  EXPECT_LT((thesis * dx - ds).norm(), 1e-3 * ds.norm());
  const Eigen::Matrix3Xd y = bumpy_surface(3);
  const SphericalFourierFeature f72(iota(72), 1, 3);
  EXPECT_GT((Eigen::MatrixXd(f72.jacobian(y)) - spherical_fourier_thesis_jacobian(f72, y)).norm(), 1e-4);
}

TEST(SphericalFourier, BadInputNamesTheFeatureAndTheCause) {
  expect_throw_with<std::invalid_argument>([] { SphericalFourierFeature(iota(20), 1, 3); },
                                           {"spherical_fourier", "20 surface points", "21 coefficients"});
  expect_throw_with<std::invalid_argument>([] { SphericalFourierFeature(iota(20), 0, 0); }, {"not both 0"});
  // A symmetric surface and two points on the polar axis through its centroid.
  const Eigen::Vector3d g(0.1, -0.05, 0.2);
  const Eigen::Matrix3Xd base = fourier_surface(g, 0.06, {{0.004, 0, 2, 0}}, 6);
  Eigen::Matrix3Xd x(3, base.cols() + 2);
  x << base, g + Eigen::Vector3d(0, 0, 0.06), g - Eigen::Vector3d(0, 0, 0.06);
  const SphericalFourierFeature f(iota(static_cast<int>(x.cols())), 1, 3);
  expect_throw_with<std::invalid_argument>([&] { f.value(x); }, {"spherical_fourier", "polar axis"});
}

/// Points on an ellipsoid of semi-axes `axes` about `c`, rotated by R: a sphere's
/// latitude-longitude grid.
Eigen::Matrix3Xd ellipsoid_points(const Eigen::Vector3d& axes, const Eigen::Matrix3d& R, const Eigen::Vector3d& c,
                                  int n = 12) {
  Eigen::Matrix3Xd x(3, n * n);
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double th = kPi * (i + 0.5) / n, ph = 2 * kPi * j / n + 0.3 * i;
      const Eigen::Vector3d u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      x.col(k++) = c + R * axes.cwiseProduct(u);
    }
  return x;
}

TEST(Moments, CentroidLengthsAndOrientationAgainstClosedForms) {
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd target = ellipsoid_points({0.05, 0.08, 0.12}, R0, {0.1, 0.2, 0.3});
  MomentsFeature f(iota(static_cast<int>(target.cols())));
  const Eigen::VectorXd s_star = f.target(target);
  ASSERT_EQ(s_star.size(), 11);
  EXPECT_LT((s_star.head<3>() - Eigen::Vector3d(0.1, 0.2, 0.3)).norm(), 1e-12);
  EXPECT_LT(s_star.tail<3>().norm(), 1e-12);  // theta-u of R* R*^T
  // l_i = sqrt(lambda_i / w) of M = tr(C) I - C, C the scatter: by hand.
  const Eigen::Matrix3Xd c = target.colwise() - Eigen::Vector3d(target.rowwise().mean());
  const Eigen::Matrix3d C = c * c.transpose();
  Eigen::Vector3d l =
      (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C.trace() * Eigen::Matrix3d::Identity() - C).eigenvalues() /
       static_cast<double>(target.cols()))
          .cwiseSqrt();
  EXPECT_LT((s_star.segment<3>(5) - l).norm(), 1e-12);  // the target's axes by ascending eigenvalue
  EXPECT_NEAR(s_star[3],
              (central_moment(target, 3, 0, 0) + central_moment(target, 0, 3, 0) + central_moment(target, 0, 0, 3)) /
                  std::pow(target.cols(), 2),
              1e-15);
  // The same shape rotated by Rd about its centroid: theta-u of Rd, lengths unchanged.
  const Eigen::AngleAxisd rd(0.3, Eigen::Vector3d(0.2, -1, 0.5).normalized());
  const Eigen::Matrix3Xd moved =
      (rd.toRotationMatrix() * (target.colwise() - Eigen::Vector3d(0.1, 0.2, 0.3))).colwise() +
      Eigen::Vector3d(0.1, 0.2, 0.3);
  f.track(moved);
  const Eigen::VectorXd s = f.value(moved);
  EXPECT_LT((s.tail<3>() - rd.angle() * rd.axis()).norm(), 1e-9);
  EXPECT_LT((s.segment<3>(5) - s_star.segment<3>(5)).norm(), 1e-12);
}

TEST(Moments, JacobianMatchesFiniteDifferencesAtDeformedStates) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 1);
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd target = ellipsoid_points({0.05, 0.08, 0.12}, R0, {0, 0, 0.05}, 6);
  MomentsFeature f(iota(static_cast<int>(target.cols())));
  f.target(target);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::Matrix3Xd x = target;
    for (Eigen::Index i = 0; i < x.cols(); ++i) x.col(i) += 5e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Matrix3d Rd = Eigen::AngleAxisd(0.2 * (trial + 1), Eigen::Vector3d(1, 0, 0)).toRotationMatrix();
    x = Rd * x;
    f.track(x);
    test::expect_feature_jacobian_matches_fd(f, x, 1e-6);
  }
}

TEST(Moments, TheAxesKeepTheirOrderAndSignsThroughANearDegenerateShape) {
  // An ellipsoid whose second and third principal moments pass each other (b from 0.1 to
  // 0.125 against c = 0.08: with these samples they cross at b = 0.08 sqrt 2), its points
  // mirrored in its three planes so that its axes stay exactly its principal axes: sorted by eigenvalue, the axes would
  // swap at the crossing and the orientation would jump by 90 degrees. Followed by track(), s stays continuous (the
  // lengths pass each other), and the Jacobian matches finite differences on both sides of the crossing.
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  const auto shape = [&](double b) {
    Eigen::Matrix3Xd x(3, 8 * 9);
    int k = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const double th = kPi / 2 * (i + 0.5) / 3, ph = kPi / 2 * (j + 0.5) / 3;
        const Eigen::Vector3d u(0.05 * std::sin(th) * std::cos(ph), b * std::sin(th) * std::sin(ph),
                                0.08 * std::cos(th));
        for (int m = 0; m < 8; ++m)
          x.col(k++) =
              R0 * Eigen::Vector3d((m & 1) ? -u.x() : u.x(), (m & 2) ? -u.y() : u.y(), (m & 4) ? -u.z() : u.z());
      }
    return x;
  };
  MomentsFeature f(iota(72));
  const Eigen::VectorXd s_star = f.target(shape(0.1));
  Eigen::VectorXd last = s_star;
  double smallest_gap = 1, largest_step = 0;
  for (int k = 0; k <= 40; ++k) {
    const double b = 0.1 + 0.025 * k / 40;
    const Eigen::Matrix3Xd x = shape(b);
    f.track(x);
    const Eigen::VectorXd s = f.value(x);
    largest_step = std::max(largest_step, (s - last).norm());
    last = s;
    smallest_gap = std::min(smallest_gap, f.ellipsoid(x).eigen_gap);
    EXPECT_EQ(f.condition(x), f.ellipsoid(x).eigen_gap);
    if (k == 17 || k == 25) test::expect_feature_jacobian_matches_fd(f, x, 1e-5);
  }
  EXPECT_LT(smallest_gap, 1e-3);           // the walk did come near the degeneracy...
  EXPECT_LT(largest_step, 0.01);           // ...and no step jumped (a swap is a 90 degree jump: 2.2 in theta-u)
  EXPECT_LT(last.tail<3>().norm(), 1e-9);  // the axes followed: the orientation did not turn
  // The first axis (along c, inertia a^2 + b^2) grew past the second (along b, a^2 + c^2)
  // and kept its place in s: sorted, the two would have swapped.
  EXPECT_LT(s_star[5], s_star[6]);
  EXPECT_GT(last[5], last[6]);
}

TEST(Moments, BadInputNamesTheFeatureAndTheCause) {
  expect_throw_with<std::invalid_argument>([] { MomentsFeature({1, 2, 3}); }, {"moments", "3 surface points"});
  Eigen::Matrix3Xd line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(i, 2.0 * i, 0);
  MomentsFeature f(iota(5));
  expect_throw_with<std::invalid_argument>([&] { f.value(line); }, {"moments", "collinear"});
  expect_throw_with<std::invalid_argument>([&] { f.set_desired_rotation(2 * Eigen::Matrix3d::Identity()); },
                                           {"not a rotation"});
}

TEST(Stacked, PointsBesideMomentsSharingNodes) {
  // A mixed vector: two feature points (nodes 100, 3) and the moments of nodes 0..35; node 3
  // is read by both parts, so it is one column of x and its derivative is the sum of both.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0, 1).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd surface = ellipsoid_points({0.05, 0.08, 0.12}, R0, {0, 0, 0.05}, 6);
  const int w = static_cast<int>(surface.cols());
  auto points = std::make_shared<PointFeature>(3, std::vector<int>{100, 3});
  auto moments = std::make_shared<MomentsFeature>(iota(w));
  StackedFeature f({points, moments});
  EXPECT_EQ(f.name(), "points+moments");
  EXPECT_EQ(f.dimension(), 6 + 11);
  EXPECT_EQ(f.offset(1), 6);
  ASSERT_EQ(f.nodes().size(), static_cast<size_t>(w + 1));  // the union: 100, 3, then 0..71 but 3
  EXPECT_EQ(f.nodes()[0], 100);
  EXPECT_EQ(f.nodes()[1], 3);
  EXPECT_EQ(f.nodes()[2], 0);
  Eigen::Matrix3Xd x(3, w + 1);  // the positions of f.nodes()
  x.col(0) = Eigen::Vector3d(0.01, 0.02, 0.2);
  for (size_t j = 1; j < f.nodes().size(); ++j) x.col(static_cast<Eigen::Index>(j)) = surface.col(f.nodes()[j]);
  // The columns of x a part reads, by node.
  const auto part_points = [&](const Eigen::Matrix3Xd& y, const std::vector<int>& nodes) {
    Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(nodes.size()));
    for (size_t j = 0; j < nodes.size(); ++j)
      p.col(static_cast<Eigen::Index>(j)) =
          y.col(std::find(f.nodes().begin(), f.nodes().end(), nodes[j]) - f.nodes().begin());
    return p;
  };
  ASSERT_EQ(part_points(x, moments->nodes()), surface);
  // target() sets the moments' R* (theta-u 0 at the target); the values are the parts'.
  const Eigen::VectorXd s_star = f.target(x);
  EXPECT_LT(s_star.tail<3>().norm(), 1e-12);
  EXPECT_EQ(Eigen::Vector3d(s_star.head<3>()), Eigen::Vector3d(x.col(0)));
  EXPECT_EQ(Eigen::Vector3d(s_star.segment<3>(3)), Eigen::Vector3d(surface.col(3)));
  MomentsFeature lone(iota(w));
  EXPECT_LT((s_star.tail(11) - lone.target(surface)).norm(), 1e-12);
  for (int trial = 0; trial < 3; ++trial) {
    Eigen::Matrix3Xd y = x;
    for (Eigen::Index i = 0; i < y.cols(); ++i) y.col(i) += 5e-3 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    f.track(y);  // the moments part follows its axes (so does a lone MomentsFeature)
    test::expect_feature_jacobian_matches_fd(f, y, 1e-6);
    Percept p;
    p.valid = true;
    p.points = y;
    EXPECT_LT((f.measure(p) - f.value(y)).norm(), 1e-15);
    EXPECT_LT((f.value(y).tail(11) - moments->value(part_points(y, moments->nodes()))).norm(), 1e-15);
    // condition: the worst part's (the moments' eigen-gap; points are 1).
    EXPECT_DOUBLE_EQ(f.condition(y), moments->condition(part_points(y, moments->nodes())));
    EXPECT_LT(f.condition(y), 1.0);
  }
}

TEST(Stacked, BadInputNamesTheCause) {
  auto planar = std::make_shared<ContourFourierFeature>(iota(32), 2);
  auto points = std::make_shared<PointFeature>(3, std::vector<int>{40});
  expect_throw_with<std::invalid_argument>([&] { StackedFeature({points}); }, {"at least two"});
  expect_throw_with<std::invalid_argument>(
      [&] {
        StackedFeature({points, planar});
      },
      {"part 1", "contour_fourier", "2 coordinates", "points"});
  StackedFeature ok({std::make_shared<PointFeature>(2, std::vector<int>{40}), planar});
  expect_throw_with<std::invalid_argument>([&] { ok.value(Eigen::Matrix3Xd::Zero(3, 5)); },
                                           {"points+contour_fourier", "33"});
}

TEST(Hausdorff, OfKnownSets) {
  Eigen::Matrix3Xd a(3, 2), b(3, 3);
  a << 0, 1, 0, 0, 0, 0;
  b << 0, 1, 3, 0, 0, 0, 0, 0, 0;
  EXPECT_DOUBLE_EQ(hausdorff_distance(a, b), 2.0);  // b's (3,0,0) is 2 from a's (1,0,0)
  EXPECT_DOUBLE_EQ(hausdorff_distance(a, a), 0.0);
  b(0, 2) = std::numeric_limits<double>::quiet_NaN();  // unseen points are skipped
  EXPECT_DOUBLE_EQ(hausdorff_distance(a, b), 0.0);
}

TEST(Selection, TheDiscContourInOrderAndTheSurfaceSpread) {
  const Mesh disc = make_disc(0.1, 256);
  const std::vector<int> all = contour_nodes(disc, 0);
  const std::vector<int> c = contour_nodes(disc, 32, {all[0]});
  ASSERT_EQ(c.size(), 32u);
  EXPECT_EQ(std::find(c.begin(), c.end(), all[0]), c.end());
  double turn = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = disc.nodes.col(c[i]), q = disc.nodes.col(c[(i + 1) % c.size()]);
    double d = std::atan2(q.y(), q.x()) - std::atan2(p.y(), p.x());
    d -= 2 * kPi * std::round(d / (2 * kPi));
    EXPECT_GT(d, 0) << "counter-clockwise at " << i;
    turn += d;
  }
  EXPECT_NEAR(turn, 2 * kPi, 1e-9);
  const Mesh dome = make_hemisphere(0.1, 600);
  const std::vector<int> s = surface_nodes(dome, 50);
  EXPECT_EQ(s.size(), 50u);
  for (int n : s) EXPECT_TRUE(std::binary_search(dome.surface_nodes.begin(), dome.surface_nodes.end(), n));
  expect_throw_with<std::invalid_argument>([&] { contour_nodes(dome, 8); }, {"not planar"});
  // The polar margin: the symmetric dome has nodes on its axis (the top, the base's centre);
  // none is left within 8 degrees of the axis through the kept nodes' centroid.
  const std::vector<int> all_surface = surface_nodes(dome, 0);
  const std::vector<int> away = surface_nodes(dome, 0, {}, 8 * kPi / 180);
  ASSERT_LT(away.size(), all_surface.size());
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (int n : away) g += dome.nodes.col(n);
  g /= static_cast<double>(away.size());
  const auto off_axis = [&](int n) {
    const Eigen::Vector3d c = dome.nodes.col(n) - g;
    return std::asin(std::min(1.0, c.head<2>().norm() / c.norm()));
  };
  double nearest = kPi;
  for (int n : away) nearest = std::min(nearest, off_axis(n));
  EXPECT_GE(nearest, 8 * kPi / 180);
  int near_axis = 0;
  for (int n : all_surface) near_axis += off_axis(n) < 1e-6;
  EXPECT_GE(near_axis, 1);  // without the margin a node sits on it
  expect_throw_with<std::invalid_argument>([&] { surface_nodes(dome, 0, {}, 1.0); }, {"features.polar_margin", "45"});
  // More points than there are: refused with the count available, not silently capped.
  EXPECT_EQ(surface_nodes(dome, int(all_surface.size())).size(), all_surface.size());
  const std::string available = std::to_string(all_surface.size() - 1);
  expect_throw_with<std::invalid_argument>([&] { surface_nodes(dome, int(all_surface.size()), {all_surface[0]}); },
                                           {"features.count = " + std::to_string(all_surface.size()), available});
  expect_throw_with<std::invalid_argument>([&] { contour_nodes(disc, int(all.size()) + 1); },
                                           {"features.count", std::to_string(all.size()) + " contour nodes"});
}

}  // namespace
}  // namespace msm
