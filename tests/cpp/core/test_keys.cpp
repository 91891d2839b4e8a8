// Options that describe their keys (msm/core/keys.hpp): every stage's defaults within the
// ranges they declare, check_keys naming the struct and the key, the schema filing them.
#include <set>
#include <string>
#include <vector>

#include "common/helpers.hpp"
#include "msm/cell/config.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/core/keys.hpp"
#include "msm/perception/perception.hpp"
#include "msm/safety/safety_filter.hpp"

namespace msm {
namespace {

using test::expect_throw_with;

/// Collects the key names a struct declares, and whether each field key has a doc.
struct NameCollector {
  std::vector<std::string> names;
  bool all_documented = true;
  void note(const char* n, const char* doc) {
    names.emplace_back(n);
    all_documented = all_documented && doc && *doc;
  }
  template <typename F>
  void number(const char* n, F, Range r, const char*, const char* doc) {
    EXPECT_LE(r.lo, r.hi) << n;
    note(n, doc);
  }
  template <typename F>
  void integer(const char* n, F, int lo, int hi, const char* doc) {
    EXPECT_LE(lo, hi) << n;
    note(n, doc);
  }
  template <typename F>
  void boolean(const char* n, F, const char* doc) {
    note(n, doc);
  }
  template <typename F>
  void text(const char* n, F, const char* doc) {
    note(n, doc);
  }
  template <typename F>
  void vec3(const char* n, F, const char*, const char* doc) {
    note(n, doc);
  }
  void custom(const char* n, const char*, const char*, const char*, const char* doc) { note(n, doc); }
};

template <typename T>
void expect_sound_keys(const char* what) {
  SCOPED_TRACE(what);
  EXPECT_NO_THROW(check_keys(T{}, what)) << "its defaults must lie within the ranges it declares";
  NameCollector v;
  T::keys(v);
  EXPECT_FALSE(v.names.empty());
  EXPECT_EQ(std::set<std::string>(v.names.begin(), v.names.end()).size(), v.names.size()) << "a key twice";
  EXPECT_TRUE(v.all_documented);
}

TEST(Keys, EveryStagesDefaultsLieInTheRangesItDeclares) {
  expect_sound_keys<PAOptions>("PAOptions");
  expect_sound_keys<MpcOptions>("MpcOptions");
  expect_sound_keys<EstimatorOptions>("EstimatorOptions");
  expect_sound_keys<PidOptions>("PidOptions");
  expect_sound_keys<ModelParams>("ModelParams");
  expect_sound_keys<FemMaterial>("FemMaterial");
  expect_sound_keys<SafetyOptions>("SafetyOptions");
  expect_sound_keys<IdentifyOptions>("IdentifyOptions");
  expect_sound_keys<OnlineIdentifyOptions>("OnlineIdentifyOptions");
  expect_sound_keys<SensorOptions>("SensorOptions");
  expect_sound_keys<DepthCameraOptions>("DepthCameraOptions");
  expect_sound_keys<MarkerCorrection>("MarkerCorrection");
  expect_sound_keys<CloudTrackingOptions>("CloudTrackingOptions");
  expect_sound_keys<ImageMarkerOptions>("ImageMarkerOptions");
  expect_sound_keys<RunOptions>("RunOptions");
}

TEST(Keys, CheckKeysNamesTheStructTheKeyAndTheRange) {
  PAOptions pa;
  pa.gain = 0;
  expect_throw_with<std::invalid_argument>([&] { check_keys(pa, "PAOptions"); },
                                           {"PAOptions: gain must be finite and > 0", "got 0"});
  pa = {};
  pa.pinv_damping = std::nan("");
  expect_throw_with<std::invalid_argument>([&] { check_keys(pa, "PAOptions"); }, {"PAOptions: pinv_damping", "nan"});
  pa = {};
  pa.threads = 0;
  expect_throw_with<std::invalid_argument>([&] { check_keys(pa, "PAOptions"); },
                                           {"PAOptions: threads", "[1, 64]", "got 0"});
  SafetyOptions s;
  s.watchdog_periods = 0;
  expect_throw_with<std::invalid_argument>([&] { SafetyFilter(s, ControlClock(), 1); },
                                           {"SafetyOptions: watchdog_periods", "[1, 100000]"});
}

TEST(Keys, TheSchemaFilesAStructsKeysUnderItsPrefixAndNames) {
  // The same field, read from its YAML path (prefix, rename) and written back there.
  const CellConfig c = parse_config(
      "controller: {mpc_horizon: 7, gain: 1.5, rho: 10}\n"
      "sensor: {depth_noise: 0.002, tool_radius: 0.01}\n"
      "perception: {marker_colour: [0, 255, 0]}\n"
      "identify: {online_every: 3, fit_damping: false}\n");
  EXPECT_EQ(c.controller.mpc.horizon, 7);
  EXPECT_EQ(c.controller.pa.gain, 1.5);
  EXPECT_EQ(c.controller.clock.rho, 10);
  EXPECT_EQ(c.sensor.depth.noise, 0.002);
  EXPECT_EQ(c.sensor.depth.tool_radius, 0.01);
  EXPECT_EQ(c.perception.image_markers.colour, Eigen::Vector3d(0, 255, 0));
  EXPECT_EQ(c.identify.online_options.every, 3);
  EXPECT_FALSE(c.identify.options.fit_damping);
  const std::string yaml = to_yaml(c);
  for (const char* key : {"mpc_horizon: 7", "depth_noise: 0.002", "online_every: 3"})
    EXPECT_NE(yaml.find(key), std::string::npos) << key;
  const CellConfig back = parse_config(yaml);
  EXPECT_EQ(back.controller.mpc.horizon, 7);
  EXPECT_EQ(back.sensor.depth.noise, 0.002);
  // A struct's key outside its section's filing is refused as unknown there.
  expect_throw_with<std::invalid_argument>([] { parse_config("controller: {horizon_mpc: 3}"); },
                                           {"controller", "horizon_mpc"});
  expect_throw_with<std::invalid_argument>([] { parse_config("sensor: {noise_depth: 0.1}"); }, {"noise_depth"});
}

}  // namespace
}  // namespace msm
