// The schema's controller section: the law, its clock and every controller's keys.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

namespace {

/// The law, the clock, the PA's keys (3.70) and every other controller's.
void add_controller_keys(std::vector<Key>& k) {
  k.push_back(registered(
      "type", [](CellConfig& c) -> std::string& { return c.controller.type; }, &controller_registry,
      "the controller (registry): pa | pa_no_b | pa_fd | mpc | broyden | local_ls | wls | pid | ..."));
  const Ref<PAOptions> pa = [](CellConfig& c) -> PAOptions& { return c.controller.pa; };
  add_keys(k, pa, Filing::up_to("gain_trust_ratio"));
  k.push_back(integer(
      "rho", [](CellConfig& c) -> int& { return c.controller.clock.rho; }, 1, 1000,
      "model steps per control period (the clock: period = rho dt)"));
  k.push_back(number(
      "dt", [](CellConfig& c) -> double& { return c.controller.clock.dt; }, 0, INFINITY, true, "s",
      "the controller model's step (the clock)"));
  add_keys(k, pa, Filing::from("feedforward"));
  // What pa_no_b and pa_fd mean (the registry builds the PA from these options).
  key_named(k, "feedforward").read = [](const Reader& r, CellConfig& c) {
    c.controller.pa.feedforward = r.boolean("feedforward", c.controller.pa.feedforward);
    if (c.controller.type == "pa_no_b") c.controller.pa.feedforward = false;
    c.controller.pa.finite_difference = c.controller.type == "pa_fd";
  };
  Key& contacts = key_named(k, "table_contacts");
  contacts.read = [](const Reader& r, CellConfig& c) {
    if (!r.given("table_contacts", "touching or bearing")) return;
    const std::string v = r.text("table_contacts", "");
    if (v == "touching")
      c.controller.pa.table_contact = TableContact::touching();
    else if (v == "bearing")
      c.controller.pa.table_contact = TableContact::bearing();
    else
      r.fail("table_contacts", "one of touching | bearing", r.get("table_contacts"));
  };
  contacts.emit = [](YAML::Emitter& e, const CellConfig& c) {
    e << (c.controller.pa.table_contact.band > 0 ? "bearing" : "touching");
  };
  add_keys<MpcOptions>(
      k, [](CellConfig& c) -> MpcOptions& { return c.controller.mpc; }, Filing::prefixed("mpc_"));
  add_keys<EstimatorOptions>(k, [](CellConfig& c) -> EstimatorOptions& { return c.controller.estimator; });
  add_keys<PidOptions>(k, [](CellConfig& c) -> PidOptions& { return c.controller.pid; });
}

}  // namespace

void add_controller_section(std::vector<Section>& s) {
  Section k{"controller", "the controller and the clock", {}, {}};
  add_controller_keys(k.keys);
  s.push_back(k);
}

}  // namespace detail
}  // namespace msm
