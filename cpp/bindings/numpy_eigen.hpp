#pragma once
// numpy <-> Eigen conversions of msmpy. Point sets are (N, 3) row-major on the Python side,
// which is the memory layout of a column-major 3 x N Eigen matrix: views share memory.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "msm/core/check.hpp"
#include "msm/sensor/depth.hpp"

namespace msm::py_bind {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

inline std::string shape_of(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// An index array: integer dtype, or floats that are all whole numbers; a non-integer
/// index (3.7) is an error naming the entry, never truncated.
inline IntArray index_array(const py::array& a, const char* what) {
  if (py::isinstance<py::array_t<double>>(a) || py::isinstance<py::array_t<float>>(a)) {
    const py::array_t<double, py::array::c_style | py::array::forcecast> d(a);
    for (py::ssize_t i = 0; i < d.size(); ++i) {
      const double v = d.data()[i];
      MSM_CHECK_ARG(std::isfinite(v) && v == std::floor(v), what, ": entry ", i, " is ", v,
                    ", not an integer node index");
    }
  } else {
    MSM_CHECK_ARG(a.dtype().kind() == 'i' || a.dtype().kind() == 'u', what,
                  ": expected integer node indices, got dtype ", std::string(py::str(a.dtype())));
  }
  return IntArray(a);
}

/// Checks `a` is (rows, cols) (-1: any) and names `what` otherwise.
inline void check_shape(const py::array& a, py::ssize_t rows, py::ssize_t cols, const char* what) {
  const bool ok = a.ndim() == 2 && (rows < 0 || a.shape(0) == rows) && (cols < 0 || a.shape(1) == cols);
  MSM_CHECK_ARG(ok, what, ": expected shape (", rows < 0 ? std::string("N") : std::to_string(rows), ", ",
                cols < 0 ? std::string("K") : std::to_string(cols), "), got ", shape_of(a));
}

/// (N, R) array -> Eigen R x N column-major matrix (a copy; R fixed).
template <typename Matrix, typename Array>
Matrix to_columns(const Array& a, py::ssize_t count, const char* what) {
  constexpr int R = Matrix::RowsAtCompileTime;
  check_shape(a, count, R, what);
  return Eigen::Map<const Matrix>(a.data(), R, a.shape(0));
}

/// Eigen R x N matrix -> (N, R) numpy array. With `base`, a view kept alive by `base`
/// (read-only unless `writeable`); without, a copy.
template <typename Matrix>
py::array from_columns(const Matrix& m, py::handle base = py::handle(), bool writeable = false) {
  using Scalar = typename Matrix::Scalar;
  const py::ssize_t R = m.rows(), N = m.cols();
  const std::vector<py::ssize_t> shape{N, R}, strides{static_cast<py::ssize_t>(sizeof(Scalar)) * R, sizeof(Scalar)};
  if (!base) return py::array_t<Scalar>(shape, strides, m.data());  // copies
  py::array_t<Scalar> a(shape, strides, m.data(), base);
  if (!writeable) py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(a);
}

/// Tool velocities: (M, 3) array (m/s) -> 3 x M map over the same memory.
inline Eigen::Map<const Eigen::Matrix3Xd> tool_velocities(const DoubleArray& u, int M) {
  if (M == 0 && u.size() == 0) return {nullptr, 3, 0};
  check_shape(u, M, 3, "u (tool velocities, m/s)");
  return {u.data(), 3, M};
}

}  // namespace msm::py_bind

namespace msm::py_bind {

/// `T(**kwargs)`: a default T with the named attributes set (an unknown name raises
/// AttributeError, a wrong type TypeError), as MuJoCo's and Drake's option structs.
template <typename T>
auto kwargs_init() {
  return py::init([](py::kwargs kw) {
    T value;
    py::object o = py::cast(&value, py::return_value_policy::reference);
    for (auto item : kw) {
      const std::string key = py::str(item.first);
      if (!py::hasattr(o, key.c_str()))
        throw py::attribute_error("'" + std::string(py::str(py::type::of(o).attr("__name__"))) + "' has no option '" +
                                  key + "'");
      o.attr(item.first) = item.second;
    }
    return value;
  });
}

/// Calls the Python override `method` of a stage written in Python. A missing method, a
/// Python exception or a result of the wrong type becomes a std::runtime_error naming the
/// stage and the method, so the loop stops with end_reason "error: msmpy.<Stage>.<method>()...".
template <typename Base, typename... Args>
py::object call_override(const Base* self, const char* stage, const char* method, Args&&... args) {
  py::gil_scoped_acquire gil;
  const py::function f = py::get_override(self, method);
  if (!f) throw std::runtime_error(std::string("msmpy.") + stage + " subclass does not implement " + method + "()");
  try {
    return f(std::forward<Args>(args)...);
  } catch (py::error_already_set& e) {
    throw std::runtime_error(std::string("msmpy.") + stage + "." + method + "() raised " + e.what());
  }
}

/// Casts a Python stage's result, naming the stage, the method and the expected type.
template <typename T>
T cast_result(const py::object& r, const char* stage, const char* method, const char* expected) {
  py::gil_scoped_acquire gil;
  try {
    return r.cast<T>();
  } catch (const py::cast_error&) {
    throw std::runtime_error(std::string("msmpy.") + stage + "." + method + "() must return " + expected + ", got " +
                             std::string(py::str(py::type::of(r).attr("__name__"))) + " " + std::string(py::repr(r)));
  }
}

/// A Python stage's method called and its result cast to T, all with the GIL taken (the C++
/// loop runs without it): the body of a trampoline's override that returns a plain value.
template <typename T, typename Base, typename... Args>
T python_result(const Base* self, const char* stage, const char* method, const char* expected, Args&&... args) {
  py::gil_scoped_acquire gil;
  return cast_result<T>(call_override<Base>(self, stage, method, std::forward<Args>(args)...), stage, method, expected);
}

/// An (N, 3) result of a Python stage as 3 x N, checked (N = count unless -1).
inline Eigen::Matrix3Xd points_result(const py::object& r, py::ssize_t count, const char* stage, const char* method) {
  py::gil_scoped_acquire gil;
  const std::string what = std::string("msmpy.") + stage + "." + method + "()";
  DoubleArray a;
  try {
    a = r.cast<DoubleArray>();
  } catch (const py::cast_error&) {
    throw std::runtime_error(what + " must return an (N, 3) array of floats, got " +
                             std::string(py::str(py::type::of(r).attr("__name__"))));
  }
  try {
    return to_columns<Eigen::Matrix3Xd>(a, count, what.c_str());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
}

/// An (H, W, 3) uint8 RGB array as a ColourImage of `width` x `height` (checked, naming `what`).
inline ColourImage colour_image(const py::object& colour, int width, int height, const char* what) {
  const auto rgb = colour.cast<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>();
  MSM_CHECK_ARG(rgb.ndim() == 3 && rgb.shape(0) == height && rgb.shape(1) == width && rgb.shape(2) == 3, what,
                " must be (", height, ", ", width, ", 3) uint8 RGB");
  ColourImage c;
  c.width = width, c.height = height;
  c.rgb.assign(rgb.data(), rgb.data() + rgb.size());
  return c;
}

/// A ColourImage as an (H, W, 3) uint8 array (a copy), None when empty.
inline py::object colour_array(const ColourImage& c) {
  if (c.empty()) return py::none();
  py::array_t<std::uint8_t> a({c.height, c.width, 3});
  std::copy(c.rgb.begin(), c.rgb.end(), a.mutable_data());
  return std::move(a);
}

}  // namespace msm::py_bind
