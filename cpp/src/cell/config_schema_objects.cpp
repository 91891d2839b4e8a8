// The schema's root keys and its object, plant and model sections (the plant's keys
// depend on its physics).
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

/// The MSM-only keys of the plant, which physics fem does not read.
const std::vector<std::string>& msm_only_keys() {
  static const std::vector<std::string> k{"mass",        "stiffness",        "damping",       "spring_damping",
                                          "max_stretch", "stiffness_factor", "damping_factor"};
  return k;
}
const std::vector<std::string>& fem_only_keys() {
  static const std::vector<std::string> k{"young", "poisson", "density", "rayleigh", "settle", "threads", "inversion"};
  return k;
}

namespace {

/// The FEM plant's keys (physics fem): its material, settling, threads and inverted elements.
void add_fem_keys(std::vector<Key>& keys, MsmConfig CellConfig::*m) {
  const Ref<FemMaterial> mat = [m](CellConfig& c) -> FemMaterial& { return (c.*m).material; };
  add_keys(keys, mat);
  Key& ray = key_named(keys, "rayleigh");
  ray.read = [mat](const Reader& r, CellConfig& c) {
    if (!r.given("rayleigh", "[alpha, beta], numbers >= 0")) return;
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
  keys.push_back(number(
      "settle", [m](CellConfig& c) -> double& { return (c.*m).settle; }, 0, 60, false, "s",
      "fem: settling time under gravity before the run (the settled state is the rest)"));
  keys.push_back(integer(
      "threads", [m](CellConfig& c) -> int& { return (c.*m).threads; }, 1, 64,
      "fem: threads of the force pass, from 2000 elements (1: never slower on a loaded machine; "
      "raise it on an idle one)"));
  keys.push_back(choice(
      "inversion", [m](CellConfig& c) -> std::string& { return (c.*m).inversion; }, {"fault", "recover"},
      "fem: an element turned inside out (det F <= 0) ends the run as a plant fault, or is pushed back "
      "by the restoring forces of invertible elements (Irving et al. 2004) and counted "
      "(summary plant_inversions)"));
  // Written only when not the default: the configs (and the studies' run ids) of before stay as they were.
  key_named(keys, "inversion").present = [m](const CellConfig& c) { return (c.*m).inversion != "fault"; };
}

/// Each physics' keys are written only for it (a written config reads back).
void write_only_for_its_physics(std::vector<Key>& keys, MsmConfig CellConfig::*m) {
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
}

}  // namespace

/// The keys of one MSM (plant or model); the plant's also choose its physics.
std::vector<Key> msm_keys(MsmConfig CellConfig::*m, bool plant) {
  const Ref<ModelParams> p = [m](CellConfig& c) -> ModelParams& { return (c.*m).params; };
  std::vector<Key> keys;
  if (plant)
    keys.push_back(choice(
        "physics", [m](CellConfig& c) -> std::string& { return (c.*m).physics; }, {"msm", "fem"},
        "the simulated object's physics: a mass-spring model (the keys mass .. damping_factor) or "
        "a finite-element one (young, poisson, density, rayleigh, settle, threads, inversion)"));
  keys.push_back(integer(
      "nodes", [m](CellConfig& c) -> int& { return (c.*m).nodes; }, 4, 5000000,
      "node count the mesh builder aims for (a bound: more allocates beyond a workstation)"));
  if (!plant) {
    keys.push_back(path_key(
        "file", [m](CellConfig& c) -> std::string& { return (c.*m).file; }, PathKind::kTetgenStem,
        "the model's own mesh, a TetGen stem (e.g. built from the cameras by msm_build_model), "
        "in the object's frame; empty: the object's shape meshed at model.nodes"));
  }
  if (plant)  // the model's step is the clock's
    keys.push_back(number(
        "dt", [p](CellConfig& c) -> double& { return p(c).dt; }, 0, INFINITY, false, "s",
        "the plant's step; 0: the largest stable sub-step of controller.dt (automatic); else it "
        "must divide controller.dt (and, for fem, be stable: the error names the largest)"));
  add_keys(keys, p);
  Key& k = key_named(keys, "stiffness");
  k.read = [p](const Reader& r, CellConfig& c) { p(c).stiffness = r.scalar_or_vec3("stiffness", p(c).stiffness); };
  k.emit = [p](YAML::Emitter& e, const CellConfig& c) { emit_vec3(e, get<ModelParams>(p, c).stiffness); };
  Key& t = key_named(keys, "table");
  t.read = [p](const Reader& r, CellConfig& c) {
    if (r.written_null("table")) p(c).table.reset();  // null: no table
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
  keys.push_back(number(
      "stiffness_factor", [m](CellConfig& c) -> double& { return (c.*m).stiffness_factor; }, 0, INFINITY, true, "",
      "multiplies the stiffness (robustness studies)"));
  keys.push_back(number(
      "damping_factor", [m](CellConfig& c) -> double& { return (c.*m).damping_factor; }, 0, INFINITY, true, "",
      "multiplies the damping (absolute and spring)"));
  if (!plant) return keys;
  add_fem_keys(keys, m);
  write_only_for_its_physics(keys, m);
  return keys;
}

/// plant: the keys of the other physics are refused (they would silently not be read).
void check_plant_physics(const Reader& r, CellConfig& c) {
  const bool fem = c.plant.physics == "fem";
  for (const std::string& key : fem ? msm_only_keys() : fem_only_keys())
    if (r.has(key.c_str()))
      r.fail(key,
             fem ? "no MSM parameter with plant.physics: fem (give young, poisson, density, rayleigh)"
                 : "no FEM parameter with plant.physics: msm (set plant.physics: fem)",
             r.get(key.c_str()));
}

void add_object_sections(std::vector<Section>& s) {
  s.push_back(
      {"",
       "keys at the root of the file",
       {text(
            "scenario", [](CellConfig& c) -> std::string& { return c.scenario; }, "name of the run (in the summary)"),
        [] {
          Key k{"seed", "integer", "", ">= 0", "seed of every random draw (sensor.seed defaults to it)", {}, {}, {}};
          k.read = [](const Reader& r, CellConfig& c) {
            c.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<int>(c.seed), 0));
            c.sensor.seed = c.seed;
          };
          k.emit = [](YAML::Emitter& e, const CellConfig& c) { e << c.seed; };
          return k;
        }()},
       {}});
  s.push_back(
      {"object",
       "the object's geometry, shared by plant and model (each meshes it at its own resolution)",
       {[] {
          Key k = choice(
              "shape", [](CellConfig& c) -> std::string& { return c.object.shape; },
              {"block", "disc", "chain", "hemisphere", "file"},
              "shape of the object (mesh: a Mesh set in code, CellConfig.object.mesh)");
          const auto read = k.read;
          k.read = [read](const Reader& r, CellConfig& c) {
            if (r.has("shape") && r.text("shape", "") == "mesh")
              r.fail("shape",
                     "block | disc | chain | hemisphere | file (a mesh is set from code: "
                     "CellConfig.object.mesh; in a file, give its TetGen stem with shape: file)",
                     r.get("shape"));
            read(r, c);
          };
          return k;
        }(),
        vec3(
            "size", [](CellConfig& c) -> Eigen::Vector3d& { return c.object.size; }, "m",
            "block: x, y, z extents (> 0)"),
        number(
            "radius", [](CellConfig& c) -> double& { return c.object.radius; }, 0, INFINITY, true, "m",
            "disc and hemisphere"),
        number(
            "length", [](CellConfig& c) -> double& { return c.object.length; }, 0, INFINITY, true, "m", "chain"),
        path_key(
            "file", [](CellConfig& c) -> std::string& { return c.object.file; }, PathKind::kTetgenStem,
            "TetGen stem (shape: file)")},
       [](const Reader& r, CellConfig& c) {
         if ((c.object.size.array() <= 0).any()) r.fail("size", "[x, y, z] > 0", r.get("size"));
         if (c.object.shape == "file" && c.object.file.empty())
           r.fail("file", "a TetGen stem (shape: file)", r.get("file"));
       }});
  s.push_back({"plant", "the simulated object's own MSM (the truth; denser and other parameters than the model)",
               msm_keys(&CellConfig::plant, true), &check_plant_physics});
  s.push_back({"model",
               "the controller's MSM (the twin); its step is the clock's (controller.dt, sub-stepped when "
               "unstable)",
               msm_keys(&CellConfig::model, false),
               {}});
}

}  // namespace detail
}  // namespace msm
