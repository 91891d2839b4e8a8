// The stiffness matrix: the Hessian of the elastic energy, checked against finite
// differences of the spring forces by the shared helper.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/model/model.hpp"
#include "msm/model/stiffness.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// A small block, deformed: stretched in x, squeezed in z and perturbed, so that springs are
/// both stretched and compressed.
Eigen::Matrix3Xd deformed(const Model& model, unsigned seed) {
  Eigen::Matrix3Xd x = model.mesh().nodes;
  for (int n = 0; n < x.cols(); ++n) {
    x(0, n) *= 1.15;
    x(2, n) *= 0.9;
  }
  std::srand(seed);
  return x + 1e-3 * Eigen::Matrix3Xd::Random(3, x.cols());
}

Eigen::VectorXd flat(const Eigen::Matrix3Xd& x) { return Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()); }

TEST(Stiffness, IsMinusTheDerivativeOfTheSpringForces) {
  const Model model(test::small_block(40), ModelParams());
  const Eigen::Matrix3Xd x = deformed(model, 3);
  const auto forces = [&](const Eigen::VectorXd& v) {
    const Eigen::Matrix3Xd f = spring_forces(model, Eigen::Map<const Eigen::Matrix3Xd>(v.data(), 3, model.num_nodes()));
    return Eigen::VectorXd(-flat(f));
  };
  const Eigen::MatrixXd K = Eigen::MatrixXd(stiffness_matrix(model, x));
  test::expect_jacobian_matches(K, test::finite_difference_jacobian(forces, flat(x)), 1e-6, "K = -df/dx");
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
}

TEST(Stiffness, HasTheRigidMotionsInItsKernelAndIsSemiDefiniteWithPsd) {
  const Model model(test::small_block(40), ModelParams());
  const Eigen::Matrix3Xd x = deformed(model, 5);
  const Eigen::MatrixXd K = Eigen::MatrixXd(stiffness_matrix(model, x, /*psd=*/true));
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Matrix3Xd t = Eigen::Matrix3Xd::Zero(3, model.num_nodes());
    t.row(axis).setOnes();
    EXPECT_LT((K * flat(t)).norm(), 1e-9 * K.norm()) << "translation along axis " << axis;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(K);
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * eig.eigenvalues().maxCoeff());
  // Without psd, compressed springs give negative lateral stiffness here.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> raw(Eigen::MatrixXd(stiffness_matrix(model, x)));
  EXPECT_LT(raw.eigenvalues().minCoeff(), -1e-6 * raw.eigenvalues().maxCoeff());
}

TEST(Stiffness, BadInputNamesTheProblem) {
  const Model model(make_chain(3, 0.1), ModelParams());
  expect_throw_with<std::invalid_argument>([&] { stiffness_matrix(model, Eigen::Matrix3Xd::Zero(3, 2)); },
                                           {"stiffness_matrix x", "3 x 3"});
  Eigen::Matrix3Xd x = model.mesh().nodes;
  x.col(1) = x.col(0);
  expect_throw_with<std::invalid_argument>([&] { stiffness_matrix(model, x); }, {"spring", "zero length"});
  x(0, 2) = NAN;
  expect_throw_with<std::invalid_argument>([&] { stiffness_matrix(model, x); }, {"non-finite"});
}

TEST(QuasiStaticResponse, LeavesNoNetForceOnTheFreeNodesAndTheSchurForceOnTheDriven) {
  const test::BlockScene b = test::block_scene(120);
  const Model model(b.mesh, ModelParams(), b.tools);
  const Eigen::Matrix3Xd x = deformed(model, 7);
  const std::vector<int> driven = {b.features[0], b.features[1], b.tools[0]};
  const QuasiStaticResponse r = quasi_static_response(model, x, driven);
  ASSERT_EQ(r.free_nodes.size(), static_cast<size_t>(model.num_nodes() - 2 - 3));
  std::srand(11);
  const Eigen::VectorXd dd = 1e-3 * Eigen::VectorXd::Random(9);
  const Eigen::VectorXd df = r.influence * dd;
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(3 * model.num_nodes());
  for (size_t d = 0; d < driven.size(); ++d) dx.segment<3>(3 * driven[d]) = dd.segment<3>(3 * d);
  for (size_t f = 0; f < r.free_nodes.size(); ++f) {
    EXPECT_EQ(r.free_index[r.free_nodes[f]], static_cast<int>(f));
    dx.segment<3>(3 * r.free_nodes[f]) = df.segment<3>(3 * f);
  }
  const Eigen::VectorXd force = Eigen::MatrixXd(stiffness_matrix(model, x, /*psd=*/true)) * dx;
  for (int n : r.free_nodes) EXPECT_LT(force.segment<3>(3 * n).norm(), 1e-8 * force.norm()) << "free node " << n;
  for (size_t d = 0; d < driven.size(); ++d)
    EXPECT_LT((force.segment<3>(3 * driven[d]) - (r.schur * dd).segment<3>(3 * d)).norm(), 1e-9 * force.norm());
  // A node on the plane keeps its z.
  std::vector<unsigned char> on_plane(model.num_nodes(), 0);
  const int n = r.free_nodes[5];
  on_plane[n] = 1;
  const QuasiStaticResponse p = quasi_static_response(model, x, driven, on_plane);
  EXPECT_EQ(p.influence.row(3 * 5 + 2).norm(), 0.0);
  EXPECT_GT(p.influence.row(3 * 5).norm(), 0.0);
}

TEST(QuasiStaticResponse, BadInputNamesTheProblem) {
  const Model model(make_chain(4, 0.1), ModelParams(), {0});
  const Eigen::Matrix3Xd x = model.mesh().nodes;
  expect_throw_with<std::invalid_argument>(
      [&] {
        quasi_static_response(model, x, {1, 1}, {}, "who.key");
      },
      {"who.key", "node 1", "driven twice"});
  expect_throw_with<std::invalid_argument>([&] { quasi_static_response(model, x, {4}, {}, "who.key"); },
                                           {"who.key", "node 4", "out of range"});
  expect_throw_with<std::invalid_argument>(
      [&] {
        quasi_static_response(model, x, {1}, {0, 1}, "who.key");
      },
      {"who.key", "2 contact flags for 4 nodes"});
}

/// The response under both backends and by the same solver reused (the warm path).
TEST(QuasiStaticSolver, CholmodAndTheReferenceLdltAgreeOnTheResponseAndItsRows) {
  if (QuasiStaticOptions::default_backend() != QuasiStaticBackend::kCholmod)
    GTEST_SKIP() << "built without CHOLMOD: the reference has nothing to be compared with";
  const test::BlockScene b = test::block_scene(300);
  const Model model(b.mesh, ModelParams(), b.tools);
  const Eigen::Matrix3Xd x = deformed(model, 13);
  const std::vector<int> driven = {b.features[0], b.tools[1], b.features[2]};  // free and held driven nodes
  QuasiStaticOptions ref;
  ref.backend = QuasiStaticBackend::kEigenLDLT;
  QuasiStaticSolver fast, slow(ref);
  const QuasiStaticResponse r = fast.response(model, x, driven), q = slow.response(model, x, driven);
  EXPECT_REL_NEAR(r.influence, q.influence, 1e-9);
  EXPECT_REL_NEAR(r.schur, q.schur, 1e-9);
  // tool_influence's rows are the response's to the tools, by the adjoint (3 rows < 9 columns)
  // and directly (12 rows > 9 columns), a tool's row its identity.
  const QuasiStaticResponse t = fast.response(model, x, model.manipulated());
  const std::vector<int> few = {b.features[1]}, many = {b.features[0], b.features[1], b.features[2], b.tools[2]};
  for (const std::vector<int>* rows : {&few, &many}) {
    const Eigen::MatrixXd G = fast.tool_influence(model, x, *rows);
    ASSERT_EQ(G.rows(), 3 * static_cast<Eigen::Index>(rows->size()));
    for (size_t k = 0; k < rows->size(); ++k) {
      const int n = (*rows)[k];
      if (n == b.tools[2])
        EXPECT_EQ(G.block(3 * k, 0, 3, 9),
                  (Eigen::MatrixXd(3, 9) << Eigen::MatrixXd::Zero(3, 6), Eigen::Matrix3d::Identity()).finished());
      else
        EXPECT_REL_NEAR(G.middleRows(3 * k, 3), t.influence.middleRows(3 * t.free_index[n], 3), 1e-8);
    }
  }
  EXPECT_EQ(fast.stats().analyses, 1);  // one pattern for every driven set
}

TEST(QuasiStaticSolver, KeepsItsAnalysisAndRefreshesByPreconditionedCgAlongAMotion) {
  const test::BlockScene b = test::block_scene(300);
  const auto model = std::make_shared<Model>(b.mesh, ModelParams::thesis_sparse(), b.tools);
  Data data(*model);
  Eigen::Matrix3Xd u(3, 3);
  u << 0.02, -0.02, 0.0, 0.0, 0.02, 0.02, 0.02, 0.0, -0.02;
  QuasiStaticOptions exact;
  exact.linearisation_tolerance = 0;  // CG on every new state
  QuasiStaticOptions ten;
  ten.linearisation_tolerance = 0.10;
  QuasiStaticSolver warm(exact), linear, tight(ten);  // the default: first order between factorisations
  double worst = 0, worst_tight = 0;
  for (int period = 0; period < 12; ++period) {
    advance(*model, data, u, 20);
    const Eigen::MatrixXd G = warm.tool_influence(*model, data.x, b.features);
    QuasiStaticOptions ref;
    ref.backend = QuasiStaticBackend::kEigenLDLT;
    QuasiStaticSolver fresh(ref);
    const Eigen::MatrixXd G_ref = fresh.tool_influence(*model, data.x, b.features);
    EXPECT_REL_NEAR(G, G_ref, 1e-6) << "period " << period;
    const double e = test::rel_diff(linear.tool_influence(*model, data.x, b.features), G_ref);
    const double e_tight = test::rel_diff(tight.tool_influence(*model, data.x, b.features), G_ref);
    worst = std::max(worst, e);
    worst_tight = std::max(worst_tight, e_tight);
    EXPECT_LE(e_tight, 2e-2) << "period " << period;  // second order in the residual's bound: 10 % ...
    EXPECT_LE(e, 8e-2) << "period " << period;        // ... and the default's 20 %
  }
  EXPECT_LT(tight.stats().linearised, linear.stats().linearised) << "a looser bound holds the first order longer";
  std::printf("first order within 10 %%: worst %.2e, %ld factorisations\n", worst_tight, tight.stats().factorisations);
  std::printf(
      "12 periods at 2 cm/s: CG: %ld factorisations, %ld CG solves, %ld iterations; first order: %ld "
      "factorisations, %ld linearised, worst %.2e\n",
      warm.stats().factorisations, warm.stats().cg_solves, warm.stats().cg_iterations, linear.stats().factorisations,
      linear.stats().linearised, worst);
  EXPECT_EQ(warm.stats().analyses, 1);
  EXPECT_EQ(warm.stats().solves, 12);
  EXPECT_GT(warm.stats().cg_solves, 6) << "the last factor should precondition most periods";
  EXPECT_LT(warm.stats().factorisations, 6);
  EXPECT_GE(linear.stats().linearised, 6);
  EXPECT_EQ(linear.stats().linearised + linear.stats().solves, 12);
  // Other parameters on the same mesh (the online identification's): the analysis is kept,
  // the result is the new model's.
  ModelParams stiffer = ModelParams::thesis_sparse();
  stiffer.stiffness *= 1.5;
  stiffer.damping *= 1.2;
  const Model other(b.mesh, stiffer, b.tools);
  QuasiStaticSolver fresh;
  EXPECT_REL_NEAR(warm.tool_influence(other, data.x, b.features), fresh.tool_influence(other, data.x, b.features),
                  1e-6);
  EXPECT_EQ(warm.stats().analyses, 1);
  // Another mesh: analysed anew.
  const test::BlockScene c = test::block_scene(120);
  const Model small(c.mesh, ModelParams(), c.tools);
  warm.tool_influence(small, small.mesh().nodes, c.features);
  EXPECT_EQ(warm.stats().analyses, 2);
}

TEST(QuasiStaticSolver, ToolStiffnessIsTheToolsSchurComplementExactlyAndToSecondOrderAlongAMotion) {
  const test::BlockScene b = test::block_scene(300);
  const Model model(b.mesh, ModelParams(), b.tools);
  const Eigen::Matrix3Xd x0 = deformed(model, 21);
  std::vector<unsigned char> resting(model.num_nodes(), 0);
  for (int n = 0; n < model.num_nodes(); ++n) resting[n] = model.kind()[n] == NodeKind::kFree && x0(2, n) < 0.01;
  QuasiStaticOptions ref;
  ref.backend = QuasiStaticBackend::kEigenLDLT;
  const auto schur = [&](const Eigen::Matrix3Xd& x) {
    QuasiStaticSolver fresh(ref);
    return fresh.response(model, x, model.manipulated(), resting).schur;
  };
  QuasiStaticSolver solver;
  const Eigen::MatrixXd S0 = solver.tool_stiffness(model, x0, resting);  // no linearisation yet: a solve
  EXPECT_REL_NEAR(S0, schur(x0), 1e-8);
  EXPECT_EQ(S0, S0.transpose());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S0).eigenvalues().minCoeff(), -1e-9 * S0.norm());
  // Along a motion: from tool_influence's last solution, without a new factorisation.
  solver.tool_influence(model, x0, b.features, resting);
  const long factorisations = solver.stats().factorisations;
  std::srand(9);
  const Eigen::Matrix3Xd x1 = x0 + 5e-5 * Eigen::Matrix3Xd::Random(3, x0.cols());
  solver.tool_influence(model, x1, b.features, resting);
  ASSERT_EQ(solver.stats().factorisations, factorisations) << "the motion should stay within the first order";
  const Eigen::MatrixXd S1 = solver.tool_stiffness(model, x1, resting), exact = schur(x1);
  EXPECT_EQ(solver.stats().factorisations, factorisations);
  EXPECT_GT(test::rel_diff(exact, S0), 1e-3) << "the motion should change S";
  EXPECT_LE(test::rel_diff(S1, exact), 1e-4) << "second order in the residual";
}

TEST(QuasiStaticSolver, NodesOnThePlaneKeepTheirZWithTheSamePattern) {
  const test::BlockScene b = test::block_scene(300);
  const Model model(b.mesh, ModelParams(), b.tools);
  const Eigen::Matrix3Xd x = deformed(model, 17);
  std::vector<unsigned char> on_plane(model.num_nodes(), 0);
  for (int n = 0; n < model.num_nodes(); ++n) on_plane[n] = model.kind()[n] == NodeKind::kFree && x(2, n) < 0.01;
  QuasiStaticSolver solver;
  const std::vector<int> bottom = {b.features[2]};  // on the bottom face (z = 0)
  ASSERT_TRUE(on_plane[b.features[2]]);
  const Eigen::MatrixXd free = solver.tool_influence(model, x, bottom);
  const Eigen::MatrixXd held = solver.tool_influence(model, x, bottom, on_plane);
  EXPECT_GT(free.row(2).norm(), 0.0);
  EXPECT_EQ(held.row(2).norm(), 0.0);
  EXPECT_GT(held.row(0).norm(), 0.0);
  EXPECT_EQ(solver.stats().analyses, 1);
  QuasiStaticOptions ref;
  ref.backend = QuasiStaticBackend::kEigenLDLT;
  QuasiStaticSolver slow(ref);
  EXPECT_REL_NEAR(held, slow.tool_influence(model, x, bottom, on_plane), 1e-9);
}

TEST(QuasiStaticSolver, TheFirstOrderCarriesAcrossContactsMadeAndLost) {
  // Between factorisations the table contacts change by a few nodes (the twin's bottom
  // bounces): the first order must stay first order about the last factor, on the new pins.
  const test::BlockScene b = test::block_scene(300);
  const Model model(b.mesh, ModelParams(), b.tools);
  const Eigen::Matrix3Xd x0 = deformed(model, 17);
  std::vector<unsigned char> resting(model.num_nodes(), 0);
  std::vector<int> bottom;
  for (int n = 0; n < model.num_nodes(); ++n)
    if (model.kind()[n] == NodeKind::kFree && x0(2, n) < 0.01) {
      resting[n] = 1;
      bottom.push_back(n);
    }
  ASSERT_GT(bottom.size(), 6u);
  std::vector<unsigned char> lifted = resting;  // two contacts lost
  lifted[bottom[1]] = lifted[bottom[bottom.size() / 2]] = 0;
  QuasiStaticSolver solver;
  QuasiStaticOptions ref;
  ref.backend = QuasiStaticBackend::kEigenLDLT;
  const auto exact = [&](const Eigen::Matrix3Xd& x, const std::vector<unsigned char>& pins) {
    QuasiStaticSolver fresh(ref);
    return fresh.tool_influence(model, x, b.features, pins);
  };
  solver.tool_influence(model, x0, b.features, resting);
  ASSERT_EQ(solver.stats().factorisations, 1);
  std::srand(5);
  const Eigen::Matrix3Xd x1 = x0 + 2e-5 * Eigen::Matrix3Xd::Random(3, x0.cols());
  const Eigen::Matrix3Xd x2 = x1 + 2e-5 * Eigen::Matrix3Xd::Random(3, x0.cols());
  const Eigen::MatrixXd G1 = solver.tool_influence(model, x1, b.features, lifted);
  const Eigen::MatrixXd G2 = solver.tool_influence(model, x2, b.features, resting);  // and made again
  EXPECT_EQ(solver.stats().factorisations, 1) << "a few contacts changed: no new factorisation";
  EXPECT_EQ(solver.stats().linearised, 2);
  const Eigen::MatrixXd E1 = exact(x1, lifted), E2 = exact(x2, resting);
  EXPECT_GT(test::rel_diff(E1, exact(x1, resting)), 1e-4) << "the lost contacts should matter";
  EXPECT_LE(test::rel_diff(G1, E1), 5e-3);
  EXPECT_LE(test::rel_diff(G2, E2), 5e-3);
}

}  // namespace
}  // namespace msm
