// Bindings of the loop's stages (sensor, perception, model twin, features, controller,
// safety, robots), each subclassable from Python (trampolines), so a user can write the loop
// around their own camera and robot, or put a Python stage into the C++ loop.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <chrono>
#include <limits>

#include "msm/controller/baselines.hpp"
#include "msm/controller/controller.hpp"
#include "msm/controller/mpc.hpp"
#include "msm/core/check.hpp"
#include "msm/core/clock.hpp"
#include "msm/features/feature.hpp"
#include "msm/features/shape.hpp"
#include "msm/model/identification.hpp"
#include "msm/model/twin.hpp"
#include "msm/perception/perception.hpp"
#include "msm/robots/robot.hpp"
#include "msm/safety/safety_filter.hpp"
#include "msm/sensor/marker_noise.hpp"
#include "msm/sensor/sensor.hpp"
#include "numpy_eigen.hpp"

namespace msm::py_bind {

namespace {

/// acquire(t) -> None (lost), an (Q, 3) array (valid, stamped t) or a Measurement.
class PySensor : public Sensor, public py::trampoline_self_life_support {
 public:
  std::string name() const override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(std::string, Sensor, name, );
  }
  void reset() override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(void, Sensor, reset, );
  }
  Measurement acquire(double t) override {
    py::gil_scoped_acquire gil;
    const py::object r = call_override<Sensor>(this, "Sensor", "acquire", t);
    if (r.is_none()) return Measurement{t, false, {}, {}};
    if (py::isinstance<Measurement>(r)) return r.cast<Measurement>();
    return Measurement{t, true, points_result(r, -1, "Sensor", "acquire"), {}};
  }
};

/// update(measurement, twin) -> Percept, an (Q, 3) array of points, or None (no data).
class PyPerception : public Perception, public py::trampoline_self_life_support {
 public:
  std::string name() const override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(std::string, Perception, name, );
  }
  void reset() override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(void, Perception, reset, );
  }
  PerceptionStatus update(const Measurement& m, ModelTwin& twin) override {
    py::gil_scoped_acquire gil;
    const py::object r =
        call_override<Perception>(this, "Perception", "update", m, py::cast(&twin, py::return_value_policy::reference));
    percept_ = Percept{};
    percept_.stamp = m.stamp;
    if (r.is_none()) return PerceptionStatus::kNoData;
    if (py::isinstance<Percept>(r))
      percept_ = r.cast<Percept>();
    else
      percept_ = Percept{m.stamp, true, points_result(r, -1, "Perception", "update")};
    if (!percept_.valid) return PerceptionStatus::kNoData;
    if (!percept_.points.allFinite()) {
      percept_.valid = false;
      return PerceptionStatus::kNonFinite;
    }
    return PerceptionStatus::kOk;
  }
  const Percept& percept() const override { return percept_; }

 private:
  Percept percept_;
};

class PyFeature : public Feature, public py::trampoline_self_life_support {
 public:
  std::string name() const override {
    py::gil_scoped_acquire gil;
    return cast_result<std::string>(call_override<Feature>(this, "Feature", "name"), "Feature", "name", "str");
  }
  int dimension() const override {
    py::gil_scoped_acquire gil;
    return cast_result<int>(call_override<Feature>(this, "Feature", "dimension"), "Feature", "dimension", "int");
  }
  int coords() const override {
    py::gil_scoped_acquire gil;
    return cast_result<int>(call_override<Feature>(this, "Feature", "coords"), "Feature", "coords", "int");
  }
  const std::vector<int>& nodes() const override {
    py::gil_scoped_acquire gil;
    nodes_ = cast_result<std::vector<int>>(call_override<Feature>(this, "Feature", "nodes"), "Feature", "nodes",
                                           "a list of node indices");
    return nodes_;
  }
  Eigen::VectorXd value(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    py::gil_scoped_acquire gil;
    return vector_result(call_override<Feature>(this, "Feature", "value", from_columns(Eigen::Matrix3Xd(x))), "value");
  }
  FeatureJacobian jacobian(const Eigen::Ref<const Eigen::Matrix3Xd>& x) const override {
    py::gil_scoped_acquire gil;
    const py::object r = call_override<Feature>(this, "Feature", "jacobian", from_columns(Eigen::Matrix3Xd(x)));
    const Eigen::MatrixXd J = cast_result<Eigen::MatrixXd>(r, "Feature", "jacobian", "a 2-D array (dim s, coords*K)");
    const int d = dimension();
    if (J.rows() != d || J.cols() != coords() * x.cols())
      throw std::runtime_error("msmpy.Feature.jacobian() must return shape (" + std::to_string(d) + ", " +
                               std::to_string(coords() * x.cols()) + "), got (" + std::to_string(J.rows()) + ", " +
                               std::to_string(J.cols()) + ")");
    return J.sparseView();
  }
  Eigen::VectorXd measure(const Percept& p) const override {
    py::gil_scoped_acquire gil;
    return vector_result(call_override<Feature>(this, "Feature", "measure", p), "measure");
  }

 private:
  Eigen::VectorXd vector_result(const py::object& r, const char* method) const {
    const Eigen::VectorXd v = cast_result<Eigen::VectorXd>(r, "Feature", method, "a 1-D array of floats");
    if (v.size() != dimension())
      throw std::runtime_error(std::string("msmpy.Feature.") + method + "() must return " +
                               std::to_string(dimension()) + " values (dimension()), got " + std::to_string(v.size()));
    return v;
  }
  mutable std::vector<int> nodes_;
};

class PyController : public Controller, public py::trampoline_self_life_support {
 public:
  std::string name() const override {
    py::gil_scoped_acquire gil;
    return cast_result<std::string>(call_override<Controller>(this, "Controller", "name"), "Controller", "name", "str");
  }
  int num_tools() const override {
    py::gil_scoped_acquire gil;
    return cast_result<int>(call_override<Controller>(this, "Controller", "num_tools"), "Controller", "num_tools",
                            "int");
  }
  int dimension() const override {
    py::gil_scoped_acquire gil;
    return cast_result<int>(call_override<Controller>(this, "Controller", "dimension"), "Controller", "dimension",
                            "int");
  }
  Eigen::Matrix3Xd update(const Eigen::Ref<const Eigen::VectorXd>& s, const Eigen::Ref<const Eigen::VectorXd>& s_star,
                          const ModelTwin& twin, double t) override {
    py::gil_scoped_acquire gil;
    const py::object r =
        call_override<Controller>(this, "Controller", "update", Eigen::VectorXd(s), Eigen::VectorXd(s_star),
                                  py::cast(&twin, py::return_value_policy::reference), t);
    return points_result(r, num_tools(), "Controller", "update");
  }
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override {
    py::gil_scoped_acquire gil;
    if (py::get_override(static_cast<const Controller*>(this), "applied"))
      call_override<Controller>(this, "Controller", "applied", from_columns(Eigen::Matrix3Xd(u)));
  }
};

class PyRobot : public Robot, public py::trampoline_self_life_support {
 public:
  std::string name() const override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(std::string, Robot, name, );
  }
  int num_tools() const override {
    py::gil_scoped_acquire gil;
    return cast_result<int>(call_override<Robot>(this, "Robot", "num_tools"), "Robot", "num_tools", "int");
  }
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
  void reset() override {
    py::gil_scoped_acquire gil;
    PYBIND11_OVERRIDE(void, Robot, reset, );
  }
};

py::array points_or_empty(const Eigen::Matrix3Xd& m) { return from_columns(m); }

}  // namespace

void bind_stages(py::module_& m) {
  py::class_<ControlClock>(m, "ControlClock", R"doc(The one clock of a loop: controller dt (s), rho model steps per
period (period = rho dt), the model's and the plant's sub-steps per dt. Immutable.)doc")
      .def(py::init<double, int, int, int>(), py::arg("dt") = 1.5e-3, py::arg("rho") = 20,
           py::arg("model_substeps") = 1, py::arg("plant_substeps") = 1)
      .def_property_readonly("dt", &ControlClock::dt)
      .def_property_readonly("rho", &ControlClock::rho)
      .def_property_readonly("period", &ControlClock::period, "control period, s")
      .def_property_readonly("model_substeps", &ControlClock::model_substeps)
      .def_property_readonly("model_dt", &ControlClock::model_dt)
      .def_property_readonly("model_steps", &ControlClock::model_steps, "twin steps per period")
      .def_property_readonly("plant_substeps", &ControlClock::plant_substeps)
      .def_property_readonly("plant_dt", &ControlClock::plant_dt)
      .def("time", &ControlClock::time, py::arg("h"), "start time of period h, s")
      .def("__repr__", [](const ControlClock& c) {
        return "ControlClock(dt=" + std::to_string(c.dt()) + ", rho=" + std::to_string(c.rho()) +
               ", model_substeps=" + std::to_string(c.model_substeps()) +
               ", plant_substeps=" + std::to_string(c.plant_substeps()) + ")";
      });

  py::class_<ModelTwin, std::shared_ptr<ModelTwin>>(m, "ModelTwin",
                                                    R"doc(The model running beside the object (Model + Data +
applied commands + constraint forces f_c). ModelTwin(model, clock): the model's dt must be
clock.model_dt. advance(u) makes one control period with tools at u (M, 3) m/s.)doc")
      .def(py::init<std::shared_ptr<const Model>, const ControlClock&>(), py::arg("model"),
           py::arg_v("clock", ControlClock(), "ControlClock()"))
      .def_property_readonly("model", &ModelTwin::model_ptr)
      .def_property_readonly(
          "data", [](const ModelTwin& t) -> const Data& { return t.data(); },
          py::return_value_policy::reference_internal, "the twin's state (a view kept alive by the twin)")
      .def_property_readonly("clock", &ModelTwin::clock)
      .def_property_readonly("num_tools", &ModelTwin::num_tools)
      .def_property_readonly("last_command", [](const ModelTwin& t) { return from_columns(t.last_command()); })
      .def(
          "positions",
          [](const ModelTwin& t, const std::vector<int>& nodes) { return from_columns(t.positions(nodes)); },
          py::arg("nodes"), "(K, 3) positions of `nodes`, m (a copy)")
      .def(
          "set_constraint_forces",
          [](ModelTwin& t, const DoubleArray& f) {
            t.set_constraint_forces(
                to_columns<Eigen::Matrix3Xd>(f, t.model().num_nodes(), "constraint forces f_c (N, 3)"));
          },
          py::arg("f"), "constraint forces f_c (4.6) in N, (N, 3), held until replaced")
      .def_property_readonly("constraint_forces",
                             [](const ModelTwin& t) { return from_columns(t.constraint_forces()); })
      .def(
          "advance",
          [](ModelTwin& t, const DoubleArray& u) {
            const Eigen::Matrix3Xd uu = tool_velocities(u, t.num_tools());
            py::gil_scoped_release release;
            t.advance(uu);
          },
          py::arg("u"), "one control period with the tools at u (M, 3), m/s; DivergenceError on blow-up")
      .def("settle", &ModelTwin::settle, py::arg("seconds"),
           "settles the twin `seconds` with the tools still (its gravity, table) and makes that its rest")
      .def("reset", &ModelTwin::reset, "back to the rest state (the mesh's, or the settled one)")
      .def("set_model", &ModelTwin::set_model, py::arg("model"),
           "replaces the model by one of other parameters on the same mesh, tools, fixed nodes and dt (state kept)");

  py::class_<OnlineIdentifyOptions>(m, "OnlineIdentifyOptions",
                                    "Options of the online identification (identify.online_*).")
      .def(kwargs_init<OnlineIdentifyOptions>())
      .def_property(
          "fit_stiffness", [](const OnlineIdentifyOptions& o) { return o.fit.fit_stiffness; },
          [](OnlineIdentifyOptions& o, bool v) { o.fit.fit_stiffness = v; })
      .def_property(
          "fit_damping", [](const OnlineIdentifyOptions& o) { return o.fit.fit_damping; },
          [](OnlineIdentifyOptions& o, bool v) { o.fit.fit_damping = v; })
      .def_property(
          "fit_spring_damping", [](const OnlineIdentifyOptions& o) { return o.fit.fit_spring_damping; },
          [](OnlineIdentifyOptions& o, bool v) { o.fit.fit_spring_damping = v; })
      .def_readwrite("every", &OnlineIdentifyOptions::every)
      .def_readwrite("forgetting", &OnlineIdentifyOptions::forgetting)
      .def_readwrite("noise", &OnlineIdentifyOptions::noise)
      .def_readwrite("prior", &OnlineIdentifyOptions::prior)
      .def_readwrite("max_step", &OnlineIdentifyOptions::max_step)
      .def_readwrite("fd_step", &OnlineIdentifyOptions::fd_step);

  py::class_<OnlineIdentifier, std::shared_ptr<OnlineIdentifier>>(m, "OnlineIdentifier", R"doc(Refines a twin's model
during servoing from each period's measured motion of `nodes` (identify.online). Per period:
begin_period(twin.data, u, measured) before the twin advances, end_period(measured_next) at the
next measurement, which returns the new model (or None) for twin.set_model.)doc")
      .def(py::init<std::shared_ptr<const Model>, std::vector<int>, int, OnlineIdentifyOptions>(), py::arg("model"),
           py::arg("nodes"), py::arg("steps_per_period"),
           py::arg_v("options", OnlineIdentifyOptions(), "OnlineIdentifyOptions()"))
      .def(
          "begin_period",
          [](OnlineIdentifier& id, const Data& state, const DoubleArray& u, const DoubleArray& measured) {
            id.begin_period(state, tool_velocities(u, id.model().num_manipulated()),
                            to_columns<Eigen::Matrix3Xd>(measured, id.num_points(), "measured (Q, 3)"));
          },
          py::arg("state"), py::arg("u"), py::arg("measured"))
      .def(
          "end_period",
          [](OnlineIdentifier& id, const DoubleArray& measured) {
            return id.end_period(to_columns<Eigen::Matrix3Xd>(measured, id.num_points(), "measured (Q, 3)"));
          },
          py::arg("measured"), "the new model when this period's update changed it, else None")
      .def("discard", &OnlineIdentifier::discard)
      .def_property_readonly("model", &OnlineIdentifier::model_ptr)
      .def_property_readonly("log_factors",
                             [](const OnlineIdentifier& id) { return Eigen::VectorXd(id.log_factors()); })
      .def_property_readonly("updates", &OnlineIdentifier::updates)
      .def_property_readonly("observations", &OnlineIdentifier::observations)
      .def_property_readonly("window_error", &OnlineIdentifier::window_error,
                             "RMS one-period prediction error per point over the last `every` periods, m")
      .def_property_readonly("window_error_start", &OnlineIdentifier::window_error_start,
                             "the same of the start model on the same periods, m");

  py::class_<PinholeCamera>(m, "PinholeCamera", R"doc(A pinhole camera without distortion: width, height (pixels),
px, py, u0, v0 (vpCameraParameters), pose (4 x 4 wMc, the camera frame in the control frame).)doc")
      .def(kwargs_init<PinholeCamera>())
      .def_readwrite("width", &PinholeCamera::width)
      .def_readwrite("height", &PinholeCamera::height)
      .def_readwrite("px", &PinholeCamera::px)
      .def_readwrite("py", &PinholeCamera::py)
      .def_readwrite("u0", &PinholeCamera::u0)
      .def_readwrite("v0", &PinholeCamera::v0)
      .def_property(
          "pose", [](const PinholeCamera& c) { return Eigen::Matrix4d(c.pose.matrix()); },
          [](PinholeCamera& c, const Eigen::Matrix4d& M) { c.pose.matrix() = M; })
      .def(
          "project",
          [](const PinholeCamera& c, const Eigen::Vector3d& p) {
            return Eigen::Vector2d(c.project(c.pose.inverse() * p));
          },
          py::arg("point"), "the pixel (u, v) where a control-frame point is seen");
  m.def("camera_looking_at", &camera_looking_at, py::arg("eye"), py::arg("at"),
        py::arg("up") = Eigen::Vector3d::UnitZ());
  py::class_<DepthFrame>(m, "DepthFrame", R"doc(One camera's frame: camera (PinholeCamera), depth ((H, W) float32, m
along the optical axis, 0 invalid) and colour ((H, W, 3) uint8 RGB registered with the depth, or None).)doc")
      .def(py::init([](const PinholeCamera& camera,
                       const py::array_t<float, py::array::c_style | py::array::forcecast>& depth,
                       const py::object& colour) {
             check_camera(camera, "DepthFrame.camera");
             MSM_CHECK_ARG(depth.ndim() == 2 && depth.shape(0) == camera.height && depth.shape(1) == camera.width,
                           "DepthFrame: depth must be (", camera.height, ", ", camera.width, ") for its camera");
             DepthFrame f{camera, Eigen::Map<const DepthImage>(depth.data(), camera.height, camera.width), {}};
             if (!colour.is_none()) {
               const auto rgb = colour.cast<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>();
               MSM_CHECK_ARG(rgb.ndim() == 3 && rgb.shape(0) == camera.height && rgb.shape(1) == camera.width &&
                                 rgb.shape(2) == 3,
                             "DepthFrame: colour must be (", camera.height, ", ", camera.width, ", 3) uint8 RGB");
               f.colour.width = camera.width, f.colour.height = camera.height;
               f.colour.rgb.assign(rgb.data(), rgb.data() + rgb.size());
             }
             return f;
           }),
           py::arg("camera"), py::arg("depth"), py::arg("colour") = py::none())
      .def_readwrite("camera", &DepthFrame::camera)
      .def_property_readonly("depth", [](const DepthFrame& f) { return Eigen::MatrixXf(f.depth); })
      .def_property_readonly("colour", [](const DepthFrame& f) -> py::object {
        if (f.colour.empty()) return py::none();
        py::array_t<std::uint8_t> a({f.colour.height, f.colour.width, 3});
        std::copy(f.colour.rgb.begin(), f.colour.rgb.end(), a.mutable_data());
        return std::move(a);
      });
  py::class_<Measurement>(m, "Measurement",
                          "One acquisition: stamp (s), valid, markers (K, 3) m, frames (DepthFrame list).")
      .def(py::init([](double stamp, bool valid, const DoubleArray& markers, std::vector<DepthFrame> frames) {
             return Measurement{
                 stamp, valid,
                 markers.size() ? to_columns<Eigen::Matrix3Xd>(markers, -1, "markers") : Eigen::Matrix3Xd(),
                 std::move(frames)};
           }),
           py::arg("stamp"), py::arg("valid") = true, py::arg("markers") = DoubleArray(),
           py::arg("frames") = std::vector<DepthFrame>())
      .def_readwrite("stamp", &Measurement::stamp)
      .def_readwrite("valid", &Measurement::valid)
      .def_readwrite("frames", &Measurement::frames)
      .def_property(
          "markers", [](const Measurement& x) { return from_columns(x.markers); },
          [](Measurement& x, const DoubleArray& a) { x.markers = to_columns<Eigen::Matrix3Xd>(a, -1, "markers"); });
  py::class_<Sensor, PySensor, py::smart_holder>(m, "Sensor", R"doc(Base class of a sensor (subclass it in Python).

Implement acquire(t) -> None (nothing arrived), an (Q, 3) array of marker positions in m
(valid, stamped t), or a Measurement; optionally reset() and name().)doc")
      .def(py::init<>())
      .def("name", &Sensor::name)
      .def("reset", &Sensor::reset)
      .def("acquire", &Sensor::acquire, py::arg("t"));
  py::class_<SensorOptions>(m, "SensorOptions",
                            "Simulated marker tracker: noise (none | uniform | gaussian), amplitude (m), "
                            "dropout probability, latency (periods), seed.")
      .def(kwargs_init<SensorOptions>())
      .def_property(
          "noise", [](const SensorOptions& s) { return std::string(noise_name(s.noise)); },
          [](SensorOptions& s, const std::string& v) { s.noise = noise_type(v); })
      .def_readwrite("amplitude", &SensorOptions::amplitude)
      .def_readwrite("dropout", &SensorOptions::dropout)
      .def_readwrite("latency", &SensorOptions::latency)
      .def_readwrite("seed", &SensorOptions::seed);
  py::class_<MarkerNoise>(m, "MarkerNoise",
                          "Noise, dropouts and latency of a marker tracker, seeded: apply(truth (K, 3), t).")
      .def(py::init<SensorOptions>(), py::arg("options"))
      .def(
          "apply",
          [](MarkerNoise& n, const DoubleArray& truth, double t) {
            return n.apply(to_columns<Eigen::Matrix3Xd>(truth, -1, "truth"), t);
          },
          py::arg("truth"), py::arg("t"))
      .def("reset", &MarkerNoise::reset);

  py::class_<Percept>(m, "Percept", "What the features read: stamp (s), valid, points (Q, 3) m.")
      .def(py::init([](const DoubleArray& points, double stamp, bool valid) {
             return Percept{stamp, valid, to_columns<Eigen::Matrix3Xd>(points, -1, "points")};
           }),
           py::arg("points"), py::arg("stamp") = 0.0, py::arg("valid") = true)
      .def_readwrite("stamp", &Percept::stamp)
      .def_readwrite("valid", &Percept::valid)
      .def_property(
          "points", [](const Percept& p) { return from_columns(p.points); },
          [](Percept& p, const DoubleArray& a) { p.points = to_columns<Eigen::Matrix3Xd>(a, -1, "points"); })
      .def_readwrite("twin_error", &Percept::twin_error,
                     "largest observed point to twin node distance, m (NaN: unknown)");
  py::class_<Perception, PyPerception, py::smart_holder>(m, "Perception", R"doc(Base class of perception.

update(measurement, twin) turns a Measurement into the percept (returns a Percept, an
(Q, 3) array of feature points, or None for no data) and may correct the twin
(twin.set_constraint_forces). percept() is the last result.)doc")
      .def(py::init<>())
      .def("name", &Perception::name)
      .def(
          "update",
          [](Perception& p, const Measurement& meas, ModelTwin& twin) {
            return std::string(status_name(p.update(meas, twin)));
          },
          py::arg("measurement"), py::arg("twin"), "returns the status: ok | no data | non-finite measurement")
      .def("percept", &Perception::percept);
  py::class_<MarkerCorrection>(m, "MarkerCorrection", R"doc(The twin corrections of the marker perception:
gain K (N/m; 0: none) and max_force (N per node; 0: no limit) of the constraint forces (4.7),
stable below 2 D_v / T; projection (fraction of the gap in [0, 1]; 0: none) and max_shift (m per
measurement; 0: no limit) of the state moved onto the markers, the free nodes following
quasi-statically.)doc")
      .def(kwargs_init<MarkerCorrection>())
      .def_readwrite("gain", &MarkerCorrection::gain)
      .def_readwrite("max_force", &MarkerCorrection::max_force)
      .def_readwrite("projection", &MarkerCorrection::projection)
      .def_readwrite("max_shift", &MarkerCorrection::max_shift);
  py::class_<MarkerPerception, Perception, py::smart_holder>(m, "MarkerPerception", R"doc(Marker q is feature point q,
seen at twin node nodes[q]; with a correction gain the constraint forces (4.7) pull the
twin's marker nodes to the measured markers. percept().twin_error: the drift, m.)doc")
      .def(py::init<int, std::vector<int>, MarkerCorrection>(), py::arg("num_points"),
           py::arg("nodes") = std::vector<int>{}, py::arg_v("correction", MarkerCorrection{}, "MarkerCorrection()"));

  py::class_<Feature, PyFeature, py::smart_holder>(m, "Feature",
                                                   R"doc(Base class of a feature s (ViSP's vpBasicFeature).

Implement name(), dimension(), coords() (2 or 3), nodes() (the twin's nodes s depends on),
value(x) with x (K, 3) the positions of nodes() -> (dim s,), jacobian(x) -> ds/dx
(dim s, coords*K), measure(percept) -> (dim s,). The controller's A_s = (ds/dx) A.)doc")
      .def(py::init<>())
      .def("name", &Feature::name)
      .def("dimension", &Feature::dimension)
      .def("coords", &Feature::coords)
      .def("nodes", &Feature::nodes)
      .def(
          "value",
          [](const Feature& f, const DoubleArray& x) {
            return Eigen::VectorXd(f.value(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)")));
          },
          py::arg("x"))
      .def(
          "jacobian",
          [](const Feature& f, const DoubleArray& x) {
            return Eigen::MatrixXd(f.jacobian(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)")));
          },
          py::arg("x"), "ds/dx as a dense (dim s, coords*K) array (a copy)")
      .def("measure", &Feature::measure, py::arg("percept"))
      .def(
          "target",
          [](Feature& f, const DoubleArray& x) {
            return Eigen::VectorXd(f.target(to_columns<Eigen::Matrix3Xd>(x, -1, "points (K, 3)")));
          },
          py::arg("points"), "s* of target points (K, 3); a feature with a reference (moments: R*) sets it")
      .def(
          "track",
          [](Feature& f, const DoubleArray& x) { f.track(to_columns<Eigen::Matrix3Xd>(x, -1, "points (K, 3)")); },
          py::arg("points"), "follows the measured points once per period (moments: the order and signs of the axes)")
      .def(
          "condition",
          [](const Feature& f, const DoubleArray& x) {
            return f.condition(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
          },
          py::arg("x"), "how well s is determined at x, in [0, 1] (logged each period as feature_condition)");
  py::class_<PointFeature, Feature, py::smart_holder>(m, "PointFeature", R"doc(Feature points (3.2): s = stacked
positions of Q nodes (dim per point), ds/dx = I. PointFeature(dim, nodes).)doc")
      .def(py::init<int, std::vector<int>>(), py::arg("dim"), py::arg("nodes"));
  py::class_<ContourFourierFeature, Feature, py::smart_holder>(m, "ContourFourierFeature", R"doc(2D contour Fourier
descriptors (5.13): s = (x_g, y_g, a_0, a_1, b_1, ..., a_p, b_p), dim 2 p + 3, of the contour nodes
given in order along it. ContourFourierFeature(nodes, harmonics).)doc")
      .def(py::init<std::vector<int>, int>(), py::arg("nodes"), py::arg("harmonics"))
      .def_property_readonly("harmonics", &ContourFourierFeature::harmonics)
      .def(
          "reconstruct",
          [](const ContourFourierFeature& f, const Eigen::VectorXd& s, const Eigen::VectorXd& theta) {
            return from_columns(f.reconstruct(s, theta));
          },
          py::arg("s"), py::arg("theta"), "the contour rho(theta) of s at the angles theta: (n, 3) points");
  m.def(
      "contour_fourier_thesis_jacobian",
      [](const ContourFourierFeature& f, const DoubleArray& x) {
        return contour_fourier_thesis_jacobian(f, to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
      },
      py::arg("feature"), py::arg("x"), "the thesis's closed form C_c^+ D of (5.14): (2 p + 3, 2 K)");
  py::class_<SphericalFourierFeature, Feature, py::smart_holder>(m, "SphericalFourierFeature", R"doc(3D spherical
Fourier descriptors (5.4): s = (x_g, y_g, z_g, a_00, ..., d_pq), dim 4 (p + 1)(q + 1) - 2 (p + q), of
the surface nodes. SphericalFourierFeature(nodes, p, q).)doc")
      .def(py::init<std::vector<int>, int, int>(), py::arg("nodes"), py::arg("p"), py::arg("q"));
  m.def(
      "spherical_fourier_thesis_jacobian",
      [](const SphericalFourierFeature& f, const DoubleArray& x) {
        return spherical_fourier_thesis_jacobian(f, to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
      },
      py::arg("feature"), py::arg("x"), "the thesis's closed form C_o^+ D of (5.9): (dim s, 3 K)");
  py::class_<MomentsFeature, Feature, py::smart_holder>(m, "MomentsFeature", R"doc(3D moments (5.25): s = (x_g, y_g,
z_g, r1, r2, l1, l2, l3, theta-u of R R*^T), dim 11, of the surface nodes. target(points) sets R*;
track(points) keeps the axes' order and signs between periods. MomentsFeature(nodes).)doc")
      .def(py::init<std::vector<int>>(), py::arg("nodes"))
      .def(
          "eigen_gap",
          [](const MomentsFeature& f, const DoubleArray& x) {
            return f.ellipsoid(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)")).eigen_gap;
          },
          py::arg("x"), "the smallest relative gap between the inertia matrix's eigenvalues")
      .def(
          "axes",
          [](const MomentsFeature& f, const DoubleArray& x) {
            const MomentsFeature::Ellipsoid e = f.ellipsoid(to_columns<Eigen::Matrix3Xd>(x, -1, "x (K, 3)"));
            return py::make_tuple(Eigen::Vector3d(e.centroid), Eigen::Matrix3d(e.axes), Eigen::Vector3d(e.lengths));
          },
          py::arg("x"), "the ellipsoid: (centroid, axes as columns, lengths)");
  m.def("contour_nodes", &contour_nodes, py::arg("mesh"), py::arg("count") = 0, py::arg("exclude") = std::vector<int>{},
        "a planar mesh's contour nodes in order (counter-clockwise), count spread by arc length (0: all)");
  m.def("surface_nodes", &surface_nodes, py::arg("mesh"), py::arg("count") = 0, py::arg("exclude") = std::vector<int>{},
        py::arg("polar_margin") = 0.0,
        "a 3D mesh's surface nodes (2D: the contour in order), count by farthest-point sampling (0: all), none\n"
        "within polar_margin (rad) of the polar axis through their centroid");
  m.def(
      "hausdorff_distance",
      [](const DoubleArray& a, const DoubleArray& b) {
        return hausdorff_distance(to_columns<Eigen::Matrix3Xd>(a, -1, "a (K, 3)"),
                                  to_columns<Eigen::Matrix3Xd>(b, -1, "b (L, 3)"));
      },
      py::arg("a"), py::arg("b"), "symmetric Hausdorff distance between two point sets (K, 3) and (L, 3), m");

  py::class_<QpReport>(m, "QpReport", R"doc(One period's QP (controller mpc): status (qp_status_name),
iterations, active inequality rows, solve_time_s, predict_time_s, slack (stretch m, force N,
workspace m), predicted_error.)doc")
      .def_readonly("status", &QpReport::status)
      .def_property_readonly("status_name", [](const QpReport& r) { return std::string(qp_status_name(r.status)); })
      .def_readonly("iterations", &QpReport::iterations)
      .def_readonly("active", &QpReport::active)
      .def_readonly("solve_time_s", &QpReport::solve_time_s)
      .def_readonly("predict_time_s", &QpReport::predict_time_s)
      .def_property_readonly(
          "slack",
          [](const QpReport& r) {
            return py::dict(py::arg("stretch") = r.slack[0], py::arg("force") = r.slack[1],
                            py::arg("workspace") = r.slack[2]);
          },
          "the soft constraints' slack by name: stretch (m), force (N), workspace (m)")
      .def_readonly("predicted_error", &QpReport::predicted_error);
  py::class_<ControllerDiagnostics>(m, "ControllerDiagnostics",
                                    "rank, sigma_min, condition of A_s; A_pinv used; qp (mpc).")
      .def_readonly("rank", &ControllerDiagnostics::rank)
      .def_readonly("sigma_min", &ControllerDiagnostics::sigma_min)
      .def_readonly("condition", &ControllerDiagnostics::condition)
      .def_readonly("A_pinv", &ControllerDiagnostics::A_pinv)
      .def_readonly("qp", &ControllerDiagnostics::qp, "a QP-solving controller's report (None otherwise)");
  py::class_<Controller, PyController, py::smart_holder>(m, "Controller", R"doc(Base class of a controller.

Implement name(), num_tools(), dimension() (size of s) and update(s, s_star, twin, t) ->
(M, 3) tool velocities in m/s; optionally applied(u) (what the robots received).)doc")
      .def(py::init<>())
      .def("name", &Controller::name)
      .def("num_tools", &Controller::num_tools)
      .def("dimension", &Controller::dimension)
      .def(
          "update",
          [](Controller& c, const Eigen::VectorXd& s, const Eigen::VectorXd& s_star, const ModelTwin& twin, double t) {
            Eigen::Matrix3Xd u;
            {
              py::gil_scoped_release release;
              u = c.update(s, s_star, twin, t);
            }
            return from_columns(u);
          },
          py::arg("s"), py::arg("s_star"), py::arg("twin"), py::arg("t") = 0.0,
          "(M, 3) tool velocities, m/s, for the coming period")
      .def(
          "applied", [](Controller& c, const DoubleArray& u) { c.applied(tool_velocities(u, c.num_tools())); },
          py::arg("u"))
      .def("diagnostics", &Controller::diagnostics);
  py::class_<PAOptions>(m, "PAOptions", R"doc(Options of the proposed approach (3.70): gain lambda (1/s),
feedforward (-A^+ b), pinv_damping mu, pinv_rel_tol, locality, threads, finite_difference,
fd_velocity (m/s), prediction_periods (1: the thesis's (3.70)), quasi_static (A = the twin's
quasi-static response). PAOptions(gain=0.7, ...).)doc")
      .def(kwargs_init<PAOptions>())
      .def_readwrite("gain", &PAOptions::gain)
      .def_readwrite("feedforward", &PAOptions::feedforward)
      .def_readwrite("pinv_damping", &PAOptions::pinv_damping)
      .def_readwrite("pinv_rel_tol", &PAOptions::pinv_rel_tol)
      .def_readwrite("locality", &PAOptions::locality)
      .def_readwrite("threads", &PAOptions::threads)
      .def_readwrite("finite_difference", &PAOptions::finite_difference)
      .def_readwrite("fd_velocity", &PAOptions::fd_velocity)
      .def_readwrite("prediction_periods", &PAOptions::prediction_periods,
                     "A and b predict over this many control periods (1: the thesis's (3.70))")
      .def_readwrite("quasi_static", &PAOptions::quasi_static,
                     "A = the twin's quasi-static response (jacobian_quasi_static), b over the prediction")
      .def_readwrite("quasi_static_refresh", &PAOptions::quasi_static_refresh,
                     "quasi_static: recompute A every this many updates (1: every period)")
      .def_readwrite("table_contact", &PAOptions::table_contact,
                     "quasi_static: the twin's nodes its A holds on the table (TableContact)");
  py::class_<ProposedController, Controller, py::smart_holder>(m, "ProposedController", R"doc(The proposed
approach (3.70)/(5.10): u = -lambda A_s^+ (s - s*) - A_s^+ b_s with A and b of the twin.
ProposedController(model, feature, clock, options); update(s, s_star, twin, t).)doc")
      .def(py::init<std::shared_ptr<const Model>, std::shared_ptr<const Feature>, const ControlClock&, PAOptions>(),
           py::arg("model"), py::arg("feature"), py::arg_v("clock", ControlClock(), "ControlClock()"),
           py::arg_v("options", PAOptions(), "PAOptions()"))
      .def_property_readonly("options", &ProposedController::options)
      .def_property_readonly(
          "A", [](const ProposedController& c) { return c.feature_jacobian().A; }, "A_s of the last update")
      .def_property_readonly(
          "b", [](const ProposedController& c) { return c.feature_jacobian().b; }, "b_s of the last update");
  py::class_<MpcOptions>(m, "MpcOptions", R"doc(Options of the receding-horizon controller
(msm/controller/mpc.hpp): horizon H (periods), refresh (periods between step responses),
gain (the reference's rate, 1/s), reference, feedforward (the twin's free response),
terminal_weight, motion_weight, rate_weight, slack_weight, max_speed (m/s),
max_acceleration (m/s^2, 0: none), max_stretch (ratio, 0: none), max_force (N, 0: none),
workspace ((2, 3) min and max corners, or None), locality, max_iterations, tolerance.
MpcOptions(horizon=10, ...). Checked when the controller is built.)doc")
      .def(kwargs_init<MpcOptions>())
      .def_readwrite("horizon", &MpcOptions::horizon)
      .def_readwrite("refresh", &MpcOptions::refresh)
      .def_readwrite("gain", &MpcOptions::gain)
      .def_readwrite("reference", &MpcOptions::reference)
      .def_readwrite("feedforward", &MpcOptions::feedforward)
      .def_readwrite("terminal_weight", &MpcOptions::terminal_weight)
      .def_readwrite("motion_weight", &MpcOptions::motion_weight)
      .def_readwrite("rate_weight", &MpcOptions::rate_weight)
      .def_readwrite("slack_weight", &MpcOptions::slack_weight)
      .def_readwrite("max_speed", &MpcOptions::max_speed)
      .def_readwrite("max_acceleration", &MpcOptions::max_acceleration)
      .def_readwrite("max_stretch", &MpcOptions::max_stretch)
      .def_readwrite("max_force", &MpcOptions::max_force)
      .def_property(
          "workspace",
          [](const MpcOptions& o) -> py::object {
            if (o.workspace.cols() == 0) return py::none();
            return from_columns(Eigen::Matrix3Xd(o.workspace));
          },
          [](MpcOptions& o, const py::object& w) {
            if (w.is_none()) {
              o.workspace.resize(3, 0);
              return;
            }
            o.workspace = to_columns<Eigen::Matrix3Xd>(w.cast<DoubleArray>(), 2, "workspace (2, 3)");
          })
      .def_readwrite("locality", &MpcOptions::locality)
      .def_readwrite("max_iterations", &MpcOptions::max_iterations)
      .def_readwrite("tolerance", &MpcOptions::tolerance);
  py::class_<MpcController, Controller, py::smart_holder>(m, "MpcController", R"doc(Receding horizon over the
twin (thesis 6.2.1.3): every period a QP over H periods of the twin's step response (proxsuite),
speed / acceleration bounds hard, workspace / stretch / force soft with named slack; the first
period applied. MpcController(model, feature, clock, options); update(s, s_star, twin, t) as the
PA's, then applied(u) with what the robots received; diagnostics().qp, plan, predicted.)doc")
      .def(py::init<std::shared_ptr<const Model>, std::shared_ptr<const Feature>, const ControlClock&, MpcOptions>(),
           py::arg("model"), py::arg("feature"), py::arg_v("clock", ControlClock(), "ControlClock()"),
           py::arg_v("options", MpcOptions(), "MpcOptions()"))
      .def_property_readonly("options", &MpcController::options)
      .def_property_readonly("report", &MpcController::report, "the last QP's report")
      .def_property_readonly(
          "plan", [](const MpcController& c) { return Eigen::MatrixXd(c.plan().transpose()); },
          "the last plan: (H, dim M) tool velocities, m/s, period by period")
      .def_property_readonly(
          "predicted", [](const MpcController& c) { return Eigen::MatrixXd(c.predicted().transpose()); },
          "the feature the plan predicts: (H, dim s), s(1) .. s(H)")
      .def(
          "last_qp",
          [](const MpcController& c) {
            const MpcController::Problem& p = c.last_problem();
            return py::dict(py::arg("H") = p.H, py::arg("g") = p.g, py::arg("C") = p.C, py::arg("l") = p.l,
                            py::arg("u") = p.u, py::arg("lbox") = p.lbox, py::arg("ubox") = p.ubox);
          },
          "the last period's QP: 1/2 z'Hz + g'z, l <= Cz <= u, lbox <= z <= ubox (z in mm per period; +-1e20: no "
          "bound)");
  m.def("qp_status_name", &qp_status_name, py::arg("status"), "the name of a QpReport.status value");
  py::class_<EstimatorOptions>(m, "EstimatorOptions", "Options of the model-free estimators (see baselines.hpp).")
      .def(kwargs_init<EstimatorOptions>())
      .def_property(
          "kind",
          [](const EstimatorOptions& o) {
            return std::string(o.kind == EstimatorKind::kBroyden   ? "broyden"
                               : o.kind == EstimatorKind::kLocalLS ? "local_ls"
                                                                   : "wls");
          },
          [](EstimatorOptions& o, const std::string& k) {
            MSM_CHECK_ARG(k == "broyden" || k == "local_ls" || k == "wls",
                          "kind: expected broyden | local_ls | wls, got '", k, "'");
            o.kind = k == "broyden"    ? EstimatorKind::kBroyden
                     : k == "local_ls" ? EstimatorKind::kLocalLS
                                       : EstimatorKind::kWLS;
          })
      .def_readwrite("dim", &EstimatorOptions::dim)
      .def_readwrite("gain", &EstimatorOptions::gain)
      .def_readwrite("period", &EstimatorOptions::period)
      .def_readwrite("explore_speed", &EstimatorOptions::explore_speed)
      .def_readwrite("explore_periods", &EstimatorOptions::explore_periods)
      .def_readwrite("explore_settle", &EstimatorOptions::explore_settle)
      .def_readwrite("alpha", &EstimatorOptions::alpha)
      .def_readwrite("window", &EstimatorOptions::window)
      .def_readwrite("horizon", &EstimatorOptions::horizon)
      .def_readwrite("excitation", &EstimatorOptions::excitation)
      .def_readwrite("forgetting", &EstimatorOptions::forgetting)
      .def_readwrite("confidence", &EstimatorOptions::confidence)
      .def_readwrite("min_motion", &EstimatorOptions::min_motion)
      .def_readwrite("pinv_damping", &EstimatorOptions::pinv_damping);
  py::class_<EstimatedJacobianController, Controller, py::smart_holder>(
      m, "EstimatedJacobianController",
      "Broyden / local LS / WLS baselines: EstimatedJacobianController(num_tools, num_points, options).")
      .def(py::init<int, int, EstimatorOptions>(), py::arg("num_tools"), py::arg("num_points"), py::arg("options"))
      .def_property_readonly("jacobian", &EstimatedJacobianController::jacobian);
  py::class_<PidOptions>(m, "PidOptions", "PID (4.8): kp (1/s), ki (1/s^2), kd, period (s), dim.")
      .def(kwargs_init<PidOptions>())
      .def_readwrite("kp", &PidOptions::kp)
      .def_readwrite("ki", &PidOptions::ki)
      .def_readwrite("kd", &PidOptions::kd)
      .def_readwrite("period", &PidOptions::period)
      .def_readwrite("dim", &PidOptions::dim);
  py::class_<PidController, Controller, py::smart_holder>(m, "PidController",
                                                          "PidController(num_tools, num_points, options); needs M = Q.")
      .def(py::init<int, int, PidOptions>(), py::arg("num_tools"), py::arg("num_points"), py::arg("options"));
  m.def(
      "_time_controller_calls",
      [](std::shared_ptr<Controller> c, const Eigen::VectorXd& s, const Eigen::VectorXd& s_star, const ModelTwin& twin,
         int n) {
        MSM_CHECK_ARG(n >= 1, "n must be >= 1");
        py::gil_scoped_release release;  // as in run_loop: a Python stage takes the GIL back
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < n; ++i) c->update(s, s_star, twin, 0.0);
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / n;
      },
      py::arg("controller"), py::arg("s"), py::arg("s_star"), py::arg("twin"), py::arg("n"),
      "Benchmark helper (bench/bench_stages.py): seconds per update() called from C++, as the loop calls it.");
  m.def("pseudo_inverse", &pseudo_inverse, py::arg("A"), py::arg("mu") = 0.0, py::arg("rel_tol") = 1e-6,
        "(damped) pseudo-inverse by SVD");

  py::class_<SafetyOptions>(m, "SafetyOptions", R"doc(The safety layer: max_speed (m/s, <= 0.25), keep_direction,
max_acceleration (m/s^2, 0 off), watchdog_periods, stretch_soft/hard (twin L/l0, 0 off),
force_soft/hard (N, 0 off), max_overruns (0: count only), max_faults, min_feature_condition (0 off); the arm-side
joint_margin_soft/hard (rad), condition_soft/hard, clearance_soft/hard (m), link_radius (m), workspace_margin (m); the
model watchdog error_growth (x the first error, 0 off), error_growth_min (m), opposite_periods (0 off),
opposite_min_motion (m).)doc")
      .def(kwargs_init<SafetyOptions>())
      .def_readwrite("max_speed", &SafetyOptions::max_speed)
      .def_readwrite("keep_direction", &SafetyOptions::keep_direction)
      .def_readwrite("max_acceleration", &SafetyOptions::max_acceleration)
      .def_readwrite("watchdog_periods", &SafetyOptions::watchdog_periods)
      .def_readwrite("stretch_soft", &SafetyOptions::stretch_soft)
      .def_readwrite("stretch_hard", &SafetyOptions::stretch_hard)
      .def_readwrite("force_soft", &SafetyOptions::force_soft)
      .def_readwrite("force_hard", &SafetyOptions::force_hard)
      .def_readwrite("max_overruns", &SafetyOptions::max_overruns)
      .def_readwrite("max_faults", &SafetyOptions::max_faults)
      .def_readwrite("min_feature_condition", &SafetyOptions::min_feature_condition)
      .def_readwrite("joint_margin_soft", &SafetyOptions::joint_margin_soft)
      .def_readwrite("joint_margin_hard", &SafetyOptions::joint_margin_hard)
      .def_readwrite("condition_soft", &SafetyOptions::condition_soft)
      .def_readwrite("condition_hard", &SafetyOptions::condition_hard)
      .def_readwrite("clearance_soft", &SafetyOptions::clearance_soft)
      .def_readwrite("clearance_hard", &SafetyOptions::clearance_hard)
      .def_readwrite("link_radius", &SafetyOptions::link_radius)
      .def_readwrite("workspace_margin", &SafetyOptions::workspace_margin)
      .def_readwrite("error_growth", &SafetyOptions::error_growth)
      .def_readwrite("error_growth_min", &SafetyOptions::error_growth_min)
      .def_readwrite("opposite_periods", &SafetyOptions::opposite_periods)
      .def_readwrite("opposite_min_motion", &SafetyOptions::opposite_min_motion);
  py::class_<SafetyOutcome>(m, "SafetyOutcome", "What the filter did this period; command (M, 3) m/s.")
      .def_property_readonly("command", [](const SafetyOutcome& o) { return from_columns(o.command); })
      .def_readonly("held", &SafetyOutcome::held)
      .def_readonly("non_finite", &SafetyOutcome::non_finite)
      .def_readonly("saturated", &SafetyOutcome::saturated)
      .def_readonly("accel_limited", &SafetyOutcome::accel_limited)
      .def_readonly("halted", &SafetyOutcome::halted)
      .def_readonly("resumed", &SafetyOutcome::resumed)
      .def_readonly("ill_conditioned", &SafetyOutcome::ill_conditioned)
      .def_readonly("model_watchdog", &SafetyOutcome::model_watchdog)
      .def_readonly("slowdown", &SafetyOutcome::slowdown)
      .def_readonly("stop", &SafetyOutcome::stop);
  py::class_<SafetyFilter, std::shared_ptr<SafetyFilter>>(m, "SafetyFilter",
                                                          R"doc(The filter between controller and robots.
filter(command (M, 3) or None, t, measured, stamp, twin=None, tool_forces=None, overrun=False, non_finite=False,
feature_condition=nan).)doc")
      .def(py::init<SafetyOptions, const ControlClock&, int>(), py::arg("options"), py::arg("clock"),
           py::arg("num_tools"))
      .def(
          "filter",
          [](SafetyFilter& f, const py::object& command, double t, bool measured, double stamp, const ModelTwin* twin,
             const py::object& tool_forces, bool overrun, bool non_finite, double feature_condition) {
            SafetyInput in;
            in.time = t;
            in.measured = measured;
            in.stamp = stamp;
            in.twin = twin;
            in.overrun = overrun;
            in.non_finite = non_finite;
            in.feature_condition = feature_condition;
            if (!tool_forces.is_none())
              in.tool_forces = to_columns<Eigen::Matrix3Xd>(tool_forces.cast<DoubleArray>(), -1, "tool_forces");
            if (command.is_none()) return f.filter(nullptr, in);
            const Eigen::Matrix3Xd u = to_columns<Eigen::Matrix3Xd>(command.cast<DoubleArray>(), -1, "command (M, 3)");
            return f.filter(&u, in);
          },
          py::arg("command"), py::arg("t"), py::arg("measured") = true, py::arg("stamp") = 0.0,
          py::arg("twin") = nullptr, py::arg("tool_forces") = py::none(), py::arg("overrun") = false,
          py::arg("non_finite") = false, py::arg("feature_condition") = std::numeric_limits<double>::quiet_NaN())
      .def("reset", &SafetyFilter::reset)
      .def_property_readonly("options", &SafetyFilter::options);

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
