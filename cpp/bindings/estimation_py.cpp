// Bindings of the estimation stage: the online identification (msm/estimation/identification.hpp).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/core/check.hpp"
#include "msm/estimation/identification.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

void bind_estimation(py::module_& m) {
  m.def("params_from_material", &params_from_material, py::arg("mesh"), py::arg("young"), py::arg("density"),
        "Coarse MSM parameters from a material (Pa, kg/m^3): k = E V / sum l^2, m = rho V / N, D = 2 sqrt(m k).");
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
