// The FEM plant against closed forms: a cantilever under its weight, a column compressed by
// its weight, energy kept without damping, Coulomb friction, rigid motions free of stress;
// and its refusals: bad materials, unstable steps, inverted elements (or their recovery).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>

#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/sim/fem_plant.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

constexpr double kG = 9.81;

std::vector<int> nodes_where(const Mesh& m, const std::function<bool(const Eigen::Vector3d&)>& in) {
  std::vector<int> out;
  for (int n = 0; n < m.num_nodes(); ++n)
    if (in(m.nodes.col(n))) out.push_back(n);
  return out;
}

FemParams params_for(const Mesh& mesh, FemMaterial material, double fraction = 1.0) {
  FemParams p;
  p.material = material;
  p.dt = fraction * fem_max_stable_time_step(mesh, material);
  return p;
}

/// Mean displacement along z of `nodes`.
double mean_dz(const FemPlant& plant, const std::vector<int>& nodes) {
  double s = 0;
  for (int n : nodes) s += plant.nodes()(2, n) - plant.mesh().nodes(2, n);
  return s / nodes.size();
}

void run_for(FemPlant& plant, double seconds) {
  const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, plant.num_tools());
  const int steps = static_cast<int>(std::lround(seconds / plant.params().dt));
  for (int k = 0; k < steps; ++k) plant.step(still, plant.params().dt);
}

/// Tip deflection of a cantilever L x b x b (clamped at x = 0) settled under its weight,
/// meshed with `across` + 1 nodes across and 5 per cm along.
double cantilever_tip(double L, double b, int across) {
  const Mesh mesh = make_block_grid({L, b, b}, 21, across + 1, across + 1);
  FemMaterial mat;
  mat.young = 1e6;
  mat.poisson = 0.0;
  mat.density = 1000;
  mat.rayleigh_alpha = 150;  // about critical for the first bending mode (64 rad/s)
  FemParams p = params_for(mesh, mat);
  p.gravity = {0, 0, -kG};
  const auto root = nodes_where(mesh, [](const Eigen::Vector3d& x) { return x.x() < 1e-9; });
  const auto tip = nodes_where(mesh, [L](const Eigen::Vector3d& x) { return x.x() > L - 1e-9; });
  FemPlant plant(mesh, p, {}, {tip[0]}, {}, root);
  run_for(plant, 0.4);
  EXPECT_LT(plant.kinetic_energy(), 1e-9);  // settled
  return -mean_dz(plant, tip);
}

TEST(Fem, CantileverTipDeflectionUnderItsWeightConvergesToTimoshenko) {
  const double L = 0.1, b = 0.02, rho = 1000, E = 1e6;
  const double q = rho * kG * b * b, I = b * b * b * b / 12, G = E / 2;
  const double bending = q * L * L * L * L / (8 * E * I), shear = q * L * L / (2 * (5.0 / 6.0) * G * b * b);
  const double expected = bending + shear;  // 3.80 mm
  // Linear tetrahedra are stiff in bending (shear locking): 2 elements across are far off,
  // 4 within 20 % and closer.
  const double coarse = cantilever_tip(L, b, 2), fine = cantilever_tip(L, b, 4);
  EXPECT_LT(coarse, fine);
  EXPECT_LT(fine, 1.02 * expected);
  EXPECT_NEAR(fine, expected, 0.2 * expected) << "tip " << fine << " m, Timoshenko " << expected << " m";
}

TEST(Fem, ColumnOnAFrictionlessTableShortensByItsWeight) {
  const double H = 0.05;
  const Mesh mesh = make_block_grid({0.04, 0.04, H}, 5, 5, 11);
  FemMaterial mat;
  mat.young = 1e5;
  mat.poisson = 0.3;
  mat.density = 1000;
  mat.rayleigh_alpha = 600;
  FemParams p = params_for(mesh, mat);
  p.gravity = {0, 0, -kG};
  p.table = TablePlane{0.0, 0.0};
  const auto top = nodes_where(mesh, [H](const Eigen::Vector3d& x) { return x.z() > H - 1e-9; });
  FemPlant plant(mesh, p, {}, {top[0]});
  EXPECT_NEAR(plant.masses().sum(), mat.density * 0.04 * 0.04 * H, 1e-12);
  run_for(plant, 0.15);
  // Uniaxial stress rho g (H - z): the top moves by rho g H^2 / (2 E), whatever nu.
  const double expected = mat.density * kG * H * H / (2 * mat.young);
  EXPECT_NEAR(-mean_dz(plant, top), expected, 0.05 * expected);
  EXPECT_GE(plant.nodes().row(2).minCoeff(), -1e-12);  // nothing under the table
}

TEST(Fem, EnergyIsKeptWithoutDamping) {
  const Mesh mesh = make_block_grid({0.05, 0.04, 0.03}, 6, 5, 4);
  FemMaterial mat;
  mat.rayleigh_alpha = 0;
  FemPlant plant(mesh, params_for(mesh, mat, 0.1), {}, {0});  // symplectic: energy error ~ (w dt)^2
  Eigen::Matrix3Xd x = mesh.nodes;
  x.row(0) *= 1.05;  // stretched 5 % along x, then released
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  const double e0 = plant.elastic_energy();
  ASSERT_GT(e0, 0);
  double lowest = e0, highest = e0;
  for (int k = 0; k < 20; ++k) {
    run_for(plant, 0.01);
    const double e = plant.kinetic_energy() + plant.elastic_energy();
    lowest = std::min(lowest, e);
    highest = std::max(highest, e);
  }
  EXPECT_LT(plant.elastic_energy(), 0.9 * e0);  // it moved
  EXPECT_NEAR(lowest, e0, 0.01 * e0);
  EXPECT_NEAR(highest, e0, 0.01 * e0);
}

TEST(Fem, DampingDissipates) {
  const Mesh mesh = make_block_grid({0.05, 0.04, 0.03}, 6, 5, 4);
  FemMaterial mat;
  mat.rayleigh_alpha = 0;
  mat.rayleigh_beta = 2e-3;
  FemPlant plant(mesh, params_for(mesh, mat), {}, {0});
  Eigen::Matrix3Xd x = mesh.nodes;
  x.row(0) *= 1.05;
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  const double e0 = plant.elastic_energy();
  run_for(plant, 0.2);
  EXPECT_LT(plant.kinetic_energy() + plant.elastic_energy(), 0.05 * e0);
}

// The force pass (elements eight at a time) is minus the gradient of elastic_energy() (one
// element at a time): the corotated stress R (2 mu eps + lambda tr(eps) I) is that energy's
// derivative. A rotated, stretched and shaken block, so that the elements of a chunk take
// different numbers of polar iterations; the forces read from one step from rest, m v / dt.
/// The plant's elastic forces at x (undamped, read from one step's velocity change) are minus
/// the finite-difference gradient of elastic_energy().
void expect_forces_are_minus_the_energy_gradient(FemPlant& plant, const Eigen::Matrix3Xd& x) {
  const int N = plant.mesh().num_nodes();
  const Eigen::Map<const Eigen::VectorXd> flat(x.data(), 3 * N);
  const auto energy = [&](const Eigen::VectorXd& v) {
    plant.set_state(Eigen::Map<const Eigen::Matrix3Xd>(v.data(), 3, N), Eigen::Matrix3Xd::Zero(3, N));
    return Eigen::VectorXd::Constant(1, plant.elastic_energy());
  };
  const Eigen::MatrixXd gradient = test::finite_difference_jacobian(energy, flat, 1e-7);
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, N));
  const double dt = plant.params().dt;
  plant.step(Eigen::Matrix3Xd::Zero(3, 0), dt);
  Eigen::Matrix3Xd force = plant.velocities();
  for (int n = 0; n < N; ++n) force.col(n) *= plant.masses()[n] / dt;
  const Eigen::Map<const Eigen::RowVectorXd> f(force.data(), 3 * N);
  ASSERT_GT(f.norm(), 1e-3);  // N: it is loaded
  EXPECT_LT((f + gradient).norm(), 1e-6 * f.norm());
}

TEST(Fem, ElasticForcesAreMinusTheGradientOfTheElasticEnergy) {
  const Mesh mesh = make_block_grid({0.05, 0.04, 0.03}, 4, 3, 3);
  FemMaterial mat;
  mat.rayleigh_alpha = 0;
  FemPlant plant(mesh, params_for(mesh, mat), {}, {0});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 1).normalized()).toRotationMatrix();
  Eigen::Matrix3Xd x = mesh.nodes;
  x.row(0) *= 1.06;
  x.row(2) *= 0.97;
  x = R * x + 1e-3 * Eigen::Matrix3Xd::Random(3, mesh.num_nodes());
  expect_forces_are_minus_the_energy_gradient(plant, x);
}

TEST(Fem, RigidMotionsCarryNoStress) {
  const Mesh mesh = make_block_grid({0.05, 0.04, 0.03}, 4, 4, 3);
  FemMaterial mat;
  mat.rayleigh_alpha = 0;
  FemPlant plant(mesh, params_for(mesh, mat), {}, {0});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3Xd x = (R * mesh.nodes).colwise() + Eigen::Vector3d(0.1, -0.2, 0.3);
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  EXPECT_LT(plant.elastic_energy(), 1e-18);
  run_for(plant, 0.01);
  EXPECT_LT((plant.nodes() - x).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Fem, CoulombFrictionStopsASlidingBlockAfterVSquaredOverTwoMuG) {
  const Mesh mesh = make_block_grid({0.04, 0.04, 0.02}, 5, 5, 3);
  FemMaterial mat;
  mat.rayleigh_alpha = 0;
  FemParams p = params_for(mesh, mat);
  p.gravity = {0, 0, -kG};
  p.table = TablePlane{0.0, 0.5};
  FemPlant plant(mesh, p, {}, {0});
  const double v0 = 0.1;
  Eigen::Matrix3Xd v = Eigen::Matrix3Xd::Zero(3, mesh.num_nodes());
  v.row(0).setConstant(v0);
  plant.set_state(mesh.nodes, v);
  run_for(plant, 0.1);  // stops after v0 / (mu g) = 20 ms
  const double slid = (plant.nodes().row(0) - mesh.nodes.row(0)).mean();
  const double expected = v0 * v0 / (2 * 0.5 * kG);  // 1.02 mm
  EXPECT_NEAR(slid, expected, 0.15 * expected);
}

TEST(Fem, ToolsMoveTheirPatchRigidly) {
  const Mesh mesh = make_block_grid({0.05, 0.05, 0.02}, 6, 6, 3);
  FemMaterial mat;
  FemParams p = params_for(mesh, mat);
  const std::vector<int> patch = grasped_nodes(mesh, {0.05, 0.05, 0.02}, 0.011);
  ASSERT_GE(patch.size(), 2u);
  const int far = nearest_node(mesh, {0.03, 0.05, 0.02});  // 2 cm from the tool
  const auto bottom = nodes_where(mesh, [](const Eigen::Vector3d& x) { return x.z() < 1e-9; });
  FemPlant plant(mesh, p, {patch}, {far}, {}, bottom);
  const Eigen::Matrix3Xd u = Eigen::Vector3d(0.01, 0, 0.02);
  const double T = 200 * p.dt;
  plant.step(u, T);
  for (int n : patch) EXPECT_LT((plant.nodes().col(n) - mesh.nodes.col(n) - u * T).norm(), 1e-12);
  EXPECT_GT((plant.nodes().col(far) - mesh.nodes.col(far)).norm(), 0.0);
  // The plant's own A by finite differences: a tool moving up lifts its neighbour, less.
  const Eigen::MatrixXd A = plant.true_jacobian(T);
  ASSERT_EQ(A.rows(), 3);
  ASSERT_EQ(A.cols(), 3);
  EXPECT_GT(A(2, 2), 0.0);
  EXPECT_LT(A(2, 2), T);
}

TEST(Fem, RefusesBadMaterialsNamingTheKey) {
  const Mesh mesh = make_block_grid({0.05, 0.05, 0.02}, 3, 3, 2);
  FemMaterial m;
  m.young = 0;
  expect_throw_with<std::invalid_argument>([&] { fem_max_stable_time_step(mesh, m); }, {"FemMaterial", "young", "> 0"});
  m = FemMaterial{};
  m.poisson = 0.5;
  expect_throw_with<std::invalid_argument>([&] { fem_max_stable_time_step(mesh, m); },
                                           {"FemMaterial", "poisson", "<= 0.4999"});
  m = FemMaterial{};
  m.density = -1;
  expect_throw_with<std::invalid_argument>([&] { fem_max_stable_time_step(mesh, m); }, {"FemMaterial", "density"});
  m = FemMaterial{};
  m.rayleigh_alpha = -1;
  expect_throw_with<std::invalid_argument>([&] { fem_max_stable_time_step(mesh, m); },
                                           {"FemMaterial", "rayleigh_alpha"});
  expect_throw_with<std::invalid_argument>([&] { fem_max_stable_time_step(make_disc(0.05, 40), FemMaterial{}); },
                                           {"volumetric", "2D"});
}

TEST(Fem, RefusesAnUnstableStepNamingTheLargestStableOne) {
  const Mesh mesh = make_block_grid({0.05, 0.05, 0.02}, 4, 4, 3);
  const FemMaterial mat;
  const double dt_max = fem_max_stable_time_step(mesh, mat);
  FemParams p = params_for(mesh, mat, 1.5);
  expect_throw_with<std::invalid_argument>([&] { FemPlant(mesh, p, {}, {0}); },
                                           {"plant.dt", "unstable", "largest stable dt"});
  EXPECT_EQ(fem_stable_substeps(mesh, mat, 10 * dt_max), 10);
  // At the largest stable step an excited, undamped block stays bounded for 10^4 steps (an
  // unstable mode would grow geometrically).
  FemMaterial undamped = mat;
  undamped.rayleigh_alpha = 0;
  FemPlant plant(mesh, params_for(mesh, undamped), {}, {0});
  Eigen::Matrix3Xd x = mesh.nodes;
  x.row(2) *= 1.02;  // a linear bound: small strains
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  const double e0 = plant.elastic_energy();
  run_for(plant, 1e4 * plant.params().dt);
  // (the energy read with the half-step velocities of symplectic Euler swings up to 2x near
  // the limit; an unstable mode would grow geometrically)
  EXPECT_LT(plant.kinetic_energy() + plant.elastic_energy(), 2.5 * e0);
}

TEST(Fem, AnInvertedElementIsAPlantFaultAndTheStateStays) {
  const Mesh mesh = make_block_grid({0.05, 0.05, 0.02}, 3, 3, 2);
  FemPlant plant(mesh, params_for(mesh, FemMaterial{}), {}, {0});
  Eigen::Matrix3Xd x = mesh.nodes;
  const int n = mesh.tetrahedra(3, 0);
  x.col(n) = 2 * x.col(mesh.tetrahedra(0, 0)) - x.col(n);  // through the opposite face: inverted
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  const Eigen::Matrix3Xd before = plant.nodes();
  expect_throw_with<PlantFault>([&] { plant.step(Eigen::Matrix3Xd(3, 0), plant.params().dt); }, {"inverted", "det F"});
  EXPECT_EQ(plant.nodes(), before);
}

/// The signed volume ratio det F of element e.
double det_f(const FemPlant& plant, int e) {
  const Eigen::Vector4i t = plant.mesh().tetrahedra.col(e);
  Eigen::Matrix3d ds, dm;
  for (int c = 0; c < 3; ++c) {
    ds.col(c) = plant.nodes().col(t[c + 1]) - plant.nodes().col(t[0]);
    dm.col(c) = plant.mesh().nodes.col(t[c + 1]) - plant.mesh().nodes.col(t[0]);
  }
  return ds.determinant() / dm.determinant();
}

/// The mesh's nodes with node 3 of element 0 pushed through the plane of its opposite face,
/// 0.3 of its height past it (det F = -0.3), and a 0.1 mm jitter (distinct singular values).
Eigen::Matrix3Xd with_element_0_inverted(const Mesh& mesh) {
  Eigen::Matrix3Xd x = mesh.nodes;
  const Eigen::Vector4i t = mesh.tetrahedra.col(0);
  const Eigen::Vector3d normal = (x.col(t[1]) - x.col(t[0])).cross(x.col(t[2]) - x.col(t[0])).normalized();
  x.col(t[3]) -= 1.3 * normal.dot(x.col(t[3]) - x.col(t[0])) * normal;
  return x + 1e-4 * Eigen::Matrix3Xd::Random(3, mesh.num_nodes());
}

TEST(Fem, RecoveredInversionsArePushedBackByForcesThatAreTheEnergysGradientAndCounted) {
  const Mesh mesh = make_block_grid({0.05, 0.05, 0.02}, 3, 3, 2);
  FemMaterial mat;
  mat.rayleigh_alpha = 0;
  FemParams p = params_for(mesh, mat);
  p.inversion = FemInversion::kRecover;
  FemPlant plant(mesh, p, {}, {0});
  const Eigen::Matrix3Xd x = with_element_0_inverted(mesh);
  plant.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  ASSERT_LT(det_f(plant, 0), 0);
  expect_forces_are_minus_the_energy_gradient(plant, x);  // the inverted elements' too
  EXPECT_GE(plant.metrics().inversions, 1);
  // Damped, the object comes back out of the inversion and stops counting.
  FemMaterial damping = mat;
  damping.rayleigh_alpha = 50;
  FemParams damped = params_for(mesh, damping);
  damped.inversion = FemInversion::kRecover;
  FemPlant back(mesh, damped, {}, {0});
  back.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  run_for(back, 0.2);
  EXPECT_GT(det_f(back, 0), 0.5);
  const long counted = back.metrics().inversions;
  EXPECT_GE(counted, 1);
  run_for(back, 0.05);
  EXPECT_EQ(back.metrics().inversions, counted);
}

TEST(Fem, RecoveredInversionsAreTheSameOnOneOrTwoThreads) {
  const Mesh mesh = make_block_grid({0.1, 0.09, 0.04}, 11, 10, 5);
  ASSERT_GE(mesh.tetrahedra.cols(), 2000);  // the force pass's threads start there
  FemParams one = params_for(mesh, FemMaterial{});
  one.inversion = FemInversion::kRecover;
  FemParams two = one;
  two.threads = 2;
  FemPlant a(mesh, one, {}, {0}), b(mesh, two, {}, {0});
  const Eigen::Matrix3Xd x = with_element_0_inverted(mesh);
  a.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  b.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  run_for(a, 0.02);
  run_for(b, 0.02);
  EXPECT_GT(a.metrics().inversions, 0);
  EXPECT_EQ(a.metrics().inversions, b.metrics().inversions);
  EXPECT_EQ(a.nodes(), b.nodes());  // to the last bit
}

TEST(Fem, AnObjectThatInvertsWhileSettlingIsRefusedInEitherMode) {
  const Mesh mesh = make_block_grid({0.05, 0.05, 0.02}, 3, 3, 2);
  FemMaterial mush;
  mush.young = 1.0;  // 1 Pa: it collapses under its own weight
  for (const FemInversion mode : {FemInversion::kFault, FemInversion::kRecover}) {
    FemParams p = params_for(mesh, mush);
    p.gravity = {0, 0, -kG};
    p.table = TablePlane{0.0, 0.5};
    p.settle = 0.5;
    p.inversion = mode;
    expect_throw_with<std::invalid_argument>([&] { FemPlant plant(mesh, p, {}, {0}); },
                                             {"does not settle", "inverted"});
  }
}

TEST(Fem, RecoveringChangesNothingWhereNoElementInverts) {
  const Mesh mesh = make_block_grid({0.05, 0.04, 0.03}, 4, 3, 3);
  FemParams fault = params_for(mesh, FemMaterial{}), recover = fault;
  recover.inversion = FemInversion::kRecover;
  FemPlant a(mesh, fault, {}, {0}), b(mesh, recover, {}, {0});
  Eigen::Matrix3Xd x = mesh.nodes;
  x.row(2) *= 0.9;
  a.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  b.set_state(x, Eigen::Matrix3Xd::Zero(3, mesh.num_nodes()));
  run_for(a, 0.05);
  run_for(b, 0.05);
  EXPECT_EQ(a.nodes(), b.nodes());  // to the last bit
  EXPECT_EQ(b.metrics().inversions, 0);
}

}  // namespace
}  // namespace msm
