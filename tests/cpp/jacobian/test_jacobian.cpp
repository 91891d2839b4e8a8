// The three ways of computing A and b of (3.69) agree, and reproduce the thesis's closed
// forms and properties.
#include <cmath>

#include "common/helpers.hpp"
#include "msm/jacobian/deformation_jacobian.hpp"

namespace msm {
namespace {

using test::expect_throw_with;
using test::rel_diff;

/// A scene: model, nodes of interest, and a deterministic sequence of tool commands that
/// leaves the object deformed and moving.
struct Scene {
  Model model;
  std::vector<int> nodes;
  int rho;
};

Eigen::Matrix3Xd command(const Model& model, int period, double amplitude) {
  Eigen::Matrix3Xd u(3, model.num_manipulated());
  for (int l = 0; l < u.cols(); ++l)
    for (int a = 0; a < 3; ++a)
      u(a, l) = a < model.dim() ? amplitude * std::sin(1.3 * period + 2.1 * l + 0.7 * a + 0.4) : 0.0;
  return u;
}

/// Drives `data` (and a recursion started at rest) through `periods` control periods.
PropagationRecursion drive(const Scene& s, Data& data, int periods, double amplitude) {
  PropagationRecursion rec(s.model, data, s.nodes, s.rho);
  for (int p = 0; p < periods; ++p) rec.advance(data, command(s.model, p, amplitude));
  return rec;
}

/// The thesis's parameters with part of the absolute damping moved into the springs (on
/// the relative velocity of their ends), per spring: c varies so that a per-spring mix-up
/// would show.
ModelParams spring_damped(const Mesh& mesh) {
  ModelParams p;
  p.damping = 0.05;
  p.spring_dampings.resize(mesh.num_springs());
  for (int s = 0; s < mesh.num_springs(); ++s) p.spring_dampings[s] = 0.002 + 0.001 * std::sin(0.7 * s);
  return p;
}

Scene chain_scene(bool damped) {
  const Mesh m = make_chain(15, 0.14);
  return {Model(m, damped ? spring_damped(m) : ModelParams{}, std::vector<int>{0, 14}), {4, 7, 10}, 10};
}
Scene disc_scene(bool damped) {
  const Mesh m = make_disc(0.1, 120);
  std::vector<int> tools = {nearest_node(m, {0.1, 0, 0}), nearest_node(m, {-0.05, 0.0866, 0}),
                            nearest_node(m, {-0.05, -0.0866, 0})};
  std::vector<int> feats = {nearest_node(m, {0.03, 0.02, 0}), nearest_node(m, {-0.04, 0.0, 0}),
                            nearest_node(m, {0.0, -0.06, 0})};
  return {Model(m, damped ? spring_damped(m) : ModelParams{}, tools), feats, 20};
}
Scene block_scene(bool damped) {
  const test::BlockScene b = test::block_scene();
  return {Model(b.mesh, damped ? spring_damped(b.mesh) : ModelParams{}, b.tools), b.features, 20};
}
Scene chain_scene() { return chain_scene(false); }
Scene disc_scene() { return disc_scene(false); }
Scene block_scene() { return block_scene(false); }
Scene chain_damped() { return chain_scene(true); }
Scene disc_damped() { return disc_scene(true); }
Scene block_damped() { return block_scene(true); }

struct Case {
  const char* name;
  Scene (*make)();
  int dim;
};
class ThreeMethods : public ::testing::TestWithParam<Case> {};

TEST_P(ThreeMethods, AgreeInADeformedMovingState) {
  const Scene s = GetParam().make();
  Data data(s.model);
  const double amplitude = 0.02;  // m/s
  const PropagationRecursion rec = drive(s, data, 6, amplitude);
  ASSERT_GT(kinetic_energy(s.model, data), 0);           // moving
  ASSERT_GT(max_stretch_ratio(s.model, data.x), 1.001);  // deformed
  JacobianOptions opt;
  opt.rho = s.rho;
  const DeformationJacobian tan = jacobian_tangent(s.model, data, s.nodes, opt);
  const DeformationJacobian fd = jacobian_finite_difference(s.model, data, s.nodes, opt);
  const DeformationJacobian lit = rec.compute(data);
  const int d = GetParam().dim, Q = static_cast<int>(s.nodes.size()), M = s.model.num_manipulated();
  ASSERT_EQ(tan.A.rows(), d * Q);
  ASSERT_EQ(tan.A.cols(), d * M);
  ASSERT_EQ(lit.A.rows(), d * Q);
  ASSERT_GT(tan.A.norm(), 1e-3);
  // Finite differences: central, eps = 1e-5 m/s; truncation O(eps^2) and round-off
  // ~1e-17 m / (dt eps) ~ 1e-9 relative, so 1e-6 has a wide margin.
  EXPECT_REL_NEAR(tan.A, fd.A, 1e-6);
  // The recursion linearises along the same free-response trajectory: same numbers, other
  // arithmetic (3x3 blocks gathered per node vs the scalar form scattered per spring).
  EXPECT_REL_NEAR(tan.A, lit.A, 1e-12);
  // b: tangent and finite differences both take the nonlinear free response, but sum the
  // spring forces in another order; b is a position difference over dt, so round-off is
  // ~1e-17 m / 1.5e-3 s ~ 1e-14 m/s against |b| ~ 1e-5 m/s.
  EXPECT_REL_NEAR(tan.b, fd.b, 1e-8);
  ASSERT_GT(tan.b.norm(), 1e-5);
  if (d == 1) {
    // A 1D chain in tension is linear: superposing the past displacements is exact.
    EXPECT_REL_NEAR(tan.b, lit.b, 1e-10);
  } else {
    // The recursion's b superposes the linearised effect of every past displacement, so it
    // differs from the nonlinear free response by O(deformation): a few % here, and halving
    // the commands halves the gap (checked in RecursionBGapIsFirstOrderInTheDeformation).
    EXPECT_LT(rel_diff(tan.b, lit.b), 0.1);
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, ThreeMethods,
                         ::testing::Values(Case{"chain1D", chain_scene, 1}, Case{"disc2D", disc_scene, 2},
                                           Case{"block3D", block_scene, 3},
                                           Case{"chain1D_spring_damped", chain_damped, 1},
                                           Case{"disc2D_spring_damped", disc_damped, 2},
                                           Case{"block3D_spring_damped", block_damped, 3}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Recursion, BGapIsFirstOrderInTheDeformation) {
  for (Scene (*make)() : {static_cast<Scene (*)()>(disc_scene), static_cast<Scene (*)()>(block_scene)}) {
    double gap[2];
    for (int k = 0; k < 2; ++k) {
      const Scene s = make();
      Data data(s.model);
      const PropagationRecursion rec = drive(s, data, 6, 0.02 / (1 << k));
      JacobianOptions opt;
      opt.rho = s.rho;
      gap[k] = rel_diff(jacobian_tangent(s.model, data, s.nodes, opt).b, rec.compute(data).b);
    }
    EXPECT_NEAR(gap[0] / gap[1], 2.0, 0.3);
  }
}

TEST(Recursion, ReproducesThe1DClosedForms) {
  // One tool at node 0 of a chain (thesis Fig. 3.2, P1 = node 0). Thesis time t_k is step k
  // here and Delta_1(t_{q+1}) is the tool displacement of step q.
  const Model model(make_chain(6, 0.05), ModelParams{}, {0});
  const double h = model.h2m()[1], c = model.velocity_factor()[1], K = 13.0;
  Data data(model);
  PropagationRecursion rec(model, data, {1}, 1);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 1);
  u(0, 0) = 0.01;
  rec.advance(data, u);
  rec.advance(data, u);
  EXPECT_NEAR(rec.gamma(1, 0, 0)(0, 0), h * K, 1e-15);  // (3.7), to rounding: gamma21^(0)(t2)
  EXPECT_EQ(rec.gamma(2, 0, 0)(0, 0), 0.0);             // P3 has not moved yet
  rec.advance(data, u);
  const double g2 = h * K;
  EXPECT_NEAR(rec.gamma(1, 0, 0)(0, 0), g2 + c * g2 + h * K * (1 - g2) - h * K * g2, 1e-15);  // (3.12)
  EXPECT_NEAR(rec.gamma(1, 0, 1)(0, 0), h * K, 1e-15);                                        // (3.13)
  EXPECT_NEAR(rec.gamma(2, 0, 0)(0, 0), h * K * g2, 1e-15);                                   // (3.15)
  EXPECT_EQ(rec.gamma(1, 0, 2)(0, 0), 0.0);  // the last displacement reaches P2 one step later
  EXPECT_EQ(rec.gamma(3, 0, 0)(0, 0), 0.0);  // and P4 at t4
  // (3.11): the simulated position is the superposition of the displacements.
  const double delta = u(0, 0) * model.dt();
  const double predicted = (rec.gamma(1, 0, 0)(0, 0) + rec.gamma(1, 0, 1)(0, 0) + rec.gamma(1, 0, 2)(0, 0)) * delta;
  EXPECT_NEAR(data.x(0, 1) - model.mesh().nodes(0, 1), predicted, 1e-17);  // a few ulp of x
}

TEST(Jacobian, PropagationDelayGivesAZeroBlockUntilRhoReachesTheNode) {
  // Node r springs from the only tool: A is exactly 0 for rho < r + 1 (3.1.3.1).
  const int r = 5;
  const Model model(make_chain(12, 0.11), ModelParams{}, {0});
  Data data(model);
  for (int rho = 1; rho <= r + 1; ++rho) {
    JacobianOptions opt;
    opt.rho = rho;
    const double a_t = jacobian_tangent(model, data, {r}, opt).A(0, 0);
    const double a_f = jacobian_finite_difference(model, data, {r}, opt).A(0, 0);
    if (rho < r + 1) {
      EXPECT_EQ(a_t, 0.0) << "rho " << rho;
      EXPECT_EQ(a_f, 0.0) << "rho " << rho;
    } else {
      EXPECT_GT(a_t, 0.0);
      // The first non-zero entry is tiny (~(dt^2 k/m)^r); finite differences resolve it
      // only to their absolute round-off, ~1e-17 m / (dt eps) ~ 1e-9.
      EXPECT_NEAR(a_t, a_f, 1e-9);
    }
  }
  // The same in 3D: the rows of a node 4 springs from every tool vanish for rho <= 4.
  const Scene s = block_scene();
  const std::vector<int> hops = hop_distances(s.model.mesh(), s.model.manipulated());
  const int far = static_cast<int>(std::find(hops.begin(), hops.end(), 4) - hops.begin());
  ASSERT_LT(far, s.model.num_nodes());
  Data d3(s.model);
  JacobianOptions opt;
  opt.rho = 4;
  EXPECT_EQ(jacobian_tangent(s.model, d3, {far}, opt).A.norm(), 0.0);
  opt.rho = 5;
  EXPECT_GT(jacobian_tangent(s.model, d3, {far}, opt).A.norm(), 0.0);
}

TEST(Jacobian, PredictionErrorShrinksQuadraticallyWithTheCommand) {
  const Scene s = block_scene();
  Data data(s.model);
  drive(s, data, 5, 0.02);
  JacobianOptions opt;
  const DeformationJacobian J = jacobian_tangent(s.model, data, s.nodes, opt);
  const Eigen::Matrix3Xd dir = command(s.model, 11, 1.0);
  double err[3];
  for (int k = 0; k < 3; ++k) {
    const double scale = 0.04 / (1 << k);  // m/s
    const Eigen::Matrix3Xd u = scale * dir;
    Data d = data;
    advance(s.model, d, u, opt.rho);
    Eigen::VectorXd v(3 * s.nodes.size());
    for (size_t q = 0; q < s.nodes.size(); ++q)
      v.segment<3>(3 * q) = (d.x.col(s.nodes[q]) - d.x_prev.col(s.nodes[q])) / s.model.dt();
    const Eigen::VectorXd pred = J.A * Eigen::Map<const Eigen::VectorXd>(u.data(), u.size()) + J.b;
    err[k] = (v - pred).norm();
    EXPECT_LT(err[k], 0.05 * (pred - J.b).norm());
  }
  EXPECT_NEAR(err[0] / err[1], 4.0, 0.5);
  EXPECT_NEAR(err[1] / err[2], 4.0, 0.5);
}

TEST(Jacobian, LocalityAndThreadsChangeNothing) {
  const Scene s = block_scene();
  Data data(s.model);
  drive(s, data, 4, 0.02);
  JacobianOptions opt;
  TangentJacobian local(s.model, s.nodes, opt);
  const DeformationJacobian a = local.compute(data);
  EXPECT_LT(local.work_fraction(), 0.9);
  opt.locality = false;
  TangentJacobian full(s.model, s.nodes, opt);
  const DeformationJacobian b = full.compute(data);
  EXPECT_EQ(full.work_fraction(), 1.0);
  // Locality also reorders the springs (by distance to the nodes of interest): round-off.
  EXPECT_LE(rel_diff(a.A, b.A), 1e-12);
  EXPECT_LE(rel_diff(a.b, b.b), 1e-8);
  opt.locality = true;
  opt.num_threads = 2;
  TangentJacobian two(s.model, s.nodes, opt);
  const DeformationJacobian c = two.compute(data);
  // Threads split the columns: the same formulas, but a column block of another width is
  // vectorised differently (FMA contraction), so agreement is to round-off, not bits...
  EXPECT_LE(rel_diff(a.A, c.A), 1e-14);
  EXPECT_EQ(a.b, c.b);
  // ...and a given thread count is deterministic.
  EXPECT_EQ(two.compute(data).A, c.A);
  // Repeated calls on the same object give the same result (buffers are reset).
  EXPECT_EQ(local.compute(data).A, a.A);
}

TEST(Jacobian, AllSurfaceNodesAsNodesOfInterest) {
  const Scene s = block_scene();
  Data data(s.model);
  drive(s, data, 3, 0.02);
  const std::vector<int>& surf = s.model.mesh().surface_nodes;
  JacobianOptions opt;
  const DeformationJacobian tan = jacobian_tangent(s.model, data, surf, opt);
  ASSERT_EQ(tan.A.rows(), 3 * static_cast<int>(surf.size()));
  EXPECT_REL_NEAR(tan.A, jacobian_finite_difference(s.model, data, surf, opt).A, 1e-6);
}

/// The 150-node block under gravity on a table with friction, settled there for `steps`.
Scene block_on_table_scene() {
  const test::BlockScene b = test::block_scene(150);
  ModelParams p;
  p.gravity = Eigen::Vector3d(0, 0, -9.81);
  p.table = TablePlane{0.0, 0.5};
  return {Model(b.mesh, p, b.tools), b.features, 20};
}
struct OnTable {
  explicit OnTable(int steps) : scene(block_on_table_scene()), data(scene.model) {
    advance(scene.model, data, Eigen::Matrix3Xd::Zero(3, 3), steps);
  }
  Scene scene;
  Data data;
};

TEST(Jacobian, AgreesWithFiniteDifferencesOnATable) {
  const OnTable t(2000);
  JacobianOptions opt;
  opt.fd_velocity = 1e-7;  // small enough that no node changes contact state
  const DeformationJacobian tan = jacobian_tangent(t.scene.model, t.data, t.scene.nodes, opt);
  EXPECT_REL_NEAR(tan.A, jacobian_finite_difference(t.scene.model, t.data, t.scene.nodes, opt).A, 1e-5);
}

/// A deformed equilibrium: the tools moved for a few periods, then held until the model has
/// settled.
void settle_deformed(const Model& model, Data& data) {
  for (int p = 0; p < 5; ++p) advance(model, data, command(model, p, 0.02), 20);
  advance(model, data, Eigen::Matrix3Xd::Zero(3, model.num_manipulated()), 8000);
}

/// The quasi-static Jacobian is the tangent Jacobian's limit over a long prediction.
void expect_quasi_static_is_the_long_prediction(const Model& model, const Data& data, const std::vector<int>& nodes) {
  JacobianOptions opt;
  opt.rho = 6000;  // 9 s: many times the slowest settling time of these models
  opt.locality = false;
  const Eigen::MatrixXd qs = jacobian_quasi_static(model, data, nodes, /*psd=*/false);
  ASSERT_EQ(qs.rows(), model.dim() * static_cast<int>(nodes.size()));
  ASSERT_EQ(qs.cols(), model.dim() * model.num_manipulated());
  EXPECT_GT(qs.norm(), 0.1);
  EXPECT_REL_NEAR(qs, jacobian_tangent(model, data, nodes, opt).A, 1e-4);
  // The controller's positive semi-definite variant stays close at these mild deformations.
  EXPECT_REL_NEAR(jacobian_quasi_static(model, data, nodes), qs, 0.1);
  // ... and not the one-period response, which is much smaller away from the tools.
  EXPECT_GT(rel_diff(qs, jacobian_tangent(model, data, nodes).A), 0.3);
}

/// The block with a third of the thesis's absolute damping: its slowest mode (overdamped,
/// time constant proportional to D) settles within the long prediction.
Scene block_light() {
  const test::BlockScene b = test::block_scene(150);
  ModelParams p;
  p.damping = 0.04;
  return {Model(b.mesh, p, b.tools), b.features, 20};
}
Scene block_light_spring_damped() {
  const test::BlockScene b = test::block_scene(150);
  return {Model(b.mesh, spring_damped(b.mesh), b.tools), b.features, 20};
}

class QuasiStatic : public ::testing::TestWithParam<Case> {};

TEST_P(QuasiStatic, IsTheLimitOfTheTangentJacobianOverALongPrediction) {
  const Scene s = GetParam().make();
  Data data(s.model);
  settle_deformed(s.model, data);
  expect_quasi_static_is_the_long_prediction(s.model, data, s.nodes);
}

INSTANTIATE_TEST_SUITE_P(Scenes, QuasiStatic,
                         ::testing::Values(Case{"chain", chain_scene, 1}, Case{"disc", disc_scene, 2},
                                           Case{"block", block_light, 3},
                                           Case{"block_spring_damped", block_light_spring_damped, 3}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(QuasiStatic, OnATableTheContactsSlide) {
  // The table's friction is viscous (it scales each step's sliding): in the limit it holds
  // no force, the contacts keep only their height.
  const OnTable t(20000);
  const Model& model = t.scene.model;
  const Data& data = t.data;
  std::vector<int> nodes = t.scene.nodes;
  int on_table = 0;
  for (int n = 0; n < model.num_nodes(); ++n)
    if (data.x(2, n) <= 1e-9 && model.kind()[n] == NodeKind::kFree) {
      if (on_table++ == 0) nodes.push_back(n);  // a contact node among the nodes of interest
    }
  ASSERT_GT(on_table, 10);
  expect_quasi_static_is_the_long_prediction(model, data, nodes);
  const Eigen::MatrixXd qs = jacobian_quasi_static(model, data, nodes);
  EXPECT_EQ(qs.row(3 * static_cast<int>(nodes.size()) - 1).norm(), 0.0) << "a contact keeps its height";
  EXPECT_GT(qs.row(3 * static_cast<int>(nodes.size()) - 3).norm(), 1e-3) << "a contact slides";
}

TEST(QuasiStatic, BearingContactsAreTheNodesThatPressOnTheTable) {
  // The twin's bottom hovers a fraction of a millimetre above the table (the projection on
  // noisy markers lifts it): the bearing contacts stay those that press on it, the touching
  // ones (the default) are lost.
  const OnTable t(20000);
  const Model& model = t.scene.model;
  const TableContact bearing = TableContact::bearing();
  const auto count = [](const std::vector<unsigned char>& on) { return std::count(on.begin(), on.end(), 1); };
  const std::vector<unsigned char> touching = resting_on_table(model, t.data.x);
  const std::vector<unsigned char> settled = resting_on_table(model, t.data.x, bearing);
  ASSERT_GT(count(settled), 10);
  for (int n = 0; n < model.num_nodes(); ++n)
    if (settled[n]) EXPECT_TRUE(touching[n]) << "node " << n << " bears on the table without touching it";
  Eigen::Matrix3Xd hover = t.data.x;
  hover.row(2).array() += 2e-4;  // the whole body 0.2 mm up
  EXPECT_EQ(resting_on_table(model, hover, bearing), settled);
  EXPECT_EQ(count(resting_on_table(model, hover)), 0) << "touching: none";
  hover.row(2).array() += 1e-3;  // 1.2 mm up: off the table
  EXPECT_EQ(count(resting_on_table(model, hover, bearing)), 0);
  // Everything above the bottom lifted by 5 mm: the bottom's springs pull it up, off the
  // table although it touches it.
  Eigen::Matrix3Xd pulled = t.data.x;
  for (int n = 0; n < model.num_nodes(); ++n)
    if (!touching[n]) pulled(2, n) += 5e-3;
  EXPECT_EQ(count(resting_on_table(model, pulled, bearing)), 0);
  EXPECT_EQ(resting_on_table(model, pulled), touching);
  // The A follows its contacts: hovering, the bearing A keeps the settled one's.
  Data hovering = t.data;
  hovering.x.row(2).array() += 2e-4;
  hovering.x_prev.row(2).array() += 2e-4;
  const std::vector<int>& nodes = t.scene.nodes;
  const Eigen::MatrixXd A_settled = jacobian_quasi_static(model, t.data, nodes, true, nullptr, bearing);
  EXPECT_REL_NEAR(jacobian_quasi_static(model, hovering, nodes, true, nullptr, bearing), A_settled, 1e-9);
  EXPECT_GT(rel_diff(jacobian_quasi_static(model, hovering, nodes), A_settled), 1e-3);
  expect_throw_with<std::invalid_argument>(
      [&] {
        resting_on_table(model, t.data.x, TableContact{-1, 0});
      },
      {"resting_on_table", "band"});
}

TEST(QuasiStatic, AToolsNodeMovesWithItAndAFixedOneNot) {
  const Model model(make_chain(8, 0.07), ModelParams{}, {0, 7}, {3});
  Data data(model);
  const Eigen::MatrixXd A = jacobian_quasi_static(model, data, {7, 3, 5});
  ASSERT_EQ(A.rows(), 3);
  EXPECT_DOUBLE_EQ(A(0, 1), 1.0);  // node 7 is tool 1
  EXPECT_DOUBLE_EQ(A(0, 0), 0.0);
  EXPECT_EQ(A.row(1).norm(), 0.0);  // node 3 is fixed
  // Node 5, between the fixed node 3 and tool 1 (node 7), two springs from each: it follows
  // tool 1 by half of its motion and tool 0 not at all (the fixed node separates them).
  EXPECT_NEAR(A(2, 1), 0.5, 1e-7);  // up to the 1e-9 regularisation
  EXPECT_NEAR(A(2, 0), 0.0, 1e-7);
  expect_throw_with<std::invalid_argument>([&] { jacobian_quasi_static(model, data, {8}); },
                                           {"jacobian_quasi_static", "node 8"});
}

TEST(Jacobian, DiagnosticsReportRankAndConditioning) {
  const Model model(make_chain(12, 0.11), ModelParams{}, {0, 11});
  Data data(model);
  JacobianOptions opt;
  opt.rho = 8;
  const JacobianDiagnostics full = diagnose(jacobian_tangent(model, data, {3, 8}, opt).A);
  EXPECT_EQ(full.rank, 2);
  EXPECT_TRUE(std::isfinite(full.condition_number));
  opt.rho = 3;  // node 5 is 5 springs from tool 0 and 6 from tool 11: its row is zero
  const JacobianDiagnostics deficient = diagnose(jacobian_tangent(model, data, {1, 5}, opt).A);
  EXPECT_EQ(deficient.rank, 1);
  EXPECT_TRUE(std::isinf(deficient.condition_number));
  EXPECT_EQ(deficient.singular_values[1], 0.0);
}

TEST(Jacobian, BadArgumentsNameTheProblem) {
  const Model model(make_chain(5, 0.1), ModelParams{}, {0});
  const Model no_tools(make_chain(5, 0.1), ModelParams{});
  Data data(model);
  expect_throw_with<std::invalid_argument>(
      [&] {
        jacobian_tangent(model, data, {2, 9});
      },
      {"nodes of interest[1]", "node 9"});
  expect_throw_with<std::invalid_argument>([&] { jacobian_tangent(no_tools, data, {2}); }, {"no manipulated"});
  JacobianOptions opt;
  opt.rho = 0;
  expect_throw_with<std::invalid_argument>([&] { jacobian_finite_difference(model, data, {2}, opt); }, {"rho"});
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 1);
  u(1, 0) = 0.1;
  expect_throw_with<std::invalid_argument>([&] { step(model, data, u); }, {"tool 0", "y velocity", "1D model"});
  u.setZero();
  u(0, 0) = 0.1;
  step(model, data, u);
  expect_throw_with<std::invalid_argument>([&] { PropagationRecursion(model, data, {2}, 3); }, {"at rest"});
}

}  // namespace
}  // namespace msm
