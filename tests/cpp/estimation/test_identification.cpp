// Identification of the model's dynamics: recovers known parameters from a response the
// model itself produced (with noise), and the material rule's coarse values.
#include <random>

#include "common/helpers.hpp"
#include "msm/estimation/identification.hpp"

namespace msm {
namespace {

struct Scene {
  Mesh mesh = test::small_block(150);
  std::vector<int> tools, features, fixed;
  Scene() {
    tools = {nearest_node(mesh, {0.03, 0.03, 0.0625}), nearest_node(mesh, {0.095, 0.095, 0.0625})};
    features = {nearest_node(mesh, {0.06, 0.06, 0.0625}), nearest_node(mesh, {0.03, 0.09, 0.0625}),
                nearest_node(mesh, {0.1, 0.03, 0.0625})};
    for (int n = 0; n < mesh.num_nodes(); ++n)
      if (mesh.nodes(2, n) < 1e-9) fixed.push_back(n);
  }
};

/// The feature trajectory of a model with `p` under `u` (the first before any command),
/// with uniform noise of `noise` m.
std::vector<Eigen::Matrix3Xd> response(const Scene& s, const ModelParams& p, const std::vector<Eigen::Matrix3Xd>& u,
                                       int steps, double noise) {
  const Model model(s.mesh, p, s.tools, s.fixed);
  Data d(model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> n(-noise, noise);
  std::vector<Eigen::Matrix3Xd> out;
  const auto record = [&] {
    Eigen::Matrix3Xd f(3, s.features.size());
    for (size_t q = 0; q < s.features.size(); ++q)
      for (int a = 0; a < 3; ++a) f(a, q) = d.x(a, s.features[q]) + n(rng);
    out.push_back(f);
  };
  record();
  for (const auto& c : u) {
    advance(model, d, c, steps);
    record();
  }
  return out;
}

TEST(Identification, ExcitationReturnsEveryToolToItsStart) {
  const auto u = excitation_commands(3, 0.02, 40, 10, 0.03);
  ASSERT_EQ(u.size(), 50u);
  Eigen::Matrix3Xd q = Eigen::Matrix3Xd::Zero(3, 3);
  double peak = 0;
  for (const auto& c : u) {
    q += c * 0.03;
    peak = std::max(peak, q.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(q.cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_GT(peak, 3e-3);  // it moved: 0.02 m/s x 1.2 s / pi
  for (int k = 40; k < 50; ++k) EXPECT_EQ(u[k].norm(), 0.0);
}

TEST(Identification, FitsAFasterObjectsResponseDownToTheNoise) {
  // The truth responds faster than the thesis's model (less absolute damping, some spring
  // damping, stiffer): what the FEM object showed. Under displacement-driven motion the
  // static shape does not depend on the scale of k; the response time does (about D / k
  // per spring^2), so that is what the excitation identifies.
  const Scene s;
  ModelParams truth;
  truth.stiffness *= 2.0;
  truth.damping = 0.03;
  truth.spring_damping = 0.002;
  const int steps = 20;
  const auto u = excitation_commands(2, 0.03, 30, 20, steps * truth.dt);
  const auto measured = response(s, truth, u, steps, 0.1e-3);
  const ModelParams start;  // k = 13, D = 0.13, c = 0
  const IdentificationResult r =
      identify_dynamics(s.mesh, start, s.tools, s.fixed, s.features, steps * truth.dt, steps, u, measured, {});
  // Found: k 25.3, D 0.028, c 0.0006 (the spring damping, small here, trades with D).
  EXPECT_NEAR(r.params.stiffness.x(), truth.stiffness.x(), 0.1 * truth.stiffness.x());
  EXPECT_NEAR(r.params.damping, truth.damping, 0.25 * truth.damping);
  // The displacement error of two noisy measurements is ~sqrt(2) x 0.1 mm per point: the
  // fitted model is there (0.44 -> 0.16 mm), the one-period error down too.
  EXPECT_LT(r.trajectory_after, 0.5 * r.trajectory_before);
  EXPECT_LT(r.trajectory_after, 0.2e-3);
  EXPECT_LT(r.one_period_after, r.one_period_before);
}

TEST(Identification, MaterialRuleGivesTheThesisOrderOfMagnitude) {
  // The thesis's block meshed at 1542 nodes, a 5 kPa foam of 200 kg/m^3.
  const Mesh mesh = make_block({0.125, 0.125, 0.0625}, 1542);
  const ModelParams p = params_from_material(mesh, 5e3, 200);
  EXPECT_NEAR(p.mass * mesh.num_nodes(), 200 * 0.125 * 0.125 * 0.0625, 1e-9);
  EXPECT_GT(p.stiffness.x(), 1.0);  // N/m: the thesis's 13 N/m is the same order
  EXPECT_LT(p.stiffness.x(), 30.0);
  EXPECT_DOUBLE_EQ(p.damping, critical_damping(p.mass, p.stiffness.x()));
  test::expect_throw_with<std::invalid_argument>([&] { params_from_material(mesh, 0, 200); }, {"E must be > 0"});
  test::expect_throw_with<std::invalid_argument>([&] { params_from_material(make_disc(0.1, 50), 5e3, 200); },
                                                 {"volumetric"});
}

TEST(Identification, BadSizesNameTheProblem) {
  const Scene s;
  const auto u = excitation_commands(2, 0.02, 4, 0, 0.03);
  std::vector<Eigen::Matrix3Xd> measured(3, Eigen::Matrix3Xd::Zero(3, 3));
  test::expect_throw_with<std::invalid_argument>(
      [&] { identify_dynamics(s.mesh, ModelParams{}, s.tools, s.fixed, s.features, 0.03, 20, u, measured, {}); },
      {"3 measurements for 4 commands"});
}

/// The online identifier fed as the loop feeds it, the twin's state on the object's (as the
/// twin set on the markers keeps it): each period the object's state, the command, the
/// noisy measured points before and after.
struct OnlineRun {
  std::shared_ptr<OnlineIdentifier> id;
  int models = 0;  ///< new models returned
};

OnlineRun run_online(const Scene& s, const ModelParams& truth, const ModelParams& start, int periods, double noise,
                     OnlineIdentifyOptions o = {}) {
  const Model object(s.mesh, truth, s.tools, s.fixed);
  Data d(object);
  OnlineRun run;
  run.id = std::make_shared<OnlineIdentifier>(std::make_shared<const Model>(s.mesh, start, s.tools, s.fixed),
                                              s.features, 20, o);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> n(-noise, noise);
  const auto measure = [&] {
    Eigen::Matrix3Xd f(3, s.features.size());
    for (size_t q = 0; q < s.features.size(); ++q)
      for (int a = 0; a < 3; ++a) f(a, q) = d.x(a, s.features[q]) + n(rng);
    return f;
  };
  const auto u = excitation_commands(2, 0.03, 40, 0, 0.03);
  Eigen::Matrix3Xd m = measure();
  for (int k = 0; k < periods; ++k) {
    const Eigen::Matrix3Xd& c = u[k % u.size()];
    run.id->begin_period(d, c, m);
    advance(object, d, c, 20);
    m = measure();
    if (run.id->end_period(m)) ++run.models;
  }
  return run;
}

TEST(OnlineIdentification, ConvergesToTheObjectsParametersFromThePeriodsMotion) {
  const Scene s;
  ModelParams truth;
  truth.stiffness *= 2.0;
  truth.damping = 0.05;
  const ModelParams start;  // k = 13, D = 0.13
  OnlineIdentifyOptions o;
  o.fit.fit_spring_damping = false;
  const OnlineRun run = run_online(s, truth, start, 240, 0.02e-3, o);
  const OnlineIdentifier& id = *run.id;
  EXPECT_EQ(id.observations(), 240);
  EXPECT_EQ(run.models, id.updates());
  EXPECT_GT(id.updates(), 3);
  EXPECT_NEAR(id.model().params().stiffness.x(), truth.stiffness.x(), 0.1 * truth.stiffness.x());
  EXPECT_NEAR(id.model().params().damping, truth.damping, 0.15 * truth.damping);
  EXPECT_DOUBLE_EQ(id.model().params().dt, start.dt);
  // The one-period prediction over the last periods: the start model's against the fitted
  // one's, which is at the noise of a measured motion (sqrt(6) x 0.012 mm per point).
  EXPECT_LT(id.window_error(), 0.5 * id.window_error_start());
  EXPECT_LT(id.window_error(), 0.04e-3);
}

TEST(OnlineIdentification, StaysWhereTheModelIsRightAndRefusesBadOptions) {
  const Scene s;
  const ModelParams truth;
  OnlineIdentifyOptions o;
  o.fit.fit_spring_damping = false;
  const OnlineRun run = run_online(s, truth, truth, 120, 0.1e-3, o);
  EXPECT_LT(run.id->log_factors().cwiseAbs().maxCoeff(), 0.05);  // noise only: within 5 % of the truth
  auto model = std::make_shared<const Model>(s.mesh, truth, s.tools, s.fixed);
  OnlineIdentifyOptions bad;
  bad.forgetting = 0;
  test::expect_throw_with<std::invalid_argument>([&] { OnlineIdentifier(model, s.features, 20, bad); },
                                                 {"OnlineIdentifyOptions", "forgetting"});
  bad = {};
  bad.fit = {false, false, false};
  test::expect_throw_with<std::invalid_argument>([&] { OnlineIdentifier(model, s.features, 20, bad); },
                                                 {"no parameter to fit"});
  test::expect_throw_with<std::invalid_argument>([&] { OnlineIdentifier(model, {100000}, 20); }, {"node 100000"});
  // A period whose end was not measured adds nothing.
  OnlineIdentifier id(model, s.features, 20);
  Data d(*model);
  const Eigen::Matrix3Xd x0 = d.x(Eigen::all, s.features);
  id.begin_period(d, Eigen::Matrix3Xd::Zero(3, 2), x0);
  id.discard();
  EXPECT_EQ(id.end_period(x0), nullptr);
  id.begin_period(d, Eigen::Matrix3Xd::Zero(3, 2), x0);
  EXPECT_EQ(id.end_period(Eigen::Matrix3Xd::Constant(3, 3, NAN)), nullptr);
  EXPECT_EQ(id.observations(), 0);
}

}  // namespace
}  // namespace msm
