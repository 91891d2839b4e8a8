// The schema's sensor and perception sections.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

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
    const std::string v = r.text("type", c.perception);
    const std::vector<std::string> parts = feature_parts(v);
    for (const std::string& p : parts)
      if (!perception_registry().has(p))
        r.fail("type", "one of " + perception_registry().list() + " (registered types), or two joined by '+'",
               r.get("type"));
    if (parts.size() > 2 || (parts.size() == 2 && parts[0] == parts[1]))
      r.fail("type", "one type, or two different ones joined by '+'", r.get("type"));
    c.perception = v;
  };
  k.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.perception; };
  return k;
}

/// perception.projection: the default (1) is the markers' only; another perception type
/// starts from 0 (cloud's builder refuses it given, saying why).
Key projection_key() {
  Key k = number(
      "projection", [](CellConfig& c) -> double& { return c.correction.projection; }, 0, 1, false, "",
      "markers: fraction of each marker's gap closed at each measurement by moving the twin's state, the "
      "other free nodes following quasi-statically (0: off; 1: marker nodes put on the markers; "
      "image_markers: as markers; other perception types: 0)");
  const auto read = k.read;
  k.read = [read](const Reader& r, CellConfig& c) {
    if (c.perception != "markers" && c.perception != "image_markers" && !r.has("projection"))
      c.correction.projection = 0;
    read(r, c);
  };
  return k;
}

namespace {

void add_sensor(std::vector<Section>& s) {
  Section t{"sensor", "the camera", {}, {}};
  t.keys.push_back(registered(
      "type", [](CellConfig& c) -> std::string& { return c.sensor_type; }, &sensor_registry, "the sensor (registry)"));
  Key noise{"noise", "string", "", "none | uniform | gaussian", "noise on every coordinate", {}, {}, {}};
  noise.read = [](const Reader& r, CellConfig& c) {
    c.sensor.noise = noise_type(r.choice("noise", noise_name(c.sensor.noise), {"none", "uniform", "gaussian"}));
  };
  noise.emit = [](YAML::Emitter& e, const CellConfig& c) { e << noise_name(c.sensor.noise); };
  t.keys.push_back(noise);
  t.keys.push_back(number(
      "amplitude", [](CellConfig& c) -> double& { return c.sensor.amplitude; }, 0, INFINITY, false, "m",
      "uniform: max |noise| per axis; gaussian: sigma"));
  t.keys.push_back(number(
      "dropout", [](CellConfig& c) -> double& { return c.sensor.dropout; }, 0, 0.999, false, "",
      "probability that a measurement is lost (any sensor.type)"));
  t.keys.push_back(integer(
      "latency", [](CellConfig& c) -> int& { return c.sensor.latency; }, 0, 1000,
      "periods of delay, any sensor.type (a measurement keeps its stamp)"));
  Key seed{"seed", "integer", "", ">= 0", "the sensor's seed (default: the top-level seed)", {}, {}, {}};
  seed.read = [](const Reader& r, CellConfig& c) {
    if (r.has("seed")) c.sensor.seed = static_cast<std::uint64_t>(r.integer("seed", 0, 0));
  };
  seed.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.sensor.seed; };
  // Written only when it is not the top-level seed's: a written config whose top-level
  // seed is changed (a sweep over seeds) must change the sensor's draw too.
  seed.present = [](const CellConfig& c) { return c.sensor.seed != c.seed; };
  t.keys.push_back(seed);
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
    if (!r.has("cameras")) return;
    const YAML::Node list = r.get("cameras");
    if (!list.IsSequence() || list.size() == 0) r.fail("cameras", "a non-empty list of {position, look_at, ...}", list);
    c.cameras.clear();
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string key = "cameras[" + std::to_string(i) + "]";
      const Reader a(list[i], r.join(key), r.source());
      a.only({"position", "look_at", "rotation", "width", "height", "px", "py", "u0", "v0"});
      if (!a.has("position")) a.fail("position", "the camera's position [x, y, z] (m)", list[i]);
      if (a.has("look_at") == a.has("rotation")) a.fail("look_at", "one of look_at and rotation", list[i]);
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
      c.cameras.push_back(cam);
    }
  };
  cams.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << YAML::BeginSeq;
    for (const CameraConfig& cam : c.cameras) {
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
  cams.present = [](const CellConfig& c) { return !c.cameras.empty(); };
  t.keys.push_back(cams);
  const auto d = [](CellConfig& c) -> DepthCameraOptions& { return c.depth; };
  t.keys.push_back(number(
      "depth_noise", [d](CellConfig& c) -> double& { return d(c).noise; }, 0, INFINITY, false, "1/m",
      "type depth: c of the depth noise sigma = c z^2 (0.003: 1 mm at 0.6 m)"));
  t.keys.push_back(number(
      "min_range", [d](CellConfig& c) -> double& { return d(c).min_range; }, 0, INFINITY, true, "m",
      "type depth: nearer is invalid (depth 0)"));
  t.keys.push_back(number(
      "max_range", [d](CellConfig& c) -> double& { return d(c).max_range; }, 0, INFINITY, true, "m",
      "type depth: farther is invalid (depth 0)"));
  t.keys.push_back(number(
      "block_dropout", [d](CellConfig& c) -> double& { return d(c).block_dropout; }, 0, 0.999, false, "",
      "type depth: probability per frame that a pixel block is lost (depth 0)"));
  t.keys.push_back(integer(
      "block_size", [d](CellConfig& c) -> int& { return d(c).block_size; }, 1, 10000,
      "type depth: side of a dropout block, pixels"));
  t.keys.push_back(number(
      "flying_pixels", [d](CellConfig& c) -> double& { return d(c).flying_pixels; }, 0, 1, false, "",
      "type depth: probability that a silhouette-edge pixel takes a depth between the two "
      "surfaces"));
  t.keys.push_back(path_key(
      "record", [](CellConfig& c) -> std::string& { return c.record; }, PathKind::kOutput,
      "folder the depth frames are written to as they are taken (PCD files, index.txt; "
      "empty: none; msm::pcl)"));
  t.keys.push_back(path_key(
      "replay", [](CellConfig& c) -> std::string& { return c.replay; }, PathKind::kFolder,
      "type depth_replay: folder of recorded depth frames (sensor.record's)"));
  t.keys.push_back(number(
      "tool_radius", [d](CellConfig& c) -> double& { return d(c).tool_radius; }, 0, INFINITY, false, "m",
      "type depth: the tools drawn as spheres of this radius (0: not drawn)"));
  t.keys.push_back(number(
      "texture", [d](CellConfig& c) -> double& { return d(c).texture; }, 0, INFINITY, false, "m",
      "type rgbd: wavelength of the object's texture, painted on its material (0: plain)"));
  t.keys.push_back(number(
      "colour_noise", [d](CellConfig& c) -> double& { return d(c).colour_noise; }, 0, 255, false, "grey levels",
      "type rgbd: sigma of each pixel's brightness noise"));
  t.keys.push_back(number(
      "blur", [d](CellConfig& c) -> double& { return d(c).blur; }, 0, 20, false, "pixels",
      "type rgbd: sigma of the colour image's Gaussian blur (0: none)"));
  s.push_back(t);
}

void add_perception(std::vector<Section>& s) {
  s.push_back(
      {"perception",
       "from measurements to what the features read, and twin corrections",
       {perception_type(),
        number(
            "gain", [](CellConfig& c) -> double& { return c.correction.gain; }, 0, INFINITY, false, "N/m",
            "markers, cloud: K of the constraint forces (4.7) pulling the twin's marker nodes to the measured "
            "markers, or its surface nodes to the cloud (0: the twin runs open loop)"),
        number(
            "max_force", [](CellConfig& c) -> double& { return c.correction.max_force; }, 0, INFINITY, false, "N",
            "markers, cloud: saturation of each constraint force (0: none)"),
        projection_key(),
        number(
            "max_shift", [](CellConfig& c) -> double& { return c.correction.max_shift; }, 0, INFINITY, false, "m",
            "markers: saturation of each marker's shift per measurement (0: none)"),
        number(
            "integral", [](CellConfig& c) -> double& { return c.cloud.integral; }, 0, INFINITY, false, "N/m",
            "cloud: K_I, each frame adds K_I times a seen node's gap to a force held from then on (0: none)"),
        number(
            "voxel", [](CellConfig& c) -> double& { return c.cloud.voxel; }, 0, INFINITY, false, "m",
            "cloud: voxel grid leaf (0: no downsampling)"),
        number(
            "crop_margin", [](CellConfig& c) -> double& { return c.cloud.crop_margin; }, 0, INFINITY, false, "m",
            "cloud: the object is what lies within this of the twin's bounding box"),
        number(
            "table_margin", [](CellConfig& c) -> double& { return c.cloud.table_margin; }, 0, INFINITY, false, "m",
            "cloud: points this near the twin's table plane are the table's"),
        number(
            "tool_clearance", [](CellConfig& c) -> double& { return c.cloud.tool_clearance; }, 0, INFINITY, false, "m",
            "cloud: points this near a tool are the tool's (removed; the tool point added as known)"),
        number(
            "max_correspondence", [](CellConfig& c) -> double& { return c.cloud.max_correspondence; }, 0, INFINITY,
            true, "m", "cloud: farther cloud-twin pairs are not corresponded"),
        boolean(
            "icp", [](CellConfig& c) -> bool& { return c.cloud.icp; },
            "cloud: align the twin's visible surface rigidly on the cloud (ICP) before the correspondences"),
        integer(
            "icp_iterations", [](CellConfig& c) -> int& { return c.cloud.icp_iterations; }, 1, 1000,
            "cloud: ICP's iterations (not converged within them: the frame is refused)"),
        integer(
            "icp_points", [](CellConfig& c) -> int& { return c.cloud.icp_points; }, 3, 1 << 30,
            "cloud: ICP aligns at most this many of the twin's visible nodes (evenly spread)"),
        number(
            "max_distance", [](CellConfig& c) -> double& { return c.cloud.max_distance; }, 0, INFINITY, true, "m",
            "cloud: a mean cloud-to-twin distance (each point's counted at most twice this) above this refuses the "
            "frame"),
        integer(
            "min_points", [](CellConfig& c) -> int& { return c.cloud.min_points; }, 3, 1 << 30,
            "cloud: fewer object points refuse the frame"),
        number(
            "line_tolerance", [](CellConfig& c) -> double& { return c.cloud.line_tolerance; }, 0, INFINITY, false, "m",
            "cloud: object points spread less than this off a line are degenerate"),
        number(
            "occlusion_tolerance", [](CellConfig& c) -> double& { return c.cloud.occlusion_tolerance; }, 0, INFINITY,
            false, "m",
            "cloud: a twin triangle facing a camera is hidden when its centre lies farther than this "
            "behind the twin's nearest surface at its pixel"),
        vec3(
            "marker_colour", [](CellConfig& c) -> Eigen::Vector3d& { return c.image_markers.colour; }, "RGB 0-255",
            "the markers' colour: what image_markers looks for, what sensor.type rgbd paints"),
        number(
            "marker_radius", [](CellConfig& c) -> double& { return c.image_markers.marker_radius; }, 0, INFINITY, true,
            "m", "the markers' radius: what image_markers expects, what sensor.type rgbd paints"),
        number(
            "colour_tolerance", [](CellConfig& c) -> double& { return c.image_markers.colour_tolerance; }, 0, 1, true,
            "", "image_markers: largest chromaticity distance of a marker's pixel to marker_colour"),
        number(
            "min_brightness", [](CellConfig& c) -> double& { return c.image_markers.min_brightness; }, 0, 255, false,
            "grey levels", "image_markers: darker pixels are no marker's"),
        number(
            "min_area", [](CellConfig& c) -> double& { return c.image_markers.min_area; }, 0, 1, false, "",
            "image_markers: a blob of less than this fraction of a facing marker's image area is occluded"),
        integer(
            "search", [](CellConfig& c) -> int& { return c.image_markers.search; }, 1, 1000,
            "image_markers: pixels around its predicted pixel where a marker not tracked is searched"),
        number(
            "max_gap", [](CellConfig& c) -> double& { return c.image_markers.max_gap; }, 0, INFINITY, true, "m",
            "image_markers: a marker lifted farther than this from the twin's prediction, or hidden by a surface "
            "this much in front of it, is not used"),
        number(
            "fuse_tolerance", [](CellConfig& c) -> double& { return c.image_markers.fuse_tolerance; }, 0, INFINITY,
            true, "m", "image_markers: cameras whose liftings of a marker are farther apart make it ambiguous"),
        integer(
            "min_depth_pixels", [](CellConfig& c) -> int& { return c.image_markers.min_depth_pixels; }, 1, 1 << 20,
            "image_markers: fewer valid depth pixels on a blob: the marker is not lifted")},
       {}});
}

}  // namespace

void add_sensing_sections(std::vector<Section>& s) {
  add_sensor(s);
  add_perception(s);
}

}  // namespace detail
}  // namespace msm
