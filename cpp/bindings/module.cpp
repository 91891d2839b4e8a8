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

/// Every bind_<area> (its own file) and the stage whose submodule it fills, in the order of
/// binding (a type is bound before the functions that take it): listed here once.
// clang-format off
#define MSM_BINDINGS(X)                                                                   \
  X(model, model) X(jacobian, jacobian) X(core, clock) X(model, twin)                     \
  X(estimation, estimation) X(sensor, sensor) X(perception, perception)                   \
  X(features, features) X(controller, controller) X(safety, safety) X(robots, robots)    \
  X(cell, cell) X(visp, visp) /* the ViSP part: empty without it */
// clang-format on

namespace msm::py_bind {
#define MSM_DECLARE_BINDING(stage_name, area) void bind_##area(py::module_& m);
MSM_BINDINGS(MSM_DECLARE_BINDING)
#undef MSM_DECLARE_BINDING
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
#define MSM_BIND(stage_name, area) stage(m, stages, #stage_name, &bind_##area);
  MSM_BINDINGS(MSM_BIND)
#undef MSM_BIND
  m.def(
      "_stages", [stages]() { return stages; }, "stage -> the names its bind_<stage> added (msmpy's submodules)");
#ifdef MSM_HAVE_VISP
  msm::register_visp_stages();  // controller.type visp_servo in configs run from Python
#endif
#ifdef MSM_HAVE_PCL
  msm::register_pcl_stages();  // perception.type cloud
#endif
}
