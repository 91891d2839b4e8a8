#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>

#include "common/helpers.hpp"
#include "msm/model/mesh.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

double tet_volume(const Mesh& m) {
  double v = 0;
  for (Eigen::Index t = 0; t < m.tetrahedra.cols(); ++t) {
    const Eigen::Vector3d a = m.nodes.col(m.tetrahedra(0, t));
    v += (m.nodes.col(m.tetrahedra(1, t)) - a)
             .dot((m.nodes.col(m.tetrahedra(2, t)) - a).cross(m.nodes.col(m.tetrahedra(3, t)) - a)) /
         6;
  }
  return v;
}

/// Sum over surface triangles of (centroid . normal area) / 3: the divergence theorem gives
/// the enclosed volume only if every face points outward.
double surface_volume(const Mesh& m) {
  double v = 0;
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t) {
    const Eigen::Vector3d a = m.nodes.col(m.triangles(0, t)), b = m.nodes.col(m.triangles(1, t)),
                          c = m.nodes.col(m.triangles(2, t));
    v += a.dot(b.cross(c)) / 6;
  }
  return v;
}

TEST(Mesh, ChainHasConsecutiveSpringsAndEnds) {
  const Mesh m = make_chain(5, 0.4);
  EXPECT_EQ(m.dim, 1);
  EXPECT_EQ(m.num_springs(), 4);
  EXPECT_DOUBLE_EQ(m.nodes(0, 4), 0.4);
  EXPECT_EQ(m.surface_nodes, (std::vector<int>{0, 4}));
}

TEST(Mesh, ThesisDiscHas256NodesAndAClosedContour) {
  const Mesh m = make_disc(0.1, 256);
  EXPECT_EQ(m.dim, 2);
  EXPECT_EQ(m.num_nodes(), 256);
  EXPECT_NEAR(m.nodes.colwise().norm().maxCoeff(), 0.1, 1e-12);
  EXPECT_TRUE((m.nodes.row(2).array() == 0).all());
  double area = 0;
  for (Eigen::Index t = 0; t < m.triangles.cols(); ++t) {
    const Eigen::Vector3d a = m.nodes.col(m.triangles(0, t));
    const double z = (m.nodes.col(m.triangles(1, t)) - a).cross(m.nodes.col(m.triangles(2, t)) - a).z() / 2;
    ASSERT_GT(z, 0) << "triangle " << t << " is not counter-clockwise";
    area += z;
  }
  // A polygon of n_outer sides inscribed in the circle: area = n/2 r^2 sin(2 pi / n).
  const int n_outer = static_cast<int>(m.contour.cols());
  EXPECT_NEAR(area, n_outer / 2.0 * 0.01 * std::sin(2 * M_PI / n_outer), 1e-12);
  std::vector<int> degree(256, 0);
  for (Eigen::Index e = 0; e < m.contour.cols(); ++e) ++degree[m.contour(0, e)], ++degree[m.contour(1, e)];
  for (int n : m.surface_nodes) EXPECT_EQ(degree[n], 2) << "contour node " << n;
  EXPECT_EQ(static_cast<int>(m.surface_nodes.size()), n_outer);
}

struct BlockCase {
  int target;
};
class ThesisBlock : public ::testing::TestWithParam<int> {};

TEST_P(ThesisBlock, HasAboutTheThesisNodeCountAndIsAWatertightTetMesh) {
  const int target = GetParam();
  const Eigen::Vector3d size(0.125, 0.125, 0.0625);
  const Mesh m = make_block(size, target);
  EXPECT_NEAR(m.num_nodes(), target, 0.03 * target);
  EXPECT_TRUE((m.nodes.rowwise().maxCoeff() - size).isZero(1e-15));
  EXPECT_NEAR(tet_volume(m), size.prod(), 1e-15);
  EXPECT_NEAR(surface_volume(m), size.prod(), 1e-15);  // faces all point outward
  // Kuhn split: every interior node has 14 neighbours (6 axis, 6 face diagonals, 2 body).
  const Adjacency adj = adjacency(m.num_nodes(), m.springs);
  const std::set<int> surf(m.surface_nodes.begin(), m.surface_nodes.end());
  for (int n = 0; n < m.num_nodes(); ++n)
    if (!surf.count(n)) ASSERT_EQ(adj.offsets[n + 1] - adj.offsets[n], 14) << "node " << n;
}
INSTANTIATE_TEST_SUITE_P(Thesis, ThesisBlock, ::testing::Values(1542, 7710));

#ifdef MSM_HAVE_TETGEN
TEST(Mesh, HemisphereHasTheRequestedSizeAndShape) {
  const double r = 0.05;
  const Mesh m = make_hemisphere(r, 1000);
  EXPECT_NEAR(m.num_nodes(), 1000, 100);
  const double v = 2.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(tet_volume(m), v, 0.05 * v);
  EXPECT_NEAR(surface_volume(m), tet_volume(m), 1e-12);
  EXPECT_GE(m.nodes.row(2).minCoeff(), -1e-12);
  EXPECT_LE(m.nodes.colwise().norm().maxCoeff(), r * (1 + 1e-9));
}
#endif

TEST(Mesh, FromArraysBuildsSpringsAndSurface) {
  Eigen::Matrix3Xd x(3, 5);
  x << 0, 1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1;
  Eigen::Matrix4Xi t(4, 2);
  t.col(0) << 0, 1, 2, 3;
  t.col(1) << 1, 2, 3, 4;
  const Mesh m = mesh_from_tetrahedra(x, t);
  EXPECT_EQ(m.num_springs(), 9);
  EXPECT_EQ(m.triangles.cols(), 6);
  EXPECT_NEAR(surface_volume(m), tet_volume(m), 1e-15);
}

double signed_volume_of(const Eigen::Matrix3Xd& x, const Eigen::Vector4i& t) {
  return (x.col(t[1]) - x.col(t[0])).cross(x.col(t[2]) - x.col(t[0])).dot(x.col(t[3]) - x.col(t[0])) / 6.0;
}

TEST(Mesh, BadMeshesNameTheOffendingElement) {
  Eigen::Matrix3Xd x(3, 4);
  x << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  Eigen::Matrix4Xi inverted(4, 1);
  inverted << 0, 2, 1, 3;
  // Consistently negative (another simulator's convention): flipped to positive volume.
  const Mesh flipped = mesh_from_tetrahedra(x, inverted);
  EXPECT_NEAR(tet_volume(flipped), 1.0 / 6.0, 1e-15);
  // Mixed orientations: an error naming the odd one out.
  Eigen::Matrix3Xd x2(3, 5);
  x2 << 0, 1, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 0, 1, 1;
  Eigen::Matrix4Xi mixed(4, 2);
  mixed << 0, 1, 1, 2, 2, 3, 3, 4;
  const bool second_negative = signed_volume_of(x2, mixed.col(1)) < 0;
  if (!second_negative) mixed.col(1).tail<2>().reverseInPlace();
  ASSERT_GT(signed_volume_of(x2, mixed.col(0)), 0);
  expect_throw_with<std::invalid_argument>([&] { mesh_from_tetrahedra(x2, mixed); },
                                           {"mixed orientations", "tetrahedron"});
  Mesh bad = flipped;
  bad.tetrahedra = inverted;  // a Mesh built by hand keeps the convention: validate() names it
  expect_throw_with<std::invalid_argument>([&] { validate(bad); }, {"tetrahedron 0", "inverted"});
  Eigen::Matrix4Xi out_of_range(4, 1);
  out_of_range << 0, 1, 2, 7;
  expect_throw_with<std::invalid_argument>([&] { mesh_from_tetrahedra(x, out_of_range); },
                                           {"tetrahedron 0", "node 7", "out of range"});
  Eigen::Matrix3Xd dup = x;
  dup.col(3) = dup.col(1);
  Eigen::Matrix4Xi ok(4, 1);
  ok << 0, 1, 2, 3;
  expect_throw_with<std::invalid_argument>([&] { mesh_from_tetrahedra(dup, ok); }, {"nodes 1 and 3", "duplicates"});

  Mesh chain = make_chain(4, 1.0);
  chain.springs.col(1) << 1, 1;
  expect_throw_with<std::invalid_argument>([&] { validate(chain); }, {"spring 1", "itself"});
  chain = make_chain(4, 1.0);
  chain.nodes.col(2) = chain.nodes.col(1) + Eigen::Vector3d(1e-14, 0, 0);
  chain.nodes(0, 3) = 5.0;
  expect_throw_with<std::invalid_argument>([&] { validate(chain); }, {"nodes 1 and 2", "duplicates"});
  chain = make_chain(4, 1.0);
  chain.springs.conservativeResize(2, 2);  // node 3 is left alone
  expect_throw_with<std::invalid_argument>([&] { validate(chain); }, {"disconnected", "node 3"});
  chain = make_chain(4, 1.0);
  chain.springs.col(2) << 0, 1;
  expect_throw_with<std::invalid_argument>([&] { validate(chain); }, {"springs 0 and 2", "nodes 0 and 1"});
  chain = make_chain(4, 1.0);
  chain.nodes(1, 2) = NAN;
  expect_throw_with<std::invalid_argument>([&] { validate(chain); }, {"node 2", "non-finite"});
  expect_throw_with<std::invalid_argument>([] { make_block({0.1, -1, 0.1}, 100); }, {"size"});
  expect_throw_with<std::invalid_argument>([] { make_disc(0.1, 2); }, {"approx_nodes"});
}

TEST(Mesh, TetgenFilesRoundTripAndBadFilesNameTheLine) {
  const Mesh m = make_block({0.02, 0.02, 0.01}, 60);
  const std::string stem = test::fresh_temp_dir("mesh") + "_block";
  write_tetgen(m, stem);
  const Mesh r = read_tetgen(stem);
  EXPECT_EQ(r.nodes, m.nodes);
  EXPECT_EQ(r.tetrahedra, m.tetrahedra);
  EXPECT_EQ(r.springs, m.springs);
  {
    std::ofstream(stem + "_bad.node") << "# comment\n3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1\n";
    std::ofstream(stem + "_bad.ele") << "1 4 0\n1 1 2 3 4\n";
  }
  expect_throw_with<std::invalid_argument>([&] { read_tetgen(stem + "_bad"); }, {"_bad.node:5", "<x> <y> <z>"});
  expect_throw_with<std::invalid_argument>([&] { read_tetgen(stem + "_missing"); }, {"cannot open", "_missing.node"});
}

TEST(Mesh, HopDistancesCountSprings) {
  const Mesh m = make_chain(6, 1.0);
  EXPECT_EQ(hop_distances(m, {0}), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(hop_distances(m, {0, 5}), (std::vector<int>{0, 1, 2, 2, 1, 0}));
}

}  // namespace
}  // namespace msm
