// Compiled with EIGEN_MAX_ALIGN_BYTES=16 (cpp/CMakeLists.txt): see pcl_bridge.hpp.
#include "pcl_bridge.hpp"

#include <pcl/features/normal_3d.h>
#include <pcl/filters/uniform_sampling.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>
#include <pcl/surface/poisson.h>

#include <algorithm>
#include <limits>

#if !defined(EIGEN_MAX_ALIGN_BYTES) || EIGEN_MAX_ALIGN_BYTES != 16
#error "pcl_bridge.cpp must be compiled with EIGEN_MAX_ALIGN_BYTES=16 (PCL's alignment)"
#endif

namespace msm::pclb {

namespace {
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr cloud_of(const Points& xyz) {
  Cloud::Ptr c(new Cloud);
  c->resize(xyz.size() / 3);
  for (size_t i = 0; i < c->size(); ++i) (*c)[i] = pcl::PointXYZ(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return c;
}

Points points_of(const Cloud& c) {
  Points p(3 * c.size());
  for (size_t i = 0; i < c.size(); ++i) p[3 * i] = c[i].x, p[3 * i + 1] = c[i].y, p[3 * i + 2] = c[i].z;
  return p;
}
}  // namespace

Points voxel_grid(const Points& xyz, float leaf) {
  if (xyz.empty()) return {};
  Cloud out;
  pcl::VoxelGrid<pcl::PointXYZ> g;
  g.setInputCloud(cloud_of(xyz));
  g.setLeafSize(leaf, leaf, leaf);
  g.filter(out);
  return points_of(out);
}

Points uniform_sampling(const Points& xyz, float leaf) {
  if (xyz.empty()) return {};
  Cloud out;
  pcl::UniformSampling<pcl::PointXYZ> us;
  us.setInputCloud(cloud_of(xyz));
  us.setRadiusSearch(leaf);
  us.filter(out);
  return points_of(out);
}

bool ransac_plane(const Points& xyz, double threshold, int iterations, double coef[4], int& inliers) {
  inliers = 0;
  if (xyz.size() < 9) return false;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(threshold);
  seg.setMaxIterations(iterations);
  seg.setInputCloud(cloud_of(xyz));
  pcl::ModelCoefficients m;
  pcl::PointIndices in;
  seg.segment(in, m);
  if (m.values.size() != 4) return false;
  for (int k = 0; k < 4; ++k) coef[k] = m.values[size_t(k)];
  inliers = static_cast<int>(in.indices.size());
  return true;
}

std::vector<int> largest_cluster(const Points& xyz, double tolerance) {
  if (xyz.empty()) return {};
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(tolerance);
  ec.setMinClusterSize(1);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(cloud_of(xyz));
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  if (clusters.empty()) return {};
  const auto best = std::max_element(clusters.begin(), clusters.end(),
                                     [](const auto& a, const auto& b) { return a.indices.size() < b.indices.size(); });
  return std::vector<int>(best->indices.begin(), best->indices.end());
}

Points convex_hull_2d(const Points& xyz) {
  if (xyz.size() < 9) return {};
  Cloud out;
  std::vector<pcl::Vertices> polygons;
  pcl::ConvexHull<pcl::PointXYZ> ch;
  ch.setDimension(2);
  ch.setInputCloud(cloud_of(xyz));
  ch.reconstruct(out, polygons);
  return points_of(out);
}

Points normals(const Points& xyz, int k) {
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setSearchMethod(tree);
  ne.setKSearch(k);
  ne.setInputCloud(cloud_of(xyz));
  pcl::PointCloud<pcl::Normal> n;
  ne.compute(n);
  Points out(3 * n.size());
  for (size_t i = 0; i < n.size(); ++i)
    out[3 * i] = n[i].normal_x, out[3 * i + 1] = n[i].normal_y, out[3 * i + 2] = n[i].normal_z;
  return out;
}

void poisson(const std::vector<float>& xyzn, int depth, double samples_per_node, int threads, Points& vertices,
             std::vector<int>& triangles) {
  pcl::PointCloud<pcl::PointNormal>::Ptr in(new pcl::PointCloud<pcl::PointNormal>);
  in->resize(xyzn.size() / 6);
  for (size_t i = 0; i < in->size(); ++i) {
    pcl::PointNormal& p = (*in)[i];
    p.x = xyzn[6 * i], p.y = xyzn[6 * i + 1], p.z = xyzn[6 * i + 2];
    p.normal_x = xyzn[6 * i + 3], p.normal_y = xyzn[6 * i + 4], p.normal_z = xyzn[6 * i + 5];
  }
  pcl::Poisson<pcl::PointNormal> ps;
  ps.setDepth(depth);
  ps.setSamplesPerNode(float(samples_per_node));
  ps.setThreads(std::max(1, threads));
  ps.setInputCloud(in);
  pcl::PointCloud<pcl::PointNormal> v;
  std::vector<pcl::Vertices> polygons;
  ps.reconstruct(v, polygons);
  vertices.resize(3 * v.size());
  for (size_t i = 0; i < v.size(); ++i)
    vertices[3 * i] = v[i].x, vertices[3 * i + 1] = v[i].y, vertices[3 * i + 2] = v[i].z;
  triangles.clear();
  for (const pcl::Vertices& poly : polygons)
    for (size_t k = 2; k < poly.vertices.size(); ++k) {
      triangles.push_back(int(poly.vertices[0]));
      triangles.push_back(int(poly.vertices[k - 1]));
      triangles.push_back(int(poly.vertices[k]));
    }
}

bool write_pcd(const std::string& path, int width, int height, const Points& xyz, const float origin[3],
               const float q[4], const std::vector<std::uint8_t>* rgb) {
  const auto save = [&](auto& cloud) {
    cloud.is_dense = false;
    cloud.sensor_origin_ << origin[0], origin[1], origin[2], 0;
    cloud.sensor_orientation_ = Eigen::Quaternionf(q[0], q[1], q[2], q[3]);
    return pcl::io::savePCDFileBinaryCompressed(path, cloud) == 0;
  };
  if (rgb) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud(static_cast<uint32_t>(width), static_cast<uint32_t>(height));
    if (rgb->size() != 3 * cloud.size()) return false;
    for (size_t i = 0; i < cloud.size(); ++i) {
      pcl::PointXYZRGB& p = cloud[i];
      p.x = xyz[3 * i], p.y = xyz[3 * i + 1], p.z = xyz[3 * i + 2];
      p.r = (*rgb)[3 * i], p.g = (*rgb)[3 * i + 1], p.b = (*rgb)[3 * i + 2];
    }
    return save(cloud);
  }
  Cloud cloud(static_cast<uint32_t>(width), static_cast<uint32_t>(height));
  for (size_t i = 0; i < cloud.size(); ++i) cloud[i] = pcl::PointXYZ(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  return save(cloud);
}

bool read_pcd(const std::string& path, int& width, int& height, Points& xyz, std::vector<std::uint8_t>* rgb) {
  if (rgb) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    if (pcl::io::loadPCDFile(path, cloud) != 0) return false;
    width = static_cast<int>(cloud.width), height = static_cast<int>(cloud.height);
    xyz.resize(3 * cloud.size());
    rgb->resize(3 * cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      const pcl::PointXYZRGB& p = cloud[i];
      xyz[3 * i] = p.x, xyz[3 * i + 1] = p.y, xyz[3 * i + 2] = p.z;
      (*rgb)[3 * i] = p.r, (*rgb)[3 * i + 1] = p.g, (*rgb)[3 * i + 2] = p.b;
    }
    return true;
  }
  Cloud cloud;
  if (pcl::io::loadPCDFile(path, cloud) != 0) return false;
  width = static_cast<int>(cloud.width), height = static_cast<int>(cloud.height);
  xyz = points_of(cloud);
  return true;
}

}  // namespace msm::pclb
