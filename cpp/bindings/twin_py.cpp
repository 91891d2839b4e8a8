// Bindings of the model twin (msm/model/twin.hpp).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/core/check.hpp"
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
}

}  // namespace msm::py_bind
