// The simulated RGB-D camera against closed forms: the depth of a plane, a sphere and the
// table seen by a pinhole, the z-buffer's nearest surface, the back-projection onto the
// rendered surface, the noise sigma = c z^2, dropout blocks and flying pixels; its colour
// image registered with the depth, a marker's disc where the camera model projects it and
// as large as it says, the texture moving with the surface as it slides along itself; and
// the refusals naming the sensor.* key.
#include <gtest/gtest.h>

#include <cmath>

#include "common/helpers.hpp"
#include "msm/sim/depth_camera.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// A square of side 2 a at height z (two triangles), as nodes and triangles.
void square(double a, double z, Eigen::Matrix3Xd& nodes, Eigen::Matrix3Xi& tris) {
  const Eigen::Index n0 = nodes.cols(), f0 = tris.cols();
  nodes.conservativeResize(3, n0 + 4);
  nodes.rightCols(4) << -a, a, a, -a, -a, -a, a, a, z, z, z, z;
  tris.conservativeResize(3, f0 + 2);
  tris.rightCols(2) << n0, n0, n0 + 1, n0 + 2, n0 + 2, n0 + 3;
}

PinholeCamera down_from(double height) { return camera_looking_down(Eigen::Vector3d::Zero(), height); }

TEST(DepthCamera, PlaneFacingTheCameraHasItsDistanceWhereItIsSeenAndNothingElsewhere) {
  Eigen::Matrix3Xd nodes(3, 0);
  Eigen::Matrix3Xi tris(3, 0);
  square(0.05, 0.0, nodes, tris);
  const PinholeCamera cam = down_from(0.6);
  const DepthImage d = render_depth(cam, nodes, tris, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
  ASSERT_EQ(d.rows(), 480);
  ASSERT_EQ(d.cols(), 640);
  EXPECT_NEAR(d(240, 320), 0.6, 1e-6);
  // The square spans +-0.05 m at 0.6 m: +-50 pixels at px = 600.
  EXPECT_NEAR(d(240, 320 + 45), 0.6, 1e-6);
  EXPECT_EQ(d(240, 320 + 55), 0.0f);
  EXPECT_EQ(d(0, 0), 0.0f);
  const long seen = (d.array() > 0).count();
  EXPECT_NEAR(static_cast<double>(seen), 100.0 * 100.0, 2 * 100.0 + 4);  // the edges' pixels either way
}

TEST(DepthCamera, ZBufferKeepsTheNearestSurfaceWhateverTheOrder) {
  for (int order = 0; order < 2; ++order) {
    Eigen::Matrix3Xd nodes(3, 0);
    Eigen::Matrix3Xi tris(3, 0);
    square(0.05, order == 0 ? 0.0 : 0.2, nodes, tris);
    square(0.05, order == 0 ? 0.2 : 0.0, nodes, tris);
    const DepthImage d = render_depth(down_from(0.6), nodes, tris, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
    EXPECT_NEAR(d(240, 320), 0.4, 1e-6) << "order " << order;
  }
}

TEST(DepthCamera, EveryPixelOfATiltedPlaneBackProjectsOntoIt) {
  // A plane through the origin with normal n, seen obliquely: the organised cloud of its
  // frame lies on it, NaN where nothing is seen.
  Eigen::Matrix3Xd nodes(3, 4);
  nodes << -0.1, 0.1, 0.1, -0.1, -0.1, -0.1, 0.1, 0.1, 0, 0, 0, 0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  nodes = R * nodes;
  Eigen::Matrix3Xi tris(3, 2);
  tris << 0, 0, 1, 2, 2, 3;
  const Eigen::Vector3d n = R.col(2);
  DepthFrame f{camera_looking_at({0.2, -0.3, 0.5}, Eigen::Vector3d::Zero()), {}};
  f.depth = render_depth(f.camera, nodes, tris, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
  const Eigen::Matrix3Xf p = organised_points(f);
  ASSERT_EQ(p.cols(), 640 * 480);
  long on = 0, nan = 0;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    if (std::isnan(p(0, i))) {
      ++nan;
      EXPECT_EQ(f.depth.data()[i], 0.0f);
      continue;
    }
    ++on;
    ASSERT_NEAR(n.dot(p.col(i).cast<double>()), 0.0, 2e-6) << "pixel " << i;
    ASSERT_LE(p.col(i).cast<double>().cwiseAbs().maxCoeff(), 0.1 * std::sqrt(2.0) + 1e-6);
  }
  EXPECT_GT(on, 1000);
  EXPECT_GT(nan, 1000);
}

TEST(DepthCamera, TheLogsSampleOfTheCloudsIsEveryKthValidPointOfAllFrames) {
  // Two 4 x 3 frames, 5 and 12 valid pixels (0: invalid): at most 6 points is every 3rd of
  // the 17 (6 points), at most 17 or more is all of them, 0 is none.
  PinholeCamera cam;
  cam.width = 4;
  cam.height = 3;
  cam.u0 = 1.5;
  cam.v0 = 1.0;
  DepthImage a = DepthImage::Zero(3, 4), b = DepthImage::Constant(3, 4, 0.5f);
  a(0, 1) = a(1, 0) = a(1, 3) = a(2, 2) = a(2, 3) = 1.0f;
  const std::vector<DepthFrame> frames{DepthFrame(cam, a), DepthFrame(cam, b)};
  std::vector<Eigen::Vector3f> valid;
  for (const DepthFrame& f : frames) {
    const Eigen::Matrix3Xf p = organised_points(f);
    for (Eigen::Index i = 0; i < p.cols(); ++i)
      if (!std::isnan(p(0, i))) valid.push_back(p.col(i));
  }
  ASSERT_EQ(valid.size(), 17u);
  const Eigen::Matrix3Xf six = sampled_points(frames, 6);
  ASSERT_EQ(six.cols(), 6);
  for (Eigen::Index j = 0; j < six.cols(); ++j) EXPECT_EQ(six.col(j), valid[static_cast<size_t>(3 * j)]) << j;
  EXPECT_EQ(sampled_points(frames, 17).cols(), 17);
  EXPECT_EQ(sampled_points(frames, 1000).cols(), 17);
  EXPECT_EQ(sampled_points(frames, 0).cols(), 0);
  EXPECT_EQ(sampled_points({}, 10).cols(), 0);
  test::expect_throw_with<std::invalid_argument>([&] { sampled_points(frames, -1); }, {"max_points"});
}

TEST(DepthCamera, TableAndSphereAtTheirClosedFormDepths) {
  const PinholeCamera cam = down_from(0.6);
  Eigen::Matrix3Xd sphere(3, 1);
  sphere << 0, 0, 0.1;
  const DepthImage d =
      render_depth(cam, Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xi(3, 0), TablePlane{-0.05, 0.5}, sphere, 0.02, 0.1, 3);
  {  // pixel (320, 240)'s ray, half a pixel off the axis, meets the sphere at the near root
    const Eigen::Vector3d ray(0.5 / 600, 0.5 / 600, 1), c(0, 0, 0.5);
    const double a = ray.squaredNorm(), b = ray.dot(c), z = (b - std::sqrt(b * b - a * (c.squaredNorm() - 0.0004))) / a;
    EXPECT_NEAR(d(240, 320), z, 1e-6);
    EXPECT_NEAR(z, 0.6 - 0.1 - 0.02, 1e-5);  // about the sphere's top
  }
  EXPECT_NEAR(d(0, 0), 0.65, 1e-6);  // the table, straight below at every pixel
  EXPECT_NEAR(d(479, 639), 0.65, 1e-6);
  // The sphere's silhouette: radius r f / sqrt(z^2 - r^2) pixels at centre depth z = 0.5.
  const double rim = 0.02 * 600 / std::sqrt(0.5 * 0.5 - 0.02 * 0.02);
  EXPECT_LT(d(240, 320 + static_cast<int>(rim) - 1), 0.6f);
  EXPECT_NEAR(d(240, 320 + static_cast<int>(rim) + 2), 0.65, 1e-6);
  // Out of range: nothing.
  const DepthImage far = render_depth(cam, Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xi(3, 0), TablePlane{-5, 0.5},
                                      Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
  EXPECT_EQ((far.array() > 0).count(), 0);
}

/// A marker's pixels in `img`: those nearest in chromaticity to the marker colour.
std::vector<Eigen::Vector2d> marker_pixels(const ColourImage& img) {
  const Eigen::Vector3d m = default_marker_colour() / default_marker_colour().sum();
  std::vector<Eigen::Vector2d> px;
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const std::uint8_t* c = img.pixel(u, v);
      const double s = double(c[0]) + c[1] + c[2];
      if (s > 30 && (Eigen::Vector3d(c[0], c[1], c[2]) / s - m).norm() < 0.05) px.emplace_back(u, v);
    }
  return px;
}

Eigen::Vector2d mean(const std::vector<Eigen::Vector2d>& px) {
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  for (const auto& p : px) m += p;
  return m / static_cast<double>(px.size());
}

/// A square plate of side 0.1 m at z = 0 (material coordinates: the plate itself) with one
/// marker at `marker`, on a table at z = -0.05.
struct Plate {
  Eigen::Matrix3Xd nodes = Eigen::Matrix3Xd(3, 0);
  Eigen::Matrix3Xi tris = Eigen::Matrix3Xi(3, 0);
  SurfaceLook look;
  explicit Plate(const Eigen::Vector3d& marker) {
    square(0.05, 0.0, nodes, tris);
    look.rest = nodes;
    look.markers = marker;
  }
  ColourImage colour(const PinholeCamera& cam, const Eigen::Matrix3Xd& x, RenderedView* out = nullptr) const {
    const RenderedView view = render_view(cam, x, tris, TablePlane{-0.05, 0.5}, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3);
    if (out) *out = view;
    return shade(cam, view, x, tris, Eigen::Matrix3Xd(3, 0), look);
  }
};

TEST(RgbdCamera, ColourIsRegisteredWithDepth) {
  const Plate plate({0.01, 0.02, 0});
  const PinholeCamera cam = camera_looking_at({0.1, -0.2, 0.5}, Eigen::Vector3d::Zero());
  RenderedView view;
  const ColourImage img = plate.colour(cam, plate.nodes, &view);
  ASSERT_EQ(img.width, 640);
  ASSERT_EQ(img.height, 480);
  long plate_px = 0;
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) {
      const std::uint8_t* c = img.pixel(u, v);
      const bool black = c[0] == 0 && c[1] == 0 && c[2] == 0;
      ASSERT_EQ(black, view.depth(v, u) == 0) << "pixel " << u << ", " << v;  // colour exactly where depth is
      if (view.id(v, u) == RenderedView::kTable) {                            // the table's grey
        EXPECT_NEAR(c[0], c[1], 3);
        continue;
      }
      if (view.id(v, u) < 0) continue;
      ++plate_px;
      // The pixel's surface point, from depth, lies on the plate (z = 0) inside it.
      const Eigen::Vector3d p = cam.pose * cam.point(u, v, view.depth(v, u));
      EXPECT_NEAR(p.z(), 0, 1e-6);
      EXPECT_LE(p.head<2>().cwiseAbs().maxCoeff(), 0.05 + 1e-3);
      // Its material point, from the barycentric weights, is that point (the plate at rest).
      const int f = view.id(v, u);
      const Eigen::Vector3d X = view.w0(v, u) * plate.nodes.col(plate.tris(0, f)) +
                                view.w1(v, u) * plate.nodes.col(plate.tris(1, f)) +
                                (1 - view.w0(v, u) - view.w1(v, u)) * plate.nodes.col(plate.tris(2, f));
      EXPECT_LT((X - p).norm(), 1e-5);
    }
  EXPECT_GT(plate_px, 5000);
}

TEST(RgbdCamera, AMarkersDiscIsSeenWhereTheCameraModelProjectsItAndAsLarge) {
  const Eigen::Vector3d marker(0.01, 0.02, 0);
  const Plate plate(marker);
  // Facing the camera 0.6 m away: a disc of radius r is a disc of r px / z pixels around
  // the projection of its centre.
  const PinholeCamera down = down_from(0.6);
  std::vector<Eigen::Vector2d> px = marker_pixels(plate.colour(down, plate.nodes));
  const double r_px = plate.look.marker_radius * 600 / 0.6;
  EXPECT_NEAR(static_cast<double>(px.size()), M_PI * r_px * r_px, 0.12 * M_PI * r_px * r_px);
  EXPECT_LT((mean(px) - down.project(down.pose.inverse() * marker)).norm(), 0.1);
  // Oblique: the ellipse's centroid within a fraction of a pixel of the centre's projection.
  const PinholeCamera side = camera_looking_at({0.1, -0.2, 0.5}, Eigen::Vector3d::Zero());
  px = marker_pixels(plate.colour(side, plate.nodes));
  ASSERT_GT(px.size(), 20u);
  EXPECT_LT((mean(px) - side.project(side.pose.inverse() * marker)).norm(), 0.3);
}

TEST(RgbdCamera, TheTextureAndTheMarkersMoveWithTheSurfaceSlidingAlongItself) {
  // The plate slid 5 mm along x (in its own plane): its depth at the centre is the same,
  // but the colour image is the old one shifted by 5 mm x 600 / 0.6 m = 5 pixels (toward -u:
  // the camera's image x is the control frame's -x).
  const Plate plate({0.0, 0.0, 0});
  const PinholeCamera down = down_from(0.6);
  Eigen::Matrix3Xd slid = plate.nodes;
  slid.row(0).array() += 0.005;
  RenderedView a, b;
  const ColourImage before = plate.colour(down, plate.nodes, &a), after = plate.colour(down, slid, &b);
  int changed = 0, checked = 0;
  for (int v = 200; v < 280; ++v)
    for (int u = 280; u < 360; ++u) {
      EXPECT_FLOAT_EQ(a.depth(v, u), b.depth(v, u));
      for (int c = 0; c < 3; ++c) {
        changed += before.pixel(u, v)[c] != after.pixel(u, v)[c];
        EXPECT_NEAR(after.pixel(u - 5, v)[c], before.pixel(u, v)[c], 1) << "pixel " << u << ", " << v;
        ++checked;
      }
    }
  EXPECT_GT(changed, checked / 4);  // the slide is visible in colour
  EXPECT_LT((mean(marker_pixels(after)) - mean(marker_pixels(before)) + Eigen::Vector2d(5, 0)).norm(), 0.05);
}

/// A simulated world of a 300-node block, still, with one tool.
std::shared_ptr<SimWorld> block_world() {
  const Mesh mesh = test::small_block(300);
  ModelParams p = ModelParams::thesis_sparse();
  const ControlClock clock(1.5e-3, 20, stable_substeps(mesh, p, 1.5e-3), stable_substeps(mesh, p, 1.5e-3));
  p.dt = clock.plant_dt();
  const Eigen::Vector3d tool(0.0625, 0.0625, 0.0625);
  auto plant = std::make_shared<SimulatedPlant>(mesh, p, std::vector<std::vector<int>>{{nearest_node(mesh, tool)}},
                                                std::vector<int>{nearest_node(mesh, {0.03, 0.03, 0.0625})});
  auto world = std::make_shared<SimWorld>(plant, clock, Eigen::Matrix3Xd(tool));
  world->set_scene(mesh.triangles, TablePlane{0.0, 0.5}, {nearest_node(mesh, {0.03, 0.03, 0.0625})});
  return world;
}

TEST(RgbdCamera, PaintsTheMarkerOnItsNodeAndItsNoiseIsTheOptions) {
  auto world = block_world();
  DepthCameraOptions o;
  o.colour = true;
  o.noise = 0;
  o.colour_noise = 0;
  DepthCamera clean(world, o);
  EXPECT_EQ(clean.name(), "rgbd");
  const Measurement m = clean.acquire(0);
  ASSERT_EQ(m.frames.size(), 1u);
  const DepthFrame& f = m.frames[0];
  ASSERT_EQ(f.colour.width, f.camera.width);
  const Eigen::Vector3d node = world->markers().col(0);
  const std::vector<Eigen::Vector2d> px = marker_pixels(f.colour);
  ASSERT_GT(px.size(), 30u);
  EXPECT_LT((mean(px) - f.camera.project(f.camera.pose.inverse() * node)).norm(), 0.5);
  // Brightness noise of sigma s: the difference to the clean image has that spread.
  o.colour_noise = 4;
  DepthCamera noisy(world, o);
  const ColourImage n = noisy.acquire(0).frames[0].colour;
  double sum = 0;
  long k = 0;
  for (size_t i = 0; i < n.rgb.size(); ++i) {
    const double c = f.colour.rgb[i];
    if (c < 20 || c > 235) continue;  // away from the clamps
    sum += (n.rgb[i] - c) * (n.rgb[i] - c);
    ++k;
  }
  EXPECT_NEAR(std::sqrt(sum / k), 4, 0.3);
  // A marker inside the object cannot be painted.
  auto inside = block_world();
  const Mesh mesh = test::small_block(300);
  inside->set_scene(mesh.triangles, TablePlane{0.0, 0.5}, {nearest_node(mesh, {0.0625, 0.0625, 0.03})});
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(inside, o); },
                                           {"sensor.type rgbd", "inside the object"});
  o.marker_radius = 0;
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(world, o); }, {"DepthCameraOptions", "marker_radius"});
}

TEST(DepthCamera, NoiseGrowsWithTheSquareOfDepth) {
  // The block's top face (z = 0.0625) seen from above at two heights: the spread of the depth
  // about the noise-free one is c z^2.
  auto world = block_world();
  for (const double h : {0.5, 1.0}) {
    DepthCameraOptions o;
    o.cameras = {camera_looking_down({0.0625, 0.0625, 0.0625}, h)};
    o.noise = 0.003;
    o.tool_radius = 0;
    DepthCamera noisy(world, o);
    o.noise = 0;
    DepthCamera clean(world, o);
    const DepthImage a = noisy.acquire(0).frames.at(0).depth, b = clean.acquire(0).frames.at(0).depth;
    double sum = 0;
    long k = 0;
    for (int v = 220; v < 260; ++v)  // +-2 cm at 1 m: the top face only
      for (int u = 300; u < 340; ++u) {
        ASSERT_NEAR(b(v, u), h, 1e-5);  // the top face everywhere in this window
        sum += (a(v, u) - b(v, u)) * (a(v, u) - b(v, u));
        ++k;
      }
    EXPECT_NEAR(std::sqrt(sum / k), 0.003 * h * h, 0.05 * 0.003 * h * h) << "at " << h << " m";
  }
}

TEST(DepthCamera, GivesNoMarkersAndDropsWholeBlocks) {
  auto world = block_world();
  DepthCameraOptions o;
  o.noise = 0;
  o.block_dropout = 0.3;
  o.block_size = 16;
  DepthCamera cam(world, o);  // the default camera: 0.6 m above the block
  const Measurement m = cam.acquire(0.25);
  EXPECT_TRUE(m.valid);
  EXPECT_DOUBLE_EQ(m.stamp, 0.25);
  EXPECT_EQ(m.markers.cols(), 0);  // depth only: no marker reaches perception
  ASSERT_EQ(m.frames.size(), 1u);
  const DepthImage& d = m.frames[0].depth;
  // Above the table everywhere: a pixel is 0 only inside a dropped block, and a dropped
  // block is 0 whole.
  int dropped = 0, blocks = 0;
  for (int v0 = 0; v0 < 480; v0 += 16)
    for (int u0 = 0; u0 < 640; u0 += 16, ++blocks) {
      const long zeros = (d.block(v0, u0, 16, 16).array() == 0.0f).count();
      EXPECT_TRUE(zeros == 0 || zeros == 256) << "block at " << u0 << ", " << v0;
      dropped += zeros == 256;
    }
  EXPECT_NEAR(static_cast<double>(dropped) / blocks, 0.3, 0.06);
}

TEST(DepthCamera, FlyingPixelsLieBetweenTheTwoSurfacesOfAnEdge) {
  auto world = block_world();
  DepthCameraOptions o;
  o.noise = 0;
  o.tool_radius = 0;
  DepthCamera clean(world, o);
  o.flying_pixels = 1;
  DepthCamera flying(world, o);
  const DepthImage a = clean.acquire(0).frames[0].depth, b = flying.acquire(0).frames[0].depth;
  long moved = 0;
  for (int v = 1; v < 479; ++v)
    for (int u = 1; u < 639; ++u) {
      if (a(v, u) == b(v, u)) continue;
      ++moved;
      const float far = std::max({a(v, u + 1), a(v, u - 1), a(v + 1, u), a(v - 1, u)});
      EXPECT_GT(far - a(v, u), 0.02f);  // only at an edge
      EXPECT_GE(b(v, u), a(v, u));
      EXPECT_LE(b(v, u), far);
    }
  EXPECT_GT(moved, 100);  // the block's silhouette against the table
}

TEST(DepthCamera, RefusesBadOptionsNamingTheKey) {
  auto world = block_world();
  DepthCameraOptions o;
  o.noise = -1;
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(world, o); }, {"DepthCameraOptions", "noise"});
  o = DepthCameraOptions{};
  o.max_range = 0.05;
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(world, o); },
                                           {"DepthCameraOptions", "min_range", "max_range"});
  o = DepthCameraOptions{};
  o.cameras = {down_from(0.6)};
  o.cameras[0].px = 0;
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(world, o); }, {"sensor.cameras[0]", "px"});
  o.cameras[0].px = 600;
  o.cameras[0].pose.linear() *= 2;
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(world, o); }, {"sensor.cameras[0]", "rotation"});
  auto flat = block_world();
  flat->set_scene(Eigen::Matrix3Xi(3, 0), std::nullopt);
  expect_throw_with<std::invalid_argument>([&] { DepthCamera c(flat, DepthCameraOptions{}); },
                                           {"sensor.type depth", "surface"});
}

}  // namespace
}  // namespace msm
