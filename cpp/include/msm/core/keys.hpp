#pragma once
/// @file Options that describe themselves, next to their fields (Drake's `Serialize`): an
/// options struct T of a stage has
///
///     template <typename V> static void keys(V& v) {
///       v.number("gain", &T::gain, kPositive, "1/s", "lambda of (3.70)");
///       v.integer("threads", &T::threads, 1, 64, "tangent Jacobian threads");
///       ...
///     }
///
/// one call per field a user sets, with its unit, its range and what it is, written once.
/// The cell's YAML schema (its reader, emitter and docs/config.md) and the Python bindings
/// (attributes with docstrings) visit it; `check_keys` checks an options value against it.
/// A key is named after its field; the cell may file it under a prefix or another name in
/// its YAML section (`controller.mpc_horizon` is MpcOptions::horizon).
///
/// A visitor V has number, integer, boolean, text and vec3 (a field and its metadata) and
/// custom (the metadata of a field whose type the visitor's owner converts itself, e.g. an
/// enum written as a string).
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace msm {

/// A number's range: [lo, hi], or (lo, hi] when open_lo.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool open_lo = false;
  bool contains(double x) const { return (open_lo ? x > lo : x >= lo) && x <= hi; }
  /// As the config reference and the errors say it: "> 0", ">= 0 and <= 1" ("" unbounded).
  std::string text() const {
    std::ostringstream os;
    if (std::isfinite(lo)) os << (open_lo ? "> " : ">= ") << lo;
    if (std::isfinite(hi)) os << (std::isfinite(lo) ? " and " : "") << "<= " << hi;
    return os.str();
  }
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Range kPositive{0, kInf, true};      ///< > 0
inline constexpr Range kNonNegative{0, kInf, false};  ///< >= 0

namespace detail {

/// check_keys' visitor: every number in its range and finite, every integer in its bounds.
template <typename T>
struct KeyChecker {
  const T& o;
  const char* where;
  void fail(const char* name, const std::string& want, const std::string& got) const {
    throw std::invalid_argument(std::string(where) + ": " + name + " must be " + want + ", got " + got);
  }
  void number(const char* name, double T::*f, Range r, const char*, const char*) const {
    const double x = o.*f;
    if (!std::isfinite(x) || !r.contains(x)) {
      std::ostringstream got;
      got << x;
      fail(name, r.text().empty() ? "finite" : "finite and " + r.text(), got.str());
    }
  }
  void integer(const char* name, int T::*f, int lo, int hi, const char*) const {
    if (o.*f < lo || o.*f > hi)
      fail(name, "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", std::to_string(o.*f));
  }
  void vec3(const char* name, Eigen::Vector3d T::*f, const char*, const char*) const {
    if (!(o.*f).allFinite()) fail(name, "finite", "a non-finite vector");
  }
  template <typename F>
  void boolean(const char*, F, const char*) const {}
  template <typename F>
  void text(const char*, F, const char*) const {}
  void custom(const char*, const char*, const char*, const char*, const char*) const {}
};

}  // namespace detail

/// Throws std::invalid_argument naming `where` and the key when a value of `o` is outside the
/// range its T::keys() declares, or not finite.
template <typename T>
void check_keys(const T& o, const char* where) {
  detail::KeyChecker<T> v{o, where};
  T::keys(v);
}

}  // namespace msm
