// The cell's YAML schema, written once: one table of sections and keys drives parsing and
// validation (type, unit, range, with errors naming the key path), emitting, the defaults,
// the Python item access and the generated reference (docs/config.md).
#include "msm/cell/config_io.hpp"
#include "msm/cell/registries.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "config_reader.hpp"
#include "msm/core/check.hpp"

namespace msm {

CellConfig CellConfig::defaults() {
  CellConfig c;
  c.scenario = "fig3_8_dense_plant_sparse_model";
  c.plant.nodes = 7710;
  c.plant.params = ModelParams::thesis_dense();
  c.plant.params.dt = 0;  // automatic sub-step
  c.model.nodes = 1542;
  c.model.params = ModelParams::thesis_sparse();
  const double top = 0.0625;
  c.tools.resize(3, 3);
  c.tools << 0.03, 0.095, 0.0625, 0.03, 0.03, 0.095, top, top, top;
  c.grasp_radius = 0.006;
  c.features.resize(3, 3);
  c.features << 0.04, 0.085, 0.0625, 0.045, 0.045, 0.08, top, top, top;
  c.target.mode = "offset";
  c.target.values.resize(3, 3);
  c.target.values << -0.005, 0.005, 0.0, 0.0, 0.0, 0.005, 0.008, 0.008, 0.008;
  c.sensor.noise = NoiseType::kUniform;
  c.sensor.amplitude = 0.4e-3;
  c.run.duration = 20.0;
  c.run.log_nodes_every = 5;
  // The controller that won the robustness zoo (docs/comparison.md, "The robustness zoo";
  // msmpy.zoo): the twin set on the markers at every measurement, the quasi-static A with a
  // damped inverse, no feed-forward term.
  c.correction.projection = 1.0;
  c.pa.feedforward = false;
  c.pa.quasi_static = true;
  c.pa.pinv_damping = 0.05;
  return c;
}

CellConfig CellConfig::thesis_default() {
  // The same scenario as examples/fig3_8_dense_plant_sparse_model.yaml (test
  // Config.ThesisDefaultIsTheFig3_8Example).
  CellConfig c = defaults();
  c.correction.projection = 0.0;
  c.pa.feedforward = true;
  c.pa.quasi_static = false;
  c.pa.pinv_damping = 0.0;
  return c;
}

namespace {

using detail::Reader;

/// One key of the schema: how to read it into a config, how to emit it, and what it is.
struct Key {
  std::string name;  ///< within its section
  std::string type;  ///< for the reference: number, integer, bool, string, [x, y, z], ...
  std::string unit, range, doc;
  std::function<void(const Reader&, CellConfig&)> read;
  std::function<void(YAML::Emitter&, const CellConfig&)> emit;  ///< emits the value only
  std::function<bool(const CellConfig&)> present;                ///< emitted only when true (default: always)
};

/// A section (a mapping of the file; the root's name is empty) and its keys, in order.
struct Section {
  std::string name, doc;
  std::vector<Key> keys;
  std::function<void(const Reader&, CellConfig&)> check;  ///< after its keys (cross-key rules)
};

template <typename T>
using Ref = std::function<T&(CellConfig&)>;

template <typename T>
T& get(const Ref<T>& ref, const CellConfig& c) {
  return ref(const_cast<CellConfig&>(c));
}

std::string number_range(double lo, double hi, bool open_lo) {
  std::string s = Reader::range_text(lo, hi, open_lo);
  return s == "a number" ? "" : s.substr(9);  // "a number > 0" -> "> 0"
}

Key number(std::string name, Ref<double> ref, double lo, double hi, bool open_lo, std::string unit, std::string doc) {
  Key k{name, "number", std::move(unit), number_range(lo, hi, open_lo), std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) { ref(c) = r.number(name.c_str(), ref(c), lo, hi, open_lo); };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

Key integer(std::string name, Ref<int> ref, int lo, int hi, std::string doc) {
  Key k{name, "integer", "", "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) { ref(c) = r.integer(name.c_str(), ref(c), lo, hi); };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

Key boolean(std::string name, Ref<bool> ref, std::string doc) {
  Key k{name, "bool", "", "", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) { ref(c) = r.boolean(name.c_str(), ref(c)); };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

Key text(std::string name, Ref<std::string> ref, std::string doc) {
  Key k{name, "string", "", "", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) { ref(c) = r.text(name.c_str(), ref(c)); };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

/// What a path key names: an input file, a TetGen stem (STEM.node, STEM.ele), an input
/// folder, or an output folder (made by the run).
enum class PathKind { kFile, kTetgenStem, kFolder, kOutput };

/// The config's one path rule: a relative path is from the config's folder (from the working
/// folder for a config given as text), stored absolute (config.yaml reloads from anywhere); an
/// input that does not exist is refused naming the key, the path as written and where it was
/// looked for.
std::string resolve_path(const Reader& r, const char* key, const std::string& written, PathKind kind) {
  if (written.empty()) return written;
  namespace fs = std::filesystem;
  fs::path path = written;
  std::error_code ec;
  if (path.is_relative() && fs::is_regular_file(r.source(), ec)) path = fs::path(r.source()).parent_path() / path;
  path = fs::absolute(path, ec).lexically_normal();
  const std::string where = path.string();
  const std::string as_written = where == written ? "'" + written + "'" : "'" + written + "' (" + where + ")";
  const auto refuse = [&](const std::string& why) {
    throw std::invalid_argument("config '" + r.source() + "': " + r.join(key) + ": " + as_written + " " + why +
                                " (a relative path is from the config's folder)");
  };
  switch (kind) {
    case PathKind::kFile:
      if (!fs::is_regular_file(path, ec)) refuse(fs::exists(path, ec) ? "is not a file" : "does not exist");
      break;
    case PathKind::kTetgenStem:
      if (!fs::is_regular_file(where + ".node", ec) || !fs::is_regular_file(where + ".ele", ec))
        refuse("is not a TetGen mesh: " + where + (fs::is_regular_file(where + ".node", ec) ? ".ele" : ".node") +
               " does not exist");
      break;
    case PathKind::kFolder:
      if (!fs::is_directory(path, ec)) refuse(fs::exists(path, ec) ? "is not a folder" : "does not exist");
      break;
    case PathKind::kOutput:
      if (fs::exists(path, ec) && !fs::is_directory(path, ec)) refuse("is not a folder");
      break;
  }
  return where;
}

/// A path key (resolve_path's rule); `applies`: whether the key is read in this config
/// (e.g. target.file only in mode file).
Key path_key(std::string name, Ref<std::string> ref, PathKind kind, std::string doc,
             std::function<bool(const CellConfig&)> applies = {}) {
  Key k{name, "path", "", "", std::move(doc) + " (a relative path is from the config's folder)", {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) {
    if (applies && !applies(c)) return;
    if (r.has(name.c_str())) ref(c) = resolve_path(r, name.c_str(), r.text(name.c_str(), ""), kind);
  };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  k.present = [=](const CellConfig& c) { return !get(ref, c).empty(); };
  return k;
}

Key choice(std::string name, Ref<std::string> ref, std::vector<std::string> options, std::string doc) {
  std::string list;
  for (const auto& o : options) list += (list.empty() ? "" : " | ") + o;
  Key k{name, "string", "", list, std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) {
    if (!r.has(name.c_str())) return;
    const std::string v = r.text(name.c_str(), ref(c));
    if (std::find(options.begin(), options.end(), v) == options.end()) r.fail(name, "one of " + list, r.get(name.c_str()));
    ref(c) = v;
  };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

/// A stage's `type`, checked against its registry (the message lists the registered ones).
template <typename R>
Key registered(std::string name, Ref<std::string> ref, R& (*registry)(), std::string doc) {
  Key k{name, "string", "", "a registered type", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) {
    const std::string v = r.text(name.c_str(), ref(c));
    if (!registry().has(v)) r.fail(name, "one of " + registry().list() + " (registered types)", r.get(name.c_str()));
    ref(c) = v;
  };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

/// perception.type: a registered perception, or two joined by '+' (SplitPerception: the
/// features read the first, the twin is corrected by the second).
Key perception_type() {
  Key k{"type", "string", "", "a registered type, or two joined by '+'",
        "the perception (registry); A+B: the features read A's percept, the twin is corrected by B alone (e.g. "
        "image_markers+cloud: markers from the images, the twin tracked on the clouds)", {}, {}, {}};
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

/// features.type: a registered feature, or several joined by '+' (a mixed vector).
Key feature_type(std::string doc) {
  Key k{"type", "string", "", "a registered type, or several joined by '+'", std::move(doc), {}, {}, {}};
  k.read = [](const Reader& r, CellConfig& c) {
    const std::string v = r.text("type", c.feature);
    const std::vector<std::string> parts = feature_parts(v);
    for (size_t i = 0; i < parts.size(); ++i) {
      if (!feature_registry().has(parts[i]))
        r.fail("type", "one of " + feature_registry().list() + " (registered types), or several joined by '+'",
               r.get("type"));
      if (std::find(parts.begin(), parts.begin() + static_cast<long>(i), parts[i]) != parts.begin() + static_cast<long>(i))
        r.fail("type", "each part once (" + parts[i] + " twice)", r.get("type"));
      if (i > 0 && parts[i] == "points") r.fail("type", "points first in a mixed type (e.g. points+moments)", r.get("type"));
    }
    c.feature = v;
  };
  k.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.feature; };
  return k;
}

void emit_vec3(YAML::Emitter& e, const Eigen::Vector3d& v) { e << YAML::Flow << std::vector<double>{v[0], v[1], v[2]}; }
void emit_points(YAML::Emitter& e, const Eigen::Matrix3Xd& m) {
  e << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < m.cols(); ++i) e << YAML::Flow << std::vector<double>{m(0, i), m(1, i), m(2, i)};
  e << YAML::EndSeq;
}

Key vec3(std::string name, Ref<Eigen::Vector3d> ref, std::string unit, std::string doc) {
  Key k{name, "[x, y, z]", std::move(unit), "", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) { ref(c) = r.vec3(name.c_str(), ref(c)); };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { emit_vec3(e, get(ref, c)); };
  return k;
}

/// A list of points [[x, y, z], ...] (count fixed by `expected`, -1: any).
Key points(std::string name, Ref<Eigen::Matrix3Xd> ref, std::function<int(const CellConfig&)> expected, std::string unit,
           std::string doc) {
  Key k{name, "[[x, y, z], ...]", std::move(unit), "", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) {
    ref(c) = r.points(name.c_str(), ref(c), expected ? expected(c) : -1);
  };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { emit_points(e, get(ref, c)); };
  return k;
}

/// The MSM-only keys of the plant, which physics fem does not read.
const std::vector<std::string>& msm_only_keys() {
  static const std::vector<std::string> k{"mass", "stiffness", "damping", "spring_damping", "max_stretch",
                                          "stiffness_factor", "damping_factor"};
  return k;
}
const std::vector<std::string>& fem_only_keys() {
  static const std::vector<std::string> k{"young", "poisson", "density", "rayleigh", "settle", "threads"};
  return k;
}

/// The keys of one MSM (plant or model); the plant's also choose its physics.
std::vector<Key> msm_keys(MsmConfig CellConfig::*m, bool plant) {
  const auto p = [m](CellConfig& c) -> ModelParams& { return (c.*m).params; };
  std::vector<Key> keys;
  if (plant)
    keys.push_back(choice("physics", [m](CellConfig& c) -> std::string& { return (c.*m).physics; }, {"msm", "fem"},
                          "the simulated object's physics: a mass-spring model (the keys mass .. damping_factor) or "
                          "a finite-element one (young, poisson, density, rayleigh, settle)"));
  keys.push_back(integer("nodes", [m](CellConfig& c) -> int& { return (c.*m).nodes; }, 4, 5000000,
                         "node count the mesh builder aims for (a bound: more allocates beyond a workstation)"));
  if (!plant) {
    keys.push_back(path_key("file", [m](CellConfig& c) -> std::string& { return (c.*m).file; }, PathKind::kTetgenStem,
                            "the model's own mesh, a TetGen stem (e.g. built from the cameras by msm_build_model), "
                            "in the object's frame; empty: the object's shape meshed at model.nodes"));
  }
  if (plant)
    keys.push_back(number("dt", [p](CellConfig& c) -> double& { return p(c).dt; }, 0, INFINITY, false, "s",
                          "the plant's step; 0: the largest stable sub-step of controller.dt (automatic); else it "
                          "must divide controller.dt (and, for fem, be stable: the error names the largest)"));
  keys.push_back(number("mass", [p](CellConfig& c) -> double& { return p(c).mass; }, 0, INFINITY, true, "kg",
                        "mass of each node"));
  Key k{"stiffness", "number or [kx, ky, kz]", "N/m", "> 0", "spring stiffness (isotropic, or per axis)", {}, {}, {}};
  k.read = [p](const Reader& r, CellConfig& c) { p(c).stiffness = r.scalar_or_vec3("stiffness", p(c).stiffness); };
  k.emit = [p](YAML::Emitter& e, const CellConfig& c) { emit_vec3(e, get<ModelParams>(p, c).stiffness); };
  keys.push_back(k);
  keys.push_back(number("damping", [p](CellConfig& c) -> double& { return p(c).damping; }, 0, INFINITY, false, "N s/m",
                        "absolute damping D_v of (3.1)"));
  keys.push_back(number("spring_damping", [p](CellConfig& c) -> double& { return p(c).spring_damping; }, 0, INFINITY,
                        false, "N s/m", "damping of every spring on its ends' relative velocity, c (v_j - v_i)"));
  keys.push_back(vec3("gravity", [p](CellConfig& c) -> Eigen::Vector3d& { return p(c).gravity; }, "m/s^2",
                      "gravity, world frame"));
  Key t{"table", "{height, friction}", "m, -", "friction >= 0 (msm: <= 1)",
        "a table z = height that free nodes cannot penetrate; msm: tangential motion scaled by (1 - friction); fem: "
        "Coulomb friction of coefficient `friction`", {}, {}, {}};
  t.read = [p](const Reader& r, CellConfig& c) {
    if (!r.has("table")) return;
    const Reader tr = r.child("table");
    tr.only({"height", "friction"});
    p(c).table = TablePlane{tr.number("height", 0.0), tr.number("friction", 0.5, 0)};
  };
  t.emit = [p](YAML::Emitter& e, const CellConfig& c) {
    const TablePlane& tp = *get<ModelParams>(p, c).table;
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "height" << YAML::Value << tp.height << YAML::Key << "friction"
      << YAML::Value << tp.friction << YAML::EndMap;
  };
  t.present = [p](const CellConfig& c) { return get<ModelParams>(p, c).table.has_value(); };
  keys.push_back(t);
  keys.push_back(number("max_stretch", [p](CellConfig& c) -> double& { return p(c).max_stretch; }, 1, INFINITY, true, "",
                        "divergence guard: a spring longer than this x its rest length stops the run"));
  keys.push_back(number("stiffness_factor", [m](CellConfig& c) -> double& { return (c.*m).stiffness_factor; }, 0,
                        INFINITY, true, "", "multiplies the stiffness (robustness studies)"));
  keys.push_back(number("damping_factor", [m](CellConfig& c) -> double& { return (c.*m).damping_factor; }, 0, INFINITY,
                        true, "", "multiplies the damping (absolute and spring)"));
  if (!plant) return keys;
  const auto mat = [m](CellConfig& c) -> FemMaterial& { return (c.*m).material; };
  keys.push_back(number("young", [mat](CellConfig& c) -> double& { return mat(c).young; }, 0, INFINITY, true, "Pa",
                        "fem: Young's modulus E"));
  keys.push_back(number("poisson", [mat](CellConfig& c) -> double& { return mat(c).poisson; }, 0, 0.4999, false, "",
                        "fem: Poisson's ratio nu (< 0.5)"));
  keys.push_back(number("density", [mat](CellConfig& c) -> double& { return mat(c).density; }, 0, INFINITY, true,
                        "kg/m^3", "fem: density (lumped on the nodes)"));
  Key ray{"rayleigh", "[alpha, beta]", "1/s, s", ">= 0",
          "fem: Rayleigh damping C = alpha M + beta K (beta shrinks the explicit step)", {}, {}, {}};
  ray.read = [mat](const Reader& r, CellConfig& c) {
    if (!r.has("rayleigh")) return;
    const YAML::Node n = r.get("rayleigh");
    if (!n.IsSequence() || n.size() != 2) r.fail("rayleigh", "[alpha, beta], numbers >= 0", n);
    YAML::Node pair;
    pair["alpha"] = n[0];
    pair["beta"] = n[1];
    const Reader pr(pair, r.join("rayleigh"), r.source());
    mat(c).rayleigh_alpha = pr.number("alpha", 0, 0);
    mat(c).rayleigh_beta = pr.number("beta", 0, 0);
  };
  ray.emit = [mat](YAML::Emitter& e, const CellConfig& c) {
    const FemMaterial& f = get<FemMaterial>(mat, c);
    e << YAML::Flow << std::vector<double>{f.rayleigh_alpha, f.rayleigh_beta};
  };
  keys.push_back(ray);
  keys.push_back(number("settle", [m](CellConfig& c) -> double& { return (c.*m).settle; }, 0, 60, false, "s",
                        "fem: settling time under gravity before the run (the settled state is the rest)"));
  if (plant)
    keys.push_back(integer("threads", [m](CellConfig& c) -> int& { return (c.*m).threads; }, 1, 64,
                           "fem: threads of the force pass, from 2000 elements (1: never slower on a loaded machine; "
                           "raise it on an idle one)"));
  // Each physics' keys are written only for it (a written config reads back).
  for (Key& key : keys) {
    const auto is = [&](const std::vector<std::string>& names) {
      return std::find(names.begin(), names.end(), key.name) != names.end();
    };
    const std::string want = is(msm_only_keys()) ? "msm" : is(fem_only_keys()) ? "fem" : "";
    if (want.empty()) continue;
    const auto present = key.present;
    key.present = [m, want, present](const CellConfig& c) {
      return (c.*m).physics == want && (!present || present(c));
    };
  }
  return keys;
}

/// plant: the keys of the other physics are refused (they would silently not be read).
void check_plant_physics(const Reader& r, CellConfig& c) {
  const bool fem = c.plant.physics == "fem";
  for (const std::string& key : fem ? msm_only_keys() : fem_only_keys())
    if (r.has(key.c_str()))
      r.fail(key, fem ? "no MSM parameter with plant.physics: fem (give young, poisson, density, rayleigh)"
                      : "no FEM parameter with plant.physics: msm (set plant.physics: fem)",
             r.get(key.c_str()));
}

/// perception.projection: the default (1) is the markers' only; another perception type
/// starts from 0 (cloud's builder refuses it given, saying why).
Key projection_key() {
  Key k = number("projection", [](CellConfig& c) -> double& { return c.correction.projection; }, 0, 1, false, "",
                 "markers: fraction of each marker's gap closed at each measurement by moving the twin's state, the "
                 "other free nodes following quasi-statically (0: off; 1: marker nodes put on the markers; "
                 "image_markers: as markers; other perception types: 0)");
  const auto read = k.read;
  k.read = [read](const Reader& r, CellConfig& c) {
    if (c.perception != "markers" && c.perception != "image_markers" && !r.has("projection")) c.correction.projection = 0;
    read(r, c);
  };
  return k;
}

int num_tools(const CellConfig& c) { return static_cast<int>(c.tools.cols()); }
int num_points(const CellConfig& c) { return static_cast<int>(c.features.cols()); }

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = [] {
    std::vector<Section> s;
    s.push_back({"", "keys at the root of the file", {
        text("scenario", [](CellConfig& c) -> std::string& { return c.scenario; }, "name of the run (in the summary)"),
        [] {
          Key k{"seed", "integer", "", ">= 0", "seed of every random draw (sensor.seed defaults to it)", {}, {}, {}};
          k.read = [](const Reader& r, CellConfig& c) {
            c.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<int>(c.seed), 0));
            c.sensor.seed = c.seed;
          };
          k.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.seed; };
          return k;
        }()}, {}});
    s.push_back({"object", "the object's geometry, shared by plant and model (each meshes it at its own resolution)", {
        [] {
          Key k = choice("shape", [](CellConfig& c) -> std::string& { return c.object.shape; },
                         {"block", "disc", "chain", "hemisphere", "file"},
                         "shape of the object (mesh: a Mesh set in code, CellConfig.object.mesh)");
          const auto read = k.read;
          k.read = [read](const Reader& r, CellConfig& c) {
            if (r.has("shape") && r.text("shape", "") == "mesh")
              r.fail("shape", "block | disc | chain | hemisphere | file (a mesh is set from code: "
                     "CellConfig.object.mesh; in a file, give its TetGen stem with shape: file)", r.get("shape"));
            read(r, c);
          };
          return k;
        }(),
        vec3("size", [](CellConfig& c) -> Eigen::Vector3d& { return c.object.size; }, "m", "block: x, y, z extents (> 0)"),
        number("radius", [](CellConfig& c) -> double& { return c.object.radius; }, 0, INFINITY, true, "m",
               "disc and hemisphere"),
        number("length", [](CellConfig& c) -> double& { return c.object.length; }, 0, INFINITY, true, "m", "chain"),
        path_key("file", [](CellConfig& c) -> std::string& { return c.object.file; }, PathKind::kTetgenStem,
                 "TetGen stem (shape: file)")},
        [](const Reader& r, CellConfig& c) {
          if ((c.object.size.array() <= 0).any()) r.fail("size", "[x, y, z] > 0", r.get("size"));
          if (c.object.shape == "file" && c.object.file.empty()) r.fail("file", "a TetGen stem (shape: file)", r.get("file"));
        }});
    s.push_back({"plant", "the simulated object's own MSM (the truth; denser and other parameters than the model)",
                 msm_keys(&CellConfig::plant, true), &check_plant_physics});
    s.push_back({"model", "the controller's MSM (the twin); its step is the clock's (controller.dt, sub-stepped when "
                 "unstable)", msm_keys(&CellConfig::model, false), {}});
    s.push_back({"tools", "the tools (the manipulated points)", {
        points("points", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.tools; }, nullptr, "m",
               "tool points on the rest shape, one per tool (M)"),
        number("max_speed", [](CellConfig& c) -> double& { return c.safety.max_speed; }, 0, SafetyOptions::kHardSpeedCap,
               true, "m/s", "per-tool speed limit (ISO 10218's 0.25 m/s cannot be raised)"),
        number("grasp_radius", [](CellConfig& c) -> double& { return c.grasp_radius; }, 0, INFINITY, false, "m",
               "plant nodes within this of a tool point move with it")}, {}});
    s.push_back({"features", "what is servoed", {
        feature_type("the feature (registry); a mixed vector joins several, points first, e.g. points+moments: "
                     "features.points stacked before the descriptor of the selected surface"),
        points("points", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.features; }, nullptr, "m",
               "feature points on the rest shape (Q; select: points, or the points of a mixed type)"),
        choice("select", [](CellConfig& c) -> std::string& { return c.feature_select; }, {"points", "surface"},
               "points: features.points; surface: the plant mesh's contour (2D, in order) or surface (3D) nodes "
               "but the tools' (chapter 5; the target then taught or read from target.file)"),
        integer("count", [](CellConfig& c) -> int& { return c.feature_count; }, 0, 1 << 20,
                "select surface: how many, spread evenly (0: all)"),
        integer("harmonics", [](CellConfig& c) -> int& { return c.harmonics; }, 0, 64,
                "contour_fourier: the harmonics p_c (dim s = 2 p_c + 3); spherical_fourier: p, in theta"),
        integer("harmonics_phi", [](CellConfig& c) -> int& { return c.harmonics_phi; }, 0, 64,
                "spherical_fourier: q, in phi (dim s = 4 (p + 1)(q + 1) - 2 (p + q))"),
        number("polar_margin", [](CellConfig& c) -> double& { return c.polar_margin; }, 0, 45, false, "deg",
               "spherical_fourier, select surface: leave out the nodes within this angle of the polar axis through "
               "the selection's rest centroid, where the azimuth is undefined (a symmetric object has nodes on it)")}, {}});
    {
      Key box{"box", "[[min x, y, z], [max x, y, z]]", "m", "min <= max",
              "nodes inside this box never move, in plant and model", {}, {}, {}};
      box.read = [](const Reader& r, CellConfig& c) {
        if (!r.has("box")) return;
        const Eigen::Matrix3Xd b = r.points("box", Eigen::Matrix3Xd(), 2);
        if ((b.col(1).array() < b.col(0).array()).any())
          r.fail("box", "[[min x, y, z], [max x, y, z]] with min <= max", r.get("box"));
        c.fixed_box = b;
      };
      box.emit = [](YAML::Emitter& e, const CellConfig& c) { emit_points(e, c.fixed_box); };
      box.present = [](const CellConfig& c) { return c.fixed_box.cols() == 2; };
      Key boxes{"boxes", "list of [[min x, y, z], [max x, y, z]]", "m", "min <= max",
                "more boxes whose nodes never move", {}, {}, {}};
      boxes.read = [](const Reader& r, CellConfig& c) {
        if (!r.has("boxes")) return;
        const YAML::Node list = r.get("boxes");
        if (!list.IsSequence()) r.fail("boxes", "a list of [[min x, y, z], [max x, y, z]]", list);
        c.fixed_boxes.clear();
        for (size_t i = 0; i < list.size(); ++i) {
          YAML::Node one;
          one["box"] = list[i];
          const Reader br(one, r.join("boxes[" + std::to_string(i) + "]"), r.source());
          const Eigen::Matrix3Xd b = br.points("box", Eigen::Matrix3Xd(), 2);
          if ((b.col(1).array() < b.col(0).array()).any())
            r.fail("boxes[" + std::to_string(i) + "]", "[[min x, y, z], [max x, y, z]] with min <= max", list[i]);
          c.fixed_boxes.push_back(b);
        }
      };
      boxes.emit = [](YAML::Emitter& e, const CellConfig& c) {
        e << YAML::BeginSeq;
        for (const Eigen::Matrix3Xd& b : c.fixed_boxes) emit_points(e, b);
        e << YAML::EndSeq;
      };
      boxes.present = [](const CellConfig& c) { return !c.fixed_boxes.empty(); };
      Key pts = points("points", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.fixed_points; }, nullptr, "m",
                       "points whose nearest node (in plant and model) never moves");
      pts.present = [](const CellConfig& c) { return c.fixed_points.cols() > 0; };
      s.push_back({"fixed", "the object held (the thesis's one-side support, Table 4.1)", {box, boxes, pts}, {}});
    }
    {
      Key list{"", "list of {point, amplitude, period, until, start}", "m, m, s, s, s", "",
               "points moved as x0 + amplitude sin(2 pi (t - start) / period) from `start` (default 0) until "
               "`until`, then released (Figs. 3.20-3.21; a push by hand, Figs. 4.13-4.14: until = start + period / 2)",
               {}, {}, {}};
      list.read = [](const Reader& r, CellConfig& c) {
        if (!r.node().IsDefined() || r.node().IsNull()) return;
        if (!r.node().IsSequence()) r.fail("", "a list of {point, amplitude, period, until, start}", r.node());
        c.perturbations.clear();
        for (size_t i = 0; i < r.node().size(); ++i) {
          const Reader p(r.node()[i], r.join("") + "[" + std::to_string(i) + "]", r.source());
          p.only({"point", "amplitude", "period", "until", "start"});
          Perturbation q;
          if (!p.has("point")) p.fail("point", "[x, y, z]", p.get("point"));
          q.point = p.vec3("point", q.point);
          q.amplitude = p.vec3("amplitude", q.amplitude);
          q.period = p.number("period", q.period, 0, INFINITY, true);
          q.until = p.number("until", q.until, 0);
          q.start = p.number("start", q.start, 0);
          if (q.start >= q.until) p.fail("start", "a time before until (" + std::to_string(q.until) + " s)", p.get("start"));
          c.perturbations.push_back(q);
        }
      };
      list.emit = [](YAML::Emitter& e, const CellConfig& c) {
        e << YAML::BeginSeq;
        for (const Perturbation& p : c.perturbations) {
          e << YAML::BeginMap << YAML::Key << "point" << YAML::Value;
          emit_vec3(e, p.point);
          e << YAML::Key << "amplitude" << YAML::Value;
          emit_vec3(e, p.amplitude);
          e << YAML::Key << "period" << YAML::Value << p.period << YAML::Key << "until" << YAML::Value << p.until;
          if (p.start > 0) e << YAML::Key << "start" << YAML::Value << p.start;
          e << YAML::EndMap;
        }
        e << YAML::EndSeq;
      };
      list.present = [](const CellConfig& c) { return !c.perturbations.empty(); };
      s.push_back({"perturbations", "perturbation points (a list, not a mapping)", {list}, {}});
    }
    {
      Section t{"target", "the wanted configuration", {}, {}};
      t.keys.push_back(choice("mode", [](CellConfig& c) -> std::string& { return c.target.mode; },
                              {"offset", "positions", "teach", "file"}, "how the target is given"));
      Key off = points("offsets", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.target.values; }, &num_points, "m",
                       "mode offset: displacement of each feature point from its rest position");
      const auto read_off = off.read;
      off.read = [read_off](const Reader& r, CellConfig& c) {
        if (c.target.mode != "offset") return;
        if (c.feature_select == "surface")
          r.fail("mode", "teach or file (features.select: surface picks the points when the cell is built)", r.get("mode"));
        if (c.target.values.cols() != num_points(c) && !r.has("offsets"))
          r.fail("offsets", std::to_string(num_points(c)) + " offsets", r.get("offsets"));
        read_off(r, c);
      };
      off.present = [](const CellConfig& c) { return c.target.mode == "offset"; };
      t.keys.push_back(off);
      Key pos = points("positions", [](CellConfig& c) -> Eigen::Matrix3Xd& { return c.target.values; }, &num_points, "m",
                       "mode positions: the target of each feature point");
      const auto read_pos = pos.read;
      pos.read = [read_pos](const Reader& r, CellConfig& c) {
        if (c.target.mode != "positions") return;
        if (c.feature_select == "surface")
          r.fail("mode", "teach or file (features.select: surface picks the points when the cell is built)", r.get("mode"));
        if (!r.has("positions")) r.fail("positions", std::to_string(num_points(c)) + " positions", r.get("positions"));
        read_pos(r, c);
      };
      pos.present = [](const CellConfig& c) { return c.target.mode == "positions"; };
      t.keys.push_back(pos);
      Key mot{"motions", "list of {duration, velocities}", "s, m/s", "",
              "mode teach: tool motions applied to the plant before it settles and the features are recorded (3.2.3.1)",
              {}, {}, {}};
      mot.read = [](const Reader& r, CellConfig& c) {
        if (c.target.mode != "teach") return;
        const YAML::Node list = r.get("motions");
        if (!list.IsSequence() || list.size() == 0) r.fail("motions", "a non-empty list of {duration, velocities}", list);
        c.target.motions.clear();
        for (size_t i = 0; i < list.size(); ++i) {
          const Reader m(list[i], r.join("motions[" + std::to_string(i) + "]"), r.source());
          m.only({"duration", "velocities"});
          ToolMotion tm;
          tm.duration = m.number("duration", 1.0, 0, INFINITY, true);
          if (!m.has("velocities"))
            m.fail("velocities", std::to_string(num_tools(c)) + " tool velocities [vx, vy, vz]", m.get("velocities"));
          tm.velocities = m.points("velocities", Eigen::Matrix3Xd(), num_tools(c));
          c.target.motions.push_back(tm);
        }
      };
      mot.emit = [](YAML::Emitter& e, const CellConfig& c) {
        e << YAML::BeginSeq;
        for (const ToolMotion& m : c.target.motions) {
          e << YAML::BeginMap << YAML::Key << "duration" << YAML::Value << m.duration << YAML::Key << "velocities"
            << YAML::Value;
          emit_points(e, m.velocities);
          e << YAML::EndMap;
        }
        e << YAML::EndSeq;
      };
      mot.present = [](const CellConfig& c) { return c.target.mode == "teach"; };
      t.keys.push_back(mot);
      Key settle = number("settle", [](CellConfig& c) -> double& { return c.target.settle; }, 0, INFINITY, false, "s",
                          "mode teach: settling time before recording");
      settle.present = mot.present;
      const auto read_settle = settle.read;
      settle.read = [read_settle](const Reader& r, CellConfig& c) {
        if (c.target.mode == "teach") read_settle(r, c);
      };
      t.keys.push_back(settle);
      Key file = path_key("file", [](CellConfig& c) -> std::string& { return c.target.file; }, PathKind::kFile,
                          "mode file: the desired shape, a points file (x y z per line: the feature points in order, "
                          "as msmpy shape writes them) or a TetGen .node file of the whole plant mesh (the feature "
                          "nodes read from it)",
                          [](const CellConfig& c) { return c.target.mode == "file"; });
      const auto read_path = file.read;
      file.read = [read_path](const Reader& r, CellConfig& c) {
        if (c.target.mode == "file" && r.text("file", "").empty())
          r.fail("file", "the path of the desired shape's points (mode file)", r.get("file"));
        read_path(r, c);
      };
      file.present = [](const CellConfig& c) { return c.target.mode == "file"; };
      t.keys.push_back(file);
      s.push_back(t);
    }
    {
      Section k{"controller", "the controller and the clock", {}, {}};
      k.keys.push_back(registered("type", [](CellConfig& c) -> std::string& { return c.controller; }, &controller_registry,
                                  "the controller (registry): pa | pa_no_b | pa_fd | mpc | broyden | local_ls | wls | pid | ..."));
      k.keys.push_back(number("gain", [](CellConfig& c) -> double& { return c.pa.gain; }, 0, INFINITY, true, "1/s",
                              "lambda of (3.70) (and of the estimators)"));
      k.keys.push_back(integer("rho", [](CellConfig& c) -> int& { return c.clock.rho; }, 1, 1000,
                               "model steps per control period (the clock: period = rho dt)"));
      k.keys.push_back(number("dt", [](CellConfig& c) -> double& { return c.clock.dt; }, 0, INFINITY, true, "s",
                              "the controller model's step (the clock)"));
      Key ff = boolean("feedforward", [](CellConfig& c) -> bool& { return c.pa.feedforward; },
                       "include -A^+ b (pa_no_b: always off)");
      ff.read = [](const Reader& r, CellConfig& c) {
        c.pa.feedforward = r.boolean("feedforward", c.pa.feedforward);
        if (c.controller == "pa_no_b") c.pa.feedforward = false;
        c.pa.finite_difference = c.controller == "pa_fd";
      };
      k.keys.push_back(ff);
      k.keys.push_back(number("pinv_damping", [](CellConfig& c) -> double& { return c.pa.pinv_damping; }, 0, INFINITY,
                              false, "", "mu of the damped pseudo-inverse (0: Moore-Penrose)"));
      k.keys.push_back(integer("prediction_periods", [](CellConfig& c) -> int& { return c.pa.prediction_periods; }, 1,
                               1000, "A and b predict over this many periods (1: the thesis's (3.70))"));
      k.keys.push_back(boolean("quasi_static", [](CellConfig& c) -> bool& { return c.pa.quasi_static; },
                               "A = the twin's quasi-static response (the limit of prediction_periods -> inf)"));
      k.keys.push_back(integer("quasi_static_refresh", [](CellConfig& c) -> int& { return c.pa.quasi_static_refresh; },
                               1, 100000, "quasi_static: recompute A every this many periods (1: every period)"));
      {
        Key contacts{"table_contacts", "string", "", "touching | bearing",
                     "quasi_static: the twin's nodes its A holds on the table: touching it (the default), or "
                     "within 0.5 mm and pressed by 3 times their weight (faster, docs/comparison.md)",
                     {}, {}, {}};
        contacts.read = [](const Reader& r, CellConfig& c) {
          if (!r.has("table_contacts")) return;
          const std::string v = r.text("table_contacts", "");
          if (v == "touching") c.pa.table_contact = TableContact::touching();
          else if (v == "bearing") c.pa.table_contact = TableContact::bearing();
          else r.fail("table_contacts", "one of touching | bearing", r.get("table_contacts"));
        };
        contacts.emit = [](YAML::Emitter& e, const CellConfig& c) {
          e << (c.pa.table_contact.band > 0 ? "bearing" : "touching");
        };
        k.keys.push_back(contacts);
      }
      k.keys.push_back(boolean("locality", [](CellConfig& c) -> bool& { return c.pa.locality; },
                               "tangent Jacobian: skip nodes the influence cannot reach (exact)"));
      k.keys.push_back(integer("threads", [](CellConfig& c) -> int& { return c.pa.threads; }, 1, 64,
                               "tangent Jacobian threads"));
      const auto mpc = [](CellConfig& c) -> MpcOptions& { return c.mpc; };
      k.keys.push_back(integer("mpc_horizon", [mpc](CellConfig& c) -> int& { return mpc(c).horizon; }, 1, 200,
                               "mpc: control periods predicted (H)"));
      k.keys.push_back(integer("mpc_refresh", [mpc](CellConfig& c) -> int& { return mpc(c).refresh; }, 1, 100000,
                               "mpc: the twin's step response is recomputed every this many periods"));
      k.keys.push_back(boolean("mpc_reference", [mpc](CellConfig& c) -> bool& { return mpc(c).reference; },
                               "mpc: track the exponential of (3.70) at rate controller.gain (false: the target at every period)"));
      k.keys.push_back(number("mpc_terminal_weight", [mpc](CellConfig& c) -> double& { return mpc(c).terminal_weight; },
                              0, INFINITY, true, "", "mpc: weight of the last period's feature error (the others: 1)"));
      k.keys.push_back(number("mpc_motion_weight", [mpc](CellConfig& c) -> double& { return mpc(c).motion_weight; }, 0,
                              INFINITY, false, "", "mpc: weight of the tools' displacement per period (against the feature error)"));
      k.keys.push_back(number("mpc_rate_weight", [mpc](CellConfig& c) -> double& { return mpc(c).rate_weight; }, 0,
                              INFINITY, false, "", "mpc: weight of its change from period to period"));
      k.keys.push_back(number("mpc_slack_weight", [mpc](CellConfig& c) -> double& { return mpc(c).slack_weight; }, 0,
                              INFINITY, true, "", "mpc: weight of a soft constraint's violation (per mm, N, mm)"));
      k.keys.push_back(number("mpc_max_stretch", [mpc](CellConfig& c) -> double& { return mpc(c).max_stretch; }, 0,
                              INFINITY, false, "",
                              "mpc: bound on the tools' springs' length / rest length (soft; 0: safety.stretch_soft, "
                              "when that is set)"));
      k.keys.push_back(number("mpc_max_force", [mpc](CellConfig& c) -> double& { return mpc(c).max_force; }, 0,
                              INFINITY, false, "N",
                              "mpc: bound on each axis of the twin's reaction at each tool (soft; 0: safety.force_soft, "
                              "when that is set)"));
      k.keys.push_back(integer("mpc_max_iterations", [mpc](CellConfig& c) -> int& { return mpc(c).max_iterations; }, 1,
                               100000, "mpc: the QP solver's iteration limit"));
      k.keys.push_back(number("mpc_tolerance", [mpc](CellConfig& c) -> double& { return mpc(c).tolerance; }, 0, INFINITY,
                              true, "", "mpc: the QP solver's absolute tolerance (mm-scaled units)"));
      const auto est = [](CellConfig& c) -> EstimatorOptions& { return c.estimator; };
      k.keys.push_back(number("alpha", [est](CellConfig& c) -> double& { return est(c).alpha; }, 0, 1, true, "",
                              "broyden: update speed"));
      k.keys.push_back(integer("window", [est](CellConfig& c) -> int& { return est(c).window; }, 1, 100000,
                               "local_ls, wls: pairs in the fit"));
      k.keys.push_back(integer("horizon", [est](CellConfig& c) -> int& { return est(c).horizon; }, 0, 100000,
                               "periods each (ds, dq) pair spans (0: the method's default)"));
      k.keys.push_back(number("min_motion", [est](CellConfig& c) -> double& { return est(c).min_motion; }, 0, INFINITY,
                              false, "m", "pairs with less tool motion are skipped (0: the method's default)"));
      k.keys.push_back(number("excitation", [est](CellConfig& c) -> double& { return est(c).excitation; }, 0, 1, true, "",
                              "local_ls, wls: fit only along directions excited above this fraction"));
      k.keys.push_back(number("forgetting", [est](CellConfig& c) -> double& { return est(c).forgetting; }, 0, 1, true, "",
                              "wls: weight of a pair k periods old = forgetting^k"));
      k.keys.push_back(number("confidence", [est](CellConfig& c) -> double& { return est(c).confidence; }, 0, INFINITY,
                              false, "m", "wls: a row is updated only above this RMS of ds"));
      k.keys.push_back(number("explore_speed", [est](CellConfig& c) -> double& { return est(c).explore_speed; }, 0,
                              INFINITY, true, "m/s", "estimators: speed of the exploratory motions"));
      k.keys.push_back(integer("explore_periods", [est](CellConfig& c) -> int& { return est(c).explore_periods; }, 1,
                               100000, "estimators: periods of each exploratory motion"));
      k.keys.push_back(integer("explore_settle", [est](CellConfig& c) -> int& { return est(c).explore_settle; }, 1,
                               100000, "estimators: still periods around each exploratory motion"));
      k.keys.push_back(number("kp", [](CellConfig& c) -> double& { return c.pid.kp; }, 0, INFINITY, false, "1/s", "pid, nearest_p"));
      k.keys.push_back(number("ki", [](CellConfig& c) -> double& { return c.pid.ki; }, 0, INFINITY, false, "1/s^2", "pid"));
      k.keys.push_back(number("kd", [](CellConfig& c) -> double& { return c.pid.kd; }, 0, INFINITY, false, "", "pid"));
      s.push_back(k);
    }
    {
      Section t{"sensor", "the camera", {}, {}};
      t.keys.push_back(registered("type", [](CellConfig& c) -> std::string& { return c.sensor_type; }, &sensor_registry,
                                  "the sensor (registry)"));
      Key noise{"noise", "string", "", "none | uniform | gaussian", "noise on every coordinate", {}, {}, {}};
      noise.read = [](const Reader& r, CellConfig& c) {
        c.sensor.noise = noise_type(r.choice("noise", noise_name(c.sensor.noise), {"none", "uniform", "gaussian"}));
      };
      noise.emit = [](YAML::Emitter& e, const CellConfig& c) { e << noise_name(c.sensor.noise); };
      t.keys.push_back(noise);
      t.keys.push_back(number("amplitude", [](CellConfig& c) -> double& { return c.sensor.amplitude; }, 0, INFINITY, false,
                              "m", "uniform: max |noise| per axis; gaussian: sigma"));
      t.keys.push_back(number("dropout", [](CellConfig& c) -> double& { return c.sensor.dropout; }, 0, 0.999, false, "",
                              "probability that a measurement is lost (any sensor.type)"));
      t.keys.push_back(integer("latency", [](CellConfig& c) -> int& { return c.sensor.latency; }, 0, 1000,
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
      Key cams{"cameras", "list of {position, look_at | rotation, width, height, px, py, u0, v0}", "m, m | rad, px",
               "", "type depth: the RGB-D cameras, each at `position` looking at `look_at` (or oriented by theta-u "
               "`rotation` of wRc), its intrinsics as vpCameraParameters (default 640 x 480, px = py = 600, the "
               "image centre); empty: one looking down from 0.6 m above the object", {}, {}, {}};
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
            if ((*cam.look_at - cam.position).norm() < 1e-6) a.fail("look_at", "a point away from the position", a.get("look_at"));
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
            << YAML::Key << "px" << YAML::Value << cam.px << YAML::Key << "py" << YAML::Value << cam.py << YAML::Key
            << "u0" << YAML::Value << cam.u0 << YAML::Key << "v0" << YAML::Value << cam.v0 << YAML::EndMap;
        }
        e << YAML::EndSeq;
      };
      cams.present = [](const CellConfig& c) { return !c.cameras.empty(); };
      t.keys.push_back(cams);
      const auto d = [](CellConfig& c) -> DepthCameraOptions& { return c.depth; };
      t.keys.push_back(number("depth_noise", [d](CellConfig& c) -> double& { return d(c).noise; }, 0, INFINITY, false,
                              "1/m", "type depth: c of the depth noise sigma = c z^2 (0.003: 1 mm at 0.6 m)"));
      t.keys.push_back(number("min_range", [d](CellConfig& c) -> double& { return d(c).min_range; }, 0, INFINITY, true,
                              "m", "type depth: nearer is invalid (depth 0)"));
      t.keys.push_back(number("max_range", [d](CellConfig& c) -> double& { return d(c).max_range; }, 0, INFINITY, true,
                              "m", "type depth: farther is invalid (depth 0)"));
      t.keys.push_back(number("block_dropout", [d](CellConfig& c) -> double& { return d(c).block_dropout; }, 0, 0.999,
                              false, "", "type depth: probability per frame that a pixel block is lost (depth 0)"));
      t.keys.push_back(integer("block_size", [d](CellConfig& c) -> int& { return d(c).block_size; }, 1, 10000,
                               "type depth: side of a dropout block, pixels"));
      t.keys.push_back(number("flying_pixels", [d](CellConfig& c) -> double& { return d(c).flying_pixels; }, 0, 1, false,
                              "", "type depth: probability that a silhouette-edge pixel takes a depth between the two "
                              "surfaces"));
      t.keys.push_back(path_key("record", [](CellConfig& c) -> std::string& { return c.record; }, PathKind::kOutput,
                                "folder the depth frames are written to as they are taken (PCD files, index.txt; "
                                "empty: none; msm::pcl)"));
      t.keys.push_back(path_key("replay", [](CellConfig& c) -> std::string& { return c.replay; }, PathKind::kFolder,
                                "type depth_replay: folder of recorded depth frames (sensor.record's)"));
      t.keys.push_back(number("tool_radius", [d](CellConfig& c) -> double& { return d(c).tool_radius; }, 0, INFINITY,
                              false, "m", "type depth: the tools drawn as spheres of this radius (0: not drawn)"));
      t.keys.push_back(number("texture", [d](CellConfig& c) -> double& { return d(c).texture; }, 0, INFINITY, false, "m",
                              "type rgbd: wavelength of the object's texture, painted on its material (0: plain)"));
      t.keys.push_back(number("colour_noise", [d](CellConfig& c) -> double& { return d(c).colour_noise; }, 0, 255, false,
                              "grey levels", "type rgbd: sigma of each pixel's brightness noise"));
      t.keys.push_back(number("blur", [d](CellConfig& c) -> double& { return d(c).blur; }, 0, 20, false, "pixels",
                              "type rgbd: sigma of the colour image's Gaussian blur (0: none)"));
      s.push_back(t);
    }
    s.push_back({"perception", "from measurements to what the features read, and twin corrections", {
        perception_type(),
        number("gain", [](CellConfig& c) -> double& { return c.correction.gain; }, 0, INFINITY, false, "N/m",
               "markers, cloud: K of the constraint forces (4.7) pulling the twin's marker nodes to the measured "
               "markers, or its surface nodes to the cloud (0: the twin runs open loop)"),
        number("max_force", [](CellConfig& c) -> double& { return c.correction.max_force; }, 0, INFINITY, false, "N",
               "markers, cloud: saturation of each constraint force (0: none)"),
        projection_key(),
        number("max_shift", [](CellConfig& c) -> double& { return c.correction.max_shift; }, 0, INFINITY, false, "m",
               "markers: saturation of each marker's shift per measurement (0: none)"),
        number("integral", [](CellConfig& c) -> double& { return c.cloud.integral; }, 0, INFINITY, false, "N/m",
               "cloud: K_I, each frame adds K_I times a seen node's gap to a force held from then on (0: none)"),
        number("voxel", [](CellConfig& c) -> double& { return c.cloud.voxel; }, 0, INFINITY, false, "m",
               "cloud: voxel grid leaf (0: no downsampling)"),
        number("crop_margin", [](CellConfig& c) -> double& { return c.cloud.crop_margin; }, 0, INFINITY, false, "m",
               "cloud: the object is what lies within this of the twin's bounding box"),
        number("table_margin", [](CellConfig& c) -> double& { return c.cloud.table_margin; }, 0, INFINITY, false, "m",
               "cloud: points this near the twin's table plane are the table's"),
        number("tool_clearance", [](CellConfig& c) -> double& { return c.cloud.tool_clearance; }, 0, INFINITY, false,
               "m", "cloud: points this near a tool are the tool's (removed; the tool point added as known)"),
        number("max_correspondence", [](CellConfig& c) -> double& { return c.cloud.max_correspondence; }, 0, INFINITY,
               true, "m", "cloud: farther cloud-twin pairs are not corresponded"),
        boolean("icp", [](CellConfig& c) -> bool& { return c.cloud.icp; },
                "cloud: align the twin's visible surface rigidly on the cloud (ICP) before the correspondences"),
        integer("icp_iterations", [](CellConfig& c) -> int& { return c.cloud.icp_iterations; }, 1, 1000,
                "cloud: ICP's iterations (not converged within them: the frame is refused)"),
        integer("icp_points", [](CellConfig& c) -> int& { return c.cloud.icp_points; }, 3, 1 << 30,
                "cloud: ICP aligns at most this many of the twin's visible nodes (evenly spread)"),
        number("max_distance", [](CellConfig& c) -> double& { return c.cloud.max_distance; }, 0, INFINITY, true, "m",
               "cloud: a mean cloud-to-twin distance (each point's counted at most twice this) above this refuses the frame"),
        integer("min_points", [](CellConfig& c) -> int& { return c.cloud.min_points; }, 3, 1 << 30,
                "cloud: fewer object points refuse the frame"),
        number("line_tolerance", [](CellConfig& c) -> double& { return c.cloud.line_tolerance; }, 0, INFINITY, false,
               "m", "cloud: object points spread less than this off a line are degenerate"),
        number("occlusion_tolerance", [](CellConfig& c) -> double& { return c.cloud.occlusion_tolerance; }, 0, INFINITY,
               false, "m", "cloud: a twin triangle facing a camera is hidden when its centre lies farther than this "
               "behind the twin's nearest surface at its pixel"),
        vec3("marker_colour", [](CellConfig& c) -> Eigen::Vector3d& { return c.image_markers.colour; }, "RGB 0-255",
             "the markers' colour: what image_markers looks for, what sensor.type rgbd paints"),
        number("marker_radius", [](CellConfig& c) -> double& { return c.image_markers.marker_radius; }, 0, INFINITY, true,
               "m", "the markers' radius: what image_markers expects, what sensor.type rgbd paints"),
        number("colour_tolerance", [](CellConfig& c) -> double& { return c.image_markers.colour_tolerance; }, 0, 1, true,
               "", "image_markers: largest chromaticity distance of a marker's pixel to marker_colour"),
        number("min_brightness", [](CellConfig& c) -> double& { return c.image_markers.min_brightness; }, 0, 255, false,
               "grey levels", "image_markers: darker pixels are no marker's"),
        number("min_area", [](CellConfig& c) -> double& { return c.image_markers.min_area; }, 0, 1, false, "",
               "image_markers: a blob of less than this fraction of a facing marker's image area is occluded"),
        integer("search", [](CellConfig& c) -> int& { return c.image_markers.search; }, 1, 1000,
                "image_markers: pixels around its predicted pixel where a marker not tracked is searched"),
        number("max_gap", [](CellConfig& c) -> double& { return c.image_markers.max_gap; }, 0, INFINITY, true, "m",
               "image_markers: a marker lifted farther than this from the twin's prediction, or hidden by a surface "
               "this much in front of it, is not used"),
        number("fuse_tolerance", [](CellConfig& c) -> double& { return c.image_markers.fuse_tolerance; }, 0, INFINITY,
               true, "m", "image_markers: cameras whose liftings of a marker are farther apart make it ambiguous"),
        integer("min_depth_pixels", [](CellConfig& c) -> int& { return c.image_markers.min_depth_pixels; }, 1, 1 << 20,
                "image_markers: fewer valid depth pixels on a blob: the marker is not lifted")}, {}});
    {
      Key arms{"arms", "list of {model, position, rotation, base_file, stick, tilt, joints}", "-, m, rad, -, m, deg, rad",
               "", "type viper: one arm per tool, its base cMf in the control frame (position and theta-u, or "
               "base_file: a 4 x 4 matrix), the stick from flange to tip, its lean from the vertical toward the base "
               "(default 45), the first joints (6; default: solved to put the tip on the tool's point)", {}, {}, {}};
      arms.read = [](const Reader& r, CellConfig& c) {
        if (!r.has("arms")) return;
        const YAML::Node list = r.get("arms");
        if (!list.IsSequence() || list.size() == 0) r.fail("arms", "a non-empty list of {model, position, ...}", list);
        c.arms.clear();
        for (size_t i = 0; i < list.size(); ++i) {
          const Reader a(list[i], r.join("arms[" + std::to_string(i) + "]"), r.source());
          a.only({"model", "position", "rotation", "base_file", "stick", "tilt", "joints"});
          ArmConfig arm;
          arm.model = a.choice("model", arm.model, {"viper850", "viper650"});
          arm.position = a.vec3("position", arm.position);
          arm.rotation = a.vec3("rotation", arm.rotation);
          arm.base_file = resolve_path(a, "base_file", a.text("base_file", ""), PathKind::kFile);
          arm.stick = a.number("stick", arm.stick, 0, INFINITY, true);
          arm.tilt = a.number("tilt", arm.tilt, 0, 80);
          if (a.has("joints")) {
            const YAML::Node q = a.get("joints");
            if (!q.IsSequence() || q.size() != 6) a.fail("joints", "a list of 6 joint values (rad)", q);
            arm.joints.resize(6);
            for (int j = 0; j < 6; ++j) {
              try {
                arm.joints[j] = q[j].as<double>();
              } catch (const YAML::Exception&) {
                a.fail("joints", "a list of 6 joint values (rad)", q);
              }
              if (!std::isfinite(arm.joints[j])) a.fail("joints", "finite joint values (rad)", q);
            }
          }
          c.arms.push_back(arm);
        }
      };
      arms.emit = [](YAML::Emitter& e, const CellConfig& c) {
        e << YAML::BeginSeq;
        for (const ArmConfig& a : c.arms) {
          e << YAML::BeginMap << YAML::Key << "model" << YAML::Value << a.model << YAML::Key << "position"
            << YAML::Value;
          emit_vec3(e, a.position);
          e << YAML::Key << "rotation" << YAML::Value;
          emit_vec3(e, a.rotation);
          if (!a.base_file.empty()) e << YAML::Key << "base_file" << YAML::Value << a.base_file;
          e << YAML::Key << "stick" << YAML::Value << a.stick << YAML::Key << "tilt" << YAML::Value << a.tilt;
          if (a.joints.size()) {
            e << YAML::Key << "joints" << YAML::Value << YAML::Flow
              << std::vector<double>(a.joints.data(), a.joints.data() + a.joints.size());
          }
          e << YAML::EndMap;
        }
        e << YAML::EndSeq;
      };
      arms.present = [](const CellConfig& c) { return !c.arms.empty(); };
      s.push_back({"robots", "what moves the tools", {
          registered("type", [](CellConfig& c) -> std::string& { return c.robot; }, &robot_registry,
                     "the robots (registry): kinematic | viper (ViSP's Viper 850 / 650 arms, simulated, msm::visp) | "
                     "viper_hw (the real arms, where ViSP has their drivers)"),
          arms,
          number("max_joint_speed", [](CellConfig& c) -> double& { return c.max_joint_speed; }, 0, INFINITY, true,
                 "rad/s", "type viper: every joint's speed limit (a faster command is scaled, its direction kept)")},
                   [](const Reader& r, CellConfig& c) {
                     if (!c.arms.empty() && c.arms.size() != static_cast<size_t>(c.tools.cols()))
                       r.fail("arms", "one arm per tool (" + std::to_string(c.tools.cols()) + ")", r.get("arms"));
                   }});
    }
    {
      const auto o = [](CellConfig& c) -> SafetyOptions& { return c.safety; };
      Section t{"safety", "the filter between the controller and the robots", {}, {}};
      t.keys.push_back(boolean("keep_direction", [o](CellConfig& c) -> bool& { return o(c).keep_direction; },
                               "saturate with one factor for all tools (the command's direction kept); false: each "
                               "tool clipped on its own"));
      t.keys.push_back(number("max_acceleration", [o](CellConfig& c) -> double& { return o(c).max_acceleration; }, 0,
                              INFINITY, false, "m/s^2", "limit on the change of a tool's velocity (0: off)"));
      t.keys.push_back(integer("watchdog_periods", [o](CellConfig& c) -> int& { return o(c).watchdog_periods; }, 1,
                               100000, "no fresh measurement (by stamp) for this many periods: halt"));
      t.keys.push_back(number("stretch_soft", [o](CellConfig& c) -> double& { return o(c).stretch_soft; }, 0, INFINITY,
                              false, "", "twin spring stretch L/l0 above which the tools slow down (0: off)"));
      t.keys.push_back(number("stretch_hard", [o](CellConfig& c) -> double& { return o(c).stretch_hard; }, 0, INFINITY,
                              false, "", "... at which they stop and the run ends (0: off)"));
      t.keys.push_back(number("force_soft", [o](CellConfig& c) -> double& { return o(c).force_soft; }, 0, INFINITY, false,
                              "N", "reaction force at a tool above which the tools slow down (0: off)"));
      t.keys.push_back(number("force_hard", [o](CellConfig& c) -> double& { return o(c).force_hard; }, 0, INFINITY, false,
                              "N", "... at which they stop and the run ends (0: off)"));
      t.keys.push_back(integer("max_overruns", [o](CellConfig& c) -> int& { return o(c).max_overruns; }, 0, 100000,
                               "late periods in a row that end the run (0: count only)"));
      t.keys.push_back(integer("max_faults", [o](CellConfig& c) -> int& { return o(c).max_faults; }, 1, 100000,
                               "non-finite commands or measurements in a row that end the run"));
      t.keys.push_back(number("min_feature_condition", [o](CellConfig& c) -> double& { return o(c).min_feature_condition; },
                              0, 1, false, "", "the measured feature's condition (logged as feature_condition) below "
                              "which the tools are held still, its interaction matrix not trusted (0: off)"));
      t.keys.push_back(number("error_growth", [o](CellConfig& c) -> double& { return o(c).error_growth; }, 0, INFINITY,
                              false, "", "model watchdog: the measured error above this x its first value (and above "
                              "error_growth_min) holds the tools and ends the run (0: off)"));
      t.keys.push_back(number("error_growth_min", [o](CellConfig& c) -> double& { return o(c).error_growth_min; }, 0,
                              INFINITY, false, "m", "... and above this"));
      t.keys.push_back(integer("opposite_periods", [o](CellConfig& c) -> int& { return o(c).opposite_periods; }, 0,
                               100000, "model watchdog: the features' measured displacement over this many periods "
                               "against the twin's predicted one (both above opposite_min_motion) ends the run (0: off; off by default: "
                               "the twin's motion after a projection on the markers is no prediction)"));
      t.keys.push_back(number("opposite_min_motion", [o](CellConfig& c) -> double& { return o(c).opposite_min_motion; },
                              0, INFINITY, false, "m", "... both displacements longer than this"));
      const auto arm_key = [&](const char* name, double SafetyOptions::*field, const char* unit, const char* doc) {
        t.keys.push_back(number(name, [o, field](CellConfig& c) -> double& { return o(c).*field; }, 0, INFINITY, false,
                                unit, doc));
      };
      arm_key("joint_margin_soft", &SafetyOptions::joint_margin_soft, "rad",
              "arms: a joint this near its limit slows the tools (0: off)");
      arm_key("joint_margin_hard", &SafetyOptions::joint_margin_hard, "rad", "... this near stops them and ends the run");
      arm_key("condition_soft", &SafetyOptions::condition_soft, "",
              "arms: the condition number of an arm's Jacobian above which the tools slow (MoveIt Servo's 17; 0: off)");
      arm_key("condition_hard", &SafetyOptions::condition_hard, "", "... at which they stop (MoveIt Servo's 30)");
      arm_key("clearance_soft", &SafetyOptions::clearance_soft, "m",
              "arms: the distance between two arms' link capsules below which the tools slow (0: off)");
      arm_key("clearance_hard", &SafetyOptions::clearance_hard, "m", "... at which they stop");
      arm_key("link_radius", &SafetyOptions::link_radius, "m", "arms: the radius of their link capsules");
      {
        Key box{"workspace", "[[min x, y, z], [max x, y, z]]", "m", "min < max",
                "a box every tool point must stay in (control frame): the tools slow within workspace_margin of its "
                "faces and stop outside it (any robots)", {}, {}, {}};
        box.read = [o](const Reader& r, CellConfig& c) {
          if (!r.has("workspace")) return;
          const Eigen::Matrix3Xd b = r.points("workspace", Eigen::Matrix3Xd(), 2);
          if ((b.col(1).array() <= b.col(0).array()).any())
            r.fail("workspace", "[[min x, y, z], [max x, y, z]] with min < max", r.get("workspace"));
          o(c).workspace = b;
        };
        box.emit = [](YAML::Emitter& e, const CellConfig& c) { emit_points(e, c.safety.workspace); };
        box.present = [](const CellConfig& c) { return c.safety.workspace.cols() == 2; };
        t.keys.push_back(box);
      }
      arm_key("workspace_margin", &SafetyOptions::workspace_margin, "m", "the slow-down band inside safety.workspace");
      t.check = [](const Reader&, CellConfig& c) {
        SafetyFilter(c.safety, ControlClock(c.clock.dt, c.clock.rho), 1);  // the pairs of limits
      };
      s.push_back(t);
    }
    {
      const auto o = [](CellConfig& c) -> IdentifyOptions& { return c.identify.options; };
      const auto on = [](CellConfig& c) -> OnlineIdentifyOptions& { return c.identify.online_options; };
      s.push_back({"identify", "identification of the model's stiffness and dampings from a short excitation of the "
                   "tools before servoing (the model, twin and controller are then built with the fit)", {
          boolean("enabled", [](CellConfig& c) -> bool& { return c.identify.enabled; }, "run the identification"),
          number("speed", [](CellConfig& c) -> double& { return c.identify.speed; }, 0, SafetyOptions::kHardSpeedCap,
                 true, "m/s", "peak speed of each tool axis's sine (axis i: i + 1 cycles over the excitation)"),
          integer("periods", [](CellConfig& c) -> int& { return c.identify.periods; }, 1, 100000,
                  "periods of excitation (every tool back at its start at the end)"),
          integer("settle_periods", [](CellConfig& c) -> int& { return c.identify.settle_periods; }, 0, 100000,
                  "still periods after the excitation (the relaxation is fitted too)"),
          boolean("fit_stiffness", [o](CellConfig& c) -> bool& { return o(c).fit_stiffness; },
                  "fit a factor on the model's stiffness"),
          boolean("fit_damping", [o](CellConfig& c) -> bool& { return o(c).fit_damping; },
                  "fit the absolute damping D"),
          boolean("fit_spring_damping", [o](CellConfig& c) -> bool& { return o(c).fit_spring_damping; },
                  "fit the spring damping c"),
          integer("max_iterations", [o](CellConfig& c) -> int& { return o(c).max_iterations; }, 1, 1000,
                  "Levenberg-Marquardt iterations"),
          number("one_period_weight", [o](CellConfig& c) -> double& { return o(c).one_period_weight; }, 0, INFINITY,
                 false, "", "weight of the one-period motion residuals beside the trajectory's"),
          boolean("online", [](CellConfig& c) -> bool& { return c.identify.online; },
                  "refine the parameters enabled by fit_* during servoing from every period's measured motion "
                  "(with or without `enabled`)"),
          integer("online_every", [on](CellConfig& c) -> int& { return on(c).every; }, 1, 100000,
                  "periods between the online updates of the model"),
          number("online_forgetting", [on](CellConfig& c) -> double& { return on(c).forgetting; }, 0, 1, true, "",
                 "weight per period of the periods observed before (1: none forgotten)"),
          number("online_noise", [on](CellConfig& c) -> double& { return on(c).noise; }, 0, INFINITY, true, "m",
                 "std of one coordinate of a measured one-period motion (the prior's weight)"),
          number("online_prior", [on](CellConfig& c) -> double& { return on(c).prior; }, 0, INFINITY, true, "",
                 "std of a log-parameter's change per update allowed by the prior"),
          number("online_max_step", [on](CellConfig& c) -> double& { return on(c).max_step; }, 0, INFINITY, true, "",
                 "largest change of a log-parameter per update")}, {}});
    }
    {
      const auto o = [](CellConfig& c) -> RunOptions& { return c.run; };
      s.push_back({"run", "stop criteria and logging", {
          number("duration", [o](CellConfig& c) -> double& { return o(c).duration; }, 0, INFINITY, true, "s", "time limit"),
          number("converge_threshold", [o](CellConfig& c) -> double& { return o(c).converge_threshold; }, 0, INFINITY,
                 true, "m", "converged when every feature point's measured error is under this..."),
          number("converge_hold", [o](CellConfig& c) -> double& { return o(c).converge_hold; }, 0, INFINITY, false, "s",
                 "... for this long"),
          number("converge_fraction", [o](CellConfig& c) -> double& { return o(c).converge_fraction; }, 0, 1, false, "",
                 "> 0: converged instead when |s - s*| is under this fraction of its first measured value, held "
                 "converge_hold (shape features: 0.05 as the thesis)"),
          number("diverge_error", [o](CellConfig& c) -> double& { return o(c).diverge_error; }, 0, INFINITY, true, "m",
                 "an error norm above this ends the run as diverged (a target this far from the rest shape is refused)"),
          integer("max_nodes", [o](CellConfig& c) -> int& { return o(c).max_nodes; }, 4, 5000000,
                  "plant.nodes or model.nodes above this are refused before any mesh is built (meshes of millions "
                  "of nodes take many minutes and gigabytes)"),
          number("max_plant_cost", [o](CellConfig& c) -> double& { return o(c).max_plant_cost; }, 0, INFINITY, true, "s",
                 "a run whose simulated plant is estimated to take longer than this on one core (settling, teaching, "
                 "identification and run.duration; the estimate is in the refusal) is refused before the plant is "
                 "built"),
          integer("log_nodes_every", [o](CellConfig& c) -> int& { return o(c).log_nodes_every; }, 0, 1 << 30,
                  "plant node positions in the log every N periods, with the rest shape and the last (the frames of "
                  "msmpy replay; 0: never)"),
          boolean("stability_check", [o](CellConfig& c) -> bool& { return o(c).stability_check; },
                  "compute the plant's A and the margin of (3.72) every period (simulation)"),
          number("progress_every", [o](CellConfig& c) -> double& { return o(c).progress_every; }, 0, INFINITY, false, "s",
                 "print progress every this many simulated s (0: 1 s unless quiet)"),
          boolean("realtime", [o](CellConfig& c) -> bool& { return o(c).realtime; },
                  "pace the loop on the wall clock: each period starts at its time (a period ending after its slot "
                  "is an overrun: counted, logged, safety.max_overruns in a row stop the run); on with real_cell"),
          boolean("real_cell", [o](CellConfig& c) -> bool& { return o(c).real_cell; },
                  "the sensor and the robots are real (hardware, a replayed session, another process): no simulated "
                  "world or plant is built, the loop is paced on the wall clock, the target is relative to the "
                  "model's rest shape; sensor and robot types that simulate are refused")}, {}});
    }
    return s;
  }();
  return sections;
}

/// The reader of a section (the root for an empty name).
Reader section_reader(const Reader& root, const Section& s) { return s.name.empty() ? root : root.child(s.name.c_str()); }

bool is_list(const Section& s) { return s.keys.size() == 1 && s.keys[0].name.empty(); }

void read_section(const Reader& r, const Section& s, CellConfig& c) {
  if (!is_list(s)) {
    std::vector<const char*> names;
    for (const Key& k : s.keys) names.push_back(k.name.c_str());
    if (!s.name.empty()) r.only(names);
  }
  for (const Key& k : s.keys) k.read(r, c);
  if (s.check) {
    try {
      s.check(r, c);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("config '" + r.source() + "': " + e.what());
    }
  }
}

void emit_section(YAML::Emitter& e, const Section& s, const CellConfig& c) {
  if (is_list(s)) {
    const Key& k = s.keys[0];
    if (k.present && !k.present(c)) return;
    e << YAML::Key << s.name << YAML::Value;
    k.emit(e, c);
    return;
  }
  bool open = false;
  for (const Key& k : s.keys) {
    if (k.present && !k.present(c)) continue;
    if (!open && !s.name.empty()) {
      e << YAML::Key << s.name << YAML::Value << YAML::BeginMap;
      open = true;
    }
    e << YAML::Key << k.name << YAML::Value;
    k.emit(e, c);
  }
  if (open) e << YAML::EndMap;
}

}  // namespace

CellConfig parse_config(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("config '" + source + "': not valid YAML: " + e.what());
  }
  MSM_CHECK_ARG(root.IsDefined() && !root.IsNull(), "config '", source,
                "': empty (no key is set); start from examples/default.yaml, which is the default experiment");
  const Reader r(root, "", source);
  std::vector<const char*> top;
  for (const Section& s : schema()) {
    if (s.name.empty())
      for (const Key& k : s.keys) top.push_back(k.name.c_str());
    else
      top.push_back(s.name.c_str());
  }
  r.only(top);
  CellConfig c = CellConfig::defaults();
  for (const Section& s : schema()) read_section(section_reader(r, s), s, c);
  return c;
}

CellConfig load_config(const std::string& path) {
  std::error_code ec;
  MSM_CHECK_ARG(!std::filesystem::is_directory(path, ec), "config: '", path, "' is a folder, not a YAML file");
  std::ifstream in(path);
  MSM_CHECK_ARG(in.good(), "config: cannot open '", path, "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_config(ss.str(), path);
}

std::string to_yaml(const CellConfig& c) {
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  for (const Section& s : schema()) emit_section(e, s, c);
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

namespace {
/// The section and key of a dotted path; an unknown path is an error listing the sections.
std::pair<const Section*, const Key*> find_key(const std::string& path) {
  for (const Section& s : schema())
    for (const Key& k : s.keys) {
      const std::string full = s.name.empty() ? k.name : k.name.empty() ? s.name : s.name + "." + k.name;
      if (full == path) return {&s, &k};
    }
  std::string sections;
  for (const Section& s : schema()) sections += s.name.empty() ? "" : (sections.empty() ? "" : ", ") + s.name;
  throw std::invalid_argument("config key '" + path + "': unknown (sections: " + sections +
                              "; docs/config.md lists every key)");
}
}  // namespace

std::string config_get(const CellConfig& c, const std::string& path) {
  const auto [s, k] = find_key(path);
  if (k->present && !k->present(c)) return "null";
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::Flow;
  k->emit(e, c);
  return e.c_str();
}

void config_set(CellConfig& c, const std::string& path, const std::string& yaml_value, const std::string& source) {
  const auto [s, k] = find_key(path);
  YAML::Node value;
  try {
    value = YAML::Load(yaml_value);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("config '" + source + "': " + path + ": not valid YAML: " + e.what());
  }
  YAML::Node section;
  if (k->name.empty()) section = value;
  else section[k->name] = value;
  const Reader r(section, s->name, source);
  CellConfig next = c;
  k->read(r, next);
  if (s->check) {
    try {
      s->check(r, next);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("config '" + source + "': " + e.what());
    }
  }
  c = next;
}

std::vector<ConfigKey> config_keys() {
  std::vector<ConfigKey> keys;
  // A key's default is the one a config that uses it gets: a fem-only key's under
  // plant.physics fem, a teach key's under target.mode teach (plain defaults use neither).
  std::vector<CellConfig> users(3, CellConfig::defaults());
  users[1].plant.physics = "fem";
  users[2].target.mode = "teach";
  for (const Section& s : schema()) {
    for (const Key& k : s.keys) {
      ConfigKey ck;
      ck.path = s.name.empty() ? k.name : k.name.empty() ? s.name : s.name + "." + k.name;
      ck.type = k.type;
      ck.unit = k.unit;
      ck.range = k.range;
      ck.doc = k.doc;
      const auto user = std::find_if(users.begin(), users.end(), [&](const CellConfig& c) { return !k.present || k.present(c); });
      if (user != users.end()) {
        YAML::Emitter e;
        e.SetDoublePrecision(6);
        e << YAML::Flow;
        k.emit(e, *user);
        ck.default_value = e.c_str();
      }
      keys.push_back(ck);
    }
  }
  return keys;
}

std::string config_reference() {
  std::ostringstream os;
  os << "# Configuration reference\n\n"
        "Every key of a cell config (YAML), generated from the schema in cpp/src/cell/config.cpp by\n"
        "`msmpy config-reference` (tests/python/test_cli_and_io.py checks this file is current).\n"
        "Defaults are those of `CellConfig.defaults()`: the scene of the thesis's Fig. 3.8 (no gravity,\n"
        "no table, an MSM plant) with the controller that won the robustness zoo (docs/comparison.md:\n"
        "perception.projection 1, controller.quasi_static true, controller.pinv_damping 0.05,\n"
        "controller.feedforward false); the thesis's own law (3.70) is `CellConfig.thesis_default()`,\n"
        "examples/fig3_8_dense_plant_sparse_model.yaml. The default cell, examples/default.yaml, sets\n"
        "the honest world (a FEM plant under gravity on a table). A key not given keeps its default,\n"
        "an unknown key is an error naming it.\n";
  const CellConfig def = CellConfig::defaults();
  for (const Section& s : schema()) {
    os << "\n## " << (s.name.empty() ? "top level" : "`" + s.name + "`") << "\n\n" << s.doc << ".\n\n"
       << "| key | type | unit | range | default | meaning |\n|---|---|---|---|---|---|\n";
    for (const ConfigKey& k : config_keys()) {
      const std::string prefix = s.name.empty() ? "" : s.name;
      const bool mine = s.name.empty() ? k.path.find('.') == std::string::npos &&
                                             std::none_of(schema().begin(), schema().end(),
                                                          [&](const Section& x) { return x.name == k.path; })
                                       : (k.path == prefix || k.path.rfind(prefix + ".", 0) == 0);
      if (!mine) continue;
      const auto cell = [](std::string t) {  // a table cell: '|' escaped
        for (size_t at = t.find('|'); at != std::string::npos; at = t.find('|', at + 2)) t.replace(at, 1, "\\|");
        return t;
      };
      os << "| `" << k.path << "` | " << cell(k.type) << " | " << k.unit << " | " << cell(k.range) << " | "
         << (k.default_value.empty() ? "(none)" : "`" + cell(k.default_value) + "`") << " | " << cell(k.doc) << " |\n";
    }
  }
  return os.str();
}

}  // namespace msm
