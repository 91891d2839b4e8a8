#pragma once
/// @file Argument checking and the error types of msm.
///
/// User input is checked with MSM_CHECK_ARG, which throws std::invalid_argument with a
/// message naming the value and what was expected (mapped to ValueError in Python).
/// Faults during a simulation (NaN, blow-up) throw msm::DivergenceError, a
/// std::runtime_error (RuntimeError in Python). `assert` is for internal invariants only.
#include <sstream>
#include <stdexcept>
#include <string>

namespace msm {

/// A simulation left its valid domain (non-finite state, spring stretch blow-up).
class DivergenceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A fault in a phase before the loop (the plant's settling, teaching, the identification):
/// what failed, and where (what() is "<phase>: <fault>").
class PhaseFault : public std::runtime_error {
 public:
  PhaseFault(std::string phase, const std::string& fault)
      : std::runtime_error(phase + ": " + fault), phase_(std::move(phase)) {}
  const std::string& phase() const { return phase_; }

 private:
  std::string phase_;
};

namespace detail {
template <typename... Args>
std::string concat(const Args&... args) {
  std::ostringstream os;
  os.precision(6);
  (os << ... << args);
  return os.str();
}
/// `p` if it is not null; else std::invalid_argument(`what`). For member initialisers.
template <typename P>
P not_null(P p, const char* what) {
  if (!p) throw std::invalid_argument(what);
  return p;
}
}  // namespace detail

}  // namespace msm

/// Throws std::invalid_argument("<message>") unless `cond` holds. The message parts are
/// streamed, e.g. MSM_CHECK_ARG(dt > 0, "dt must be > 0, got ", dt).
#define MSM_CHECK_ARG(cond, ...)                                                  \
  do {                                                                            \
    if (!(cond)) throw std::invalid_argument(::msm::detail::concat(__VA_ARGS__)); \
  } while (false)

/// Wrong-size check in the style "name: wrong size: expected 3 x 4, got 3 x 2".
#define MSM_CHECK_SIZE(name, got_rows, got_cols, exp_rows, exp_cols)                                               \
  MSM_CHECK_ARG((got_rows) == (exp_rows) && (got_cols) == (exp_cols), name, ": wrong size: expected ", (exp_rows), \
                " x ", (exp_cols), ", got ", (got_rows), " x ", (got_cols))
