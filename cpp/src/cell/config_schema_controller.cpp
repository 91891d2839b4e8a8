// The schema's controller section: the law, its clock and every controller's keys.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

#include "msm/cell/registries.hpp"

namespace msm {
namespace detail {

namespace {

/// The law, the clock, and the PA's keys (3.70).
void add_clock_and_pa_keys(Section& k) {
  k.keys.push_back(registered(
      "type", [](CellConfig& c) -> std::string& { return c.controller; }, &controller_registry,
      "the controller (registry): pa | pa_no_b | pa_fd | mpc | broyden | local_ls | wls | pid | ..."));
  k.keys.push_back(number(
      "gain", [](CellConfig& c) -> double& { return c.pa.gain; }, 0, INFINITY, true, "1/s",
      "lambda of (3.70) (and of the estimators)"));
  k.keys.push_back(integer(
      "rho", [](CellConfig& c) -> int& { return c.clock.rho; }, 1, 1000,
      "model steps per control period (the clock: period = rho dt)"));
  k.keys.push_back(number(
      "dt", [](CellConfig& c) -> double& { return c.clock.dt; }, 0, INFINITY, true, "s",
      "the controller model's step (the clock)"));
  Key ff = boolean(
      "feedforward", [](CellConfig& c) -> bool& { return c.pa.feedforward; }, "include -A^+ b (pa_no_b: always off)");
  ff.read = [](const Reader& r, CellConfig& c) {
    c.pa.feedforward = r.boolean("feedforward", c.pa.feedforward);
    if (c.controller == "pa_no_b") c.pa.feedforward = false;
    c.pa.finite_difference = c.controller == "pa_fd";
  };
  k.keys.push_back(ff);
  k.keys.push_back(number(
      "pinv_damping", [](CellConfig& c) -> double& { return c.pa.pinv_damping; }, 0, INFINITY, false, "",
      "mu of the damped pseudo-inverse (0: Moore-Penrose)"));
  k.keys.push_back(integer(
      "prediction_periods", [](CellConfig& c) -> int& { return c.pa.prediction_periods; }, 1, 1000,
      "A and b predict over this many periods (1: the thesis's (3.70))"));
  k.keys.push_back(boolean(
      "quasi_static", [](CellConfig& c) -> bool& { return c.pa.quasi_static; },
      "A = the twin's quasi-static response (the limit of prediction_periods -> inf)"));
  k.keys.push_back(integer(
      "quasi_static_refresh", [](CellConfig& c) -> int& { return c.pa.quasi_static_refresh; }, 1, 100000,
      "quasi_static: recompute A every this many periods (1: every period)"));
  {
    Key contacts{"table_contacts",
                 "string",
                 "",
                 "touching | bearing",
                 "quasi_static: the twin's nodes its A holds on the table: touching it (the default), or "
                 "within 0.5 mm and pressed by 3 times their weight (faster, docs/comparison.md)",
                 {},
                 {},
                 {}};
    contacts.read = [](const Reader& r, CellConfig& c) {
      if (!r.has("table_contacts")) return;
      const std::string v = r.text("table_contacts", "");
      if (v == "touching")
        c.pa.table_contact = TableContact::touching();
      else if (v == "bearing")
        c.pa.table_contact = TableContact::bearing();
      else
        r.fail("table_contacts", "one of touching | bearing", r.get("table_contacts"));
    };
    contacts.emit = [](YAML::Emitter& e, const CellConfig& c) {
      e << (c.pa.table_contact.band > 0 ? "bearing" : "touching");
    };
    k.keys.push_back(contacts);
  }
  k.keys.push_back(boolean(
      "locality", [](CellConfig& c) -> bool& { return c.pa.locality; },
      "tangent Jacobian: skip nodes the influence cannot reach (exact)"));
  k.keys.push_back(integer(
      "threads", [](CellConfig& c) -> int& { return c.pa.threads; }, 1, 64, "tangent Jacobian threads"));
}

/// The receding-horizon controller's keys (mpc_*).
void add_mpc_keys(Section& k) {
  const auto mpc = [](CellConfig& c) -> MpcOptions& { return c.mpc; };
  k.keys.push_back(integer(
      "mpc_horizon", [mpc](CellConfig& c) -> int& { return mpc(c).horizon; }, 1, 200,
      "mpc: control periods predicted (H)"));
  k.keys.push_back(integer(
      "mpc_refresh", [mpc](CellConfig& c) -> int& { return mpc(c).refresh; }, 1, 100000,
      "mpc: the twin's step response is recomputed every this many periods"));
  k.keys.push_back(boolean(
      "mpc_reference", [mpc](CellConfig& c) -> bool& { return mpc(c).reference; },
      "mpc: track the exponential of (3.70) at rate controller.gain (false: the target at every period)"));
  k.keys.push_back(number(
      "mpc_terminal_weight", [mpc](CellConfig& c) -> double& { return mpc(c).terminal_weight; }, 0, INFINITY, true, "",
      "mpc: weight of the last period's feature error (the others: 1)"));
  k.keys.push_back(number(
      "mpc_motion_weight", [mpc](CellConfig& c) -> double& { return mpc(c).motion_weight; }, 0, INFINITY, false, "",
      "mpc: weight of the tools' displacement per period (against the feature error)"));
  k.keys.push_back(number(
      "mpc_rate_weight", [mpc](CellConfig& c) -> double& { return mpc(c).rate_weight; }, 0, INFINITY, false, "",
      "mpc: weight of its change from period to period"));
  k.keys.push_back(number(
      "mpc_slack_weight", [mpc](CellConfig& c) -> double& { return mpc(c).slack_weight; }, 0, INFINITY, true, "",
      "mpc: weight of a soft constraint's violation (per mm, N, mm)"));
  k.keys.push_back(number(
      "mpc_max_stretch", [mpc](CellConfig& c) -> double& { return mpc(c).max_stretch; }, 0, INFINITY, false, "",
      "mpc: bound on the tools' springs' length / rest length (soft; 0: safety.stretch_soft, "
      "when that is set)"));
  k.keys.push_back(number(
      "mpc_max_force", [mpc](CellConfig& c) -> double& { return mpc(c).max_force; }, 0, INFINITY, false, "N",
      "mpc: bound on each axis of the twin's reaction at each tool (soft; 0: safety.force_soft, "
      "when that is set)"));
  k.keys.push_back(integer(
      "mpc_max_iterations", [mpc](CellConfig& c) -> int& { return mpc(c).max_iterations; }, 1, 100000,
      "mpc: the QP solver's iteration limit"));
  k.keys.push_back(number(
      "mpc_tolerance", [mpc](CellConfig& c) -> double& { return mpc(c).tolerance; }, 0, INFINITY, true, "",
      "mpc: the QP solver's absolute tolerance (mm-scaled units)"));
}

/// The model-free estimators' keys (broyden, local_ls, wls).
void add_estimator_keys(Section& k) {
  const auto est = [](CellConfig& c) -> EstimatorOptions& { return c.estimator; };
  k.keys.push_back(number(
      "alpha", [est](CellConfig& c) -> double& { return est(c).alpha; }, 0, 1, true, "", "broyden: update speed"));
  k.keys.push_back(integer(
      "window", [est](CellConfig& c) -> int& { return est(c).window; }, 1, 100000, "local_ls, wls: pairs in the fit"));
  k.keys.push_back(integer(
      "horizon", [est](CellConfig& c) -> int& { return est(c).horizon; }, 0, 100000,
      "periods each (ds, dq) pair spans (0: the method's default)"));
  k.keys.push_back(number(
      "min_motion", [est](CellConfig& c) -> double& { return est(c).min_motion; }, 0, INFINITY, false, "m",
      "pairs with less tool motion are skipped (0: the method's default)"));
  k.keys.push_back(number(
      "excitation", [est](CellConfig& c) -> double& { return est(c).excitation; }, 0, 1, true, "",
      "local_ls, wls: fit only along directions excited above this fraction"));
  k.keys.push_back(number(
      "forgetting", [est](CellConfig& c) -> double& { return est(c).forgetting; }, 0, 1, true, "",
      "wls: weight of a pair k periods old = forgetting^k"));
  k.keys.push_back(number(
      "confidence", [est](CellConfig& c) -> double& { return est(c).confidence; }, 0, INFINITY, false, "m",
      "wls: a row is updated only above this RMS of ds"));
  k.keys.push_back(number(
      "explore_speed", [est](CellConfig& c) -> double& { return est(c).explore_speed; }, 0, INFINITY, true, "m/s",
      "estimators: speed of the exploratory motions"));
  k.keys.push_back(integer(
      "explore_periods", [est](CellConfig& c) -> int& { return est(c).explore_periods; }, 1, 100000,
      "estimators: periods of each exploratory motion"));
  k.keys.push_back(integer(
      "explore_settle", [est](CellConfig& c) -> int& { return est(c).explore_settle; }, 1, 100000,
      "estimators: still periods around each exploratory motion"));
}

/// The PID and nearest-tool P laws' keys.
void add_pid_keys(Section& k) {
  k.keys.push_back(number(
      "kp", [](CellConfig& c) -> double& { return c.pid.kp; }, 0, INFINITY, false, "1/s", "pid, nearest_p"));
  k.keys.push_back(number(
      "ki", [](CellConfig& c) -> double& { return c.pid.ki; }, 0, INFINITY, false, "1/s^2", "pid"));
  k.keys.push_back(number(
      "kd", [](CellConfig& c) -> double& { return c.pid.kd; }, 0, INFINITY, false, "", "pid"));
}

}  // namespace

void add_controller_section(std::vector<Section>& s) {
  Section k{"controller", "the controller and the clock", {}, {}};
  add_clock_and_pa_keys(k);
  add_mpc_keys(k);
  add_estimator_keys(k);
  add_pid_keys(k);
  s.push_back(k);
}

}  // namespace detail
}  // namespace msm
