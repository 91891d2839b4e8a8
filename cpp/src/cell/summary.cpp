// The run summary's fixed and closing parts (summary.hpp).
#include "summary.hpp"

namespace msm {
namespace detail {

RunSummary start_summary(const Stages& st, const std::string& scenario) {
  RunSummary s;
  s.scenario = scenario;
  s.controller = st.controller->name();
  s.feature = st.feature->name();
  s.feature_dimension = st.feature->dimension();
  s.tool_dof = st.twin->model().dim() * st.robot->num_tools();
  return s;
}

void close_summary(RunSummary& s, const Stages& st, const QuasiStaticStats& qs_start, double wall_time, double period,
                   const std::map<std::string, double>& phases) {
  if (st.identifier) {
    const OnlineIdentifier& id = *st.identifier;
    s.online_identified = true;
    s.online_updates = id.updates();
    s.online_stiffness = id.model().params().stiffness.maxCoeff();
    s.online_damping = id.model().params().damping;
    s.online_spring_damping = id.model().params().spring_damping;
    s.online_window_error_m = id.window_error();
    s.online_window_error_start_m = id.window_error_start();
  }
  s.robot_events = st.robot->events();
  const QuasiStaticStats& qs = st.twin->quasi_static().stats();
  s.quasi_static_factorisations = qs.factorisations - qs_start.factorisations;
  s.quasi_static_linearised = qs.linearised - qs_start.linearised;
  s.wall_time_s = wall_time;
  s.realtime_factor = wall_time > 0 ? s.periods * period / wall_time : 0;
  s.phase_wall_s = phases;
  s.phase_wall_s["servo"] = wall_time;
}

}  // namespace detail
}  // namespace msm
