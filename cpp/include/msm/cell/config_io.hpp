#pragma once
/// @file The cell's config as YAML: reading and validating it, writing it, a key by its
/// dotted path, and the reference of every key. Errors name the key path and what was
/// expected, e.g. "config 'a.yaml': plant.params.stiffness: expected a number > 0, got 'soft'".
#include <string>
#include <vector>

#include "msm/cell/config.hpp"

namespace msm {
/// Parses and validates YAML text; `source` names it in errors. Keys not in the schema are
/// errors (a typo must not pass silently).
CellConfig parse_config(const std::string& yaml, const std::string& source = "<string>");
CellConfig load_config(const std::string& path);

/// One key of the schema, for the reference and for tools (Python item access, sweeps).
struct ConfigKey {
  std::string path;  ///< e.g. "controller.gain"
  std::string type, unit, range, doc;
  std::string default_value;  ///< YAML of the default (empty: none)
};
/// Every key of the schema, in file order.
std::vector<ConfigKey> config_keys();
/// The value at a dotted path as YAML ("null" when absent); an unknown path is an error.
std::string config_get(const CellConfig& config, const std::string& path);
/// Sets the key at a dotted path from YAML text, validated as in a file (errors name the key).
void config_set(CellConfig& config, const std::string& path, const std::string& yaml_value,
                const std::string& source = "<set>");
/// The reference of every key as Markdown (docs/config.md).
std::string config_reference();
/// The config as YAML (every key, with its value), loadable by parse_config.
std::string to_yaml(const CellConfig& config);

}  // namespace msm
