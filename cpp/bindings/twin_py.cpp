// Bindings of the model twin and the online identifier (msm/model/twin.hpp, identification.hpp).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/core/check.hpp"
#include "msm/model/identification.hpp"
#include "msm/model/twin.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

void bind_twin(py::module_& m) {
  py::class_<ModelTwin, std::shared_ptr<ModelTwin>>(m, "ModelTwin",
                                                    R"doc(The model running beside the object (Model + Data +
applied commands + constraint forces f_c). ModelTwin(model, clock): the model's dt must be
clock.model_dt. advance(u) makes one control period with tools at u (M, 3) m/s.)doc")
      .def(py::init<std::shared_ptr<const Model>, const ControlClock&>(), py::arg("model"),
           py::arg_v("clock", ControlClock(), "ControlClock()"))
      .def_property_readonly("model", &ModelTwin::model_ptr)
      .def_property_readonly(
          "data", [](const ModelTwin& t) -> const Data& { return t.data(); },
          py::return_value_policy::reference_internal, "the twin's state (a view kept alive by the twin)")
      .def_property_readonly("clock", &ModelTwin::clock)
      .def_property_readonly("num_tools", &ModelTwin::num_tools)
      .def_property_readonly("last_command", [](const ModelTwin& t) { return from_columns(t.last_command()); })
      .def(
          "positions",
          [](const ModelTwin& t, const std::vector<int>& nodes) { return from_columns(t.positions(nodes)); },
          py::arg("nodes"), "(K, 3) positions of `nodes`, m (a copy)")
      .def(
          "set_constraint_forces",
          [](ModelTwin& t, const DoubleArray& f) {
            t.set_constraint_forces(
                to_columns<Eigen::Matrix3Xd>(f, t.model().num_nodes(), "constraint forces f_c (N, 3)"));
          },
          py::arg("f"), "constraint forces f_c (4.6) in N, (N, 3), held until replaced")
      .def_property_readonly("constraint_forces",
                             [](const ModelTwin& t) { return from_columns(t.constraint_forces()); })
      .def(
          "advance",
          [](ModelTwin& t, const DoubleArray& u) {
            const Eigen::Matrix3Xd uu = tool_velocities(u, t.num_tools());
            py::gil_scoped_release release;
            t.advance(uu);
          },
          py::arg("u"), "one control period with the tools at u (M, 3), m/s; DivergenceError on blow-up")
      .def("settle", &ModelTwin::settle, py::arg("seconds"),
           "settles the twin `seconds` with the tools still (its gravity, table) and makes that its rest")
      .def("reset", &ModelTwin::reset, "back to the rest state (the mesh's, or the settled one)")
      .def("set_model", &ModelTwin::set_model, py::arg("model"),
           "replaces the model by one of other parameters on the same mesh, tools, fixed nodes and dt (state kept)");

  def_keys(py::class_<OnlineIdentifyOptions>(m, "OnlineIdentifyOptions",
                                             "Options of the online identification (identify.online_*)."))
      .def(kwargs_init<OnlineIdentifyOptions>())
      .def_property(
          "fit_stiffness", [](const OnlineIdentifyOptions& o) { return o.fit.fit_stiffness; },
          [](OnlineIdentifyOptions& o, bool v) { o.fit.fit_stiffness = v; })
      .def_property(
          "fit_damping", [](const OnlineIdentifyOptions& o) { return o.fit.fit_damping; },
          [](OnlineIdentifyOptions& o, bool v) { o.fit.fit_damping = v; })
      .def_property(
          "fit_spring_damping", [](const OnlineIdentifyOptions& o) { return o.fit.fit_spring_damping; },
          [](OnlineIdentifyOptions& o, bool v) { o.fit.fit_spring_damping = v; })
      .def_readwrite("fd_step", &OnlineIdentifyOptions::fd_step);

  py::class_<OnlineIdentifier, std::shared_ptr<OnlineIdentifier>>(m, "OnlineIdentifier", R"doc(Refines a twin's model
during servoing from each period's measured motion of `nodes` (identify.online). Per period:
begin_period(twin.data, u, measured) before the twin advances, end_period(measured_next) at the
next measurement, which returns the new model (or None) for twin.set_model.)doc")
      .def(py::init<std::shared_ptr<const Model>, std::vector<int>, int, OnlineIdentifyOptions>(), py::arg("model"),
           py::arg("nodes"), py::arg("steps_per_period"),
           py::arg_v("options", OnlineIdentifyOptions(), "OnlineIdentifyOptions()"))
      .def(
          "begin_period",
          [](OnlineIdentifier& id, const Data& state, const DoubleArray& u, const DoubleArray& measured) {
            id.begin_period(state, tool_velocities(u, id.model().num_manipulated()),
                            to_columns<Eigen::Matrix3Xd>(measured, id.num_points(), "measured (Q, 3)"));
          },
          py::arg("state"), py::arg("u"), py::arg("measured"))
      .def(
          "end_period",
          [](OnlineIdentifier& id, const DoubleArray& measured) {
            return id.end_period(to_columns<Eigen::Matrix3Xd>(measured, id.num_points(), "measured (Q, 3)"));
          },
          py::arg("measured"), "the new model when this period's update changed it, else None")
      .def("discard", &OnlineIdentifier::discard)
      .def_property_readonly("model", &OnlineIdentifier::model_ptr)
      .def_property_readonly("log_factors",
                             [](const OnlineIdentifier& id) { return Eigen::VectorXd(id.log_factors()); })
      .def_property_readonly("updates", &OnlineIdentifier::updates)
      .def_property_readonly("observations", &OnlineIdentifier::observations)
      .def_property_readonly("window_error", &OnlineIdentifier::window_error,
                             "RMS one-period prediction error per point over the last `every` periods, m")
      .def_property_readonly("window_error_start", &OnlineIdentifier::window_error_start,
                             "the same of the start model on the same periods, m");
}

}  // namespace msm::py_bind
