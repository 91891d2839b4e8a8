// Bindings of the sensor stage: cameras, measurements, the Sensor base (subclassable from Python), the marker tracker.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "keys_py.hpp"
#include "msm/core/check.hpp"
#include "msm/sensor/marker_noise.hpp"
#include "msm/sensor/sensor.hpp"
#include "numpy_eigen.hpp"
#include "trampoline.hpp"

namespace msm::py_bind {

namespace {

/// acquire(t) -> None (lost), an (Q, 3) array (valid, stamped t) or a Measurement.
class PySensor : public Sensor, public py::trampoline_self_life_support {
 public:
  MSM_PY_NAME_AND_RESET(Sensor)
  Measurement acquire(double t) override {
    py::gil_scoped_acquire gil;
    const py::object r = call_override<Sensor>(this, "Sensor", "acquire", t);
    if (r.is_none()) return Measurement{t, false, {}, {}};
    if (py::isinstance<Measurement>(r)) return r.cast<Measurement>();
    return Measurement{t, true, points_result(r, -1, "Sensor", "acquire"), {}};
  }
};

}  // namespace

void bind_sensor(py::module_& m) {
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
             if (!colour.is_none()) f.colour = colour_image(colour, camera.width, camera.height, "DepthFrame: colour");
             return f;
           }),
           py::arg("camera"), py::arg("depth"), py::arg("colour") = py::none())
      .def_readwrite("camera", &DepthFrame::camera)
      .def_property_readonly("depth", [](const DepthFrame& f) { return Eigen::MatrixXf(f.depth); })
      .def_property_readonly("colour", [](const DepthFrame& f) { return colour_array(f.colour); });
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
  def_keys(py::class_<SensorOptions>(m, "SensorOptions",
                                     "Simulated marker tracker: noise (none | uniform | gaussian), amplitude (m), "
                                     "dropout probability, latency (periods), seed."))
      .def(kwargs_init<SensorOptions>())
      .def_property(
          "noise", [](const SensorOptions& s) { return std::string(noise_name(s.noise)); },
          [](SensorOptions& s, const std::string& v) { s.noise = noise_type(v); })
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
}

}  // namespace msm::py_bind
