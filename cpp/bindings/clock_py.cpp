// Bindings of the loop's clock (msm/core/clock.hpp).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "msm/core/clock.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

void bind_clock(py::module_& m) {
  py::class_<ControlClock>(m, "ControlClock", R"doc(The one clock of a loop: controller dt (s), rho model steps per
period (period = rho dt), the model's and the plant's sub-steps per dt. Immutable.)doc")
      .def(py::init<double, int, int, int>(), py::arg("dt") = 1.5e-3, py::arg("rho") = 20,
           py::arg("model_substeps") = 1, py::arg("plant_substeps") = 1)
      .def_property_readonly("dt", &ControlClock::dt)
      .def_property_readonly("rho", &ControlClock::rho)
      .def_property_readonly("period", &ControlClock::period, "control period, s")
      .def_property_readonly("model_substeps", &ControlClock::model_substeps)
      .def_property_readonly("model_dt", &ControlClock::model_dt)
      .def_property_readonly("model_steps", &ControlClock::model_steps, "twin steps per period")
      .def_property_readonly("plant_substeps", &ControlClock::plant_substeps)
      .def_property_readonly("plant_dt", &ControlClock::plant_dt)
      .def("time", &ControlClock::time, py::arg("h"), "start time of period h, s")
      .def("__repr__", [](const ControlClock& c) {
        return "ControlClock(dt=" + std::to_string(c.dt()) + ", rho=" + std::to_string(c.rho()) +
               ", model_substeps=" + std::to_string(c.model_substeps()) +
               ", plant_substeps=" + std::to_string(c.plant_substeps()) + ")";
      });
}

}  // namespace msm::py_bind
