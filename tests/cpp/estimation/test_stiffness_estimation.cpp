// Stiffness estimation of thesis 4.1.2 on simulated data: the plant an MSM of the same mesh
// with a known K, a growing deformation recorded, the estimate run twice (the thesis's two
// passes, the second from the first's result). Its gradient (4.2) and curvature are checked
// against finite differences by the shared helper.
#include <gtest/gtest.h>

#include <cmath>

#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/estimation/identification.hpp"
#include "msm/estimation/stiffness_estimation.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

constexpr double kDt = 1e-3;
// The material: its springs' K on the 300-node block is 3.03 N/m, about the value the thesis
// selects (Figs. 4.2-4.3). The plant is that MSM; the model has its mesh (as a model built
// from the object's cloud would) and another K. (On a mesh of other resolution the one-step
// estimate is not reliable: docs/perception.md.)
constexpr double kYoung = 2550.0, kDensity = 60.0;  // Pa, kg/m^3

ModelParams material(const Mesh& mesh) {
  ModelParams p = params_from_material(mesh, kYoung, kDensity);  // D by (4.4)
  p.dt = kDt;
  return p;
}

struct Scene {
  Mesh plant = test::small_block(300), mesh = plant;  // the model built on the object: its mesh
  ModelParams model = material(mesh);
  double k_material = model.stiffness.x();  // the plant's value, on the model's mesh
  DeformationRecord record;
  Scene() {
    std::vector<int> tools{nearest_node(plant, {0.125, 0.0625, 0.0625})}, fixed;
    for (int n = 0; n < plant.num_nodes(); ++n)
      if (plant.nodes(0, n) < 1e-9) fixed.push_back(n);  // clamped at x = 0 (Table 4.1's block)
    const Model truth(plant, material(plant), tools, fixed);
    Eigen::Matrix3Xd d(3, 1);
    d << 0.012, 0.008, -0.015;  // the thesis's growing deformation, over 320 steps
    record = observe_on(record_deformation(truth, ramp_commands(d, 320, kDt)), plant, mesh);
  }
  ModelParams start(double k) const {
    ModelParams p = model;
    p.stiffness.setConstant(k);
    p.damping = critical_damping(p.mass, k);
    return p;
  }
};

TEST(StiffnessEstimation, TheGradientAndCurvatureOfTheOneStepErrorMatchFiniteDifferences) {
  const Scene s;
  const DeformationRecord& r = s.record;
  std::vector<int> exclude = r.tools;
  exclude.insert(exclude.end(), r.fixed.begin(), r.fixed.end());
  const std::vector<int> free = free_surface_nodes(s.mesh, 2, exclude);
  std::vector<int> held = r.tools;
  for (int n : s.mesh.surface_nodes)
    if (!std::binary_search(free.begin(), free.end(), n) &&
        std::find(exclude.begin(), exclude.end(), n) == exclude.end())
      held.push_back(n);
  const int t = 150;  // in the middle of the motion
  auto error = [&](const Eigen::Vector3d& k, Eigen::Vector3d* g, Eigen::Vector3d* H) {
    ModelParams p = s.model;
    p.stiffness = k;  // D held: (4.2) differentiates at a given D
    const Model m(s.mesh, p, held, r.fixed);
    Data d(m);
    d.set_state(r.positions[t], r.positions[t - 1]);
    Eigen::Matrix3Xd u(3, held.size());
    for (size_t j = 0; j < held.size(); ++j)
      u.col(j) = (r.positions[t + 1].col(held[j]) - r.positions[t].col(held[j])) / kDt;
    return one_step_error(m, d, u, free, r.positions[t + 1], g, H);
  };
  const Eigen::Vector3d k(2.0, 4.0, 6.0);
  Eigen::Vector3d g, H;
  error(k, &g, &H);
  const auto E = [&](const Eigen::VectorXd& kk) { return Eigen::VectorXd::Constant(1, error(kk, nullptr, nullptr)); };
  const auto G = [&](const Eigen::VectorXd& kk) {
    Eigen::Vector3d gg;
    error(kk, &gg, nullptr);
    return Eigen::VectorXd(gg);
  };
  const double scale = g.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0);
  test::expect_jacobian_matches(g.transpose() / scale, test::finite_difference_jacobian(E, k, 1e-4) / scale, 1e-6,
                                "dE/dK (4.2)");
  const Eigen::MatrixXd hessian = test::finite_difference_jacobian(G, k, 1e-4);
  test::expect_jacobian_matches(Eigen::MatrixXd(H.asDiagonal()) / H.maxCoeff(), hessian / H.maxCoeff(), 1e-6,
                                "d2E/dK2 (separable: x_bar_a depends on k_a only)");
}

/// The thesis's two passes from `k0`: the second starts from the first's result.
std::pair<StiffnessEstimate, StiffnessEstimate> two_passes(const Scene& s, double k0,
                                                           const StiffnessEstimationOptions& o) {
  StiffnessEstimate first = estimate_stiffness(s.mesh, s.start(k0), s.record, o);
  ModelParams p = s.start(k0);
  p.stiffness = first.final_stiffness;
  return {first, estimate_stiffness(s.mesh, p, s.record, o)};
}

TEST(StiffnessEstimation, VisionBasedFrom30And1EndsNearThePlantsStiffness) {
  const Scene s;
  for (int n : {2, 3, 5, 10}) {
    StiffnessEstimationOptions o;
    o.distribution = n;
    for (double k0 : {30.0, 1.0}) {
      const auto [first, second] = two_passes(s, k0, o);
      ASSERT_GT(first.max_stable_stiffness, 30.0);  // 30 N/m is a real start, not clipped
      const Eigen::Vector3d k = second.final_stiffness;
      std::printf(
          "y%-2d from %4.1f: after pass 1 %.2f %.2f %.2f, pass 2 %.2f %.2f %.2f N/m (material %.2f; %d free, "
          "%d held)\n",
          n, k0, first.final_stiffness.x(), first.final_stiffness.y(), first.final_stiffness.z(), k.x(), k.y(), k.z(),
          s.k_material, first.free_points, first.held_points);
      EXPECT_LT((k.array() / s.k_material - 1).abs().maxCoeff(), 0.02) << "y" << n << " from " << k0;
      EXPECT_LT((first.final_stiffness.array() / s.k_material - 1).abs().maxCoeff(), 0.05)
          << "y" << n << " from " << k0;
      EXPECT_NEAR(second.damping, critical_damping(s.model.mass, k.maxCoeff()), 1e-12);  // (4.4)
    }
  }
}

TEST(StiffnessEstimation, ARecordThatDeformsNothingSaysSoInsteadOfReturningTheStart) {
  // The tools held still: E is flat in K, K keeps its start, and the estimate says it was
  // not identified (msm_estimate then refuses, naming the axes) where a real record is.
  const Scene s;
  EXPECT_TRUE(estimate_stiffness(s.mesh, s.start(30), s.record).identified());
  EXPECT_GT(estimate_stiffness(s.mesh, s.start(30), s.record).curvature.minCoeff(), 0);
  std::vector<int> tools{nearest_node(s.plant, {0.125, 0.0625, 0.0625})}, fixed;
  for (int n = 0; n < s.plant.num_nodes(); ++n)
    if (s.plant.nodes(0, n) < 1e-9) fixed.push_back(n);
  const Model truth(s.plant, material(s.plant), tools, fixed);
  const DeformationRecord still = record_deformation(truth, ramp_commands(Eigen::Matrix3Xd::Zero(3, 1), 50, kDt));
  const StiffnessEstimate e = estimate_stiffness(s.mesh, s.start(30), still);
  EXPECT_FALSE(e.identified());
  EXPECT_EQ(e.curvature, Eigen::Vector3d::Zero());
  EXPECT_EQ(e.final_stiffness, Eigen::Vector3d::Constant(30));
}

TEST(StiffnessEstimation, ForceBasedFrom30And1EndsNearThePlantsStiffness) {
  const Scene s;
  StiffnessEstimationOptions o;
  o.method = "force";
  for (double k0 : {30.0, 1.0}) {
    const auto [first, second] = two_passes(s, k0, o);
    const Eigen::Vector3d k = second.final_stiffness;
    std::printf("force from %4.1f: pass 1 %.2f %.2f %.2f, pass 2 %.2f %.2f %.2f N/m (material %.2f)\n", k0,
                first.final_stiffness.x(), first.final_stiffness.y(), first.final_stiffness.z(), k.x(), k.y(), k.z(),
                s.k_material);
    EXPECT_LT((k.array() / s.k_material - 1).abs().maxCoeff(), 0.02) << "from " << k0;
  }
}

TEST(StiffnessEstimation, ForceBasedUnderGravityCountsTheWeightOnce) {
  // The force a sensor reads holds the tool node's weight; the model adds its own gravity.
  Scene s;
  s.model.gravity << 0, 0, -9.81;
  std::vector<int> tools{nearest_node(s.mesh, {0.125, 0.0625, 0.0625})}, fixed;
  for (int n = 0; n < s.mesh.num_nodes(); ++n)
    if (s.mesh.nodes(0, n) < 1e-9) fixed.push_back(n);
  const Model truth(s.mesh, s.model, tools, fixed);
  Eigen::Matrix3Xd d(3, 1);
  d << 0.012, 0.008, -0.015;
  s.record = record_deformation(truth, ramp_commands(d, 320, kDt));
  StiffnessEstimationOptions o;
  o.method = "force";
  const Eigen::Vector3d k = two_passes(s, 30.0, o).second.final_stiffness;
  EXPECT_LT((k.array() / s.k_material - 1).abs().maxCoeff(), 0.02) << k.transpose();
}

TEST(StiffnessEstimation, BadInputIsRefusedByName) {
  const Scene s;
  const DeformationRecord& r = s.record;
  StiffnessEstimationOptions o;
  o.method = "magic";
  expect_throw_with<std::invalid_argument>([&] { estimate_stiffness(s.mesh, s.start(3), r, o); }, {"method"});
  o = {};
  o.learning_rate = 2;
  expect_throw_with<std::invalid_argument>([&] { estimate_stiffness(s.mesh, s.start(3), r, o); }, {"learning_rate"});
  o = {};
  o.method = "force";
  DeformationRecord no_forces = r;
  no_forces.tool_forces.clear();
  expect_throw_with<std::invalid_argument>([&] { estimate_stiffness(s.mesh, s.start(3), no_forces, o); },
                                           {"one tool force per step"});
  DeformationRecord short_record = r;
  short_record.positions[7].conservativeResize(3, 10);
  expect_throw_with<std::invalid_argument>([&] { estimate_stiffness(s.mesh, s.start(3), short_record, {}); },
                                           {"record 7 has 10 points"});
  DeformationRecord nan = r;
  nan.positions[3](1, 4) = std::nan("");
  expect_throw_with<std::invalid_argument>([&] { estimate_stiffness(s.mesh, s.start(3), nan, {}); },
                                           {"record 3", "non-finite"});
}

}  // namespace
}  // namespace msm
