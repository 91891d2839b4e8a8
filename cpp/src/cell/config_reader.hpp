#pragma once
// Private to cell/: a view of one YAML mapping of the config with its key path, for errors
// that name the key ("config 'a.yaml': plant.stiffness: expected a number > 0, got 'soft'").
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "msm/core/keys.hpp"

namespace msm::detail {

inline void set_flow(YAML::Node n) {
  n.SetStyle(YAML::EmitterStyle::Flow);
  if (n.IsSequence())
    for (YAML::Node child : n) set_flow(child);
  if (n.IsMap())
    for (auto kv : n) set_flow(kv.second);
}
/// A value as one line of YAML (flow style, whatever style it was written in).
inline std::string show(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "null";
  const YAML::Node copy = YAML::Clone(n);
  set_flow(copy);
  YAML::Emitter e;
  e << YAML::Flow << copy;
  return e.c_str();
}

/// A view of one mapping of the config with its key path, for errors that name the key.
class Reader {
 public:
  Reader(YAML::Node node, std::string path, const std::string& source)
      : node_(std::move(node)), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected, const YAML::Node& got) const {
    throw std::invalid_argument("config '" + source_ + "': " + join(key) + ": expected " + expected + ", got '" +
                                show(got) + "'");
  }
  std::string join(const std::string& key) const {
    return path_.empty() ? key : key.empty() ? path_ : path_ + "." + key;
  }
  /// The value at `key`; a null node if absent (yaml-cpp's missing-key nodes are invalid
  /// and throw on use, so they never leave here).
  YAML::Node get(const char* key) const {
    if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node();
    const YAML::Node v = static_cast<const YAML::Node&>(node_)[key];
    return v.IsDefined() ? v : YAML::Node();
  }
  bool has(const char* key) const { return !get(key).IsNull(); }
  /// Whether `key` is set; false when it is absent (its default applies); a key written with
  /// no value (`duration:`, `--set run.duration=`) fails, saying what was expected: an empty
  /// value is a typo (an unset variable), not the default.
  bool given(const char* key, const std::string& expected) const {
    if (has(key)) return true;
    if (written_null(key))
      throw std::invalid_argument("config '" + source_ + "': " + join(key) + ": expected " + expected +
                                  ", got an empty value (null)");
    return false;
  }
  /// Whether `key` is written with no value (`table:`, `table: null`): for a key whose absence
  /// means "none" (a table, a workspace, a fixed box), what clears it.
  bool written_null(const char* key) const {
    return !has(key) && node_.IsDefined() && node_.IsMap() && static_cast<const YAML::Node&>(node_)[key].IsDefined();
  }

  /// Unknown keys are errors: a misspelt key must not silently fall back to a default.
  void only(std::initializer_list<const char*> keys) const { only(std::vector<const char*>(keys)); }
  Reader child(const char* key) const { return Reader(get(key), join(key), source_); }

  double number(const char* key, double def, double lo = -INFINITY, double hi = INFINITY, bool open_lo = false) const {
    if (!given(key, range_text(lo, hi, open_lo))) return def;
    double v;
    try {
      v = get(key).as<double>();
    } catch (const YAML::Exception&) {
      fail(key, range_text(lo, hi, open_lo), get(key));
    }
    if (!std::isfinite(v) || v < lo || v > hi || (open_lo && v == lo)) fail(key, range_text(lo, hi, open_lo), get(key));
    return v;
  }
  int integer(const char* key, int def, int lo, int hi = 1 << 30) const {
    if (!given(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]")) return def;
    int v;
    try {
      v = get(key).as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", get(key));
    }
    if (v < lo || v > hi) fail(key, "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", get(key));
    return v;
  }
  bool boolean(const char* key, bool def) const {
    if (!given(key, "true or false")) return def;
    try {
      return get(key).as<bool>();
    } catch (const YAML::Exception&) {
      fail(key, "true or false", get(key));
    }
  }
  std::string choice(const char* key, const std::string& def, std::initializer_list<const char*> options) const {
    std::string v;
    std::string list;
    for (const char* o : options) list += (list.empty() ? "" : " | ") + std::string(o);
    if (!given(key, "one of " + list)) return def;
    try {
      v = get(key).as<std::string>();
    } catch (const YAML::Exception&) {
      fail(key, "one of " + list, get(key));
    }
    if (std::find_if(options.begin(), options.end(), [&](const char* o) { return v == o; }) == options.end())
      fail(key, "one of " + list, get(key));
    return v;
  }
  std::string text(const char* key, const std::string& def) const {
    if (!given(key, "a string")) return def;
    try {
      return get(key).as<std::string>();
    } catch (const YAML::Exception&) {
      fail(key, "a string", get(key));
    }
  }
  Eigen::Vector3d vec3(const char* key, const Eigen::Vector3d& def) const {
    if (!given(key, "[x, y, z] (numbers)")) return def;
    return vec3_of(get(key), join(key));
  }
  /// A number k (isotropic) or a list of three (kx, ky, kz).
  Eigen::Vector3d scalar_or_vec3(const char* key, const Eigen::Vector3d& def) const {
    if (!given(key, "a number > 0 or [x, y, z] > 0")) return def;
    if (get(key).IsScalar()) {
      const double v = number(key, 0, 0, INFINITY, true);
      return Eigen::Vector3d::Constant(v);
    }
    const Eigen::Vector3d v = vec3_of(get(key), join(key));
    if ((v.array() <= 0).any()) fail(key, "numbers > 0", get(key));
    return v;
  }
  /// A list of points [[x, y, z], ...] as 3 x K.
  Eigen::Matrix3Xd points(const char* key, const Eigen::Matrix3Xd& def, int expected = -1) const {
    if (!given(key, "a non-empty list of [x, y, z]")) return def;
    const YAML::Node n = get(key);
    if (!n.IsSequence() || n.size() == 0) fail(key, "a non-empty list of [x, y, z]", n);
    if (expected >= 0 && static_cast<int>(n.size()) != expected)
      fail(key, "a list of " + std::to_string(expected) + " [x, y, z] (one per " + (expected ? "point" : "") + ")", n);
    Eigen::Matrix3Xd m(3, n.size());
    for (size_t i = 0; i < n.size(); ++i) m.col(i) = vec3_of(n[i], join(key) + "[" + std::to_string(i) + "]");
    return m;
  }
  /// A non-empty list of mappings at `key` (absent: nothing is called): item(reader, i) for each,
  /// the reader of key[i] allowing only `fields`; else fails naming the key.
  template <typename F>
  void mappings(const char* key, std::initializer_list<const char*> fields, const F& item) const {
    std::string names;
    for (const char* f : fields) names += (names.empty() ? "" : ", ") + std::string(f);
    const std::string expected = "a non-empty list of {" + names + "}";
    if (!given(key, expected)) return;
    const YAML::Node list = get(key);
    if (!list.IsSequence() || list.size() == 0) fail(key, expected, list);
    for (size_t i = 0; i < list.size(); ++i) {
      const Reader a(list[i], join(std::string(key) + "[" + std::to_string(i) + "]"), source_);
      a.only(fields);
      item(a, i);
    }
  }
  Eigen::Vector3d vec3_of(const YAML::Node& n, const std::string& where) const {
    Eigen::Vector3d v;
    bool ok = n.IsSequence() && n.size() == 3;
    for (int a = 0; ok && a < 3; ++a) {
      try {
        v[a] = n[a].as<double>();
        ok = std::isfinite(v[a]);
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok)
      throw std::invalid_argument("config '" + source_ + "': " + where + ": expected [x, y, z] (numbers), got '" +
                                  show(n) + "'");
    return v;
  }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  /// Unknown keys are errors: a misspelt key must not silently fall back to a default.
  void only(const std::vector<const char*>& keys) const {
    if (!node_.IsDefined() || node_.IsNull()) return;
    if (!node_.IsMap()) fail("", "a mapping", node_);
    const std::set<std::string> allowed(keys.begin(), keys.end());
    std::map<std::string, int> seen;  // key -> line (1-based)
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      const int line = kv.first.Mark().line + 1;
      const auto [it, fresh] = seen.emplace(k, line);
      if (!fresh)
        throw std::invalid_argument("config '" + source_ + "': " + join(k) + ": duplicate key (lines " +
                                    std::to_string(it->second) + " and " + std::to_string(line) + ")");
      if (!allowed.count(k)) {
        std::string list;
        for (const char* a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
        throw std::invalid_argument("config '" + source_ + "': " + join(k) + ": unknown key (expected one of: " + list +
                                    ")");
      }
    }
  }

  static std::string range_text(double lo, double hi, bool open_lo) {
    const std::string r = Range{lo, hi, open_lo}.text();
    return r.empty() ? "a number" : "a number " + r;
  }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& source_;
};

}  // namespace msm::detail
