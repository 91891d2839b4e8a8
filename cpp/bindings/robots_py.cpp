// Bindings of the robot stage: the Robot base (subclassable from Python).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "msm/core/check.hpp"
#include "msm/robots/robot.hpp"
#include "numpy_eigen.hpp"
#include "trampoline.hpp"

namespace msm::py_bind {

namespace {

class PyRobot : public Robot, public py::trampoline_self_life_support {
 public:
  MSM_PY_NAME_AND_RESET(Robot)
  int num_tools() const override { return python_result<int, Robot>(this, "Robot", "num_tools", "int"); }
  void send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double t) override {
    py::gil_scoped_acquire gil;
    call_override<Robot>(this, "Robot", "send", from_columns(Eigen::Matrix3Xd(twists)), t);
  }
  Eigen::Matrix3Xd tool_poses() const override {
    py::gil_scoped_acquire gil;
    return points_result(call_override<Robot>(this, "Robot", "tool_poses"), num_tools(), "Robot", "tool_poses");
  }
  Eigen::Matrix3Xd tool_forces() const override {
    py::gil_scoped_acquire gil;
    if (!py::get_override(static_cast<const Robot*>(this), "tool_forces")) return {};
    const py::object r = call_override<Robot>(this, "Robot", "tool_forces");
    if (r.is_none()) return {};
    return points_result(r, num_tools(), "Robot", "tool_forces");
  }
};

py::array points_or_empty(const Eigen::Matrix3Xd& m) { return from_columns(m); }

}  // namespace

void bind_robots(py::module_& m) {
  py::class_<Robot, PyRobot, py::smart_holder>(m, "Robot",
                                               R"doc(Base class of the robots of a cell (subclass in Python).

Implement num_tools(), send(twists (M, 3) m/s, t) and tool_poses() -> (M, 3) m; optionally
tool_forces() -> (M, 3) N or None, reset(), name().)doc")
      .def(py::init<>())
      .def("name", &Robot::name)
      .def("num_tools", &Robot::num_tools)
      .def(
          "send", [](Robot& r, const DoubleArray& u, double t) { r.send(tool_velocities(u, r.num_tools()), t); },
          py::arg("twists"), py::arg("t"))
      .def("tool_poses", [](const Robot& r) { return from_columns(r.tool_poses()); })
      .def("tool_forces", [](const Robot& r) { return points_or_empty(r.tool_forces()); })
      .def("stop", &Robot::stop, py::arg("t"))
      .def("reset", &Robot::reset);
}

}  // namespace msm::py_bind
