// Texture followed in colour images (KLT, msm/visp/texture_tracker.hpp) with small fakes of
// its neighbours: RGB-D frames rendered and shaded from a displaced copy of a 300-node
// block's mesh, its texture painted on the material. The corners are found on the object
// only, each is lifted onto its surface and follows it as it moves; a dropped track ends; and
// the cloud tracking with them brings the twin along a slide of the top face that depth alone
// does not see.
#define MSM_TEST_CELL
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "common/helpers.hpp"
#include "common/rgbd_block.hpp"
#include "msm/cell/cell.hpp"
#include "msm/visp/servo.hpp"
#include "msm/visp/texture_tracker.hpp"
#ifdef MSM_HAVE_PCL
#include "msm/pcl/cloud_tracking.hpp"
#endif

namespace msm {
namespace {

using test::expect_throw_with;

const Eigen::Vector3d kLo(-0.02, -0.02, 0.003), kHi(0.145, 0.145, 0.085);  // the block's crop box

using Fixture = test::RgbdBlock;

std::map<long, Eigen::Vector3d> by_id(const std::vector<SurfaceTrack>& tracks) {
  std::map<long, Eigen::Vector3d> m;
  for (const SurfaceTrack& t : tracks) m[t.id] = t.point;
  return m;
}

TEST(TextureTracker, FindsCornersOnTheObjectAndFollowsThemAsItMoves) {
  Fixture f;
  KltSurfaceTracker tracker(80);
  const auto first = by_id(tracker.update(f.frames_of(f.mesh.nodes).frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.012));
  ASSERT_GT(first.size(), 80u);  // of at most 2 x 80
  for (const auto& [id, p] : first) {
    // On the object's surface (the block [0, 0.125]^2 x [0, 0.0625]), not on the table.
    EXPECT_GT(p.z(), 0.005) << "track " << id;
    EXPECT_LT((p - p.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(Eigen::Vector3d(0.125, 0.125, 0.0625))).norm(), 1e-3);
  }
  // The object slides 0.8 mm a frame: each track moves with its material point.
  const Eigen::Vector3d step(0.0008, 0.0004, 0.0002);
  std::map<long, Eigen::Vector3d> now;
  for (int k = 1; k <= 5; ++k)
    now = by_id(tracker.update(f.frames_of(f.shifted(k * step)).frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.012));
  int kept = 0;
  std::vector<double> err;
  for (const auto& [id, p] : first) {
    const auto it = now.find(id);
    if (it == now.end()) continue;
    ++kept;
    err.push_back((it->second - p - 5 * step).norm());
  }
  EXPECT_GT(kept, 0.8 * static_cast<double>(first.size()));
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 3e-4);         // the median track within 0.3 mm of its point
  EXPECT_LT(err[err.size() * 9 / 10], 1.0e-3);  // and nine in ten within 1 mm
}

TEST(TextureTracker, TracksKeepTheirMaterialPointsOverALongStretch) {
  // 30 frames of the top face stretched along x and sheared along y (18 mm in the mean at the
  // end, up to 34 mm): the texture's look-alikes would catch a corner that jumps; the
  // forward-backward check ends such a track. Recorded: 120 of 165 kept, median 0.34 mm,
  // nine in ten within 0.70 mm, the worst 6.9 mm (without the check one in ten jumped by
  // 9-60 mm).
  Fixture f;
  KltSurfaceTracker tracker(80);
  const auto first = by_id(tracker.update(f.frames_of(f.mesh.nodes).frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.012));
  const Eigen::Vector2d step(0.0009, -0.0007);  // per frame, at x = 0.125
  const auto moved = [&](const Eigen::Vector3d& X, int k) {
    return Eigen::Vector3d(X.x() + k * step.x() * X.x() / 0.125, X.y() + k * step.y() * X.x() / 0.125, X.z());
  };
  std::map<long, Eigen::Vector3d> now;
  for (int k = 1; k <= 30; ++k) {
    Eigen::Matrix3Xd x(3, f.mesh.num_nodes());
    for (int n = 0; n < f.mesh.num_nodes(); ++n) x.col(n) = moved(f.mesh.nodes.col(n), k);
    now = by_id(tracker.update(f.frames_of(x).frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.012));
  }
  std::vector<double> err;
  for (const auto& [id, p] : first)
    if (now.count(id)) err.push_back((now[id] - moved(p, 30)).norm());
  ASSERT_GT(err.size(), 0.6 * static_cast<double>(first.size()));
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 6e-4);
  EXPECT_LT(err[err.size() * 9 / 10], 1.2e-3);
  // The worst, 6.9 mm, crept there (the round trip passes a slow slide); the cloud tracking
  // drops a track farther than max_correspondence (10 mm) from its anchor.
  EXPECT_LT(err.back(), 1e-2);
}

TEST(TextureTracker, ADroppedTrackEndsAndTracksNearAToolEnd) {
  Fixture f;
  KltSurfaceTracker tracker(60);
  const Measurement m = f.frames_of(f.mesh.nodes);
  const auto first = by_id(tracker.update(m.frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.012));
  ASSERT_FALSE(first.empty());
  const long gone = first.begin()->first;
  tracker.drop(gone);
  const auto second = by_id(tracker.update(m.frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.012));
  EXPECT_EQ(second.count(gone), 0u);
  EXPECT_GT(second.size(), first.size() / 2);
  // A tool at the top face's centre: no track within its clearance, kept or new.
  const Eigen::Matrix3Xd tool = Eigen::Vector3d(0.0625, 0.0625, 0.0625);
  for (const auto& [id, p] : by_id(tracker.update(m.frames, kLo, kHi, tool, 0.02)))
    EXPECT_GE((p - tool.col(0)).norm(), 0.02) << "track " << id;
}

TEST(TextureTracker, RefusesFramesWithoutColourAndBadOptionsNamingTheKey) {
  Fixture f;
  Measurement m = f.frames_of(f.mesh.nodes);
  for (DepthFrame& fr : m.frames) fr.colour = ColourImage{};
  KltSurfaceTracker tracker(50);
  expect_throw_with<std::invalid_argument>([&] { tracker.update(m.frames, kLo, kHi, Eigen::Matrix3Xd(3, 0), 0.01); },
                                           {"perception.texture_points", "sensor.type rgbd"});
  expect_throw_with<std::invalid_argument>([] { KltSurfaceTracker t(0); }, {"perception.texture_points"});
}

#ifdef MSM_HAVE_PCL
TEST(TextureTracker, TheCloudTrackingFollowsASlideDepthDoesNotSee) {
  // The object's top face slides 4 mm along itself over 10 frames (a shear growing with
  // height) and stays there, the twin left at rest: on depth alone the top face is where the
  // twin's is, so the twin's top nodes stay behind; the texture's tracks, anchored on the
  // twin while both were at rest, pull them along.
  register_visp_stages();
  Fixture f;
  ModelParams p = ModelParams::thesis_sparse();
  p.table = TablePlane{0.0, 0.5};  // the frames' table: the twin's, so that segmentation leaves it out
  const ControlClock clock(1.5e-3, 20, stable_substeps(f.mesh, p, 1.5e-3));
  p.dt = clock.model_dt();
  const int tool = nearest_node(f.mesh, {0.0, 0.0625, 0.0});  // held at the bottom of a side: out of the way
  const int feature = nearest_node(f.mesh, {0.09, 0.04, 0.0625});
  const auto slid = [&](double s) {
    Eigen::Matrix3Xd x = f.mesh.nodes;
    for (int n = 0; n < f.mesh.num_nodes(); ++n) x(0, n) += s * x(2, n) / 0.0625;
    return x;
  };
  std::vector<Measurement> frames;
  for (int k = 0; k <= 10; ++k) frames.push_back(f.frames_of(slid(0.0004 * k)));
  const Eigen::Matrix3Xd x = slid(0.004);
  std::map<int, double> behind;  // texture_points -> the feature node's gap at the end, m
  for (const int points : {0, 150}) {
    auto twin = std::make_shared<ModelTwin>(
        std::make_shared<const Model>(f.mesh, p, std::vector<int>{tool}, std::vector<int>{}), clock);
    CloudTrackingOptions o;
    o.gain = 4;
    o.integral = 0.5;
    o.texture_points = points;
    CloudTracking tracking({feature}, {}, o,
                           points ? surface_tracker_registry().make("klt", o) : std::shared_ptr<SurfaceTracker>());
    for (int k = 0; k < 50; ++k) {
      ASSERT_EQ(tracking.update(frames[std::min<size_t>(k, 10)], *twin), PerceptionStatus::kOk) << "frame " << k;
      twin->advance(Eigen::Matrix3Xd::Zero(3, 1));
    }
    if (points) EXPECT_GT(tracking.percept().texture_points, 100);
    behind[points] = (twin->positions({feature}).col(0) - x.col(feature)).norm();
  }
  // Recorded: 1.56 mm behind on depth alone, 0.34 mm with the texture.
  EXPECT_GT(behind[0], 0.0012) << "depth alone sees the slide: the test shows nothing";
  EXPECT_LT(behind[150], 0.4 * behind[0]);
  EXPECT_LT(behind[150], 0.0007);
}

TEST(TextureTracker, TheCellRunsOnTheCloudsAndTheTextureAndLogsTheTracks) {
  register_visp_stages();
  register_pcl_stages();
  CellConfig c = test::small_cell_config();
  c.sensor.type = "rgbd";
  c.sensor.cameras = test::two_oblique_cameras();
  c.perception.type = "cloud";
  c.perception.correction.gain = 4;
  c.perception.correction.projection = 0;
  c.perception.cloud.integral = 0.5;
  c.perception.cloud.texture_points = 100;
  c.run.duration = 0.6;
  test::MemoryLog log;
  const RunSummary s = test::run_cell(c, &log);
  ASSERT_EQ(log.records.size(), 20u) << s.end_reason;
  for (const PeriodRecord& r : log.records) {
    ASSERT_TRUE(r.measured) << "period " << r.period;
    EXPECT_GT(r.texture_points, 50) << "period " << r.period;  // the tracks pulling the twin, logged
    // What the controller read (the twin's feature points and the tracks near them): within
    // 1.5 mm of the plant's true points (the features start on them: the plant's nodes).
    EXPECT_LT((r.measurement - r.truth).colwise().norm().maxCoeff(), 1.5e-3) << "period " << r.period;
  }
  EXPECT_LT(log.records.back().error, log.records.front().error);  // it servoes
  // Texture needs the colour images: on depth cameras refused before anything is built.
  c.sensor.type = "depth";
  expect_throw_with<std::invalid_argument>([&] { build_cell(c); }, {"texture_points", "sensor.type rgbd", "is depth"});
}
#endif

}  // namespace
}  // namespace msm
