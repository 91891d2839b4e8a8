// Bindings of the safety filter.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <limits>

#include "keys_py.hpp"
#include "msm/core/check.hpp"
#include "msm/safety/safety_filter.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

void bind_safety(py::module_& m) {
  def_keys(
      py::class_<SafetyOptions>(m, "SafetyOptions", R"doc(The safety layer: max_speed (m/s, <= 0.25), keep_direction,
max_acceleration (m/s^2, 0 off), watchdog_periods, stretch_soft/hard (twin L/l0, 0 off),
force_soft/hard (N, 0 off), max_overruns (0: count only), max_faults, min_feature_condition (0 off); the arm-side
joint_margin_soft/hard (rad), condition_soft/hard, clearance_soft/hard (m), link_radius (m), workspace_margin (m); the
model watchdog error_growth (x the first error, 0 off), error_growth_min (m), opposite_periods (0 off),
opposite_min_motion (m).)doc"))
      .def(kwargs_init<SafetyOptions>())
      .def_readwrite("max_speed", &SafetyOptions::max_speed);
  py::class_<SafetyOutcome>(m, "SafetyOutcome", "What the filter did this period; command (M, 3) m/s.")
      .def_property_readonly("command", [](const SafetyOutcome& o) { return from_columns(o.command); })
      .def_readonly("held", &SafetyOutcome::held)
      .def_readonly("non_finite", &SafetyOutcome::non_finite)
      .def_readonly("saturated", &SafetyOutcome::saturated)
      .def_readonly("accel_limited", &SafetyOutcome::accel_limited)
      .def_readonly("halted", &SafetyOutcome::halted)
      .def_readonly("resumed", &SafetyOutcome::resumed)
      .def_readonly("ill_conditioned", &SafetyOutcome::ill_conditioned)
      .def_readonly("model_watchdog", &SafetyOutcome::model_watchdog)
      .def_readonly("slowdown", &SafetyOutcome::slowdown)
      .def_readonly("stop", &SafetyOutcome::stop);
  py::class_<SafetyFilter, std::shared_ptr<SafetyFilter>>(m, "SafetyFilter",
                                                          R"doc(The filter between controller and robots.
filter(command (M, 3) or None, t, measured, stamp, twin=None, tool_forces=None, overrun=False, non_finite=False,
feature_condition=nan).)doc")
      .def(py::init<SafetyOptions, const ControlClock&, int>(), py::arg("options"), py::arg("clock"),
           py::arg("num_tools"))
      .def(
          "filter",
          [](SafetyFilter& f, const py::object& command, double t, bool measured, double stamp, const ModelTwin* twin,
             const py::object& tool_forces, bool overrun, bool non_finite, double feature_condition) {
            SafetyInput in;
            in.time = t;
            in.measured = measured;
            in.stamp = stamp;
            in.twin = twin;
            in.overrun = overrun;
            in.non_finite = non_finite;
            in.feature_condition = feature_condition;
            if (!tool_forces.is_none())
              in.tool_forces = to_columns<Eigen::Matrix3Xd>(tool_forces.cast<DoubleArray>(), -1, "tool_forces");
            if (command.is_none()) return f.filter(nullptr, in);
            const Eigen::Matrix3Xd u = to_columns<Eigen::Matrix3Xd>(command.cast<DoubleArray>(), -1, "command (M, 3)");
            return f.filter(&u, in);
          },
          py::arg("command"), py::arg("t"), py::arg("measured") = true, py::arg("stamp") = 0.0,
          py::arg("twin") = nullptr, py::arg("tool_forces") = py::none(), py::arg("overrun") = false,
          py::arg("non_finite") = false, py::arg("feature_condition") = std::numeric_limits<double>::quiet_NaN())
      .def("reset", &SafetyFilter::reset)
      .def_property_readonly("options", &SafetyFilter::options);
}

}  // namespace msm::py_bind
