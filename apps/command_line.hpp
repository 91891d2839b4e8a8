#pragma once
/// @file The apps' one command-line reader and their one way out: every app parses its
/// arguments and reports its errors with the same messages and exit statuses.
///
///   int main(int argc, char** argv) {
///     return msm::app::run("msm_x", argc, argv, usage, [](msm::app::CommandLine& a) {
///       const std::string out = a.text("--out");            // required: no default
///       const double noise = a.number("--noise", 0.001, 0, 1);  // finite, in [0, 1]
///       a.done();                                            // anything left is an error
///       ...
///       return 0;
///     });
///   }
///
/// Exit statuses: 0 done (the body's own status otherwise), 2 bad usage or input (one line
/// naming it: the option, the key, the file), 3 a failure while running, 130 / 143 stopped by
/// SIGINT / SIGTERM.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "msm/core/stop.hpp"

namespace msm::app {

/// A command line that cannot be read (an unknown option, a missing or bad value): the
/// message, then the usage, exit 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The arguments of one app, read option by option; each value is checked as it is read.
class CommandLine {
 public:
  CommandLine(int argc, char** argv) : args_(argv + 1, argv + argc), used_(args_.size(), false) {}

  bool help() const {
    for (const std::string& a : args_)
      if (a == "-h" || a == "--help") return true;
    return false;
  }
  /// Whether the flag `name` (or `alias`) is given.
  bool flag(const std::string& name, const std::string& alias = "") {
    bool found = false;
    for (size_t i = 0; i < args_.size(); ++i)
      if (!used_[i] && (args_[i] == name || (!alias.empty() && args_[i] == alias))) used_[i] = found = true;
    return found;
  }
  /// The `count` values after option `name`, or nothing when it is not given.
  std::optional<std::vector<std::string>> values(const std::string& name, int count = 1) {
    std::optional<std::vector<std::string>> out;
    for (size_t i = 0; i < args_.size(); ++i) {
      if (used_[i] || args_[i] != name) continue;
      const std::string expects = name + ": expects " + std::to_string(count) + " value" + (count > 1 ? "s" : "");
      if (i + static_cast<size_t>(count) >= args_.size()) throw UsageError(expects);
      std::vector<std::string> v(args_.begin() + static_cast<long>(i) + 1,
                                 args_.begin() + static_cast<long>(i) + 1 + count);
      for (const std::string& s : v)
        if (s.rfind("--", 0) == 0) throw UsageError(expects + ", got the option '" + s + "'");
      for (int k = 0; k <= count; ++k) used_[i + k] = true;
      out = std::move(v);  // the last one given counts
    }
    return out;
  }
  /// Option `name`'s text; `def` when it is not given (required when `def` is null).
  std::string text(const std::string& name, const char* def = nullptr) {
    const auto v = values(name);
    if (v) return v->front();
    if (!def) throw UsageError(name + " is required");
    return def;
  }
  /// Option `name`'s `count` numbers, each finite and in [lo, hi]; `def` when not given.
  std::vector<double> numbers(const std::string& name, int count, std::vector<double> def, double lo = -INFINITY,
                              double hi = INFINITY) {
    const auto v = values(name, count);
    if (!v) return def;
    std::vector<double> out;
    for (const std::string& s : *v) out.push_back(parse(name, s, lo, hi));
    return out;
  }
  double number(const std::string& name, double def, double lo = -INFINITY, double hi = INFINITY) {
    return numbers(name, 1, {def}, lo, hi).front();
  }
  int integer(const std::string& name, int def, int lo, int hi) {
    const double v = number(name, def, lo, hi);
    if (v != std::floor(v)) throw UsageError(name + ": expects an integer, got " + std::to_string(v));
    return static_cast<int>(v);
  }
  /// The next argument that is no option, or "" when none is left.
  std::string positional() {
    for (size_t i = 0; i < args_.size(); ++i)
      if (!used_[i] && !args_[i].empty() && args_[i][0] != '-') {
        used_[i] = true;
        return args_[i];
      }
    return "";
  }
  /// Every argument has been read: anything left is an error.
  void done() const {
    for (size_t i = 0; i < args_.size(); ++i)
      if (!used_[i]) throw UsageError("unexpected argument '" + args_[i] + "'");
  }

 private:
  static double parse(const std::string& name, const std::string& s, double lo, double hi) {
    size_t end = 0;
    double v = 0;
    try {
      v = std::stod(s, &end);
    } catch (const std::exception&) {
      end = 0;
    }
    if (end != s.size() || s.empty()) throw UsageError(name + ": expects a number, got '" + s + "'");
    if (!std::isfinite(v) || v < lo || v > hi)
      throw UsageError(name + ": " + s + " is not a finite number in [" + text_of(lo) + ", " + text_of(hi) + "]");
    return v;
  }
  static std::string text_of(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
  }
  std::vector<std::string> args_;
  std::vector<bool> used_;
};

/// What an app built without the library it needs does: says so, exit 2.
inline int built_without(const char* app, const char* library, const char* option) {
  std::fprintf(stderr, "%s: built without %s (configure with -D%s=ON)\n", app, library, option);
  return 2;
}

/// Runs an app's `body` with the shared errors and exit statuses (see the file's comment):
/// -h / --help prints `usage` to stdout, exit 0.
inline int run(const char* app, int argc, char** argv, void (*usage)(std::FILE*),
               const std::function<int(CommandLine&)>& body) {
  CommandLine args(argc, argv);
  if (args.help()) {
    usage(stdout);
    return 0;
  }
  try {
    return body(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\n", app, e.what());
    usage(stderr);
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: error: %s\n", app, e.what());
    return 2;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "%s: %s\n", app, e.what());
    return stop_signal() == SIGTERM ? 143 : 130;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", app, e.what());
    return 3;
  }
}

}  // namespace msm::app
