// Bindings of the cell box: the config schema, Python-supplied plants and sensors, runs.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "msm/cell/config.hpp"
#include "msm/log/hdf5_log.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

namespace {

/// A plant written in Python: subclass msmpy.Plant and implement num_tools, num_features,
/// reset, features() -> (Q, 3) and step(u (M, 3), duration) -> (Q, 3).
class PyPlant : public Plant {
 public:
  int num_tools() const override { PYBIND11_OVERRIDE_PURE(int, Plant, num_tools, ); }
  int num_features() const override { PYBIND11_OVERRIDE_PURE(int, Plant, num_features, ); }
  void reset() override { PYBIND11_OVERRIDE_PURE(void, Plant, reset, ); }
  Eigen::Matrix3Xd features() const override {
    py::gil_scoped_acquire gil;
    return points(call("features"), "Plant.features()");
  }
  Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) override {
    py::gil_scoped_acquire gil;
    return points(call("step", from_columns(u), duration), "Plant.step()");
  }

 private:
  template <typename... Args>
  py::object call(const char* name, Args&&... args) const {
    const py::function f = py::get_override(static_cast<const Plant*>(this), name);
    if (!f) throw std::runtime_error(std::string("msmpy.Plant subclass does not implement ") + name + "()");
    return f(std::forward<Args>(args)...);
  }
  Eigen::Matrix3Xd points(const py::object& r, const char* what) const {
    return to_columns<Eigen::Matrix3Xd>(r.cast<DoubleArray>(), num_features(), what);
  }
};

/// A sensor written in Python: subclass msmpy.Sensor and implement reset() and
/// measure(truth (Q, 3), time) -> (Q, 3) or None (lost).
class PySensor : public Sensor {
 public:
  void reset() override { PYBIND11_OVERRIDE_PURE(void, Sensor, reset, ); }
  std::optional<Eigen::Matrix3Xd> measure(const Eigen::Matrix3Xd& truth, double time) override {
    py::gil_scoped_acquire gil;
    const py::function f = py::get_override(static_cast<const Sensor*>(this), "measure");
    if (!f) throw std::runtime_error("msmpy.Sensor subclass does not implement measure()");
    const py::object r = f(from_columns(truth), time);
    if (r.is_none()) return std::nullopt;
    return to_columns<Eigen::Matrix3Xd>(r.cast<DoubleArray>(), truth.cols(), "Sensor.measure()");
  }
};

template <typename T>
auto points_property(Eigen::Matrix3Xd T::*member, const char* what) {
  return std::make_pair(
      [member](const T& c) { return from_columns(c.*member); },
      [member, what](T& c, const DoubleArray& a) { c.*member = to_columns<Eigen::Matrix3Xd>(a, -1, what); });
}

}  // namespace

void bind_cell(py::module_& m) {
  py::class_<ObjectConfig>(m, "ObjectConfig", "Geometry of the object: shape (block | disc | chain | hemisphere | file).")
      .def_readwrite("shape", &ObjectConfig::shape)
      .def_readwrite("size", &ObjectConfig::size)
      .def_readwrite("radius", &ObjectConfig::radius)
      .def_readwrite("length", &ObjectConfig::length)
      .def_readwrite("file", &ObjectConfig::file);
  py::class_<MsmConfig>(m, "MsmConfig", "One MSM of the object: node count, parameters, error factors.")
      .def_readwrite("nodes", &MsmConfig::nodes)
      .def_readwrite("params", &MsmConfig::params)
      .def_readwrite("stiffness_factor", &MsmConfig::stiffness_factor)
      .def_readwrite("damping_factor", &MsmConfig::damping_factor);
  py::class_<PAOptions>(m, "PAOptions", "Options of the proposed approach (3.70).")
      .def_readwrite("gain", &PAOptions::gain)
      .def_readwrite("feedforward", &PAOptions::feedforward)
      .def_readwrite("pinv_damping", &PAOptions::pinv_damping)
      .def_readwrite("prediction_periods", &PAOptions::prediction_periods,
                     "A and b predict over this many control periods (1: the thesis's (3.70))")
      .def_readwrite("jacobian", &PAOptions::jacobian);
  py::class_<SensorOptions>(m, "SensorOptions", "Simulated sensor: noise (none | uniform | gaussian), amplitude (m), "
                                                "dropout probability, latency (periods), seed.")
      .def_property(
          "noise",
          [](const SensorOptions& s) {
            return std::string(s.noise == NoiseType::kNone ? "none" : s.noise == NoiseType::kUniform ? "uniform" : "gaussian");
          },
          [](SensorOptions& s, const std::string& v) {
            MSM_CHECK_ARG(v == "none" || v == "uniform" || v == "gaussian",
                          "sensor.noise: expected none | uniform | gaussian, got '", v, "'");
            s.noise = v == "none" ? NoiseType::kNone : v == "uniform" ? NoiseType::kUniform : NoiseType::kGaussian;
          })
      .def_readwrite("amplitude", &SensorOptions::amplitude)
      .def_readwrite("dropout", &SensorOptions::dropout)
      .def_readwrite("latency", &SensorOptions::latency)
      .def_readwrite("seed", &SensorOptions::seed);
  py::class_<RunOptions>(m, "RunOptions", "Clock and stop criteria of a run (s, m, m/s).")
      .def_readwrite("duration", &RunOptions::duration)
      .def_readwrite("period", &RunOptions::period)
      .def_readwrite("converge_threshold", &RunOptions::converge_threshold)
      .def_readwrite("converge_hold", &RunOptions::converge_hold)
      .def_readwrite("diverge_error", &RunOptions::diverge_error)
      .def_readwrite("max_tool_speed", &RunOptions::max_tool_speed)
      .def_readwrite("log_nodes_every", &RunOptions::log_nodes_every)
      .def_readwrite("stability_check", &RunOptions::stability_check)
      .def_readwrite("progress_every", &RunOptions::progress_every);
  py::class_<TargetConfig>(m, "TargetConfig", "mode: offset | positions | teach; values (Q, 3) m; settle s.")
      .def_readwrite("mode", &TargetConfig::mode)
      .def_property("values", points_property(&TargetConfig::values, "target.values").first,
                    points_property(&TargetConfig::values, "target.values").second)
      .def_readwrite("settle", &TargetConfig::settle);

  const auto tools = points_property(&CellConfig::tools, "tools.points");
  const auto feats = points_property(&CellConfig::features, "features.points");
  py::class_<CellConfig>(m, "CellConfig", R"doc(A cell experiment: the one schema, shared with the YAML files.

Build one with ``CellConfig.thesis_default()``, ``parse_config(text)`` or
``load_config(path)``; change fields in code; ``to_yaml()`` gives the file. Point sets
(``tools``, ``features``, ``target.values``) are (K, 3) arrays in m (copies).)doc")
      .def(py::init<>())
      .def_static("thesis_default", &CellConfig::thesis_default)
      .def_readwrite("scenario", &CellConfig::scenario)
      .def_readwrite("seed", &CellConfig::seed)
      .def_readwrite("object", &CellConfig::object)
      .def_readwrite("plant", &CellConfig::plant)
      .def_readwrite("model", &CellConfig::model)
      .def_property("tools", tools.first, tools.second)
      .def_property("features", feats.first, feats.second)
      .def_readwrite("grasp_radius", &CellConfig::grasp_radius)
      .def_property(
          "fixed_box", [](const CellConfig& c) { return from_columns(Eigen::Matrix3Xd(c.fixed_box)); },
          [](CellConfig& c, const DoubleArray& a) {
            c.fixed_box = a.size() ? to_columns<Eigen::Matrix3Xd>(a, 2, "fixed.box") : Eigen::Matrix3Xd();
          },
          "(2, 3) min and max corners (m) of the box of nodes that never move; empty: none (a copy).")
      .def_readwrite("target", &CellConfig::target)
      .def_readwrite("controller", &CellConfig::controller)
      .def_readwrite("pa", &CellConfig::pa)
      .def_readwrite("sensor", &CellConfig::sensor)
      .def_readwrite("run", &CellConfig::run)
      .def("to_yaml", &to_yaml);
  m.def("parse_config", &parse_config, py::arg("yaml"), py::arg("source") = "<string>",
        "Parses and validates YAML; ValueError names the key path.");
  m.def("load_config", &load_config, py::arg("path"));

  py::class_<Plant, PyPlant, std::shared_ptr<Plant>>(m, "Plant", R"doc(Base class of a plant written in Python.

Implement num_tools(), num_features(), reset(), features() -> (Q, 3) m and
step(u, duration) -> (Q, 3) m, where u is (M, 3) in m/s held for ``duration`` s.)doc")
      .def(py::init<>())
      .def("num_tools", &Plant::num_tools)
      .def("num_features", &Plant::num_features)
      .def("reset", &Plant::reset)
      .def("features", [](const Plant& p) { return from_columns(p.features()); })
      .def(
          "step", [](Plant& p, const DoubleArray& u, double duration) {
            return from_columns(p.step(to_columns<Eigen::Matrix3Xd>(u, p.num_tools(), "u"), duration));
          },
          py::arg("u"), py::arg("duration"));
  py::class_<Sensor, PySensor, std::shared_ptr<Sensor>>(m, "Sensor", R"doc(Base class of a sensor written in Python.

Implement reset() and measure(truth, time) -> (Q, 3) m, or None for a lost measurement.)doc")
      .def(py::init<>())
      .def("reset", &Sensor::reset);

  m.def(
      "run_experiment",
      [](const CellConfig& c, const std::string& out_dir, bool quiet, std::shared_ptr<Plant> plant,
         std::shared_ptr<Sensor> sensor) {
        RunSummary s;
        {
          py::gil_scoped_release release;  // Python plants/sensors take the GIL back when called
          s = run_experiment(c, out_dir, quiet, std::move(plant), std::move(sensor));
        }
        return summary_json(s);
      },
      py::arg("config"), py::arg("out_dir"), py::arg("quiet") = false, py::arg("plant") = nullptr,
      py::arg("sensor") = nullptr,
      "Runs a config; writes out_dir/log.h5, summary.json, config.yaml; returns the summary as JSON text.");
}

}  // namespace msm::py_bind
