#pragma once
// What every stage written in Python overrides alike (msmpy.Sensor, Perception, Robot).
#include <pybind11/pybind11.h>

#include <string>

namespace msm::py_bind {
/// The name of the Python class of the stage `self` is (a stage whose class does not name it:
/// a fault says which class, not "robot").
template <typename Base>
std::string python_class_name(const Base* self) {
  const pybind11::object obj = pybind11::cast(self, pybind11::return_value_policy::reference);
  return pybind11::str(pybind11::type::handle_of(obj).attr("__name__"));
}
}  // namespace msm::py_bind

/// A Python stage's name() (its class's own, else the class name) and reset(), each calling
/// Python with the GIL taken (the C++ loop runs without it); `Base` is the stage's interface.
/// In the trampoline class's public part.
#define MSM_PY_NAME_AND_RESET(Base)                                                                  \
  std::string name() const override {                                                                \
    pybind11::gil_scoped_acquire gil;                                                                \
    if (const pybind11::function f = pybind11::get_override(static_cast<const Base*>(this), "name")) \
      return f().cast<std::string>();                                                                \
    return msm::py_bind::python_class_name(static_cast<const Base*>(this));                          \
  }                                                                                                  \
  void reset() override {                                                                            \
    pybind11::gil_scoped_acquire gil;                                                                \
    PYBIND11_OVERRIDE(void, Base, reset, );                                                          \
  }
