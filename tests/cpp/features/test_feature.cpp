// The Feature interface: points and a fake nonlinear feature against finite differences.
#define MSM_TEST_CELL
#include "common/fakes.hpp"
#include "common/finite_difference.hpp"
#include "common/helpers.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/registries.hpp"
#include "msm/model/stiffness.hpp"
#include "msm/sensor/frame_loss.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

TEST(Features, JacobiansMatchFiniteDifferences) {
  const Eigen::Matrix3Xd x = Eigen::Matrix3Xd::Random(3, 4);
  test::expect_feature_jacobian_matches_fd(PointFeature(3, {1, 2, 3, 4}), x);
  test::expect_feature_jacobian_matches_fd(PointFeature(2, {1, 2, 3, 4}), x);
  test::expect_feature_jacobian_matches_fd(test::CentroidFeature({1, 2, 3, 4}), x);
  const PointFeature f(3, {5, 6});
  Percept p{0, true, Eigen::Matrix3Xd::Random(3, 2)};
  EXPECT_EQ(f.measure(p), stack_points(p.points, 3));
  EXPECT_EQ(unstack_points(stack_points(p.points, 3), 3), p.points);
  expect_throw_with<std::invalid_argument>([] { PointFeature(4, {1}); }, {"dim must be 2 or 3"});
}

}  // namespace
}  // namespace msm
