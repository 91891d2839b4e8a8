// msmpy._core: one module, one bind_<area> per DESIGN.md box.
#include <pybind11/pybind11.h>

#include "msm/core/build_info.hpp"
#ifdef MSM_HAVE_VISP
#include "msm/visp/servo.hpp"
#endif
#ifdef MSM_HAVE_PCL
#include "msm/pcl/cloud_tracking.hpp"
#endif

namespace py = pybind11;

namespace msm::py_bind {
void bind_model(py::module_& m);
void bind_jacobian(py::module_& m);
void bind_clock(py::module_& m);
void bind_twin(py::module_& m);
void bind_sensor(py::module_& m);
void bind_perception(py::module_& m);
void bind_features(py::module_& m);
void bind_controller(py::module_& m);
void bind_safety(py::module_& m);
void bind_robots(py::module_& m);
void bind_cell(py::module_& m);
}  // namespace msm::py_bind

PYBIND11_MODULE(_core, m) {
  m.doc() = "msm: mass-spring models of soft objects and their deformation Jacobian (C++ core of msmpy)";
  m.def("build_info", &msm::build_info, "Version and optional components of the C++ library.");
  msm::py_bind::bind_model(m);
  msm::py_bind::bind_jacobian(m);
  msm::py_bind::bind_clock(m);
  msm::py_bind::bind_twin(m);
  msm::py_bind::bind_sensor(m);
  msm::py_bind::bind_perception(m);
  msm::py_bind::bind_features(m);
  msm::py_bind::bind_controller(m);
  msm::py_bind::bind_safety(m);
  msm::py_bind::bind_robots(m);
  msm::py_bind::bind_cell(m);
#ifdef MSM_HAVE_VISP
  msm::register_visp_stages();  // controller.type visp_servo in configs run from Python
#endif
#ifdef MSM_HAVE_PCL
  msm::register_pcl_stages();  // perception.type cloud
#endif
}
