#pragma once
/// @file Mesh of a mass-spring model: nodes, springs and the cells they come from.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace msm {

/// Geometry and topology of an object. Positions are always stored in 3D (metres, one
/// column per node); a planar mesh (dim = 2) lies in z = 0, a chain (dim = 1) on the x axis.
/// Indices are 0-based node indices.
struct Mesh {
  int dim = 3;                     ///< 1 (chain), 2 (planar) or 3 (volumetric)
  Eigen::Matrix3Xd nodes;          ///< rest positions, 3 x N, m
  Eigen::Matrix2Xi springs;        ///< 2 x S node pairs, i < j
  Eigen::Matrix4Xi tetrahedra;     ///< 4 x T volume cells (3D), positive orientation
  Eigen::Matrix3Xi triangles;      ///< 3 x F: surface triangles (3D, outward) or cells (2D)
  Eigen::Matrix2Xi contour;        ///< 2 x E boundary edges of a planar mesh (2D)
  std::vector<int> surface_nodes;  ///< sorted: nodes on the surface (3D) or contour (2D); both ends (1D)

  int num_nodes() const { return static_cast<int>(nodes.cols()); }
  int num_springs() const { return static_cast<int>(springs.cols()); }
};

/// Checks a mesh and throws std::invalid_argument naming the first offending element:
/// out-of-range index, duplicate nodes (closer than 1e-9 of the bounding box), zero-length
/// spring, repeated spring, inverted or flat tetrahedron, disconnected parts, non-finite
/// coordinate.
void validate(const Mesh& mesh);

/// Hop distance (in springs) from the nearest of `sources` to every node; -1 if unreachable.
std::vector<int> hop_distances(const Mesh& mesh, const std::vector<int>& sources);

/// Node adjacency in compressed rows: neighbours of n are adj[offsets[n] .. offsets[n+1]).
struct Adjacency {
  std::vector<int> offsets, neighbours;
};
Adjacency adjacency(int num_nodes, const Eigen::Matrix2Xi& springs);

/// Unique edges of cells (tetrahedra: 4 x T, triangles: 3 x F), sorted, i < j.
Eigen::Matrix2Xi unique_edges(const Eigen::MatrixXi& cells);

/// Index of the mesh node nearest to `point` (m).
int nearest_node(const Mesh& mesh, const Eigen::Vector3d& point);

// ---- builders ---------------------------------------------------------------------------

/// 1D chain of `num_nodes` nodes on the x axis from 0 to `length` (m).
Mesh make_chain(int num_nodes, double length);

/// Planar disc of `radius` (m) centred at the origin with about `approx_nodes` nodes on
/// concentric rings, triangulated; springs on triangle edges; contour = outer ring.
Mesh make_disc(double radius, int approx_nodes);

/// Tetrahedral block [0,sx] x [0,sy] x [0,sz] (m) on a regular grid split into 6
/// tetrahedra per cell (Kuhn split, springs on tetrahedron edges). The grid size is chosen
/// to come closest to `approx_nodes` with near-cubic cells.
Mesh make_block(const Eigen::Vector3d& size, int approx_nodes);

/// Block from explicit grid counts (nx x ny x nz nodes, each >= 2).
Mesh make_block_grid(const Eigen::Vector3d& size, int nx, int ny, int nz);

/// Solid hemisphere of `radius` (m), flat face on z = 0, dome up, about `approx_nodes`
/// nodes. Requires TetGen (MSM_HAVE_TETGEN); throws std::runtime_error otherwise.
Mesh make_hemisphere(double radius, int approx_nodes);

/// The Delaunay tetrahedra (4 x T, positively oriented) of points (3 x N, N >= 4, not all
/// coplanar): TetGen without a boundary, so they fill the points' convex hull (the model
/// builder carves them to the object). Requires TetGen; throws std::runtime_error otherwise
/// and std::invalid_argument on too few or degenerate points.
Eigen::Matrix4Xi delaunay_tetrahedra(const Eigen::Matrix3Xd& points);

/// Volumetric mesh from nodes (3 x N) and tetrahedra (4 x T): springs on tetrahedron
/// edges, surface from faces used once. Validated. Our convention is positive volume
/// ((x1 - x0) x (x2 - x0)) . (x3 - x0) > 0; a mesh whose tetrahedra are all negatively
/// oriented is flipped (nodes 2 and 3 swapped), mixed orientations are an error.
Mesh mesh_from_tetrahedra(const Eigen::Matrix3Xd& nodes, const Eigen::Matrix4Xi& tetrahedra);

/// Planar mesh from nodes (3 x N, z = 0 or 2 x N) and triangles (3 x F). Validated.
Mesh mesh_from_triangles(const Eigen::MatrixXd& nodes, const Eigen::Matrix3Xi& triangles);

/// Reads TetGen files `<stem>.node` and `<stem>.ele` (0- or 1-based, as the file says).
/// Errors name the file and line.
Mesh read_tetgen(const std::string& stem);

/// Points (3 x K, m) from a file: a TetGen `.node` file (every node of a mesh), or a text
/// file of one point per line, 'x y z' separated by spaces, commas or tabs ('#' starts a
/// comment; .xyz, .csv, .txt). Errors name the file and line.
Eigen::Matrix3Xd read_points(const std::string& path);
/// Writes points (3 x K) as such a text file, full precision.
void write_points(const Eigen::Ref<const Eigen::Matrix3Xd>& points, const std::string& path);

/// Writes TetGen files `<stem>.node` and `<stem>.ele` (0-based).
void write_tetgen(const Mesh& mesh, const std::string& stem);

}  // namespace msm
