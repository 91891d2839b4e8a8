// Markers found in colour images (thesis 4.2) with small fakes of their neighbours: RGB-D
// frames rendered and shaded from a displaced copy of the twin's own mesh (the object, its
// markers painted at three top-face nodes), a twin of a 300-node block. Each marker is found
// where the object's node is and lifted onto its surface, tracked from frame to frame, fused
// over two cameras; a tool in front, a hole in the depth, a view elsewhere and a camera
// whose extrinsics are wrong each give the marker's state, the status kMarkerLost and NaN
// at that marker only; the cell closes on the simulated RGB-D cameras alone.
#define MSM_TEST_CELL
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "common/helpers.hpp"
#include "common/rgbd_block.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/sim/depth_camera.hpp"
#include "msm/visp/image_markers.hpp"
#include "msm/visp/servo.hpp"
#ifdef MSM_HAVE_PCL
#include "msm/pcl/cloud_tracking.hpp"
#endif

namespace msm {
namespace {

using test::expect_throw_with;

/// The textured block (test::RgbdBlock) with its markers painted at three top-face nodes and
/// a twin of it.
struct Fixture : test::RgbdBlock {
  std::shared_ptr<ModelTwin> twin;
  int tool = -1;
  std::vector<int> markers;  ///< the twin's (and the object's) marker nodes
  Fixture() {
    ModelParams p = ModelParams::thesis_sparse();
    const ControlClock clock(1.5e-3, 20, stable_substeps(mesh, p, 1.5e-3));
    p.dt = clock.model_dt();
    tool = nearest_node(mesh, {0.0625, 0.0625, 0.0625});
    for (const Eigen::Vector3d& q :
         {Eigen::Vector3d(0.03, 0.03, 0.0625), Eigen::Vector3d(0.1, 0.04, 0.0625), Eigen::Vector3d(0.05, 0.1, 0.0625)})
      markers.push_back(nearest_node(mesh, q));
    twin = std::make_shared<ModelTwin>(
        std::make_shared<const Model>(mesh, p, std::vector<int>{tool}, std::vector<int>{}), clock);
    look.markers.resize(3, 3);
    for (int q = 0; q < 3; ++q) look.markers.col(q) = mesh.nodes.col(markers[q]);
  }
  Eigen::Matrix3Xd marker_positions(const Eigen::Matrix3Xd& x) const {
    Eigen::Matrix3Xd p(3, 3);
    for (int q = 0; q < 3; ++q) p.col(q) = x.col(markers[q]);
    return p;
  }
};

TEST(ImageMarkers, FindsEachMarkerWhereTheObjectsNodeIsAndLiftsItOntoTheSurface) {
  Fixture f;
  ImageMarkers perception(f.markers, ImageMarkerOptions{});
  EXPECT_EQ(perception.name(), "image_markers");
  const Eigen::Matrix3Xd x = f.shifted({0.004, -0.003, 0.001});  // the object beside the twin
  ASSERT_EQ(perception.update(f.frames_of(x), *f.twin), PerceptionStatus::kOk);
  const Percept& p = perception.percept();
  ASSERT_TRUE(p.valid);
  ASSERT_EQ(p.points.cols(), 3);
  for (int q = 0; q < 3; ++q) {
    EXPECT_EQ(perception.states()[q], MarkerState::kSeen);
    EXPECT_LT((p.points.col(q) - x.col(f.markers[q])).norm(), 5e-4) << "marker " << q;
  }
  EXPECT_NEAR(p.twin_error, std::sqrt(16 + 9 + 1) * 1e-3, 6e-4);  // the gap to the twin at rest
}

TEST(ImageMarkers, DepthAndColourNoiseCostLessThanAMillimetre) {
  Fixture f;
  ImageMarkers perception(f.markers, ImageMarkerOptions{});
  const Eigen::Matrix3Xd x = f.shifted({0.002, 0.002, 0});
  Measurement m = f.frames_of(x);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0, 1);
  for (DepthFrame& fr : m.frames) {
    for (Eigen::Index i = 0; i < fr.depth.size(); ++i) {
      float& z = fr.depth.data()[i];
      if (z > 0) z += static_cast<float>(0.003 * z * z * gauss(rng));  // the D4xx-like sigma = c z^2
    }
    for (std::uint8_t& c : fr.colour.rgb) c = static_cast<std::uint8_t>(std::clamp(c + 4 * gauss(rng), 0.0, 255.0));
  }
  ASSERT_EQ(perception.update(m, *f.twin), PerceptionStatus::kOk);
  for (int q = 0; q < 3; ++q)
    EXPECT_LT((perception.percept().points.col(q) - x.col(f.markers[q])).norm(), 1e-3) << "marker " << q;
}

TEST(ImageMarkers, TracksTheMarkersFromFrameToFrame) {
  // The object slides 1.2 mm a frame for 15 frames while the twin stays at rest: the blobs are
  // tracked from their last place (vpDot2), not found anew around a prediction left behind.
  Fixture f;
  ImageMarkers perception(f.markers, ImageMarkerOptions{});
  for (int k = 1; k <= 15; ++k) {
    const Eigen::Matrix3Xd x = f.shifted({0.0012 * k, 0, 0});
    ASSERT_EQ(perception.update(f.frames_of(x), *f.twin), PerceptionStatus::kOk) << "frame " << k;
    EXPECT_LT((perception.percept().points - f.marker_positions(x)).colwise().norm().maxCoeff(), 5e-4) << "frame " << k;
  }
}

TEST(ImageMarkers, ALostMarkerHasItsStateTheOthersAreStillFound) {
  Fixture f;
  ImageMarkers perception(f.markers, ImageMarkerOptions{});
  const Eigen::Matrix3Xd x = f.mesh.nodes;
  // A tool 4 cm in front of marker 1 on each camera's ray to it.
  Eigen::Matrix3Xd tools(3, 2);
  for (int k = 0; k < 2; ++k)
    tools.col(k) = x.col(f.markers[1]) + 0.04 * (f.cameras[k].centre() - x.col(f.markers[1])).normalized();
  EXPECT_EQ(perception.update(f.frames_of(x, tools), *f.twin), PerceptionStatus::kMarkerLost);
  EXPECT_EQ(perception.states()[0], MarkerState::kSeen);
  EXPECT_EQ(perception.states()[1], MarkerState::kHidden);
  EXPECT_EQ(perception.states()[2], MarkerState::kSeen);
  const Eigen::Matrix3Xd& p = perception.percept().points;
  EXPECT_FALSE(perception.percept().valid);
  EXPECT_TRUE(p.col(0).allFinite());
  EXPECT_TRUE(p.col(1).array().isNaN().all());
  EXPECT_TRUE(p.col(2).allFinite());
  // A hole in the depth under marker 0 in both cameras: found, but not lifted.
  Measurement m = f.frames_of(x);
  for (DepthFrame& fr : m.frames) {
    const Eigen::Vector2d uv = fr.camera.project(fr.camera.pose.inverse() * x.col(f.markers[0]));
    fr.depth.block(static_cast<int>(uv.y()) - 12, static_cast<int>(uv.x()) - 12, 25, 25).setZero();
  }
  EXPECT_EQ(perception.update(m, *f.twin), PerceptionStatus::kMarkerLost);
  EXPECT_EQ(perception.states()[0], MarkerState::kNoDepth);
  EXPECT_EQ(perception.states()[1], MarkerState::kSeen);
  // Cameras looking away: out of view.
  Fixture away;
  away.cameras = {camera_looking_at({1.0, 1.0, 0.5}, {2.0, 2.0, 0.0})};
  ImageMarkers blind(away.markers, ImageMarkerOptions{});
  EXPECT_EQ(blind.update(away.frames_of(x), *away.twin), PerceptionStatus::kMarkerLost);
  for (MarkerState s : blind.states()) EXPECT_EQ(s, MarkerState::kOutOfView);
  // Nothing measured: no data.
  EXPECT_EQ(blind.update(Measurement{}, *away.twin), PerceptionStatus::kNoData);
  EXPECT_STREQ(status_name(PerceptionStatus::kMarkerLost), "marker lost");
}

TEST(ImageMarkers, CamerasThatDisagreeMakeTheMarkerAmbiguous) {
  Fixture f;
  ImageMarkers perception(f.markers, ImageMarkerOptions{});
  Measurement m = f.frames_of(f.mesh.nodes);
  ASSERT_EQ(perception.update(m, *f.twin), PerceptionStatus::kOk);
  m.frames[1].camera.pose.translation().z() += 0.01;  // camera 1's extrinsics 1 cm off
  EXPECT_EQ(perception.update(m, *f.twin), PerceptionStatus::kMarkerLost);
  for (MarkerState s : perception.states()) EXPECT_EQ(s, MarkerState::kAmbiguous);
  // One camera alone is enough.
  m.frames.resize(1);
  perception.reset();
  EXPECT_EQ(perception.update(m, *f.twin), PerceptionStatus::kOk);
}

TEST(ImageMarkers, HandsTheMarkersToTheTwinsCorrection) {
  Fixture f;
  MarkerCorrection c;
  c.projection = 1;
  ImageMarkers perception(f.markers, ImageMarkerOptions{}, c);
  const Eigen::Matrix3Xd x = f.shifted({0, 0, -0.002});  // pressed 2 mm down
  ASSERT_EQ(perception.update(f.frames_of(x), *f.twin), PerceptionStatus::kOk);
  // Projection 1: the twin's marker nodes are put on the found markers.
  EXPECT_LT((f.twin->positions(f.markers) - f.marker_positions(x)).colwise().norm().maxCoeff(), 5e-4);
}

TEST(ImageMarkers, RefusesADepthOnlySensorAndBadOptionsNamingTheKey) {
  Fixture f;
  ImageMarkers perception(f.markers, ImageMarkerOptions{});
  Measurement m = f.frames_of(f.mesh.nodes);
  for (DepthFrame& fr : m.frames) fr.colour = ColourImage{};
  expect_throw_with<std::invalid_argument>([&] { perception.update(m, *f.twin); },
                                           {"image_markers", "sensor.type rgbd"});
  ImageMarkerOptions o;
  o.colour_tolerance = 0;
  expect_throw_with<std::invalid_argument>([&] { ImageMarkers p(f.markers, o); },
                                           {"ImageMarkerOptions", "colour_tolerance"});
  o = ImageMarkerOptions{};
  o.search = 0;
  expect_throw_with<std::invalid_argument>([&] { ImageMarkers p(f.markers, o); }, {"ImageMarkerOptions", "search"});
  o = ImageMarkerOptions{};
  o.colour = Eigen::Vector3d(300, 0, 0);
  expect_throw_with<std::invalid_argument>([&] { ImageMarkers p(f.markers, o); }, {"ImageMarkerOptions", "colour"});
}

/// The small cell closed on the simulated RGB-D cameras alone: markers from their images.
CellConfig rgbd_cell() {
  CellConfig c = test::small_cell_config();
  c.sensor.type = "rgbd";
  c.perception.type = "image_markers";
  c.sensor.cameras = test::two_oblique_cameras();
  c.run.duration = 0.6;
  return c;
}

TEST(ImageMarkers, TheCellRunsOnTheRgbdCamerasAlone) {
  register_visp_stages();
  test::MemoryLog log;
  const RunSummary s = test::run_cell(rgbd_cell(), &log);
  ASSERT_EQ(log.records.size(), 20u) << s.end_reason;
  for (const PeriodRecord& r : log.records) {
    ASSERT_TRUE(r.measured) << "period " << r.period;
    // What the controller read: the markers found in the images, within a millimetre of the
    // plant's true feature points.
    EXPECT_LT((r.measurement - r.truth).colwise().norm().maxCoeff(), 1e-3) << "period " << r.period;
  }
  EXPECT_LT(log.records.back().error, log.records.front().error);  // it servoes
  // A config without the colour camera is refused before anything is built, naming the sensor.
  CellConfig c = rgbd_cell();
  c.sensor.type = "depth";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"image_markers", "sensor.type rgbd", "is depth"});
  EXPECT_EQ(parse_config("perception: {type: image_markers}\n").perception.correction.projection, 1.0);
}

/// The simulated RGB-D cameras with a hand over marker 0 (its pixels painted black in every
/// image) from acquisition `from` to `to` - 1.
class HandOverMarker : public Sensor {
 public:
  HandOverMarker(std::shared_ptr<Sensor> cameras, std::shared_ptr<const SimWorld> world, int from, int to)
      : cameras_(std::move(cameras)), world_(std::move(world)), from_(from), to_(to) {}
  Measurement acquire(double t) override {
    Measurement m = cameras_->acquire(t);
    if (k_ >= from_ && k_ < to_)
      for (DepthFrame& f : m.frames) {
        const Eigen::Vector2d uv = f.camera.project(f.camera.pose.inverse() * world_->markers().col(0));
        for (int v = std::max(0, int(uv.y()) - 15); v <= std::min(f.camera.height - 1, int(uv.y()) + 15); ++v)
          for (int u = std::max(0, int(uv.x()) - 15); u <= std::min(f.camera.width - 1, int(uv.x()) + 15); ++u)
            std::fill_n(f.colour.pixel(u, v), 3, std::uint8_t{20});
      }
    ++k_;
    return m;
  }

 private:
  std::shared_ptr<Sensor> cameras_;
  std::shared_ptr<const SimWorld> world_;
  int from_, to_, k_ = 0;
};

TEST(ImageMarkers, AMarkerCoveredMidRunHoldsTheToolsThenTheRunGoesOn) {
  // A hand covers marker 0 for periods 5-8: those periods are 'marker lost', the tools held
  // (zero command), the log NaN at marker 0 only; from period 9 the marker is found again and
  // the servoing goes on.
  register_visp_stages();
  CellConfig c = rgbd_cell();
  c.run.duration = 1.2;
  c.safety.watchdog_periods = 10;  // the hold, not the watchdog's halt, is what is tested
  Cell cell = build_cell(c);
  cell.stages.sensor = std::make_shared<HandOverMarker>(cell.stages.sensor, cell.world, 5, 9);
  test::MemoryLog log;
  const RunSummary s = run_loop(cell.stages, cell.target, cell.clock, c.run, cell.world.get(), &log, c.scenario);
  ASSERT_EQ(log.records.size(), 40u) << s.end_reason;
  for (const PeriodRecord& r : log.records) {
    const bool covered = r.period >= 5 && r.period < 9;
    EXPECT_EQ(r.measured, !covered) << "period " << r.period;
    if (!covered) continue;
    EXPECT_EQ(r.perception_status, static_cast<unsigned char>(PerceptionStatus::kMarkerLost));
    EXPECT_EQ(r.command.norm(), 0.0) << "period " << r.period;  // held
    EXPECT_TRUE(r.measurement.col(0).array().isNaN().all());    // the log says which marker...
    EXPECT_TRUE(r.measurement.rightCols(2).allFinite());
    ASSERT_EQ(r.point_states.size(), 3u);  // ...and why: not found, or
    // ambiguous where the search around it reached a neighbour's blob
    const auto why = static_cast<MarkerState>(r.point_states[0]);
    EXPECT_TRUE(why == MarkerState::kNotFound || why == MarkerState::kAmbiguous) << marker_state_name(why);
    EXPECT_EQ(r.point_states[1], static_cast<unsigned char>(MarkerState::kSeen));
  }
  for (const PeriodRecord& r : log.records)
    if (r.measured) EXPECT_EQ(r.point_states, std::vector<unsigned char>(3, 0)) << "period " << r.period;
  EXPECT_EQ(s.perception_statuses.at("marker lost"), 4);
  EXPECT_GT(log.records[9].command.norm(), 0.0);  // found again: the tools move again
  EXPECT_LT(log.records.back().error, log.records[9].error);
}

#ifdef MSM_HAVE_PCL
TEST(ImageMarkers, ARecordedRgbdSessionReplaysIntoTheSameRun) {
  // sensor.record writes colour with depth (XYZRGB PCD files); sensor.type depth_replay gives
  // both back: the replayed run finds the same markers and sends the same commands.
  register_visp_stages();
  register_pcl_stages();
  const std::string dir = ::testing::TempDir() + "msm_rgbd_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  CellConfig c = rgbd_cell();
  c.run.duration = 0.3;
  c.sensor.record = dir;
  test::MemoryLog recorded, replayed;
  test::run_cell(c, &recorded);
  ASSERT_EQ(recorded.records.size(), 10u);
  c.sensor.record.clear();
  c.sensor.type = "depth_replay";
  c.sensor.replay = dir;
  test::run_cell(c, &replayed);
  ASSERT_EQ(replayed.records.size(), 10u);
  for (size_t k = 0; k < 10; ++k) {
    ASSERT_TRUE(replayed.records[k].measured) << k;
    EXPECT_TRUE(replayed.records[k].measurement.isApprox(recorded.records[k].measurement, 1e-6)) << k;
    EXPECT_TRUE(replayed.records[k].command.isApprox(recorded.records[k].command, 1e-6)) << k;
  }
  std::filesystem::remove_all(dir);
}

TEST(ImageMarkers, MarkersFromTheImagesAndTheTwinFromTheClouds) {
  // perception.type image_markers+cloud (SplitPerception): the controller reads the markers
  // found in the colour images, the twin is tracked on the clouds of the same frames.
  register_visp_stages();
  register_pcl_stages();
  CellConfig c = rgbd_cell();
  c.perception.type = "image_markers+cloud";
  c.perception.correction.gain = 4;
  c.perception.correction.projection = 0;
  test::MemoryLog log;
  const RunSummary s = test::run_cell(c, &log);
  ASSERT_EQ(log.records.size(), 20u) << s.end_reason;
  for (const PeriodRecord& r : log.records) {
    ASSERT_TRUE(r.measured) << "period " << r.period;
    EXPECT_LT((r.measurement - r.truth).colwise().norm().maxCoeff(), 1e-3) << "period " << r.period;
    EXPECT_GT(r.cloud_points, 100) << "period " << r.period;  // tracked on the clouds
    EXPECT_LT(r.cloud_distance_mean, 0.003) << "period " << r.period;
  }
  EXPECT_LT(log.records.back().error, log.records.front().error);
  const Cell cell = build_cell(c);
  EXPECT_EQ(cell.stages.perception->name(), "image_markers+cloud");
  expect_throw_with<std::invalid_argument>([] { parse_config("perception: {type: cloud+cloud}\n"); },
                                           {"perception.type", "two different"});
  expect_throw_with<std::invalid_argument>([] { parse_config("perception: {type: image_markers+kalman}\n"); },
                                           {"perception.type", "registered types"});
}
#endif

}  // namespace
}  // namespace msm
