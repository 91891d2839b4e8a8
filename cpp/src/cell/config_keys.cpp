// The key builders of the cell's schema (config_schema.hpp): each reads its key with the
// Reader's checks, emits it, and says its type, unit and range for the reference.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace msm {
namespace detail {

std::string number_range(double lo, double hi, bool open_lo) { return Range{lo, hi, open_lo}.text(); }

Key number(std::string name, Ref<double> ref, double lo, double hi, bool open_lo, std::string unit, std::string doc) {
  Key k{name, "number", std::move(unit), number_range(lo, hi, open_lo), std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) { ref(c) = r.number(name.c_str(), ref(c), lo, hi, open_lo); };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
  return k;
}

Key& key_named(std::vector<Key>& keys, const std::string& name) {
  for (Key& k : keys)
    if (k.name == name) return k;
  throw std::logic_error("schema: no key '" + name + "'");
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
             std::function<bool(const CellConfig&)> applies) {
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
    if (std::find(options.begin(), options.end(), v) == options.end())
      r.fail(name, "one of " + list, r.get(name.c_str()));
    ref(c) = v;
  };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { e << get(ref, c); };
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
Key points(std::string name, Ref<Eigen::Matrix3Xd> ref, std::function<int(const CellConfig&)> expected,
           std::string unit, std::string doc) {
  Key k{name, "[[x, y, z], ...]", std::move(unit), "", std::move(doc), {}, {}, {}};
  k.read = [=](const Reader& r, CellConfig& c) {
    ref(c) = r.points(name.c_str(), ref(c), expected ? expected(c) : -1);
  };
  k.emit = [=](YAML::Emitter& e, const CellConfig& c) { emit_points(e, get(ref, c)); };
  return k;
}

}  // namespace detail
}  // namespace msm
