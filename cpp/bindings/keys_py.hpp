#pragma once
// An options struct's keys (T::keys, msm/core/keys.hpp) as Python attributes: each field a
// read-write attribute whose docstring is its key's doc, then its unit and range in parentheses
// ("lambda of (3.70) (1/s, > 0)"), written once in C++.
#include <pybind11/pybind11.h>

#include <string>

#include "msm/core/keys.hpp"
#include "numpy_eigen.hpp"

namespace msm {
namespace py = pybind11;

namespace detail {

template <typename T, typename Class>
struct PyKeys {
  Class& cls;
  static std::string doc(const char* doc, const char* unit, const std::string& range) {
    std::string d = doc;
    const std::string u = unit ? unit : "";
    if (!u.empty() || !range.empty()) d += " (" + u + (u.empty() || range.empty() ? "" : ", ") + range + ")";
    return d;
  }
  template <typename F>
  void def(const char* n, F T::*m, const std::string& d) {
    cls.def_readwrite(n, m, d.c_str());
  }
  void number(const char* n, double T::*m, Range r, const char* unit, const char* d) {
    def(n, m, doc(d, unit, r.text()));
  }
  void integer(const char* n, int T::*m, int lo, int hi, const char* d) {
    def(n, m, doc(d, "", "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"));
  }
  void boolean(const char* n, bool T::*m, const char* d) { def(n, m, d); }
  void text(const char* n, std::string T::*m, const char* d) { def(n, m, d); }
  void vec3(const char* n, Eigen::Vector3d T::*m, const char* unit, const char* d) { def(n, m, doc(d, unit, "")); }
  void custom(const char*, const char*, const char*, const char*, const char*) {}  // bound by hand
};

}  // namespace detail

/// Binds T's keys as attributes of `cls` (returned, for chaining).
template <typename T, typename... Options>
py::class_<T, Options...> def_keys(py::class_<T, Options...> cls) {
  detail::PyKeys<T, py::class_<T, Options...>> v{cls};
  T::keys(v);
  return cls;
}

}  // namespace msm
