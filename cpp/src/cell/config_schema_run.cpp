// The schema's identify and run sections.
#include "config_schema.hpp"
#include "msm/core/check.hpp"

#include <cmath>

namespace msm {
namespace detail {

namespace {

void add_identify(std::vector<Section>& s) {
  const auto o = [](CellConfig& c) -> IdentifyOptions& { return c.identify.options; };
  const auto on = [](CellConfig& c) -> OnlineIdentifyOptions& { return c.identify.online_options; };
  s.push_back(
      {"identify",
       "identification of the model's stiffness and dampings from a short excitation of the "
       "tools before servoing (the model, twin and controller are then built with the fit)",
       {boolean(
            "enabled", [](CellConfig& c) -> bool& { return c.identify.enabled; }, "run the identification"),
        number(
            "speed", [](CellConfig& c) -> double& { return c.identify.speed; }, 0, SafetyOptions::kHardSpeedCap, true,
            "m/s", "peak speed of each tool axis's sine (axis i: i + 1 cycles over the excitation)"),
        integer(
            "periods", [](CellConfig& c) -> int& { return c.identify.periods; }, 1, 100000,
            "periods of excitation (every tool back at its start at the end)"),
        integer(
            "settle_periods", [](CellConfig& c) -> int& { return c.identify.settle_periods; }, 0, 100000,
            "still periods after the excitation (the relaxation is fitted too)"),
        boolean(
            "fit_stiffness", [o](CellConfig& c) -> bool& { return o(c).fit_stiffness; },
            "fit a factor on the model's stiffness"),
        boolean(
            "fit_damping", [o](CellConfig& c) -> bool& { return o(c).fit_damping; }, "fit the absolute damping D"),
        boolean(
            "fit_spring_damping", [o](CellConfig& c) -> bool& { return o(c).fit_spring_damping; },
            "fit the spring damping c"),
        integer(
            "max_iterations", [o](CellConfig& c) -> int& { return o(c).max_iterations; }, 1, 1000,
            "Levenberg-Marquardt iterations"),
        number(
            "one_period_weight", [o](CellConfig& c) -> double& { return o(c).one_period_weight; }, 0, INFINITY, false,
            "", "weight of the one-period motion residuals beside the trajectory's"),
        boolean(
            "online", [](CellConfig& c) -> bool& { return c.identify.online; },
            "refine the parameters enabled by fit_* during servoing from every period's measured motion "
            "(with or without `enabled`)"),
        integer(
            "online_every", [on](CellConfig& c) -> int& { return on(c).every; }, 1, 100000,
            "periods between the online updates of the model"),
        number(
            "online_forgetting", [on](CellConfig& c) -> double& { return on(c).forgetting; }, 0, 1, true, "",
            "weight per period of the periods observed before (1: none forgotten)"),
        number(
            "online_noise", [on](CellConfig& c) -> double& { return on(c).noise; }, 0, INFINITY, true, "m",
            "std of one coordinate of a measured one-period motion (the prior's weight)"),
        number(
            "online_prior", [on](CellConfig& c) -> double& { return on(c).prior; }, 0, INFINITY, true, "",
            "std of a log-parameter's change per update allowed by the prior"),
        number(
            "online_max_step", [on](CellConfig& c) -> double& { return on(c).max_step; }, 0, INFINITY, true, "",
            "largest change of a log-parameter per update")},
       {}});
}

void add_run(std::vector<Section>& s) {
  const auto o = [](CellConfig& c) -> RunOptions& { return c.run; };
  s.push_back(
      {"run",
       "stop criteria and logging",
       {number(
            "duration", [o](CellConfig& c) -> double& { return o(c).duration; }, 0, INFINITY, true, "s", "time limit"),
        number(
            "converge_threshold", [o](CellConfig& c) -> double& { return o(c).converge_threshold; }, 0, INFINITY, true,
            "m", "converged when every feature point's measured error is under this..."),
        number(
            "converge_hold", [o](CellConfig& c) -> double& { return o(c).converge_hold; }, 0, INFINITY, false, "s",
            "... for this long"),
        number(
            "converge_fraction", [o](CellConfig& c) -> double& { return o(c).converge_fraction; }, 0, 1, false, "",
            "> 0: converged instead when |s - s*| is under this fraction of its first measured value, held "
            "converge_hold (shape features: 0.05 as the thesis)"),
        number(
            "diverge_error", [o](CellConfig& c) -> double& { return o(c).diverge_error; }, 0, INFINITY, true, "m",
            "an error norm above this ends the run as diverged (a target this far from the rest shape is refused)"),
        integer(
            "max_nodes", [o](CellConfig& c) -> int& { return o(c).max_nodes; }, 4, 5000000,
            "plant.nodes or model.nodes above this are refused before any mesh is built (meshes of millions "
            "of nodes take many minutes and gigabytes)"),
        number(
            "max_plant_cost", [o](CellConfig& c) -> double& { return o(c).max_plant_cost; }, 0, INFINITY, true, "s",
            "a run whose simulated plant is estimated to take longer than this on one core (settling, teaching, "
            "identification and run.duration; the estimate is in the refusal) is refused before the plant is "
            "built"),
        integer(
            "log_nodes_every", [o](CellConfig& c) -> int& { return o(c).log_nodes_every; }, 0, 1 << 30,
            "plant node positions in the log every N periods, with the rest shape and the last (the frames of "
            "msmpy replay; 0: never)"),
        boolean(
            "stability_check", [o](CellConfig& c) -> bool& { return o(c).stability_check; },
            "compute the plant's A and the margin of (3.72) every period (simulation)"),
        number(
            "progress_every", [o](CellConfig& c) -> double& { return o(c).progress_every; }, 0, INFINITY, false, "s",
            "print progress every this many simulated s (0: 1 s unless quiet)"),
        boolean(
            "realtime", [o](CellConfig& c) -> bool& { return o(c).realtime; },
            "pace the loop on the wall clock: each period starts at its time (a period ending after its slot "
            "is an overrun: counted, logged, safety.max_overruns in a row stop the run); on with real_cell"),
        boolean(
            "real_cell", [o](CellConfig& c) -> bool& { return o(c).real_cell; },
            "the sensor and the robots are real (hardware, a replayed session, another process): no simulated "
            "world or plant is built, the loop is paced on the wall clock, the target is relative to the "
            "model's rest shape; sensor and robot types that simulate are refused")},
       {}});
}

}  // namespace

void add_run_sections(std::vector<Section>& s) {
  add_identify(s);
  add_run(s);
}

}  // namespace detail
}  // namespace msm
