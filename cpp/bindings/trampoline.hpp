#pragma once
// What every stage written in Python overrides alike (msmpy.Sensor, Perception, Robot).
#include <pybind11/pybind11.h>

#include <string>

/// A Python stage's name() and reset(), each calling Python with the GIL taken (the C++ loop
/// runs without it); `Base` is the stage's interface. In the trampoline class's public part.
#define MSM_PY_NAME_AND_RESET(Base)               \
  std::string name() const override {             \
    pybind11::gil_scoped_acquire gil;             \
    PYBIND11_OVERRIDE(std::string, Base, name, ); \
  }                                               \
  void reset() override {                         \
    pybind11::gil_scoped_acquire gil;             \
    PYBIND11_OVERRIDE(void, Base, reset, );       \
  }
