// The sensor stage: the marker tracker and frame loss on any sensor (with a fake sensor).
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

TEST(MarkerSensor, NoiseIsBoundedSeededStampedAndDelayed) {
  SensorOptions o;
  o.noise = NoiseType::kUniform;
  o.amplitude = 4e-4;
  o.seed = 7;
  MarkerNoise a(o), b(o);
  const Eigen::Matrix3Xd truth = Eigen::Matrix3Xd::Random(3, 4);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const Measurement ma = a.apply(truth, k), mb = b.apply(truth, k);
    ASSERT_TRUE(ma.valid && mb.valid);
    EXPECT_EQ(ma.markers, mb.markers);  // same seed, same noise
    EXPECT_EQ(ma.stamp, k);
    worst = std::max(worst, (ma.markers - truth).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 4e-4);
  EXPECT_GT(worst, 3e-4);
  o.noise = NoiseType::kNone;
  o.latency = 2;
  MarkerNoise late(o);
  EXPECT_FALSE(late.apply(truth, 0).valid);
  EXPECT_FALSE(late.apply(2 * truth, 1).valid);
  const Measurement m = late.apply(3 * truth, 2);
  EXPECT_EQ(m.markers, truth);  // the first one, two periods late, with its own stamp
  EXPECT_EQ(m.stamp, 0);
  o.latency = 0;
  o.dropout = 0.5;
  MarkerNoise lossy(o);
  int lost = 0;
  for (int k = 0; k < 1000; ++k) lost += !lossy.apply(truth, k).valid;
  EXPECT_NEAR(lost, 500, 60);
  o.dropout = 1.0;
  expect_throw_with<std::invalid_argument>([&] { MarkerNoise bad(o); }, {"sensor.dropout"});
}
/// A fake sensor: every frame valid, its stamp the time asked, one marker at (t, 0, 0).
class ClockSensor : public Sensor {
 public:
  Measurement acquire(double t) override {
    Measurement m;
    m.stamp = t;
    m.valid = true;
    m.markers = Eigen::Matrix3Xd::Zero(3, 1);
    m.markers(0, 0) = t;
    ++acquired;
    return m;
  }
  void reset() override { ++resets; }
  int acquired = 0, resets = 0;
};
TEST(FrameLoss, AnySensorLosesAndDelaysFramesAsTheMarkerTrackerDoes) {
  // sensor.dropout and sensor.latency on a sensor that is not the marker tracker (the
  // depth cameras, a user's own): the same rule, seeded, the stamps kept.
  const auto inner = std::make_shared<ClockSensor>();
  CellConfig c;
  EXPECT_EQ(with_frame_loss(inner, c), inner);  // nothing to apply: the sensor itself
  c.sensor.latency = 2;
  const std::shared_ptr<Sensor> late = with_frame_loss(inner, c);
  ASSERT_NE(late, inner);
  EXPECT_FALSE(late->acquire(0).valid);
  EXPECT_FALSE(late->acquire(1).valid);
  const Measurement m = late->acquire(2);
  EXPECT_TRUE(m.valid);
  EXPECT_EQ(m.stamp, 0);  // the first frame, two periods late, with its own stamp
  EXPECT_EQ(m.markers(0, 0), 0);
  late->reset();
  EXPECT_EQ(inner->resets, 1);
  EXPECT_FALSE(late->acquire(3).valid);  // the delay fills again after a reset
  c.sensor.latency = 0;
  c.sensor.dropout = 0.5;
  c.sensor.seed = 3;
  const std::shared_ptr<Sensor> lossy = with_frame_loss(inner, c), again = with_frame_loss(inner, c);
  int lost = 0, same = 0;
  for (int k = 0; k < 1000; ++k) {
    const bool a = lossy->acquire(k).valid, b = again->acquire(k).valid;
    lost += !a;
    same += a == b;
  }
  EXPECT_NEAR(lost, 500, 60);
  EXPECT_EQ(same, 1000);  // seeded: the same config loses the same frames
  c.sensor.dropout = 1.0;
  expect_throw_with<std::invalid_argument>([&] { with_frame_loss(inner, c); }, {"sensor.dropout"});
}

}  // namespace
}  // namespace msm
