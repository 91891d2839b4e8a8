// Tracking on point clouds (thesis 4.1.3) with small fakes of its neighbours: depth frames
// rendered from a displaced copy of the twin's own mesh (the object), a twin of a 300-node
// block. The constraint forces point from the twin to the cloud; repeated, they bring the
// twin onto the object; every kind of bad frame gives its status and leaves the twin's last
// correction in place; the cell runs closed on the simulated cameras alone.
#define MSM_TEST_CELL
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/pcl/cloud_tracking.hpp"
#include "msm/pcl/frames.hpp"
#include "msm/sim/depth_camera.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

const Eigen::Vector3d kCentre(0.0625, 0.0625, 0.03);

struct Fixture {
  Mesh mesh = test::small_block(300);
  std::shared_ptr<ModelTwin> twin;
  int tool = -1, feature = -1;
  std::vector<PinholeCamera> cameras = {camera_looking_at({0.0625, -0.3, 0.5}, kCentre),
                                        camera_looking_at({0.45, 0.0625, 0.45}, kCentre)};
  Fixture() {
    ModelParams p = ModelParams::thesis_sparse();
    const ControlClock clock(1.5e-3, 20, stable_substeps(mesh, p, 1.5e-3));
    p.dt = clock.model_dt();
    tool = nearest_node(mesh, {0.0625, 0.0625, 0.0625});
    feature = nearest_node(mesh, {0.1, 0.03, 0.0625});
    twin = std::make_shared<ModelTwin>(
        std::make_shared<const Model>(mesh, p, std::vector<int>{tool}, std::vector<int>{}), clock);
  }
  /// Frames of the object: the mesh with its nodes at `x`.
  Measurement frames_of(const Eigen::Matrix3Xd& x, double t = 0) const {
    Measurement m{t, true, {}, {}};
    for (const PinholeCamera& c : cameras)
      m.frames.push_back({c, render_depth(c, x, mesh.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3)});
    return m;
  }
  /// The twin's rest shape with every node but the tool's moved by `d`.
  Eigen::Matrix3Xd shifted(const Eigen::Vector3d& d) const {
    Eigen::Matrix3Xd x = mesh.nodes;
    for (int n = 0; n < mesh.num_nodes(); ++n)
      if (n != tool) x.col(n) += d;
    return x;
  }
};

CloudTrackingOptions options(double gain = 4, bool icp = false) {
  CloudTrackingOptions o;
  o.gain = gain;
  o.icp = icp;
  return o;
}

TEST(CloudTracking, ForcesPullTheVisibleSurfaceTowardTheCloud) {
  Fixture f;
  CloudTracking tracking({f.feature}, {}, options());
  const Eigen::Vector3d d(0, 0, 0.003);  // the object 3 mm above the twin
  ASSERT_EQ(tracking.update(f.frames_of(f.shifted(d)), *f.twin), PerceptionStatus::kOk);
  const Percept& p = tracking.percept();
  EXPECT_TRUE(p.valid);
  EXPECT_GT(p.cloud_points, 500);
  EXPECT_GT(p.correspondences, p.cloud_points);  // both ways
  // 3 mm on the top face, 0 on the sides (raised along themselves).
  EXPECT_GT(p.cloud_distance_mean, 0.001);
  EXPECT_LT(p.cloud_distance_mean, 0.0032);
  const Eigen::Matrix3Xd& fc = f.twin->constraint_forces();
  int top = 0;
  for (int n = 0; n < f.mesh.num_nodes(); ++n) {
    if (n == f.tool) {
      EXPECT_EQ(fc.col(n).norm(), 0.0);  // a tool's node is where the tool puts it
      continue;
    }
    // An edge node also meets the side faces' points, raised along their own plane (no gap):
    // the top face's inner nodes only.
    const Eigen::Vector3d at = f.mesh.nodes.col(n);
    if (at.z() < 0.0625 - 1e-9 || at.head<2>().minCoeff() < 1e-3 || at.head<2>().maxCoeff() > 0.124 ||
        fc.col(n).norm() == 0)
      continue;
    ++top;  // a corresponded inner node of the top face: pulled up by K times the gap
    EXPECT_NEAR(fc(2, n), 4 * 0.003, 4 * 0.0006) << "node " << n;
    EXPECT_LT(fc.col(n).head<2>().norm(), 4 * 0.0015) << "node " << n;
  }
  EXPECT_GT(top, 10);
  // The features read the twin's node (plus its offset), not the cloud.
  EXPECT_TRUE(p.points.isApprox(f.twin->positions({f.feature})));
}

TEST(CloudTracking, TheFeaturesReadAMaterialPointOfTheTwin) {
  // A feature point 2 mm beside its node at rest; the twin (and the object) stretched 1.5x
  // along x and sheared: the point read moves as the material around it (exact for an affine
  // motion: barycentric weights in its tetrahedron), not as its node plus the rest offset.
  Fixture f;
  const Eigen::Vector3d offset(0.002, 0.001, -0.0005);
  Eigen::Matrix3Xd offsets = offset;
  CloudTracking tracking({f.feature}, offsets, options());
  Eigen::Matrix3d A;
  A << 1.5, 0, 0, 0.2, 1, 0, 0, 0, 1;
  const Eigen::Vector3d t(-0.03, -0.01, 0);
  Eigen::Matrix3Xd x = (A * f.mesh.nodes).colwise() + t;
  f.twin->set_state(x, x);
  ASSERT_EQ(tracking.update(f.frames_of(x), *f.twin), PerceptionStatus::kOk);
  const Eigen::Vector3d rest = f.mesh.nodes.col(f.feature) + offset;
  EXPECT_LT((tracking.percept().points.col(0) - (A * rest + t)).norm(), 1e-9);
  EXPECT_GT((tracking.percept().points.col(0) - (x.col(f.feature) + offset)).norm(), 1e-3);
}

TEST(CloudTracking, TheTwinsOwnHiddenPartsAreNotCorrected) {
  // A U-shaped twin (two walls on a base, a slot between them, y in [0.05, 0.075] above
  // z = 0.025) seen by a camera in front: the front wall hides the rear wall's front face,
  // which faces the camera. The object is the twin itself, so every correction of that face
  // is a wrong pairing (a hidden node paired with a seen point of another part).
  const Mesh grid = make_block_grid({0.125, 0.2, 0.125}, 6, 9, 6);
  std::vector<int> index(size_t(grid.num_nodes()), -1);
  std::vector<Eigen::Vector4i> kept;
  int used = 0;
  for (Eigen::Index e = 0; e < grid.tetrahedra.cols(); ++e) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) c += grid.nodes.col(grid.tetrahedra(k, e)) / 4;
    if (c.y() > 0.05 && c.y() < 0.075 && c.z() > 0.025) continue;  // the slot
    Eigen::Vector4i t;
    for (int k = 0; k < 4; ++k) {
      int& i = index[size_t(grid.tetrahedra(k, e))];
      if (i < 0) i = used++;
      t[k] = i;
    }
    kept.push_back(t);
  }
  Eigen::Matrix3Xd x(3, used);
  for (int n = 0; n < grid.num_nodes(); ++n)
    if (index[size_t(n)] >= 0) x.col(index[size_t(n)]) = grid.nodes.col(n);
  Eigen::Matrix4Xi t(4, Eigen::Index(kept.size()));
  for (size_t e = 0; e < kept.size(); ++e) t.col(Eigen::Index(e)) = kept[e];
  const Mesh mesh = mesh_from_tetrahedra(x, t);
  ModelParams p = ModelParams::thesis_sparse();
  const ControlClock clock(1.5e-3, 20, stable_substeps(mesh, p, 1.5e-3));
  p.dt = clock.model_dt();
  const int tool = nearest_node(mesh, {0.0625, 0.0, 0.125});
  const PinholeCamera camera = camera_looking_at({0.0625, -0.35, 0.2}, {0.0625, 0.1, 0.06});
  const Measurement m{
      0,
      true,
      {},
      {{camera, render_depth(camera, mesh.nodes, mesh.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3)}}};
  // The rear wall's front face (y = 0.075) below the front wall's shadow line (z ~ 0.12).
  std::vector<int> hidden;
  for (int n = 0; n < mesh.num_nodes(); ++n)
    if (std::abs(mesh.nodes(1, n) - 0.075) < 1e-9 && mesh.nodes(2, n) > 0.03 && mesh.nodes(2, n) < 0.11)
      hidden.push_back(n);
  ASSERT_GT(hidden.size(), 10u);
  double culled_max = 0, hidden_max = 0;
  for (const double tolerance : {0.005, 1e3}) {  // 1e3 m: nothing hidden, every facing triangle seen
    const auto twin = std::make_shared<ModelTwin>(
        std::make_shared<const Model>(mesh, p, std::vector<int>{tool}, std::vector<int>{}), clock);
    CloudTrackingOptions o = options(4);
    o.max_correspondence = 0.05;  // far enough to pair the hidden face with the seen rear top
    o.occlusion_tolerance = tolerance;
    CloudTracking tracking({tool}, {}, o);
    ASSERT_EQ(tracking.update(m, *twin), PerceptionStatus::kOk);
    double worst = 0;
    for (int n : hidden) worst = std::max(worst, twin->constraint_forces().col(n).norm());
    (tolerance < 1 ? culled_max : hidden_max) = worst;
  }
  std::printf("largest force on the hidden face: %.4f N culled, %.4f N not\n", culled_max, hidden_max);
  EXPECT_EQ(culled_max, 0.0);
  EXPECT_GT(hidden_max, 4 * 0.01);  // a pairing 1 cm or more off
}

TEST(CloudTracking, RepeatedCorrectionsBringTheTwinOntoTheObject) {
  for (const bool icp : {false, true}) {
    Fixture f;
    CloudTrackingOptions o = options(4, icp);
    o.integral = 0.5;
    CloudTracking tracking({f.feature}, {}, o);
    // A bump: the top face raised by up to 6 mm away from the tool (held), not a rigid motion.
    Eigen::Matrix3Xd x = f.mesh.nodes;
    for (int n = 0; n < f.mesh.num_nodes(); ++n)
      x(2, n) += 0.006 * (x(2, n) / 0.0625) * std::abs(x(0, n) - 0.0625) / 0.0625;
    const Measurement m = f.frames_of(x);
    ASSERT_EQ(tracking.update(m, *f.twin), PerceptionStatus::kOk);
    const double before = tracking.percept().cloud_distance_mean;
    for (int k = 0; k < 40; ++k) {
      f.twin->advance(Eigen::Matrix3Xd::Zero(3, 1));
      ASSERT_EQ(tracking.update(m, *f.twin), PerceptionStatus::kOk) << "frame " << k;
    }
    const double after = tracking.percept().cloud_distance_mean;
    EXPECT_GT(before, 0.0008) << "icp " << icp;  // after ICP's rigid part with icp
    EXPECT_LT(after, 0.4 * before) << "icp " << icp;
    if (icp) EXPECT_LT(tracking.percept().icp_rms, 0.004);
  }
}

/// A frame that the tracking must refuse with `status`, after a good one: the twin keeps the
/// good frame's forces.
void expect_refused(Fixture& f, CloudTracking& tracking, const Measurement& bad, PerceptionStatus status) {
  ASSERT_EQ(tracking.update(f.frames_of(f.shifted({0, 0, 0.002})), *f.twin), PerceptionStatus::kOk);
  const Eigen::Matrix3Xd held = f.twin->constraint_forces();
  ASSERT_GT(held.norm(), 0);
  EXPECT_EQ(tracking.update(bad, *f.twin), status) << status_name(status);
  EXPECT_FALSE(tracking.percept().valid);
  EXPECT_TRUE(f.twin->constraint_forces() == held) << status_name(status);
}

TEST(CloudTracking, EveryBadFrameHasItsStatusAndKeepsTheLastCorrection) {
  Fixture f;
  CloudTracking tracking({f.feature}, {}, options());
  Measurement m = f.frames_of(f.mesh.nodes);
  {  // empty: no frame; a frame of zeros
    Measurement none{0, true, {}, {}};
    expect_refused(f, tracking, none, PerceptionStatus::kEmptyCloud);
    Measurement zeros = m;
    for (DepthFrame& fr : zeros.frames) fr.depth.setZero();
    expect_refused(f, tracking, zeros, PerceptionStatus::kEmptyCloud);
  }
  {  // all NaN
    Measurement nan = m;
    for (DepthFrame& fr : nan.frames) fr.depth.setConstant(std::nanf(""));
    expect_refused(f, tracking, nan, PerceptionStatus::kNonFinite);
  }
  {  // a single point; a line of points (one image row of the top face)
    Measurement one = m;
    for (DepthFrame& fr : one.frames) {
      const float z = fr.depth(240, 320);
      fr.depth.setZero();
      fr.depth(240, 320) = z;
    }
    expect_refused(f, tracking, one, PerceptionStatus::kDegenerateCloud);
    Measurement line{0, true, {}, {}};
    DepthFrame fr{camera_looking_down({0.0625, 0.0625, 0.0625}, 0.5), {}};
    fr.depth = render_depth(fr.camera, f.mesh.nodes, f.mesh.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
    const DepthImage row = fr.depth.row(240);
    fr.depth.setZero();
    fr.depth.row(240) = row;
    line.frames.push_back(fr);
    expect_refused(f, tracking, line, PerceptionStatus::kDegenerateCloud);
  }
  {  // the object out of view: the cameras see only a table 1 m away from it
    Measurement away = m;
    for (DepthFrame& fr : away.frames)
      fr.depth = render_depth(fr.camera, Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xi(3, 0), TablePlane{-1.0, 0.5},
                              Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
    expect_refused(f, tracking, away, PerceptionStatus::kObjectLost);
    // A narrow camera that sees only a surface within the crop margin beside the twin: points
    // in the box, but no part of the twin in the image.
    CloudTrackingOptions o = options();
    o.min_points = 10;
    CloudTracking beside({f.feature}, {}, o);
    PinholeCamera narrow = camera_looking_down({-0.012, 0.0625, 0.0}, 0.3);
    narrow.width = narrow.height = 40;
    narrow.u0 = narrow.v0 = 19.5;
    Measurement edge{0,
                     true,
                     {},
                     {{narrow, render_depth(narrow, Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xi(3, 0),
                                            TablePlane{0.03, 0.5}, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3)}}};
    expect_refused(f, beside, edge, PerceptionStatus::kObjectLost);
    EXPECT_GE(beside.percept().cloud_points, 10);  // refused for the twin out of view, not for too few points
  }
  {  // the cloud far from the twin (1.5 cm everywhere, within the crop margin)
    CloudTrackingOptions o = options();
    o.max_distance = 0.005;
    CloudTracking strict({f.feature}, {}, o);
    expect_refused(f, strict, f.frames_of(f.shifted({0, 0, 0.015})), PerceptionStatus::kDriftTooLarge);
    EXPECT_GT(strict.percept().cloud_distance_mean, 0.005);
  }
  {  // ICP not converged within its iterations
    CloudTrackingOptions o = options(4, true);
    o.icp_iterations = 1;
    CloudTracking hasty({f.feature}, {}, o);
    Fixture g;  // a fresh twin: the good frame first with ICP on too
    ASSERT_EQ(hasty.update(g.frames_of(g.mesh.nodes), *g.twin), PerceptionStatus::kIcpFailed);
    CloudTrackingOptions p = options(4, true);
    p.icp_iterations = 50;
    CloudTracking patient({g.feature}, {}, p);
    EXPECT_EQ(patient.update(g.frames_of(g.shifted({0.004, 0, 0})), *g.twin), PerceptionStatus::kOk);
    const Eigen::Matrix3Xd held = g.twin->constraint_forces();
    p.icp_iterations = 1;
    CloudTracking again({g.feature}, {}, p);
    EXPECT_EQ(again.update(g.frames_of(g.shifted({0.004, 0, 0})), *g.twin), PerceptionStatus::kIcpFailed);
    EXPECT_TRUE(g.twin->constraint_forces() == held);
  }
  {  // a lost measurement
    Measurement lost{0, false, {}, {}};
    expect_refused(f, tracking, lost, PerceptionStatus::kNoData);
  }
}

CellConfig cloud_cell();

TEST(CloudTracking, RefusesMarkersAndBadOptionsNamingTheKey) {
  Fixture f;
  CloudTracking tracking({f.feature}, {}, options());
  Measurement markers{0, true, Eigen::Matrix3Xd::Zero(3, 1), {}};
  expect_throw_with<std::invalid_argument>([&] { tracking.update(markers, *f.twin); }, {"sensor.type depth"});
  CloudTrackingOptions o = options();
  o.max_correspondence = 0;
  expect_throw_with<std::invalid_argument>([&] { CloudTracking t({f.feature}, {}, o); },
                                           {"CloudTrackingOptions", "max_correspondence"});
  o = options();
  o.gain = -1;
  expect_throw_with<std::invalid_argument>([&] { CloudTracking t({f.feature}, {}, o); }, {"perception.gain"});
  expect_throw_with<std::invalid_argument>([&] { CloudTracking t({}, {}, options()); }, {"feature node"});
  // perception.projection's default (1) is the markers' only; given with a cloud it is refused.
  register_pcl_stages();
  CellConfig c = cloud_cell();
  c.perception.correction.projection = 1;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"perception.projection", "markers only"});
  EXPECT_EQ(parse_config("perception: {type: cloud}\n").perception.correction.projection, 0.0);
}

/// The small cell closed on the simulated depth cameras alone.
CellConfig cloud_cell() {
  CellConfig c = test::small_cell_config();
  c.sensor.type = "depth";
  c.perception.type = "cloud";
  c.perception.correction.gain = 4;
  c.sensor.cameras = test::two_oblique_cameras();
  c.run.duration = 0.3;
  return c;
}

TEST(CloudTracking, TheCellRunsOnTheCamerasAloneAndLogsTheTracking) {
  register_pcl_stages();
  test::MemoryLog log;
  const RunSummary s = test::run_cell(cloud_cell(), &log);
  ASSERT_EQ(log.records.size(), 10u) << s.end_reason;
  for (const PeriodRecord& r : log.records) {
    EXPECT_TRUE(r.measured) << "period " << r.period;
    EXPECT_EQ(r.perception_status, 0);
    EXPECT_GT(r.cloud_points, 100);
    EXPECT_GT(r.correspondences, 100);
    EXPECT_LT(r.cloud_distance_mean, 0.003);
    EXPECT_TRUE(std::isfinite(r.icp_rms));
  }
  // What the controller read is the twin's node, not the plant's marker (they differ once
  // the object moves).
  const PeriodRecord& last = log.records.back();
  EXPECT_GT((last.measurement - last.truth).norm(), 1e-6);
}

TEST(CloudTracking, SensorDropoutActsOnTheDepthCameras) {
  // sensor.dropout is not the marker tracker's alone: with the depth cameras frames are lost
  // too (it was silently ignored there), counted as lost measurements.
  register_pcl_stages();
  CellConfig c = cloud_cell();
  c.sensor.dropout = 0.5;
  test::MemoryLog log;
  const RunSummary s = test::run_cell(c, &log);
  ASSERT_EQ(log.records.size(), 10u) << s.end_reason;
  int unmeasured = 0;
  for (const PeriodRecord& r : log.records) unmeasured += !r.measured;
  EXPECT_GT(s.lost_measurements, 0);
  EXPECT_EQ(unmeasured, s.lost_measurements);
  EXPECT_LT(s.lost_measurements, 10);
}

TEST(CloudTracking, FramesLostInTheLoopHoldThenHaltTheToolsAndAreCounted) {
  register_pcl_stages();
  CellConfig c = cloud_cell();
  c.sensor.depth.block_dropout = 0.999;  // one block the size of the image: (almost) every frame empty
  c.sensor.depth.block_size = 10000;
  c.run.duration = 0.6;
  test::MemoryLog log;
  const RunSummary s = test::run_cell(c, &log);
  ASSERT_EQ(log.records.size(), 20u) << s.end_reason;
  for (const PeriodRecord& r : log.records) {
    EXPECT_FALSE(r.measured);
    EXPECT_EQ(r.perception_status, static_cast<unsigned char>(PerceptionStatus::kEmptyCloud));
    EXPECT_EQ(r.command.norm(), 0.0) << "period " << r.period;  // held, then halted
  }
  EXPECT_EQ(s.perception_statuses.at("empty cloud"), 20);
  EXPECT_EQ(s.lost_measurements, 20);
  EXPECT_GE(s.halted_periods, 20 - c.safety.watchdog_periods);
}

TEST(CloudTracking, RecordedFramesReplayedGiveTheSameRun) {
  register_pcl_stages();
  const std::string dir = ::testing::TempDir() + "msm_frames_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  CellConfig c = cloud_cell();
  c.sensor.noise = NoiseType::kNone;
  c.sensor.depth.noise = 0.003;
  c.sensor.record = dir;
  test::MemoryLog recorded, replayed;
  test::run_cell(c, &recorded);
  ASSERT_EQ(recorded.records.size(), 10u);
  ASSERT_TRUE(std::filesystem::exists(dir + "/frame_000009_cam1.pcd"));
  c.sensor.record.clear();
  expect_throw_with<std::invalid_argument>(
      [&] {
        CellConfig d = c;
        d.sensor.record = dir;
        build_cell(d);
      },
      {"not empty"});
  c.sensor.type = "depth_replay";
  c.sensor.replay = dir;
  test::run_cell(c, &replayed);
  ASSERT_EQ(replayed.records.size(), 10u);
  for (size_t k = 0; k < 10; ++k) {  // the same frames: the same tracking, the same commands
    EXPECT_EQ(replayed.records[k].cloud_points, recorded.records[k].cloud_points) << k;
    EXPECT_TRUE(replayed.records[k].measurement.isApprox(recorded.records[k].measurement, 1e-9)) << k;
    EXPECT_TRUE(replayed.records[k].command.isApprox(recorded.records[k].command, 1e-6)) << k;
  }
  FrameReplay replay(dir);
  EXPECT_EQ(replay.size(), 10u);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(replay.acquire(0.03 * k).valid);
  EXPECT_FALSE(replay.acquire(0.3).valid);  // the recording is over
  {                                         // a damaged index names its file and line
    std::ofstream(dir + "/index.txt", std::ios::app) << "frame 640 480\n";
    expect_throw_with<std::invalid_argument>([&] { FrameReplay r(dir); }, {"index.txt:", "without its acquisition"});
  }
  expect_throw_with<std::invalid_argument>([&] { FrameReplay r(dir + "/none"); }, {"sensor.replay", "no recording"});
  std::filesystem::remove_all(dir);
}

TEST(CloudTracking, TheCellRefusesMismatchedSensorAndPerception) {
  register_pcl_stages();
  // Refused before anything is built (bad input), naming both keys.
  CellConfig c = cloud_cell();
  c.perception.type = "markers";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                           {"perception.type markers", "sensor.type markers", "sensor.type is depth"});
  c = cloud_cell();
  c.sensor.type = "markers";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); },
                                           {"perception.type cloud", "sensor.type depth or rgbd", "is markers"});
  c = cloud_cell();
  c.perception.correction.gain = 100;
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"perception.gain", "unstable"});
}

}  // namespace
}  // namespace msm
