// The FEM plant in a cell: selected by plant.physics, its keys checked against the physics,
// settled under gravity with the twin, sub-stepped automatically or refused naming the
// largest stable step, and closing the loop.
#include <gtest/gtest.h>

#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/log/hdf5_log.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// The fem example on coarse meshes (fast).
CellConfig small_fem() {
  CellConfig c = load_config(MSM_SOURCE_DIR "/examples/fem_block_on_table.yaml");
  c.plant.nodes = 300;
  c.model.nodes = 300;
  c.tools.grasp_radius = 0.02;
  c.run.duration = 1.5;
  return c;
}

TEST(FemCell, PhysicsSelectsThePlantAndItsKeysRoundTrip) {
  const CellConfig c = small_fem();
  EXPECT_EQ(c.plant.physics, "fem");
  EXPECT_EQ(c.plant.material.young, 5000);
  EXPECT_EQ(c.plant.material.rayleigh_alpha, 5);
  const std::string yaml = to_yaml(c);
  EXPECT_EQ(yaml.find("stiffness_factor"), yaml.find("stiffness_factor", yaml.find("model:")));  // only the model's
  EXPECT_EQ(to_yaml(parse_config(yaml)), yaml);
  EXPECT_EQ(yaml.find("inversion"), std::string::npos);  // the default is not written (run ids of before stay)
  CellConfig recovering = c;
  recovering.plant.inversion = "recover";
  const std::string written = to_yaml(recovering);
  EXPECT_NE(written.find("inversion: recover"), std::string::npos);
  EXPECT_EQ(parse_config(written).plant.inversion, "recover");
  const Cell cell = build_cell(c);
  EXPECT_NE(dynamic_cast<const FemPlant*>(&cell.world->plant()), nullptr);
}

TEST(FemCell, KeysOfTheOtherPhysicsAreRefused) {
  const std::string base = "object: {shape: block, size: [0.1, 0.1, 0.05]}\n";
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {physics: fem, stiffness: 13}\n"); },
                                           {"plant.stiffness", "no MSM parameter with plant.physics: fem"});
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {young: 5000}\n"); },
                                           {"plant.young", "set plant.physics: fem"});
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {physics: fem, poisson: 0.5}\n"); },
                                           {"plant.poisson"});
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {physics: fem, rayleigh: [1]}\n"); },
                                           {"plant.rayleigh", "[alpha, beta]"});
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {physics: fe}\n"); },
                                           {"plant.physics", "msm | fem"});
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {inversion: recover}\n"); },
                                           {"plant.inversion", "set plant.physics: fem"});
  expect_throw_with<std::invalid_argument>([&] { parse_config(base + "plant: {physics: fem, inversion: bounce}\n"); },
                                           {"plant.inversion", "fault | recover"});
}

TEST(FemCell, AnInvertedElementEndsTheRunUnlessThePlantRecoversItAndCountsIt) {
  CellConfig c = small_fem();
  c.tools.grasp_radius = 0;  // single nodes pushed 3 cm into the foam at 25 cm/s
  c.safety.max_speed = 0.25;
  c.target.values = Eigen::Matrix3Xd::Zero(3, 3);
  c.target.values.row(2).setConstant(-0.03);
  c.run.duration = 1.0;
  {
    Cell cell = build_cell(c);
    RunOptions o = c.run;
    const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, o, cell.world.get());
    EXPECT_EQ(s.end_reason.rfind("fault: plant: fem: element", 0), 0u) << s.end_reason;
    EXPECT_NE(s.end_reason.find("inverted"), std::string::npos) << s.end_reason;
    EXPECT_EQ(s.plant_inversions, 0);
  }
  c.plant.inversion = "recover";
  Cell cell = build_cell(c);
  RunOptions o = c.run;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, o, cell.world.get());
  EXPECT_EQ(s.end, EndReason::kTimeLimit) << s.end_reason;
  EXPECT_GT(s.plant_inversions, 0);
  EXPECT_NE(summary_json(s).find("\"plant_inversions\""), std::string::npos);
}

TEST(FemCell, AnUnstablePlantStepIsRefusedNamingTheLargestStableOne) {
  CellConfig c = small_fem();
  c.plant.material.young = 5e5;               // a stiffer foam...
  c.plant.params.dt = c.controller.clock.dt;  // ...and one plant step per controller step: too long
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"plant", "plant.dt", "largest stable dt"});
  c.plant.params.dt = 0;  // automatic: sub-stepped
  const Cell cell = build_cell(c);
  EXPECT_GT(cell.clock.plant_substeps(), 1);
  EXPECT_LE(cell.clock.plant_dt(), fem_max_stable_time_step(cell.plant_mesh, c.plant.material));
}

TEST(FemCell, PlantAndTwinStartSettledOnTheTable) {
  const CellConfig c = small_fem();
  Cell cell = build_cell(c);
  // The plant sagged under its weight and rests on the table; reset comes back there.
  const Eigen::Matrix3Xd settled = cell.world->plant().nodes();
  EXPECT_GE(settled.row(2).minCoeff(), -1e-9);
  EXPECT_LT((settled - cell.plant_mesh.nodes).row(2).minCoeff(), -1e-4);
  cell.world->advance();
  cell.world->reset();
  EXPECT_EQ(cell.world->plant().nodes(), settled);
  // The twin too (its own sag), at rest.
  const Data& d = cell.stages.twin->data();
  EXPECT_LT((d.x - cell.model_mesh.nodes).row(2).minCoeff(), -1e-4);
  EXPECT_LT((d.x - d.x_prev).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(FemCell, TheLoopClosesOnTheFemPlant) {
  CellConfig c = small_fem();
  c.run.duration = 2.0;
  Cell cell = build_cell(c);
  RunOptions o = c.run;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, o, cell.world.get());
  EXPECT_EQ(s.end_reason.rfind("fault", 0), std::string::npos) << s.end_reason;
  EXPECT_TRUE(std::isfinite(s.final_error_m));
  EXPECT_LT(s.final_error_m, 0.8 * s.initial_error_m);  // it moves the object toward the target
}

}  // namespace
}  // namespace msm

namespace msm {
namespace {

TEST(FemCell, IdentificationBeforeServoingFitsTheTwinToTheObject) {
  CellConfig c = small_fem();
  c.identify.enabled = true;
  c.identify.periods = 30;
  c.identify.settle_periods = 10;
  c.identify.options.max_iterations = 6;
  c.sensor.noise = NoiseType::kNone;
  const Cell cell = build_cell(c);
  ASSERT_TRUE(cell.identification.has_value());
  const IdentificationResult& r = *cell.identification;
  // (On this 300-node cell the model's structure limits the fit: 0.61 -> 0.55 mm; on the
  // example's 1542 nodes 4.8 -> 0.95 mm, docs/comparison.md. The fit's quality is tested
  // against a known truth in tests/cpp/model/test_identification.cpp.)
  EXPECT_LT(r.trajectory_after, 0.95 * r.trajectory_before);
  // The cell's twin is built with the fit, and starts again from the settled rest.
  EXPECT_EQ(cell.stages.twin->model().params().damping, r.params.damping);
  EXPECT_EQ(cell.stages.twin->model().params().spring_damping, r.params.spring_damping);
  EXPECT_LT((cell.world->tool_points() - c.tools.points).norm(), 1e-12);
  CellConfig fast = c;
  fast.identify.speed = 1.0;
  expect_throw_with<std::invalid_argument>([&] { build_cell(fast); }, {"identify.speed", "tools.max_speed"});
}

TEST(FemCell, OnlineIdentificationRefinesTheTwinDuringServoing) {
  CellConfig c = small_fem();
  c.run.duration = 2.0;
  c.identify.online = true;
  Cell cell = build_cell(c);
  ASSERT_NE(cell.stages.identifier, nullptr);
  const ModelParams start = cell.stages.twin->model().params();
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get());
  EXPECT_EQ(s.end_reason.rfind("fault", 0), std::string::npos) << s.end_reason;
  EXPECT_TRUE(s.online_identified);
  EXPECT_GT(s.online_updates, 0);
  // The twin took the identifier's model (the controller followed it, or the run would
  // have ended with an error), other parameters on the same mesh and time step.
  EXPECT_EQ(&cell.stages.twin->model(), &cell.stages.identifier->model());
  EXPECT_NE(cell.stages.twin->model().params().damping, start.damping);
  EXPECT_EQ(cell.stages.twin->model().dt(), start.dt);
  EXPECT_EQ(s.online_damping, cell.stages.twin->model().params().damping);
  // Its one-period prediction over the last periods beats the start model's on them.
  EXPECT_LT(s.online_window_error_m, s.online_window_error_start_m);
  const std::string json = summary_json(s);
  EXPECT_NE(json.find("\"online_updates\""), std::string::npos);
}

}  // namespace
}  // namespace msm
