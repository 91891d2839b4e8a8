// The schema's identify and run sections.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

namespace msm {
namespace detail {

namespace {

void add_identify(std::vector<Section>& s) {
  Section t{"identify",
            "identification of the model's stiffness and dampings from a short excitation of the "
            "tools before servoing (the model, twin and controller are then built with the fit)",
            {boolean(
                 "enabled", [](CellConfig& c) -> bool& { return c.identify.enabled; }, "run the identification"),
             number(
                 "speed", [](CellConfig& c) -> double& { return c.identify.speed; }, 0, SafetyOptions::kHardSpeedCap,
                 true, "m/s", "peak speed of each tool axis's sine (axis i: i + 1 cycles over the excitation)"),
             integer(
                 "periods", [](CellConfig& c) -> int& { return c.identify.periods; }, 1, 100000,
                 "periods of excitation (every tool back at its start at the end)"),
             integer(
                 "settle_periods", [](CellConfig& c) -> int& { return c.identify.settle_periods; }, 0, 100000,
                 "still periods after the excitation (the relaxation is fitted too)")},
            {}};
  add_keys<IdentifyOptions>(t.keys, [](CellConfig& c) -> IdentifyOptions& { return c.identify.options; });
  t.keys.push_back(boolean(
      "online", [](CellConfig& c) -> bool& { return c.identify.online; },
      "refine the parameters enabled by fit_* during servoing from every period's measured motion "
      "(with or without `enabled`)"));
  add_keys<OnlineIdentifyOptions>(
      t.keys, [](CellConfig& c) -> OnlineIdentifyOptions& { return c.identify.online_options; },
      Filing::prefixed("online_"));
  s.push_back(t);
}

void add_run(std::vector<Section>& s) {
  Section t{"run", "stop criteria and logging", {}, {}};
  add_keys<RunOptions>(t.keys, [](CellConfig& c) -> RunOptions& { return c.run; });
  s.push_back(t);
}

}  // namespace

void add_run_sections(std::vector<Section>& s) {
  add_identify(s);
  add_run(s);
}

}  // namespace detail
}  // namespace msm
