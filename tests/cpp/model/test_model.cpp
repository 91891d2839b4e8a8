#include <cmath>

#include "common/helpers.hpp"
#include "msm/core/check.hpp"
#include "msm/model/model.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

Eigen::Matrix3Xd no_tools() { return Eigen::Matrix3Xd(3, 0); }

TEST(Stability, PowerIterationMatchesTheChainsClosedForm) {
  // Free-free chain of N equal masses: lambda_max = 2 k/m (1 + cos(pi/N)).
  const int N = 30;
  ModelParams p;
  const StabilityReport r = analyse_stability(make_chain(N, 0.3), p);
  EXPECT_NEAR(r.lambda_max, 2 * 13.0 / 0.35e-3 * (1 + std::cos(M_PI / N)), 1e-4 * r.lambda_max);
}

TEST(Stability, SparseThesisBlockIsStableAndDenseIsRefusedNamingDt) {
  const Mesh sparse = make_block({0.125, 0.125, 0.0625}, 1542);
  EXPECT_TRUE(analyse_stability(sparse, ModelParams::thesis_sparse()).stable);
  const Mesh dense = make_block({0.125, 0.125, 0.0625}, 7710);
  const StabilityReport r = analyse_stability(dense, ModelParams::thesis_dense());
  EXPECT_FALSE(r.stable);
  EXPECT_GT(r.h, r.h_limit);
  EXPECT_LT(r.max_stable_dt, 1.5e-3);
  expect_throw_with<std::invalid_argument>([&] { Model(dense, ModelParams::thesis_dense()); },
                                           {"params.dt = 0.0015", "k = 8", "m = 7e-05", "largest stable dt"});
  ModelParams sub = ModelParams::thesis_dense();
  sub.dt = 1.5e-3 / std::ceil(1.5e-3 / r.max_stable_dt);  // sub-stepping the control period
  EXPECT_NO_THROW(Model(dense, sub));
}

TEST(Stability, TheBoundIsSharp) {
  // Just under the bound an alternating perturbation (the chain's fastest mode) decays; a
  // model just over it is refused.
  const Mesh m = make_chain(20, 0.2);
  ModelParams p;
  p.damping = 0;
  const StabilityReport r = analyse_stability(m, p);
  const double dt_edge = std::sqrt(4.0 / r.lambda_max);  // h = 2 (1 + c) with c = 1
  ModelParams q = p;
  q.dt = 0.95 * dt_edge;
  q.damping = 0.002;  // small, so the bound moves little
  Model model(m, q);
  Data d(model);
  Eigen::Matrix3Xd x = d.x;
  for (int n = 0; n < 20; ++n) x(0, n) += (n % 2 ? 1e-4 : -1e-4);
  d.set_state(x, d.x);
  const double start = max_stretch_ratio(model, d.x) - 1;
  double peak_late = 0;  // the largest stretch over the last 500 steps
  for (int k = 0; k < 3000; ++k) {
    advance(model, d, no_tools(), 1);
    if (k >= 2500) peak_late = std::max(peak_late, max_stretch_ratio(model, d.x) - 1);
  }
  EXPECT_GT(start, 0.01);
  EXPECT_LT(peak_late, 0.5 * start) << "start " << start;
  ModelParams over = p;
  over.dt = 1.05 * dt_edge;
  EXPECT_THROW(Model(m, over), std::invalid_argument);
}

TEST(Model, RestStateStaysExactlyAtRest) {
  const Mesh m = test::small_block();
  const Model model(m, ModelParams{});
  Data d(model);
  advance(model, d, no_tools(), 50);
  EXPECT_EQ(d.x, m.nodes);
  EXPECT_EQ(kinetic_energy(model, d), 0.0);
  EXPECT_DOUBLE_EQ(max_stretch_ratio(model, d.x), 1.0);
  EXPECT_NEAR(d.time, 50 * 1.5e-3, 1e-15);
}

TEST(Model, ToolsMoveKinematicallyAndFixedNodesStay) {
  const Mesh m = test::small_block();
  const Model model(m, ModelParams{}, {5, 17}, {0});
  Data d(model);
  Eigen::Matrix3Xd u(3, 2);
  u << 0.01, -0.02, 0.0, 0.03, 0.005, 0.0;
  advance(model, d, u, 10);
  EXPECT_TRUE((d.x.col(5) - m.nodes.col(5) - 10 * 1.5e-3 * u.col(0)).isZero(1e-15));
  EXPECT_TRUE((d.x.col(17) - m.nodes.col(17) - 10 * 1.5e-3 * u.col(1)).isZero(1e-15));
  EXPECT_EQ(d.x.col(0), m.nodes.col(0));
  EXPECT_GT((d.x - m.nodes).norm(), 0);  // the tools pulled their neighbours
}

TEST(Model, UndampedFreeMotionConservesMomentumAndEnergy) {
  const Mesh m = test::small_block(120);
  ModelParams p;
  p.damping = 0;
  p.dt = 0.2e-3;  // dt^2 lambda_max ~ 0.02: the half-step energy below fluctuates by about that
  const Model model(m, p);
  Data d(model);
  Eigen::Matrix3Xd x = d.x;
  x.col(7) += Eigen::Vector3d(2e-3, -1e-3, 1.5e-3);
  d.set_state(x, x);
  const Eigen::Vector3d p0 = (d.x - d.x_prev).rowwise().sum();
  const double e0 = elastic_energy(model, d.x);
  // The scheme is symplectic for D = 0: energy (kinetic at the half step + elastic)
  // oscillates but does not drift.
  double first = 0, last = 0, emin = 1e300, emax = 0;
  const int K = 4000;
  for (int k = 0; k < K; ++k) {
    step(model, d, no_tools());
    const double e = kinetic_energy(model, d) + elastic_energy(model, d.x);
    emin = std::min(emin, e);
    emax = std::max(emax, e);
    if (k < K / 4) first += e / (K / 4);
    if (k >= K - K / 4) last += e / (K / 4);
  }
  EXPECT_TRUE(((d.x - d.x_prev).rowwise().sum() - p0).isZero(1e-14));  // internal forces cancel
  EXPECT_LT((emax - emin) / e0, 0.1);
  EXPECT_NEAR(first, last, 0.005 * e0);
}

TEST(Model, SpringDampingSparesRigidTranslationAndDampsTheRelativeMotionAtRateCOverM) {
  // Two free nodes, one spring (k, c), no absolute damping: the centre of mass keeps its
  // velocity; the stretch obeys (m / 2) r'' = -k r - c r', an envelope exp(-c t / m).
  const Mesh m = make_chain(2, 0.01);
  ModelParams p;
  p.damping = 0;
  p.spring_damping = 0.02;
  p.dt = 1e-5;
  const Model model(m, p);
  Data d(model);
  Eigen::Matrix3Xd x = d.x;
  x(0, 1) += 1e-3;  // stretched 1 mm
  Eigen::Matrix3Xd xp = x;
  xp.row(0).array() -= 0.01 * p.dt;  // and all moving at 1 cm/s
  d.set_state(x, xp);
  // Successive peaks of the stretch r = x1 - x0 - l0 decay by exp(-(c / m) dt_peaks).
  std::vector<std::pair<double, double>> peaks;  // (time, stretch)
  double r_prev2 = 0, r_prev = 1e-3;
  for (int k = 1; k <= 10000 && peaks.size() < 3; ++k) {  // period 23 ms = 2300 steps
    step(model, d, no_tools());
    const double r = d.x(0, 1) - d.x(0, 0) - 0.01;
    if (k > 1 && r_prev > r_prev2 && r_prev > r) peaks.emplace_back((k - 1) * p.dt, r_prev);
    r_prev2 = r_prev;
    r_prev = r;
  }
  ASSERT_EQ(peaks.size(), 3u);
  for (int i = 0; i < 2; ++i) {
    const double ratio = peaks[i + 1].second / peaks[i].second;
    const double expected = std::exp(-p.spring_damping / p.mass * (peaks[i + 1].first - peaks[i].first));
    EXPECT_NEAR(ratio, expected, 0.01 * expected);
  }
  const Eigen::Matrix3Xd v = velocities(model, d);
  EXPECT_NEAR(v.row(0).mean(), 0.01, 1e-9);  // the translation is not damped (round-off of x / dt)
}

TEST(Model, SpringDampingEntersTheStabilityBound) {
  const Mesh m = test::small_block(120);
  ModelParams p;  // stable at dt = 1.5 ms with D = 0.13 N s/m alone
  EXPECT_TRUE(analyse_stability(m, p).stable);
  p.spring_damping = 0.05;  // 2 x (~12 springs) x c / m: dt q far above 2
  const StabilityReport r = analyse_stability(m, p);
  EXPECT_FALSE(r.stable);
  EXPECT_GT(r.damping_ratio, 2.0);
  test::expect_throw_with<std::invalid_argument>([&] { Model(m, p); }, {"unstable", "largest stable dt"});
  p.dt = r.max_stable_dt;
  EXPECT_NO_THROW(Model(m, p));
  p.spring_damping = -1;
  test::expect_throw_with<std::invalid_argument>([&] { analyse_stability(m, p); }, {"params.spring_damping"});
}

TEST(Model, FreeFallFollowsTheSchemesClosedForm) {
  const Mesh m = make_chain(3, 0.1);
  ModelParams p;
  p.damping = 0;
  p.gravity = Eigen::Vector3d(0, 0, -9.81);
  const Model model(m, p);
  Data d(model);
  const int n = 40;
  advance(model, d, no_tools(), n);
  // x_{k+1} = 2 x_k - x_{k-1} + dt^2 g from rest: z_n = g dt^2 n (n + 1) / 2.
  EXPECT_NEAR(d.x(2, 1), -9.81 * 1.5e-3 * 1.5e-3 * n * (n + 1) / 2, 1e-15);
}

TEST(Model, ConstantExternalForceStretchesAFixedChainByFOverK) {
  const int N = 6;
  const Mesh m = make_chain(N, 0.05);
  ModelParams p;
  p.damping = critical_damping(p.mass, 13.0);
  const Model model(m, p, {}, {0});
  Data d(model);
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, N);
  f(0, N - 1) = 0.02;  // N
  d.set_external_force(f);
  advance(model, d, no_tools(), 20000);
  // Every spring carries the load: extension F / k each.
  EXPECT_NEAR(d.x(0, N - 1) - m.nodes(0, N - 1), (N - 1) * 0.02 / 13.0, 1e-9);
  // The same load held by a tool: the tool reads the force the object pulls it with.
  const Model held(m, p, {N - 1}, {0});
  Data h(held);
  h.set_state(d.x, d.x);
  EXPECT_NEAR(reaction_forces(held, h)(0, 0), -0.02, 1e-9);
}

TEST(Model, TableStopsPenetrationAndTheBlockComesToRest) {
  const Mesh m = test::small_block(150);
  ModelParams p;
  p.gravity = Eigen::Vector3d(0, 0, -9.81);
  p.table = TablePlane{0.0, 0.5};
  const Model model(m, p);
  Data d(model);
  double zmin = 0;
  for (int k = 0; k < 3000; ++k) {
    step(model, d, no_tools());
    zmin = std::min(zmin, d.x.row(2).minCoeff());
  }
  EXPECT_EQ(zmin, 0.0);
  EXPECT_LT(kinetic_energy(model, d), 1e-12);
  EXPECT_LT(d.x.row(2).maxCoeff(), 0.0625);  // sagged under its weight
}

TEST(Model, DivergenceRaisesNamingTheSpringAndKeepsTheState) {
  const Mesh m = test::small_block(150);
  ModelParams p;
  p.max_stretch = 1.5;
  const Model model(m, p, {0});
  Data d(model);
  Eigen::Matrix3Xd u(3, 1);
  u << -5.0, 0.0, 0.0;  // pulls one corner away at 5 m/s
  Eigen::Matrix3Xd before;
  try {
    for (int k = 0; k < 100; ++k) {
      before = d.x;
      step(model, d, u);
    }
    FAIL() << "no divergence reported";
  } catch (const DivergenceError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("spring"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("max_stretch"));
    EXPECT_EQ(d.x, before);
  }
}

TEST(Model, BadInputNamesTheProblem) {
  const Mesh m = make_chain(4, 0.1);
  ModelParams p;
  p.masses = Eigen::VectorXd::Ones(3);
  expect_throw_with<std::invalid_argument>([&] { Model(m, p); }, {"params.masses", "expected 4"});
  p = ModelParams{};
  p.masses = Eigen::VectorXd::Constant(4, 1e-3);
  p.masses[2] = -1;
  expect_throw_with<std::invalid_argument>([&] { Model(m, p); }, {"params.masses[2]"});
  p = ModelParams{};
  p.spring_stiffness = Eigen::Matrix3Xd::Constant(3, 3, 10.0);
  p.spring_stiffness(1, 1) = 0;
  expect_throw_with<std::invalid_argument>([&] { Model(m, p); }, {"spring 1"});
  expect_throw_with<std::invalid_argument>([&] { Model(m, ModelParams{}, {9}); }, {"manipulated[0]", "node 9"});
  expect_throw_with<std::invalid_argument>([&] { Model(m, ModelParams{}, {1, 1}); }, {"listed twice"});
  expect_throw_with<std::invalid_argument>([&] { Model(m, ModelParams{}, {1}, {1}); }, {"also manipulated"});
  const Model model(m, ModelParams{}, {3});
  Data d(model);
  expect_throw_with<std::invalid_argument>([&] { step(model, d, Eigen::Matrix3Xd::Zero(3, 2)); },
                                           {"u (tool velocities)", "expected 3 x 1"});
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 1);
  u(1, 0) = NAN;
  expect_throw_with<std::invalid_argument>([&] { step(model, d, u); }, {"tool 0", "node 3", "not finite"});
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, 4);
  f(0, 2) = INFINITY;
  expect_throw_with<std::invalid_argument>([&] { d.set_external_force(f); }, {"node 2"});
}

TEST(Model, SameInputSameBits) {
  const test::BlockScene s = test::block_scene();
  const Model model(s.mesh, ModelParams{}, s.tools);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Random(3, 3) * 0.02;
  Data a(model), b(model);
  advance(model, a, u, 200);
  advance(model, b, u, 200);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.x_prev, b.x_prev);
}

TEST(Model, HeterogeneousStiffnessChangesTheResponse) {
  const Mesh m = make_chain(5, 0.1);
  ModelParams p;
  p.spring_stiffness = Eigen::Matrix3Xd::Constant(3, 4, 13.0);
  p.spring_stiffness.col(3).setConstant(26.0);  // stiffer last spring
  p.damping = critical_damping(p.mass, 26.0);
  const Model model(m, p, {}, {0});
  Data d(model);
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, 5);
  f(0, 4) = 0.01;
  d.set_external_force(f);
  advance(model, d, no_tools(), 20000);
  EXPECT_NEAR(d.x(0, 4) - d.x(0, 3) - 0.025, 0.01 / 26.0, 1e-9);
  EXPECT_NEAR(d.x(0, 3) - d.x(0, 2) - 0.025, 0.01 / 13.0, 1e-9);
}

}  // namespace
}  // namespace msm
