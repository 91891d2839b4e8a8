#pragma once
// The cell's YAML schema as a table (internal to cpp/src/cell): a Key reads, emits and
// documents one key, a Section a mapping of the file. config.cpp walks the table to parse,
// emit, get, set and document a config; config_schema_*.cpp each write the sections of one
// part of the cell, with the key builders of config_keys.cpp.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "config_reader.hpp"
#include "msm/cell/config.hpp"

namespace msm {
namespace detail {

using detail::Reader;

/// One key of the schema: how to read it into a config, how to emit it, and what it is.
struct Key {
  std::string name;  ///< within its section
  std::string type;  ///< for the reference: number, integer, bool, string, [x, y, z], ...
  std::string unit, range, doc;
  std::function<void(const Reader&, CellConfig&)> read;
  std::function<void(YAML::Emitter&, const CellConfig&)> emit;  ///< emits the value only
  std::function<bool(const CellConfig&)> present;               ///< emitted only when true (default: always)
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

// ---- key builders (config_keys.cpp) ---------------------------------------------------------

Key number(std::string name, Ref<double> ref, double lo, double hi, bool open_lo, std::string unit, std::string doc);
Key integer(std::string name, Ref<int> ref, int lo, int hi, std::string doc);
Key boolean(std::string name, Ref<bool> ref, std::string doc);
Key text(std::string name, Ref<std::string> ref, std::string doc);
/// One of `options`, listed in the reference and in the error.
Key choice(std::string name, Ref<std::string> ref, std::vector<std::string> options, std::string doc);
Key vec3(std::string name, Ref<Eigen::Vector3d> ref, std::string unit, std::string doc);
/// A list of points [[x, y, z], ...] (count fixed by `expected`, -1: any).
Key points(std::string name, Ref<Eigen::Matrix3Xd> ref, std::function<int(const CellConfig&)> expected,
           std::string unit, std::string doc);
void emit_vec3(YAML::Emitter& e, const Eigen::Vector3d& v);
void emit_points(YAML::Emitter& e, const Eigen::Matrix3Xd& m);

/// What a path key names: an input file, a TetGen stem (STEM.node, STEM.ele), an input
/// folder, or an output folder (made by the run).
enum class PathKind { kFile, kTetgenStem, kFolder, kOutput };

/// The config's one path rule: a relative path is from the config's folder (from the working
/// folder for a config given as text), stored absolute (config.yaml reloads from anywhere); an
/// input that does not exist is refused naming the key, the path as written and where it was
/// looked for.
std::string resolve_path(const Reader& r, const char* key, const std::string& written, PathKind kind);
/// A path key (resolve_path's rule); `applies`: whether the key is read in this config
/// (e.g. target.file only in mode file).
Key path_key(std::string name, Ref<std::string> ref, PathKind kind, std::string doc,
             std::function<bool(const CellConfig&)> applies = {});

/// How an options struct's keys (T::keys, msm/core/keys.hpp) are filed in a section: under a
/// prefix (controller.mpc_horizon is MpcOptions::horizon), a few under other names, and, for
/// a section that interleaves them with other keys, from its key `first` to its key `last`.
struct Filing {
  std::string prefix, first, last;
  std::map<std::string, std::string> renames;  ///< key -> name in the section (before the prefix)

  static Filing prefixed(std::string p) { return {std::move(p), "", "", {}}; }
  static Filing from(std::string key) { return {"", std::move(key), "", {}}; }
  static Filing up_to(std::string key) { return {"", "", std::move(key), {}}; }
  Filing& rename(const std::string& key, std::string name) {
    renames[key] = std::move(name);
    return *this;
  }
};

/// T::keys' visitor for the schema: a Key per key of T, read and emitted through `sub`; a
/// custom key gets its metadata only (its section writes its read and emit).
template <typename T>
struct SchemaVisitor {
  Ref<T> sub;
  const Filing& filing;
  std::vector<Key>& out;
  bool on = filing.first.empty(), done = false;

  bool take(const char* name) {
    if (!on && name == filing.first) on = true;
    const bool take = on && !done;
    if (take && name == filing.last) done = true;
    return take;
  }
  std::string yaml(const char* name) const {
    const auto it = filing.renames.find(name);
    return filing.prefix + (it == filing.renames.end() ? std::string(name) : it->second);
  }
  template <typename F>
  Ref<F> field(F T::*m) const {
    return [s = sub, m](CellConfig& c) -> F& { return s(c).*m; };
  }
  void number(const char* n, double T::*m, Range r, const char* unit, const char* doc) {
    if (take(n)) out.push_back(detail::number(yaml(n), field(m), r.lo, r.hi, r.open_lo, unit, doc));
  }
  void integer(const char* n, int T::*m, int lo, int hi, const char* doc) {
    if (take(n)) out.push_back(detail::integer(yaml(n), field(m), lo, hi, doc));
  }
  void boolean(const char* n, bool T::*m, const char* doc) {
    if (take(n)) out.push_back(detail::boolean(yaml(n), field(m), doc));
  }
  void text(const char* n, std::string T::*m, const char* doc) {
    if (take(n)) out.push_back(detail::text(yaml(n), field(m), doc));
  }
  void vec3(const char* n, Eigen::Vector3d T::*m, const char* unit, const char* doc) {
    if (take(n)) out.push_back(detail::vec3(yaml(n), field(m), unit, doc));
  }
  void custom(const char* n, const char* type, const char* unit, const char* range, const char* doc) {
    if (take(n)) out.push_back(Key{yaml(n), type, unit, range, doc, {}, {}, {}});
  }
};

/// Appends T's keys (T::keys) to `keys`, filed by `filing`, read and emitted through `sub`.
template <typename T>
void add_keys(std::vector<Key>& keys, Ref<T> sub, const Filing& filing = {}) {
  SchemaVisitor<T> v{std::move(sub), filing, keys};
  T::keys(v);
  if (!filing.first.empty() && !v.on) throw std::logic_error("schema: no key '" + filing.first + "' to start from");
  if (!filing.last.empty() && !v.done) throw std::logic_error("schema: no key '" + filing.last + "' to end at");
}

/// The key of that name in `keys` (a custom key's read and emit are set through it; a
/// schema written wrong is a logic_error, found by every parse).
Key& key_named(std::vector<Key>& keys, const std::string& name);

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

inline int num_tools(const CellConfig& c) { return static_cast<int>(c.tools.points.cols()); }
inline int num_points(const CellConfig& c) { return static_cast<int>(c.features.points.cols()); }

// ---- the sections, by part of the cell (config_schema_*.cpp), in file order -------------------

/// The root keys, object, plant and model.
void add_object_sections(std::vector<Section>& s);
/// tools, features, fixed, perturbations and target.
void add_task_sections(std::vector<Section>& s);
/// controller.
void add_controller_section(std::vector<Section>& s);
/// sensor and perception.
void add_sensing_sections(std::vector<Section>& s);
/// robots and safety.
void add_robot_sections(std::vector<Section>& s);
/// identify and run.
void add_run_sections(std::vector<Section>& s);

}  // namespace detail
}  // namespace msm
