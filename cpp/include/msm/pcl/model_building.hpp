#pragma once
/// @file The object's model from depth frames (thesis 4.1.1; the msm_build_model app).
///
/// From one or several calibrated views of an object resting on a plane (a table):
///  1. the frames' valid points in the control frame (invalid depth dropped), PCL's voxel grid;
///  2. the support plane by RANSAC (PCL's SACSegmentation), its normal toward the cameras;
///  3. the object: the largest Euclidean cluster (PCL) above the plane; the convex hull of its
///     points projected on the plane (PCL's ConvexHull, qhull); the prism over that hull
///     extracts the object's points of every frame at full resolution, then voxelised;
///  4. normals from k = 75 neighbours (PCL's NormalEstimation), each turned toward a camera
///     that sees the point;
///  5. the hidden part closed by the prism: the plane inside the hull (normals into the
///     table) and, where the seen surface ends above the plane at the hull's boundary, the
///     prism's wall up to it (the object is taken to fill its prism below what the cameras
///     see: exact for a view from above of an object without overhangs);
///  6. Poisson reconstruction (PCL's Poisson) of the oriented points: a closed surface;
///  7. the volume mesh: the Poisson surface's vertices trimmed to the prism (and those within
///     1.5 voxels of its plane, or of a wall and 1.5 voxels below its top, moved onto it:
///     Poisson rounds the closure's edges; that band counts as inside too) and sampled at a
///     spacing h, interior points on a jittered grid of spacing h inside both the surface
///     and the prism, their Delaunay tetrahedra (TetGen) carved to the inside, the largest
///     connected part kept; h chosen so that the node count before the carving comes within
///     4 % of the target (the built meshes: within 5 %);
///  8. the mesh (springs on the tetrahedra's edges) in the control frame, written as TetGen
///     files that a config reads with object.shape file.
/// Each refusal is a std::invalid_argument naming what is missing (no valid depth, no
/// support plane, nothing on it, an object leaving a view, too few points, a degenerate
/// hull, no closed surface).
#include <Eigen/Core>
#include <vector>

#include "msm/model/mesh.hpp"
#include "msm/sensor/depth.hpp"

namespace msm {

struct BuildModelOptions {
  int nodes = 1500;                     ///< target node count of the volume mesh (about: within 5 % in the tests)
  double voxel = 0.003;                 ///< m: voxel grid of the clouds (and the closure's spacing)
  double plane_threshold = 0.004;       ///< m: RANSAC's inlier distance for the support plane
  double min_height = 0.005;            ///< m: an object point is at least this far above the plane
  double max_height = 0.5;              ///< m: and at most this far (beyond: not the object)
  double cluster_tolerance = 0.01;      ///< m: the object is the largest cluster of points this close
  int normal_neighbours = 75;           ///< k of the normal estimation (thesis 4.1.1)
  int poisson_depth = 7;                ///< octree depth of the Poisson reconstruction
  double poisson_samples_per_node = 3;  ///< fewest points in a Poisson leaf (more: smoother and faster)
  int min_object_points = 200;          ///< fewer points on the object (after the voxel grid): refused
  int border = 2;                       ///< pixels: an object point this close to an image border is cut by it
  int threads = 0;                      ///< threads of the Poisson reconstruction (0: every core)
};

/// What each part found, and its time (s).
struct BuildModelReport {
  int cloud_points = 0;                             ///< valid points of all frames
  int plane_inliers = 0;                            ///< of the voxelised cloud
  Eigen::Vector4d plane = Eigen::Vector4d::Zero();  ///< n . x + d = 0, |n| = 1, n toward the cameras
  int object_points = 0;                            ///< voxelised object points (with normals)
  int closure_points = 0;                           ///< points added on the plane and the prism's walls
  double hull_area = 0;                             ///< m^2
  double height = 0;                                ///< m: the object's highest point above the plane
  int poisson_vertices = 0, poisson_triangles = 0;
  double spacing = 0;  ///< m: the node spacing h
  int surface_samples = 0, interior_points = 0;
  int nodes = 0, tetrahedra = 0;
  double volume = 0;  ///< m^3
  double seconds_segmentation = 0, seconds_normals = 0, seconds_poisson = 0, seconds_meshing = 0, seconds = 0;
};

/// Checks the options (messages name the option).
void check_build_options(const BuildModelOptions& options);

/// The object's volume mesh from `frames` (one or several cameras, poses in the control frame;
/// the mesh comes in that frame). Throws std::invalid_argument naming the problem.
Mesh build_model(const std::vector<DepthFrame>& frames, const BuildModelOptions& options = {},
                 BuildModelReport* report = nullptr);

/// Volume of a tetrahedral mesh, m^3.
double mesh_volume(const Mesh& mesh);

/// Symmetric Hausdorff distance between the surfaces (triangles) of two meshes, m: the
/// largest distance from a point of one surface to the other, over both surfaces sampled at
/// `spacing` (m; every vertex and points on every triangle).
double surface_hausdorff(const Mesh& a, const Mesh& b, double spacing);

}  // namespace msm
