// Perception (thesis 4.1, 4.2): the simulated RGB-D camera rendering the thesis's dense block
// (7710 nodes) at 640 x 480, in depth and in colour, one frame of point-cloud tracking of the
// sparse twin (1542 nodes) on it, with the time of each part (segmentation, voxel grid, ICP,
// correspondences, forces) as counters, ms, and one frame of markers found in its colour
// image and lifted by its depth (with ViSP). The camera's period is 33 ms.
//   build/bench/bench_perception --benchmark_min_time=0.5   (or ./bench/run.sh)
#include <benchmark/benchmark.h>

#include <memory>

#include "msm/model/twin.hpp"
#include "msm/pcl/cloud_tracking.hpp"
#include "msm/pcl/model_building.hpp"
#include "msm/sim/depth_camera.hpp"
#ifdef MSM_HAVE_VISP
#include "msm/visp/image_markers.hpp"
#include "msm/visp/texture_tracker.hpp"
#endif

namespace {

using namespace msm;

const Eigen::Vector3d kSize(0.125, 0.125, 0.0625);

/// The dense block, its top pushed down by up to 4 mm toward +x (a deformed object).
struct Scene {
  Mesh plant = make_block(kSize, 7710);
  Eigen::Matrix3Xd nodes = plant.nodes;
  PinholeCamera camera = camera_looking_at({0.0625, -0.35, 0.5}, {0.0625, 0.0625, 0.03});
  Scene() {
    for (Eigen::Index n = 0; n < nodes.cols(); ++n)
      nodes(2, n) -= 0.004 * (nodes(0, n) / kSize.x()) * (nodes(2, n) / kSize.z());
  }
  DepthImage render() const {
    return render_depth(camera, nodes, plant.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3.0);
  }
  /// Three markers on the top face (the dense block's nodes nearest these points).
  std::vector<Eigen::Vector3d> marker_points = {{0.03, 0.03, 0.0625}, {0.08, 0.0625, 0.0625}, {0.05, 0.1, 0.0625}};
  SurfaceLook look() const {
    SurfaceLook l;
    l.rest = plant.nodes;
    l.markers.resize(3, 3);
    for (int q = 0; q < 3; ++q) l.markers.col(q) = plant.nodes.col(nearest_node(plant, marker_points[q]));
    return l;
  }
  DepthFrame rgbd() const {
    RenderedView v = render_view(camera, nodes, plant.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3.0);
    ColourImage c = shade(camera, v, nodes, plant.triangles, Eigen::Matrix3Xd(3, 0), look());
    return {camera, std::move(v.depth), std::move(c)};
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

/// The sparse twin (1542 nodes, one tool on the top face) at rest, and a frame of the scene.
struct Twin {
  Mesh mesh = make_block(kSize, 1542);
  std::unique_ptr<ModelTwin> twin;
  Twin() {
    ModelParams p;
    const ControlClock clock(1.5e-3, 20, stable_substeps(mesh, p, 1.5e-3));
    p.dt = clock.model_dt();
    auto model = std::make_shared<const Model>(mesh, p, std::vector<int>{nearest_node(mesh, {0.0625, 0.11, 0.0625})},
                                               std::vector<int>{});
    twin = std::make_unique<ModelTwin>(model, clock);
  }
};
Measurement frame_of(DepthFrame f) {
  Measurement m;
  m.stamp = 0;
  m.valid = true;
  m.frames.push_back(std::move(f));
  return m;
}

void BM_RenderDepth(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) benchmark::DoNotOptimize(s.render());
  state.counters["triangles"] = static_cast<double>(s.plant.triangles.cols());
}
BENCHMARK(BM_RenderDepth)->Unit(benchmark::kMillisecond);

void BM_RenderColour(benchmark::State& state) {  // the z-buffer with what each pixel sees, and its shading
  const Scene& s = scene();
  const SurfaceLook look = s.look();
  for (auto _ : state) {
    const RenderedView v =
        render_view(s.camera, s.nodes, s.plant.triangles, std::nullopt, Eigen::Matrix3Xd(3, 0), 0, 0.1, 3.0);
    benchmark::DoNotOptimize(shade(s.camera, v, s.nodes, s.plant.triangles, Eigen::Matrix3Xd(3, 0), look));
  }
}
BENCHMARK(BM_RenderColour)->Unit(benchmark::kMillisecond);

/// One frame of the cloud tracking; with `texture` (an RGB-D frame), 150 KLT corners followed
/// and pulling the twin too (the same image each time: KLT's tracking and its round trip).
void cloud_tracking_frame(benchmark::State& state, bool icp, bool texture) {
  const Scene& s = scene();
  const Measurement m = frame_of(texture ? s.rgbd() : DepthFrame{s.camera, s.render()});
  Twin t;
  ModelTwin& twin = *t.twin;
  const Mesh& mesh = t.mesh;
  CloudTrackingOptions o;
  o.gain = 4;
  o.icp = icp;
  std::shared_ptr<SurfaceTracker> klt;
#ifdef MSM_HAVE_VISP
  o.texture_points = texture ? 150 : 0;
  if (texture) klt = std::make_shared<KltSurfaceTracker>(o.texture_points);
#endif
  CloudTracking tracking({nearest_node(mesh, {0.08, 0.0625, 0.0625})}, {}, o, klt);
  CloudTimings sum;
  for (auto _ : state) {
    if (tracking.update(m, twin) != PerceptionStatus::kOk) state.SkipWithError("the frame was refused");
    const CloudTimings& t = tracking.timings();
    sum.segment += t.segment, sum.downsample += t.downsample, sum.icp += t.icp;
    sum.correspondences += t.correspondences, sum.texture += t.texture, sum.forces += t.forces;
  }
  const double k = 1e3 / static_cast<double>(state.iterations());
  state.counters["segment_ms"] = sum.segment * k;
  state.counters["voxel_ms"] = sum.downsample * k;
  state.counters["icp_ms"] = sum.icp * k;
  state.counters["corresp_ms"] = sum.correspondences * k;
  state.counters["texture_ms"] = sum.texture * k;
  state.counters["forces_ms"] = sum.forces * k;
  state.counters["points"] = tracking.percept().cloud_points;
  state.counters["texture_points"] = tracking.percept().texture_points;
}
void BM_CloudTrackingFrame(benchmark::State& state) { cloud_tracking_frame(state, state.range(0) != 0, false); }
BENCHMARK(BM_CloudTrackingFrame)->ArgName("icp")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
#ifdef MSM_HAVE_VISP
void BM_CloudTrackingTextureFrame(benchmark::State& state) { cloud_tracking_frame(state, true, true); }
BENCHMARK(BM_CloudTrackingTextureFrame)->Unit(benchmark::kMillisecond);
#endif

#ifdef MSM_HAVE_VISP
/// One RGB-D frame: the three markers found in the colour image (vpDot2), lifted by the
/// depth; the twin at rest predicts them (the object's top pushed down by up to 4 mm).
void BM_ImageMarkersFrame(benchmark::State& state) {
  const Scene& s = scene();
  const Measurement m = frame_of(s.rgbd());
  Twin t;
  std::vector<int> nodes;
  for (const Eigen::Vector3d& q : s.marker_points) nodes.push_back(nearest_node(t.mesh, q));
  ImageMarkers markers(nodes, ImageMarkerOptions{});
  for (auto _ : state)
    if (markers.update(m, *t.twin) != PerceptionStatus::kOk) state.SkipWithError("a marker was not found");
}
BENCHMARK(BM_ImageMarkersFrame)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

/// msm_build_model's single view (thesis 4.1.1): the block at rest on the table seen from
/// 0.6 m above, 1500 nodes; `threads` of the Poisson reconstruction.
void BM_BuildModelSingleView(benchmark::State& state) {
  const Scene& s = scene();
  const PinholeCamera above = camera_looking_down({0.0625, 0.0625, 0.0}, 0.6);
  const std::vector<DepthFrame> frames{
      {above, render_depth(above, s.plant.nodes, s.plant.triangles, TablePlane{0.0, 0.5}, Eigen::Matrix3Xd(3, 0), 0,
                           0.1, 3.0)}};
  BuildModelOptions o;
  o.threads = static_cast<int>(state.range(0));
  BuildModelReport r;
  for (auto _ : state) benchmark::DoNotOptimize(build_model(frames, o, &r));
  state.counters["segment_ms"] = 1e3 * r.seconds_segmentation;
  state.counters["normals_ms"] = 1e3 * r.seconds_normals;
  state.counters["poisson_ms"] = 1e3 * r.seconds_poisson;
  state.counters["mesh_ms"] = 1e3 * r.seconds_meshing;
  state.counters["nodes"] = r.nodes;
}
BENCHMARK(BM_BuildModelSingleView)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK_MAIN();
