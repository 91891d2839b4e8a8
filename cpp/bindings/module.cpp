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
void bind_estimation(py::module_& m);
void bind_sensor(py::module_& m);
void bind_perception(py::module_& m);
void bind_features(py::module_& m);
void bind_controller(py::module_& m);
void bind_safety(py::module_& m);
void bind_robots(py::module_& m);
void bind_cell(py::module_& m);
void bind_visp(py::module_& m);
}  // namespace msm::py_bind

namespace {

/// Runs `bind` on the module and records the names it added under `stage` in
/// `_core._stages()` (stage -> names): msmpy builds its submodules (msmpy.model, ...) from it,
/// so a binding is listed in one place, its own file.
void stage(py::module_& m, py::dict& stages, const char* name, void (*bind)(py::module_&)) {
  const py::set before(m.attr("__dict__").attr("keys")());
  bind(m);
  py::list added = stages.contains(name) ? py::list(stages[name]) : py::list();
  for (const py::handle key : m.attr("__dict__").attr("keys")())
    if (!before.contains(key) && key.cast<std::string>().rfind('_', 0) != 0) added.append(key);  // not _private
  stages[name] = added;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  using namespace msm::py_bind;
  m.doc() = "msm: mass-spring models of soft objects and their deformation Jacobian (C++ core of msmpy)";
  py::dict stages;
  stage(m, stages, "core", [](py::module_& m) {
    m.def("build_info", &msm::build_info, "Version and optional components of the C++ library.");
  });
  stage(m, stages, "model", &bind_model);
  stage(m, stages, "jacobian", &bind_jacobian);
  stage(m, stages, "core", &bind_clock);
  stage(m, stages, "model", &bind_twin);
  stage(m, stages, "estimation", &bind_estimation);
  stage(m, stages, "sensor", &bind_sensor);
  stage(m, stages, "perception", &bind_perception);
  stage(m, stages, "features", &bind_features);
  stage(m, stages, "controller", &bind_controller);
  stage(m, stages, "safety", &bind_safety);
  stage(m, stages, "robots", &bind_robots);
  stage(m, stages, "cell", &bind_cell);
  stage(m, stages, "visp", &bind_visp);  // the ViSP part: empty without it
  m.def(
      "_stages", [stages]() { return stages; }, "stage -> the names its bind_<stage> added (msmpy's submodules)");
#ifdef MSM_HAVE_VISP
  msm::register_visp_stages();  // controller.type visp_servo in configs run from Python
#endif
#ifdef MSM_HAVE_PCL
  msm::register_pcl_stages();  // perception.type cloud
#endif
}
