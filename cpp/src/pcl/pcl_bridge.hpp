#pragma once
// The library's one door to PCL. Debian's PCL is compiled for generic x86-64, where Eigen
// aligns to 16 bytes; the msm libraries are compiled with -march=native, where Eigen aligns
// to up to 64 and allocates with its own aligned malloc. A PCL object or point vector
// allocated on one side and freed on the other corrupts the heap (AddressSanitizer showed it
// for RANSAC). So every PCL call is made in pcl_bridge.cpp, compiled as PCL is (generic
// x86-64, EIGEN_MAX_ALIGN_BYTES=16: with -march=native kept, its VoxelGrid crashed), and
// only std types cross this header.
#include <cstdint>
#include <string>
#include <vector>

namespace msm::pclb {

/// Points as x, y, z triples (3 P floats).
using Points = std::vector<float>;

/// PCL's VoxelGrid (the centroid of each voxel of side `leaf`, m).
Points voxel_grid(const Points& xyz, float leaf);
/// PCL's UniformSampling: of each voxel of side `leaf`, the input point nearest its centre.
Points uniform_sampling(const Points& xyz, float leaf);
/// PCL's RANSAC plane (SACSegmentation, its fixed seed, coefficients optimised): a x + b y +
/// c z + d = 0 in `coef`, the inlier count in `inliers`; false when no plane was found.
bool ransac_plane(const Points& xyz, double threshold, int iterations, double coef[4], int& inliers);
/// PCL's EuclideanClusterExtraction: the indices of the largest cluster.
std::vector<int> largest_cluster(const Points& xyz, double tolerance);
/// PCL's ConvexHull (qhull) in two dimensions of points with z = 0: the hull's vertices in order.
Points convex_hull_2d(const Points& xyz);
/// PCL's NormalEstimation from `k` nearest neighbours (kd-tree): nx, ny, nz per point (NaN
/// where undefined), not oriented.
Points normals(const Points& xyz, int k);
/// PCL's Poisson reconstruction of oriented points (x, y, z, nx, ny, nz per point) at octree
/// `depth` with at least `samples_per_node` points in a leaf, on `threads` threads: the
/// surface's vertices and its triangles (3 indices each; polygons fanned).
void poisson(const std::vector<float>& xyz_normals, int depth, double samples_per_node, int threads, Points& vertices,
             std::vector<int>& triangles);
/// An organised cloud (width x height, NaN where invalid) as a binary compressed PCD with the
/// sensor's origin and orientation (quaternion w, x, y, z). False when it cannot be written.
/// With `rgb` (3 bytes a point), an XYZRGB cloud.
bool write_pcd(const std::string& path, int width, int height, const Points& xyz, const float origin[3],
               const float quaternion_wxyz[4], const std::vector<std::uint8_t>* rgb = nullptr);
/// A PCD's cloud: false when it cannot be read. With `rgb`, its colours too (the file must be
/// XYZRGB).
bool read_pcd(const std::string& path, int& width, int& height, Points& xyz, std::vector<std::uint8_t>* rgb = nullptr);

}  // namespace msm::pclb
