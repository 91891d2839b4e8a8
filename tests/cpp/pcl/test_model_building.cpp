// Model building from depth frames (thesis 4.1.1): simulated views (the renderer of
// sim/depth_camera with its noise model) of the Table 4.1 block and the hemisphere of
// Figs. 4.14-4.16 on a table; the built volume and surface against the true ones, and
// every cloud that cannot give a closed object refused with its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/helpers.hpp"
#include "msm/model/model.hpp"
#include "msm/pcl/model_building.hpp"
#include "msm/sim/depth_camera.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// A view of `object` (resting on the table z = 0) with the camera's depth noise c z^2.
DepthFrame view(const Mesh& object, const PinholeCamera& camera, double noise = 0.003, unsigned seed = 1) {
  DepthFrame f{camera, render_depth(camera, object.nodes, object.triangles, TablePlane{0.0, 0.5},
                                    Eigen::Matrix3Xd(3, 0), 0, 0.1, 3)};
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  for (Eigen::Index i = 0; i < f.depth.size(); ++i) {
    float& z = f.depth.data()[i];
    if (z > 0) z = float(z + noise * z * z * g(rng));
  }
  return f;
}

const double kBlockVolume = 0.125 * 0.125 * 0.0625;

Mesh block() { return make_block({0.125, 0.125, 0.0625}, 7710); }

TEST(ModelBuilding, ABlockFromOneViewFromAboveHasItsVolumeAndSurface) {
  const Mesh truth = block();
  for (unsigned seed : {1u, 2u, 3u}) {  // three draws of the depth noise
    SCOPED_TRACE(seed);
    const std::vector<DepthFrame> frames{view(truth, camera_looking_down({0.0625, 0.0625, 0.0}, 0.6), 0.003, seed)};
    BuildModelReport rep;
    BuildModelOptions o;
    o.nodes = 1500;
    o.threads = 1;  // the same reconstruction on any machine
    const Mesh m = build_model(frames, o, &rep);
    const double hd = surface_hausdorff(m, truth, 0.002);
    std::printf(
        "block (noise seed %u): %d nodes, volume %.4g (true %.4g), hausdorff %.2f mm, h %.1f mm, %.3f s (seg %.3f "
        "normals %.3f poisson %.3f mesh %.3f), poisson %d vertices\n",
        seed, rep.nodes, rep.volume, kBlockVolume, hd * 1e3, rep.spacing * 1e3, rep.seconds, rep.seconds_segmentation,
        rep.seconds_normals, rep.seconds_poisson, rep.seconds_meshing, rep.poisson_vertices);
    EXPECT_NEAR(rep.volume / kBlockVolume, 1.0, 0.05);
    EXPECT_NEAR(double(m.num_nodes()) / o.nodes, 1.0, 0.05);
    EXPECT_LE(hd, 0.003);
    EXPECT_NEAR(rep.plane.head<3>().dot(Eigen::Vector3d::UnitZ()), 1.0, 1e-3);  // the table, normal up
    EXPECT_NEAR(rep.plane(3), 0.0, 1e-3);
    EXPECT_NEAR(rep.height, 0.0625, 0.0045);  // the highest point: within 4 sigma of the depth noise
    EXPECT_NO_THROW(Model(m, ModelParams::thesis_sparse()));
  }
}

TEST(ModelBuilding, AHemisphereFromOneViewFromAboveHasItsVolumeAndSurface) {
  const double r = 0.06;
  const Mesh truth = make_hemisphere(r, 3000);
  const std::vector<DepthFrame> frames{view(truth, camera_looking_down({0.0, 0.0, 0.0}, 0.6))};
  BuildModelReport rep;
  BuildModelOptions o;
  o.threads = 1;  // the same reconstruction on any machine
  const Mesh m = build_model(frames, o, &rep);
  const double hd = surface_hausdorff(m, truth, 0.002);
  const double v_true = 2.0 / 3.0 * M_PI * r * r * r;
  std::printf("hemisphere: %d nodes, volume %.4g (true %.4g, mesh %.4g), hausdorff %.2f mm, %.3f s\n", rep.nodes,
              rep.volume, v_true, mesh_volume(truth), hd * 1e3, rep.seconds);
  EXPECT_NEAR(rep.volume / v_true, 1.0, 0.05);
  EXPECT_LE(hd, 0.003);
}

TEST(ModelBuilding, TwoViewsGiveTheBlockToo) {
  const Mesh truth = block();
  const Eigen::Vector3d c(0.0625, 0.0625, 0.03);
  const std::vector<DepthFrame> frames{view(truth, camera_looking_at({0.0625, -0.35, 0.5}, c), 0.003, 1),
                                       view(truth, camera_looking_at({0.5, 0.0625, 0.45}, c), 0.003, 2)};
  BuildModelReport rep;
  BuildModelOptions o;
  o.threads = 1;  // the same reconstruction on any machine
  const Mesh m = build_model(frames, o, &rep);
  const double hd = surface_hausdorff(m, truth, 0.002);
  std::printf("two views: %d nodes, volume %.4g (true %.4g), hausdorff %.2f mm, %.3f s\n", rep.nodes, rep.volume,
              kBlockVolume, hd * 1e3, rep.seconds);
  EXPECT_NEAR(rep.volume / kBlockVolume, 1.0, 0.05);
  EXPECT_LE(hd, 0.006);  // measured 5.4 mm (3 mm asked of a single top view)
}

TEST(ModelBuilding, CloudsThatCannotGiveAClosedObjectAreRefusedWithTheirReason) {
  const Mesh truth = block();
  const PinholeCamera above = camera_looking_down({0.0625, 0.0625, 0.0}, 0.6);
  expect_throw_with<std::invalid_argument>([&] { build_model({}); }, {"no depth frame"});
  DepthFrame zeros = view(truth, above);
  zeros.depth.setZero();
  expect_throw_with<std::invalid_argument>([&] { build_model({zeros}); }, {"no valid depth"});
  DepthFrame nan = zeros;
  nan.depth.setConstant(std::nanf(""));
  expect_throw_with<std::invalid_argument>([&] { build_model({nan}); }, {"no valid depth"});
  // The table alone: a plane and nothing on it.
  DepthFrame table{above, render_depth(above, Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xi(3, 0), TablePlane{0.0, 0.5},
                                       Eigen::Matrix3Xd(3, 0), 0, 0.1, 3)};
  expect_throw_with<std::invalid_argument>([&] { build_model({table}); }, {"nothing on the support plane"});
  // The object without a table: no support plane under it (its top face is the only plane,
  // with nothing above it).
  DepthFrame floating{
      above, render_depth(above, truth.nodes, truth.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3)};
  expect_throw_with<std::invalid_argument>([&] { build_model({floating}); }, {"nothing on the support plane"});
  // A camera that sees only the block's edge at its image border (and the table): cut.
  const DepthFrame cut = view(truth, camera_looking_down({-0.25, 0.0625, 0.0}, 0.6));
  expect_throw_with<std::invalid_argument>([&] { build_model({cut}); }, {"leaves the view of frame 0"});
  // A pebble of 1 cm: its footprint is too small to close.
  const Mesh pebble = make_block({0.01, 0.01, 0.01}, 27);
  const DepthFrame small = view(pebble, camera_looking_down({0.005, 0.005, 0.0}, 0.6));
  expect_throw_with<std::invalid_argument>([&] { build_model({small}); }, {"footprint on the plane is degenerate"});
  BuildModelOptions few;
  few.min_object_points = 100000;
  expect_throw_with<std::invalid_argument>([&] { build_model({view(truth, above)}, few); },
                                           {"points on the object", "min_object_points 100000"});
  BuildModelOptions bad;
  bad.nodes = 5;
  expect_throw_with<std::invalid_argument>([&] { build_model({view(truth, above)}, bad); }, {"nodes must be"});
  BuildModelOptions sparse;
  sparse.poisson_samples_per_node = 0.5;
  expect_throw_with<std::invalid_argument>([&] { build_model({view(truth, above)}, sparse); },
                                           {"poisson_samples_per_node must be"});
}

TEST(ModelBuilding, HausdorffAndVolumeOfKnownMeshes) {
  const Mesh a = make_block_grid({0.1, 0.1, 0.1}, 3, 3, 3);
  Mesh b = a;
  b.nodes.row(2) *= 1.02;  // 2 mm taller
  EXPECT_NEAR(mesh_volume(a), 1e-3, 1e-12);
  EXPECT_NEAR(surface_hausdorff(a, a, 0.01), 0.0, 1e-12);
  EXPECT_NEAR(surface_hausdorff(a, b, 0.005), 0.002, 1e-9);
  expect_throw_with<std::invalid_argument>([&] { surface_hausdorff(a, b, 0); }, {"spacing"});
}

}  // namespace
}  // namespace msm
