#pragma once
/// @file A registry of stage implementations keyed by the config's `type`: adding a
/// controller, a feature, a sensor or a robot registers a factory and touches no switch.
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace msm {

/// Factories of `Base` taking `Args...`, keyed by type name.
template <typename Base, typename... Args>
class Registry {
 public:
  using Factory = std::function<std::shared_ptr<Base>(Args...)>;
  /// A check of a type's inputs that needs nothing built (the same arguments as the factory,
  /// of which only what the config gives is set), run before any work: a type whose input is
  /// wrong refuses in the first second.
  using Precheck = std::function<void(Args...)>;
  /// `what` names the config key in errors, e.g. "controller.type".
  explicit Registry(std::string what) : what_(std::move(what)) {}

  /// Adds (or replaces) the factory of `type`.
  void add(const std::string& type, Factory factory, std::string doc = "", Precheck precheck = {}) {
    factories_[type] = Entry{std::move(factory), std::move(doc), std::move(precheck)};
  }
  /// Runs `type`'s precheck, if it has one (an unknown type is an error as in make).
  void precheck(const std::string& type, Args... args) const {
    const Entry& e = entry(type);
    if (e.precheck) e.precheck(std::forward<Args>(args)...);
  }
  bool has(const std::string& type) const { return factories_.count(type) > 0; }
  std::vector<std::string> types() const {
    std::vector<std::string> t;
    for (const auto& kv : factories_) t.push_back(kv.first);
    return t;
  }
  const std::string& doc(const std::string& type) const { return entry(type).doc; }
  /// Builds a `type`; an unknown type is a std::invalid_argument listing the registered ones.
  std::shared_ptr<Base> make(const std::string& type, Args... args) const {
    return entry(type).factory(std::forward<Args>(args)...);
  }
  std::string list() const {
    std::string s;
    for (const auto& kv : factories_) s += (s.empty() ? "" : " | ") + kv.first;
    return s;
  }

 private:
  struct Entry {
    Factory factory;
    std::string doc;
    Precheck precheck;
  };
  const Entry& entry(const std::string& type) const {
    const auto it = factories_.find(type);
    if (it == factories_.end())
      throw std::invalid_argument(what_ + ": unknown type '" + type + "' (registered: " + list() + ")");
    return it->second;
  }
  std::string what_;
  std::map<std::string, Entry> factories_;
};

}  // namespace msm
