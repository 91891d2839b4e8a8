// The schema's sensor and perception sections.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

namespace {

/// perception.type: a registered perception, or two joined by '+' (SplitPerception: the
/// features read the first, the twin is corrected by the second).
Key perception_type() {
  Key k{"type",
        "string",
        "",
        "a registered type, or two joined by '+'",
        "the perception (registry); A+B: the features read A's percept, the twin is corrected by B alone (e.g. "
        "image_markers+cloud: markers from the images, the twin tracked on the clouds)",
        {},
        {},
        {}};
  k.read = [](const Reader& r, CellConfig& c) {
    const std::string v = r.text("type", c.perception.type);
    const std::vector<std::string> parts = feature_parts(v);
    for (const std::string& p : parts)
      if (!perception_registry().has(p))
        r.fail("type", "one of " + perception_registry().list() + " (registered types), or two joined by '+'",
               r.get("type"));
    if (parts.size() > 2 || (parts.size() == 2 && parts[0] == parts[1]))
      r.fail("type", "one type, or two different ones joined by '+'", r.get("type"));
    c.perception.type = v;
  };
  k.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.perception.type; };
  return k;
}

/// perception.projection: the default (1) is the markers' only; another perception type
/// starts from 0 (cloud's builder refuses it given, saying why).
void wrap_projection(Key& k) {
  const auto read = k.read;
  k.read = [read](const Reader& r, CellConfig& c) {
    if (c.perception.type != "markers" && c.perception.type != "image_markers" && !r.has("projection"))
      c.perception.correction.projection = 0;
    read(r, c);
  };
}

/// sensor.cameras: the RGB-D cameras, each a mapping.
Key cameras_key() {
  Key cams{"cameras",
           "list of {position, look_at | rotation, width, height, px, py, u0, v0}",
           "m, m | rad, px",
           "",
           "type depth: the RGB-D cameras, each at `position` looking at `look_at` (or oriented by theta-u "
           "`rotation` of wRc), its intrinsics as vpCameraParameters (default 640 x 480, px = py = 600, the "
           "image centre); empty: one looking down from 0.6 m above the object",
           {},
           {},
           {}};
  cams.read = [](const Reader& r, CellConfig& c) {
    if (!r.given("cameras", "a non-empty list of {position, look_at, ...}")) return;
    c.sensor.cameras.clear();
    r.mappings("cameras", {"position", "look_at", "rotation", "width", "height", "px", "py", "u0", "v0"},
               [&](const Reader& a, size_t) {
                 if (!a.has("position")) a.fail("position", "the camera's position [x, y, z] (m)", a.node());
                 if (a.has("look_at") == a.has("rotation")) a.fail("look_at", "one of look_at and rotation", a.node());
                 CameraConfig cam;
                 cam.position = a.vec3("position", cam.position);
                 if (a.has("look_at")) {
                   cam.look_at = a.vec3("look_at", Eigen::Vector3d::Zero());
                   if ((*cam.look_at - cam.position).norm() < 1e-6)
                     a.fail("look_at", "a point away from the position", a.get("look_at"));
                 } else {
                   cam.rotation = a.vec3("rotation", cam.rotation);
                 }
                 cam.width = a.integer("width", cam.width, 1, 10000);
                 cam.height = a.integer("height", cam.height, 1, 10000);
                 cam.px = a.number("px", cam.px, 0, INFINITY, true);
                 cam.py = a.number("py", cam.py, 0, INFINITY, true);
                 cam.u0 = a.number("u0", 0.5 * (cam.width - 1));
                 cam.v0 = a.number("v0", 0.5 * (cam.height - 1));
                 c.sensor.cameras.push_back(cam);
               });
  };
  cams.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const CameraConfig& cam : c.sensor.cameras) {
      e << YAML::BeginMap << YAML::Key << "position" << YAML::Value;
      emit_vec3(e, cam.position);
      e << YAML::Key << (cam.look_at ? "look_at" : "rotation") << YAML::Value;
      emit_vec3(e, cam.look_at ? *cam.look_at : cam.rotation);
      e << YAML::Key << "width" << YAML::Value << cam.width << YAML::Key << "height" << YAML::Value << cam.height
        << YAML::Key << "px" << YAML::Value << cam.px << YAML::Key << "py" << YAML::Value << cam.py << YAML::Key << "u0"
        << YAML::Value << cam.u0 << YAML::Key << "v0" << YAML::Value << cam.v0 << YAML::EndMap;
    }
    e << YAML::EndSeq;
  };
  cams.present = [](const CellConfig& c) { return !c.sensor.cameras.empty(); };
  return cams;
}

void add_sensor(std::vector<Section>& s) {
  Section t{"sensor", "the camera", {}, {}};
  t.keys.push_back(registered(
      "type", [](CellConfig& c) -> std::string& { return c.sensor.type; }, &sensor_registry, "the sensor (registry)"));
  const Ref<SensorOptions> so = [](CellConfig& c) -> SensorOptions& { return c.sensor; };
  add_keys(t.keys, so);
  Key& noise = key_named(t.keys, "noise");
  noise.read = [](const Reader& r, CellConfig& c) {
    c.sensor.noise = noise_type(r.choice("noise", noise_name(c.sensor.noise), {"none", "uniform", "gaussian"}));
  };
  noise.emit = [](YAML::Emitter& e, const CellConfig& c) { e << noise_name(c.sensor.noise); };
  Key& seed = key_named(t.keys, "seed");
  seed.read = [](const Reader& r, CellConfig& c) {
    if (r.given("seed", "an integer >= 0")) c.sensor.seed = static_cast<std::uint64_t>(r.integer("seed", 0, 0));
  };
  seed.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.sensor.seed; };
  // Written only when it is not the top-level seed's: a written config whose top-level
  // seed is changed (a sweep over seeds) must change the sensor's draw too.
  seed.present = [](const CellConfig& c) { return c.sensor.seed != c.seed; };
  t.keys.push_back(cameras_key());
  const Ref<DepthCameraOptions> d = [](CellConfig& c) -> DepthCameraOptions& { return c.sensor.depth; };
  add_keys(t.keys, d, Filing::up_to("flying_pixels").rename("noise", "depth_noise"));
  t.keys.push_back(path_key(
      "record", [](CellConfig& c) -> std::string& { return c.sensor.record; }, PathKind::kOutput,
      "folder the depth frames are written to as they are taken (PCD files, index.txt; "
      "empty: none; msm::pcl)"));
  t.keys.push_back(path_key(
      "replay", [](CellConfig& c) -> std::string& { return c.sensor.replay; }, PathKind::kFolder,
      "type depth_replay: folder of recorded depth frames (sensor.record's)"));
  add_keys(t.keys, d, Filing::from("tool_radius"));
  t.check = [](const Reader&, CellConfig& c) {
    MSM_CHECK_ARG(c.sensor.depth.max_range > c.sensor.depth.min_range, "sensor.max_range = ", c.sensor.depth.max_range,
                  " m must be above sensor.min_range = ", c.sensor.depth.min_range, " m");
  };
  s.push_back(t);
}

void add_perception(std::vector<Section>& s) {
  Section t{"perception", "from measurements to what the features read, and twin corrections", {perception_type()}, {}};
  add_keys<MarkerCorrection>(t.keys, [](CellConfig& c) -> MarkerCorrection& { return c.perception.correction; });
  wrap_projection(key_named(t.keys, "projection"));
  add_keys<CloudTrackingOptions>(t.keys, [](CellConfig& c) -> CloudTrackingOptions& { return c.perception.cloud; });
  add_keys<ImageMarkerOptions>(
      t.keys, [](CellConfig& c) -> ImageMarkerOptions& { return c.perception.image_markers; },
      Filing().rename("colour", "marker_colour"));
  s.push_back(t);
}

}  // namespace

void add_sensing_sections(std::vector<Section>& s) {
  add_sensor(s);
  add_perception(s);
}

}  // namespace detail
}  // namespace msm
