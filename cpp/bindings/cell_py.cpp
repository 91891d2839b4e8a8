// Bindings of the cell box: the config schema, Python-supplied plants and sensors, runs.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/cell/experiment.hpp"
#include "msm/cell/registries.hpp"
#include "msm/log/hdf5_log.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

using namespace pybind11::literals;

namespace {

/// A plant written in Python: subclass msmpy.Plant and implement num_tools, num_features,
/// reset, features() -> (Q, 3) and step(u (M, 3), duration) -> (Q, 3).
class PyPlant : public Plant, public py::trampoline_self_life_support {
 public:
  int num_tools() const override { return python_result<int, Plant>(this, "Plant", "num_tools", "int"); }
  int num_features() const override { return python_result<int, Plant>(this, "Plant", "num_features", "int"); }
  void reset() override {
    py::gil_scoped_acquire gil;
    call_override<Plant>(this, "Plant", "reset");
  }
  Eigen::Matrix3Xd features() const override {
    py::gil_scoped_acquire gil;
    return points_result(call_override<Plant>(this, "Plant", "features"), num_features(), "Plant", "features");
  }
  Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) override {
    py::gil_scoped_acquire gil;
    return points_result(call_override<Plant>(this, "Plant", "step", from_columns(u), duration), num_features(),
                         "Plant", "step");
  }
};

template <typename T>
auto points_property(Eigen::Matrix3Xd T::*member, const char* what) {
  return std::make_pair(
      [member](const T& c) { return from_columns(c.*member); },
      [member, what](T& c, const DoubleArray& a) { c.*member = to_columns<Eigen::Matrix3Xd>(a, -1, what); });
}

/// CellConfig's flat Python name for a field of one of its sections (`harmonics` is
/// features.harmonics): a read-write attribute, a struct by reference to the config.
template <typename Class, typename S, typename T>
void def_alias(Class& cls, const char* name, S CellConfig::*section, T S::*field, const char* doc) {
  cls.def_property(name,
                   py::cpp_function([section, field](CellConfig& c) -> T& { return c.*section.*field; },
                                    py::return_value_policy::reference_internal),
                   py::cpp_function([section, field](CellConfig& c, const T& v) { c.*section.*field = v; }), doc);
}

}  // namespace

/// Registers a factory written in Python for `type` in `registry`: `call(factory, config,
/// context)` gives its result, cast to the registry's stage (`fn` and `what` name the call in
/// the error). A Python factory gets the whole config (StageContext::config), as it always
/// has; a C++ one its section. The registry outlives the interpreter: the factory is kept for
/// the process and never released after Python has finalised.
template <typename Stage, typename Section, typename Call>
void add_python_factory(Registry<Stage, const Section&, const StageContext&>& registry, const std::string& type,
                        py::function factory, const char* fn, const char* what, Call call) {
  const auto* kept = new py::function(std::move(factory));
  registry.add(
      type,
      [kept, fn, what, call, type](const Section&, const StageContext& ctx) {
        MSM_CHECK_ARG(ctx.config != nullptr, fn, " '", type,
                      "': a factory written in Python gets the whole config, and this StageContext has none");
        py::gil_scoped_acquire gil;
        return cast_result<std::shared_ptr<Stage>>(call(*kept, *ctx.config, ctx), fn, "factory", what);
      },
      "registered from Python");
}

void bind_cell(py::module_& m) {
  py::class_<ObjectConfig>(m, "ObjectConfig",
                           "Geometry of the object: shape (block | disc | chain | hemisphere | file).")
      .def_readwrite("shape", &ObjectConfig::shape)
      .def_readwrite("size", &ObjectConfig::size)
      .def_readwrite("radius", &ObjectConfig::radius)
      .def_readwrite("length", &ObjectConfig::length)
      .def_readwrite("file", &ObjectConfig::file)
      .def_property(
          "mesh", [](const ObjectConfig& o) { return o.mesh ? std::optional<Mesh>(*o.mesh) : std::nullopt; },
          [](ObjectConfig& o, const std::optional<Mesh>& m) {
            o.mesh = m ? std::make_shared<const Mesh>(*m) : nullptr;
            if (m) o.shape = "mesh";
          },
          "A Mesh given in code (a copy); setting it sets shape = 'mesh'. Used for plant and model alike.");
  py::class_<MsmConfig>(m, "MsmConfig", "One MSM of the object: node count, parameters, error factors.")
      .def_readwrite("nodes", &MsmConfig::nodes)
      .def_readwrite("params", &MsmConfig::params)
      .def_readwrite("stiffness_factor", &MsmConfig::stiffness_factor)
      .def_readwrite("damping_factor", &MsmConfig::damping_factor)
      .def_readwrite("file", &MsmConfig::file, "model.file: the model's own mesh (TetGen stem), empty: the object's");
  py::class_<ClockConfig>(m, "ClockConfig",
                          "controller.dt (s) and controller.rho: the source of the cell's ControlClock.")
      .def(kwargs_init<ClockConfig>())
      .def_readwrite("dt", &ClockConfig::dt)
      .def_readwrite("rho", &ClockConfig::rho);
  def_keys(py::class_<RunOptions>(m, "RunOptions", "Stop criteria and logging of a run (s, m)."))
      .def(kwargs_init<RunOptions>());
  py::class_<ArmConfig>(m, "ArmConfig", R"doc(One arm of robots.type viper: model (viper850 | viper650), position (m)
and rotation (theta-u, rad) of its base in the control frame, or base_file (a 4 x 4 cMf); stick (m); tilt (deg, the
stick's lean toward the base); joints (6 rad, empty: solved).)doc")
      .def(py::init<>())
      .def_readwrite("model", &ArmConfig::model)
      .def_readwrite("position", &ArmConfig::position)
      .def_readwrite("rotation", &ArmConfig::rotation)
      .def_readwrite("base_file", &ArmConfig::base_file)
      .def_readwrite("stick", &ArmConfig::stick)
      .def_readwrite("tilt", &ArmConfig::tilt)
      .def_readwrite("joints", &ArmConfig::joints);
  py::class_<TargetConfig>(
      m, "TargetConfig",
      "mode: offset | positions | teach | file; values (Q, 3) m; settle s; min_displacement m; file.")
      .def_readwrite("mode", &TargetConfig::mode)
      .def_property("values", points_property(&TargetConfig::values, "target.values").first,
                    points_property(&TargetConfig::values, "target.values").second)
      .def_readwrite("settle", &TargetConfig::settle)
      .def_readwrite("min_displacement", &TargetConfig::min_displacement,
                     "target.min_displacement (mode teach): the motions scaled up until a feature moves this far, m")
      .def_readwrite("file", &TargetConfig::file);

  const auto tools = points_property(&ToolsConfig::points, "tools.points");
  const auto feats = points_property(&FeaturesConfig::points, "features.points");
  py::class_<CellConfig> cell_config(m, "CellConfig",
                                     R"doc(A cell experiment: the one schema, shared with the YAML files.

Build one with ``CellConfig.defaults()``, ``parse_config(text)`` or
``load_config(path)``; change fields in code, or any key by its YAML path
(``c["features.harmonics"] = 4``); ``to_yaml()`` gives the file. The C++ struct has one
section per YAML mapping (``c.features.harmonics``); Python keeps its flat names
(``c.harmonics``, ``c.tools``), each the alias of one key. Point sets (``tools``,
``features``, ``target.values``) are (K, 3) arrays in m (copies).)doc");
  cell_config.def(py::init<>())
      .def_static("defaults", &CellConfig::defaults)
      .def_static("thesis_default", &CellConfig::thesis_default)
      .def_readwrite("scenario", &CellConfig::scenario)
      .def_readwrite("seed", &CellConfig::seed)
      .def_readwrite("object", &CellConfig::object)
      .def_readwrite("plant", &CellConfig::plant)
      .def_readwrite("model", &CellConfig::model)
      .def_property(
          "tools", [tools](const CellConfig& c) { return tools.first(c.tools); },
          [tools](CellConfig& c, const DoubleArray& a) { tools.second(c.tools, a); }, "tools.points (a copy)")
      .def_property(
          "features", [feats](const CellConfig& c) { return feats.first(c.features); },
          [feats](CellConfig& c, const DoubleArray& a) { feats.second(c.features, a); }, "features.points (a copy)")
      .def_property(
          "fixed_box", [](const CellConfig& c) { return from_columns(Eigen::Matrix3Xd(c.fixed.box)); },
          [](CellConfig& c, const DoubleArray& a) {
            c.fixed.box = a.size() ? to_columns<Eigen::Matrix3Xd>(a, 2, "fixed.box") : Eigen::Matrix3Xd();
          },
          "fixed.box: (2, 3) min and max corners (m) of the box of nodes that never move; empty: none (a copy).")
      .def_property(
          "fixed_boxes",
          [](const CellConfig& c) {
            std::vector<py::array> out;
            for (const Eigen::Matrix3Xd& b : c.fixed.boxes) out.push_back(from_columns(b));
            return out;
          },
          [](CellConfig& c, const std::vector<DoubleArray>& boxes) {
            c.fixed.boxes.clear();
            for (const DoubleArray& b : boxes)
              c.fixed.boxes.push_back(to_columns<Eigen::Matrix3Xd>(b, 2, "fixed.boxes"));
          },
          "fixed.boxes: more boxes, each (2, 3) min and max corners, m (copies)")
      .def_property(
          "fixed_points", [](const CellConfig& c) { return from_columns(c.fixed.points); },
          [](CellConfig& c, const DoubleArray& a) {
            c.fixed.points = a.size() ? to_columns<Eigen::Matrix3Xd>(a, -1, "fixed.points") : Eigen::Matrix3Xd();
          },
          "fixed.points: (K, 3) points whose nearest node never moves, m (a copy)")
      .def_readwrite("target", &CellConfig::target)
      .def_property(
          "sensor",
          py::cpp_function([](CellConfig& c) -> SensorOptions& { return c.sensor; },
                           py::return_value_policy::reference_internal),
          py::cpp_function([](CellConfig& c, const SensorOptions& o) { static_cast<SensorOptions&>(c.sensor) = o; }),
          "sensor.noise, amplitude, dropout, latency and seed (SensorOptions)")
      .def_readwrite("safety", &CellConfig::safety)
      .def_readwrite("run", &CellConfig::run);
  def_alias(cell_config, "grasp_radius", &CellConfig::tools, &ToolsConfig::grasp_radius, "tools.grasp_radius, m");
  def_alias(cell_config, "controller", &CellConfig::controller, &ControllerConfig::type, "controller.type");
  def_alias(cell_config, "clock", &CellConfig::controller, &ControllerConfig::clock,
            "controller.dt and controller.rho");
  def_alias(cell_config, "pa", &CellConfig::controller, &ControllerConfig::pa, "controller.* of the PA");
  def_alias(cell_config, "estimator", &CellConfig::controller, &ControllerConfig::estimator,
            "controller.* of the estimators");
  def_alias(cell_config, "pid", &CellConfig::controller, &ControllerConfig::pid, "controller.kp, ki, kd");
  def_alias(cell_config, "feature", &CellConfig::features, &FeaturesConfig::type, "features.type");
  def_alias(cell_config, "feature_select", &CellConfig::features, &FeaturesConfig::select,
            "features.select: points | surface");
  def_alias(cell_config, "feature_count", &CellConfig::features, &FeaturesConfig::count,
            "features.count (select surface; 0: all)");
  def_alias(cell_config, "harmonics", &CellConfig::features, &FeaturesConfig::harmonics, "features.harmonics");
  def_alias(cell_config, "harmonics_phi", &CellConfig::features, &FeaturesConfig::harmonics_phi,
            "features.harmonics_phi");
  def_alias(cell_config, "polar_margin", &CellConfig::features, &FeaturesConfig::polar_margin,
            "features.polar_margin, deg");
  def_alias(cell_config, "sensor_type", &CellConfig::sensor, &SensorConfig::type, "sensor.type");
  def_alias(cell_config, "perception", &CellConfig::perception, &PerceptionConfig::type, "perception.type");
  def_alias(cell_config, "correction", &CellConfig::perception, &PerceptionConfig::correction,
            "perception.gain, max_force, projection and max_shift");
  def_alias(cell_config, "robot", &CellConfig::robots, &RobotsConfig::type, "robots.type");
  def_alias(cell_config, "arms", &CellConfig::robots, &RobotsConfig::arms,
            "robots.arms (a list of ArmConfig; assign the whole list)");
  def_alias(cell_config, "max_joint_speed", &CellConfig::robots, &RobotsConfig::max_joint_speed,
            "robots.max_joint_speed, rad/s");
  cell_config.def("to_yaml", &to_yaml)
      .def(
          "__getitem__",
          [](const CellConfig& c, const std::string& path) {
            return py::module_::import("yaml").attr("safe_load")(config_get(c, path));
          },
          py::arg("key"), "The value at a dotted key (e.g. 'controller.gain'), as YAML would give it.")
      .def(
          "__setitem__",
          [](CellConfig& c, const std::string& path, const py::object& value) {
            const std::string text =
                py::str(py::module_::import("yaml").attr("safe_dump")(value, "default_flow_style"_a = true));
            config_set(c, path, text);
          },
          py::arg("key"), py::arg("value"),
          "Sets a dotted key from a Python value, validated as in a file (ValueError names the key).")
      .def_static(
          "keys",
          [] {
            std::vector<std::string> k;
            for (const ConfigKey& ck : config_keys()) k.push_back(ck.path);
            return k;
          },
          "Every dotted key of the schema (docs/config.md).");
  m.def(
      "exit_code",
      [](bool converged, const std::string& end_reason) {
        RunSummary s;
        set_end(s, parse_end_reason(end_reason));
        s.converged = converged;
        return exit_code(s);
      },
      py::arg("converged"), py::arg("end_reason"),
      "The exit status of a run: 0 converged, 1 not converged, 3 a fault, 130 / 143 interrupted (2: bad input).");
  m.def("config_reference", &config_reference, "The reference of every config key as Markdown (docs/config.md).");
  m.def("parse_config", &parse_config, py::arg("yaml"), py::arg("source") = "<string>",
        "Parses and validates YAML; ValueError names the key path.");
  m.def("load_config", &load_config, py::arg("path"));

  py::class_<Plant, PyPlant, py::smart_holder>(m, "Plant", R"doc(Base class of a plant written in Python.

Implement num_tools(), num_features(), reset(), features() -> (Q, 3) m and
step(u, duration) -> (Q, 3) m, where u is (M, 3) in m/s held for ``duration`` s.)doc")
      .def(py::init<>())
      .def("num_tools", &Plant::num_tools)
      .def("num_features", &Plant::num_features)
      .def("reset", &Plant::reset)
      .def("features", [](const Plant& p) { return from_columns(p.features()); })
      .def(
          "step",
          [](Plant& p, const DoubleArray& u, double duration) {
            return from_columns(p.step(to_columns<Eigen::Matrix3Xd>(u, p.num_tools(), "u"), duration));
          },
          py::arg("u"), py::arg("duration"));
  py::class_<SimWorld, std::shared_ptr<SimWorld>>(m, "SimWorld", R"doc(The simulated world around a plant: its kinematic
tools and markers. SimWorld(plant, clock, tool_points (M, 3)); advance() makes one period
under the commanded tool velocities.)doc")
      .def(py::init<std::shared_ptr<Plant>, const ControlClock&, Eigen::Matrix3Xd>(), py::arg("plant"),
           py::arg("clock"), py::arg("tool_points"))
      .def_property_readonly(
          "markers", [](const SimWorld& w) { return from_columns(w.markers()); }, "true marker positions (Q, 3)")
      .def_property_readonly("tool_points", [](const SimWorld& w) { return from_columns(w.tool_points()); })
      .def_property_readonly("time", &SimWorld::time)
      .def(
          "command", [](SimWorld& w, const DoubleArray& u) { w.command(tool_velocities(u, w.num_tools())); },
          py::arg("u"))
      .def("advance",
           [](SimWorld& w) {
             py::gil_scoped_release release;
             w.advance();
           })
      .def("reset", &SimWorld::reset);
  py::class_<KinematicTools, Robot, py::smart_holder>(m, "KinematicTools", "The simulated world's tools as a Robot.")
      .def(py::init([](std::shared_ptr<SimWorld> w) { return std::make_shared<KinematicTools>(std::move(w)); }),
           py::arg("world"));
  py::class_<MarkerCamera, Sensor, py::smart_holder>(m, "MarkerCamera", "Simulated marker tracker of a SimWorld.")
      .def(py::init([](std::shared_ptr<SimWorld> w, SensorOptions o) {
             return std::make_shared<MarkerCamera>(std::move(w), o);
           }),
           py::arg("world"), py::arg_v("options", SensorOptions(), "SensorOptions()"));

  py::class_<Stages>(m, "Stages",
                     "The stages of one loop (sensor, perception, twin, feature, controller, safety, robot).")
      .def(kwargs_init<Stages>())
      .def_readwrite("sensor", &Stages::sensor)
      .def_readwrite("perception", &Stages::perception)
      .def_readwrite("twin", &Stages::twin)
      .def_readwrite("feature", &Stages::feature)
      .def_readwrite("controller", &Stages::controller)
      .def_readwrite("safety", &Stages::safety)
      .def_readwrite("robot", &Stages::robot)
      .def_readwrite("identifier", &Stages::identifier);
  py::class_<Cell>(m, "Cell", "A simulated cell built from a config: clock, world, stages, target (Q, 3).")
      .def_readonly("clock", &Cell::clock)
      .def_readonly("world", &Cell::world)
      .def_readwrite("stages", &Cell::stages)
      .def_property_readonly("target", [](const Cell& c) { return from_columns(c.target); })
      .def_readonly("model_features", &Cell::model_features)
      .def_readonly("model_tools", &Cell::model_tools);
  m.def(
      "build_cell", [](const CellConfig& c, std::shared_ptr<Plant> plant) { return build_cell(c, std::move(plant)); },
      py::arg("config"), py::arg("plant") = nullptr,
      "Builds the simulated cell of a config (stages through the registries).");
  m.def("make_clock", &make_clock, py::arg("config"), py::arg("model_mesh"), py::arg("plant_mesh"));
  m.def(
      "registered_types",
      [](const std::string& stage) {
        if (stage == "controller") return controller_registry().types();
        if (stage == "features") return feature_registry().types();
        if (stage == "sensor") return sensor_registry().types();
        if (stage == "perception") return perception_registry().types();
        MSM_CHECK_ARG(stage == "robots",
                      "registered_types: expected controller | features | sensor | perception | robots, got '", stage,
                      "'");
        return robot_registry().types();
      },
      py::arg("stage"), "The types a config section can name (controller.type, features.type, ...).");
  m.def(
      "register_controller",
      [](const std::string& type, py::function factory) {
        add_python_factory(controller_registry(), type, std::move(factory), "register_controller", "a Controller",
                           [](const py::function& f, const CellConfig& c, const StageContext& ctx) {
                             return f(c, ctx.twin,
                                      ctx.feature ? std::const_pointer_cast<Feature>(ctx.feature) : nullptr);
                           });
      },
      py::arg("type"), py::arg("factory"),
      "Registers controller.type `type`: factory(config, twin, feature) -> Controller (a Python subclass or a "
      "built-in).");
  m.def(
      "register_feature",
      [](const std::string& type, py::function factory) {
        add_python_factory(feature_registry(), type, std::move(factory), "register_feature", "a Feature",
                           [](const py::function& f, const CellConfig& c, const StageContext& ctx) {
                             return f(c, ctx.model_features);
                           });
      },
      py::arg("type"), py::arg("factory"),
      "Registers features.type `type`: factory(config, nodes) -> Feature (a Python subclass), `nodes` the twin's "
      "nodes of the feature points (Feature.nodes() must return them).");
  m.def(
      "register_perception",
      [](const std::string& type, py::function factory) {
        add_python_factory(perception_registry(), type, std::move(factory), "register_perception", "a Perception",
                           [](const py::function& f, const CellConfig& c, const StageContext& ctx) {
                             return f(c, ctx.twin, ctx.model_features);
                           });
      },
      py::arg("type"), py::arg("factory"),
      "Registers perception.type `type`: factory(config, twin, nodes) -> Perception (a Python subclass), `nodes` "
      "the twin's nodes of the feature points.");
  m.def(
      "register_robot",
      [](const std::string& type, py::function factory) {
        add_python_factory(robot_registry(), type, std::move(factory), "register_robot", "a Robot",
                           [](const py::function& f, const CellConfig& c, const StageContext& ctx) {
                             // What a robot of the simulated cell moves: its kinematic tools (as the
                             // arms do); none on a real cell (run.real_cell).
                             const std::shared_ptr<Robot> tools =
                                 ctx.world ? robot_registry().make("kinematic", c.robots, ctx) : nullptr;
                             return f(c, tools);
                           });
      },
      py::arg("type"), py::arg("factory"),
      "Registers robots.type `type`: factory(config, tools) -> Robot (a Python subclass), `tools` the simulated "
      "cell's kinematic tools it may drive (what moves the object in simulation; None on a real cell).");
  m.def(
      "run_loop",
      [](Stages& stages, const DoubleArray& target, const ControlClock& clock, const RunOptions& options,
         std::shared_ptr<SimWorld> world, const std::string& scenario) {
        const Eigen::Matrix3Xd t = to_columns<Eigen::Matrix3Xd>(target, -1, "target (Q, 3)");
        RunSummary s;
        {
          py::gil_scoped_release release;  // Python stages take the GIL back when called
          s = run_loop(stages, t, clock, options, world.get(), nullptr, scenario);
        }
        return summary_json(s);
      },
      py::arg("stages"), py::arg("target"), py::arg("clock"), py::arg_v("options", RunOptions(), "RunOptions()"),
      py::arg("world") = nullptr, py::arg("scenario") = "",
      "Runs the C++ loop on these stages (any may be a Python subclass); returns the summary as JSON text.");

  m.def(
      "run_experiment",
      [](const CellConfig& c, const std::string& out_dir, bool quiet, std::shared_ptr<Plant> plant,
         std::shared_ptr<Sensor> sensor, bool overwrite) {
        RunSummary s;
        {
          py::gil_scoped_release release;  // Python plants/sensors take the GIL back when called
          s = run_experiment(c, out_dir, quiet, std::move(plant), std::move(sensor), overwrite);
        }
        return summary_json(s);
      },
      py::arg("config"), py::arg("out_dir"), py::arg("quiet") = false, py::arg("plant") = nullptr,
      py::arg("sensor") = nullptr, py::arg("overwrite") = false,
      "Runs a config; writes out_dir/log.h5, summary.json, config.yaml; returns the summary as JSON text.");
}

}  // namespace msm::py_bind
