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

#include "config_schema.hpp"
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
  c.tools.points.resize(3, 3);
  c.tools.points << 0.03, 0.095, 0.0625, 0.03, 0.03, 0.095, top, top, top;
  c.tools.grasp_radius = 0.006;
  c.features.points.resize(3, 3);
  c.features.points << 0.04, 0.085, 0.0625, 0.045, 0.045, 0.08, top, top, top;
  c.target.mode = "offset";
  c.target.values.resize(3, 3);
  c.target.values << -0.005, 0.005, 0.0, 0.0, 0.0, 0.005, 0.008, 0.008, 0.008;
  c.sensor.noise = NoiseType::kUniform;
  c.sensor.amplitude = 0.4e-3;
  c.run.duration = 20.0;
  c.run.log_nodes_every = 5;
  // The controller that won the robustness zoo (docs/comparison.md, "The robustness zoo";
  // msmpy.zoo): the twin set on the markers at every measurement and PAOptions::robust().
  c.perception.correction.projection = 1.0;
  c.controller.pa = PAOptions::robust();
  return c;
}

CellConfig CellConfig::thesis_default() {
  // The same scenario as examples/fig3_8_dense_plant_sparse_model.yaml (test
  // Config.ThesisDefaultIsTheFig3_8Example).
  CellConfig c = defaults();
  c.perception.correction.projection = 0.0;
  c.controller.pa.feedforward = true;
  c.controller.pa.quasi_static = false;
  c.controller.pa.pinv_damping = 0.0;  // energy_weight acts on the quasi-static A only: left as it is
  c.controller.pa.gain_near = 0.0;     // (3.70)'s constant lambda
  return c;
}

namespace {

using namespace detail;

const std::vector<Section>& schema() {
  static const std::vector<Section> sections = [] {
    std::vector<Section> s;
    add_object_sections(s);
    add_task_sections(s);
    add_controller_section(s);
    add_sensing_sections(s);
    add_robot_sections(s);
    add_run_sections(s);
    return s;
  }();
  return sections;
}

/// A section check's message with the config it came from, once (a Reader's own failures
/// name it already).
std::string with_source(const std::string& what, const std::string& source) {
  const std::string prefix = "config '" + source + "': ";
  return what.rfind(prefix, 0) == 0 ? what : prefix + what;
}

/// The reader of a section (the root for an empty name).
Reader section_reader(const Reader& root, const Section& s) {
  if (s.name.empty()) return root;
  root.given(s.name.c_str(), s.keys.size() == 1 && s.keys[0].name.empty() ? "a list" : "a mapping of its keys");
  return root.child(s.name.c_str());
}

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
      throw std::invalid_argument(with_source(e.what(), r.source()));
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
  if (k->name.empty())
    section = value;
  else
    section[k->name] = value;
  const Reader r(section, s->name, source);
  CellConfig next = c;
  k->read(r, next);
  if (s->check) {
    try {
      s->check(r, next);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(with_source(e.what(), source));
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
      const auto user =
          std::find_if(users.begin(), users.end(), [&](const CellConfig& c) { return !k.present || k.present(c); });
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
        "perception.projection 1, controller.quasi_static true, controller.quasi_static_refresh 2,\n"
        "controller.pinv_damping 0.05, controller.energy_weight 5, controller.feedforward false,\n"
        "controller.gain_near 6); the\n"
        "thesis's own law (3.70) is `CellConfig.thesis_default()`,\n"
        "examples/fig3_8_dense_plant_sparse_model.yaml. The default cell, examples/default.yaml, sets\n"
        "the honest world (a FEM plant under gravity on a table).\n"
        "A key not given keeps its default, an unknown key is an error naming it.\n";
  const CellConfig def = CellConfig::defaults();
  for (const Section& s : schema()) {
    os << "\n## " << (s.name.empty() ? "top level" : "`" + s.name + "`") << "\n\n"
       << s.doc << ".\n\n"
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
