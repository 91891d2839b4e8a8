// msm_build_model: the object's MSM mesh from depth frames (thesis 4.1.1).
//   msm_build_model --frames DIR [--acquisition K] --out STEM [options]
//     frames recorded by sensor.record (or a real camera's, in that layout)
//   msm_build_model --config CONFIG.yaml --out STEM [options]
//     the config's simulated cameras (sensor.cameras, sensor.noise...; one view from above
//     by default) see its plant at rest on a table
// Writes STEM.node / STEM.ele (TetGen), which a config reads as model.file (or object.file
// with object.shape file), and prints what each part found and took.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#ifdef MSM_HAVE_PCL
#include <cstdlib>

#include "command_line.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/core/check.hpp"
#include "msm/pcl/cloud_tracking.hpp"
#include "msm/pcl/frames.hpp"
#include "msm/pcl/model_building.hpp"
#include "msm/sim/depth_camera.hpp"
#include "msm/sim/world.hpp"
#endif

namespace {
void usage(FILE* f) {
  std::fprintf(f,
               "usage: msm_build_model (--frames DIR [--acquisition K] | --config CONFIG.yaml) --out STEM\n"
               "                       [--nodes N] [--voxel M] [--poisson-depth D] [--poisson-samples S]\n"
               "                       [--neighbours K]\n"
               "  --frames DIR         depth frames recorded with sensor.record (index.txt and PCD files)\n"
               "  --acquisition K      which recorded acquisition (default 0)\n"
               "  --config FILE        render the config's simulated cameras seeing its plant at rest on a table\n"
               "  --out STEM           writes STEM.node and STEM.ele (a config's model.file)\n"
               "  --nodes N            target node count (default 1500; about, within 5 %% in the tests)\n"
               "  --voxel M            voxel grid, m (default 0.003)\n"
               "  --poisson-depth D    Poisson octree depth (default 7)\n"
               "  --poisson-samples S  fewest points in a Poisson leaf (default 3; more: smoother, faster)\n"
               "  --neighbours K       neighbours of the normal estimation (default 75)\n"
               "  Exit status: 0 done, 2 bad usage or input (one line naming it), 3 a failure while running.\n");
}
}  // namespace

int main([[maybe_unused]] int argc, [[maybe_unused]] char** argv) {
#ifndef MSM_HAVE_PCL
  return msm::app::built_without("msm_build_model", "PCL", "MSM_WITH_PCL");
#else
  return msm::app::run("msm_build_model", argc, argv, usage, [](msm::app::CommandLine& a) {
    msm::BuildModelOptions o;
    const std::string frames_dir = a.text("--frames", ""), config = a.text("--config", ""), out = a.text("--out");
    const int acquisition = a.integer("--acquisition", 0, 0, 1 << 30);
    o.nodes = a.integer("--nodes", o.nodes, 4, 5000000);
    o.voxel = a.number("--voxel", o.voxel, 0, 1);
    o.poisson_depth = a.integer("--poisson-depth", o.poisson_depth, 1, 16);
    o.poisson_samples_per_node = a.number("--poisson-samples", o.poisson_samples_per_node, 0, 1e6);
    o.normal_neighbours = a.integer("--neighbours", o.normal_neighbours, 3, 100000);
    a.done();
    if (frames_dir.empty() == config.empty())
      throw msm::app::UsageError("give either --frames DIR or --config CONFIG.yaml");
    std::vector<msm::DepthFrame> frames;
    if (!frames_dir.empty()) {
      msm::FrameReplay replay(frames_dir);
      MSM_CHECK_ARG(acquisition >= 0 && static_cast<size_t>(acquisition) < replay.size(), "--acquisition: ", frames_dir,
                    " holds ", replay.size(), " acquisitions, ", acquisition, " asked");
      msm::Measurement m;
      for (int k = 0; k <= acquisition; ++k) m = replay.acquire(0.0);
      frames = m.frames;
    } else {
      msm::register_pcl_stages();
      const msm::CellConfig c = msm::load_config(config);
      const msm::Cell cell = msm::build_cell(c);
      MSM_CHECK_ARG(cell.plant_mesh.dim == 3, "--config: '", config, "' has a ", cell.plant_mesh.dim,
                    "D object; a volume is built from a 3D one");
      // The object rests on its support: the plant's table, or one under its lowest node.
      const double floor = cell.plant_mesh.nodes.row(2).minCoeff();
      cell.world->set_scene(cell.plant_mesh.triangles, c.plant.params.table.value_or(msm::TablePlane{floor, 0.5}));
      msm::DepthCameraOptions d = c.sensor.depth;
      d.seed = c.sensor.seed;
      d.tool_radius = 0;  // the model is built before the tools grasp the object
      d.cameras.clear();
      for (const msm::CameraConfig& cam : c.sensor.cameras) d.cameras.push_back(cam.camera());
      frames = msm::DepthCamera(cell.world, d).acquire(0.0).frames;
    }
    msm::BuildModelReport r;
    const msm::Mesh mesh = msm::build_model(frames, o, &r);
    msm::write_tetgen(mesh, out);
    std::printf("%zu frame(s), %d valid points; support plane %.4f %.4f %.4f %.4f (%d inliers)\n", frames.size(),
                r.cloud_points, r.plane(0), r.plane(1), r.plane(2), r.plane(3), r.plane_inliers);
    std::printf("object: %d points (+%d closing the prism), footprint %.1f cm^2, height %.1f mm\n", r.object_points,
                r.closure_points, r.hull_area * 1e4, r.height * 1e3);
    std::printf(
        "Poisson: %d vertices, %d triangles; mesh: %d nodes (%d on the surface), %d tetrahedra, spacing %.1f mm, "
        "volume %.1f cm^3\n",
        r.poisson_vertices, r.poisson_triangles, r.nodes, r.surface_samples, r.tetrahedra, r.spacing * 1e3,
        r.volume * 1e6);
    std::printf("time: %.2f s (segmentation %.2f, normals %.2f, Poisson %.2f, meshing %.2f)\n", r.seconds,
                r.seconds_segmentation, r.seconds_normals, r.seconds_poisson, r.seconds_meshing);
    std::printf("written: %s.node, %s.ele (in a config: model: {file: %s})\n", out.c_str(), out.c_str(), out.c_str());
    return 0;
  });
#endif
}
