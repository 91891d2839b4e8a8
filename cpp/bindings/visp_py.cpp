// Bindings of the ViSP part's calibration (msm/visp/calibration.hpp, arms.hpp, driver.hpp):
// an arm's driver (subclassable from Python, for a real arm behind any SDK), the capture of a
// calibration session on it, the four-dot target, the eye-to-hand fit. Empty without ViSP.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>

#include "keys_py.hpp"
#include "numpy_eigen.hpp"
#ifdef MSM_HAVE_VISP
#include "msm/visp/arms.hpp"
#include "msm/visp/calibration.hpp"
#include "msm/visp/driver.hpp"
#endif

namespace msm::py_bind {

#ifdef MSM_HAVE_VISP
namespace {

/// An arm's driver written in Python: joints() -> 6 floats, joint_velocity(qdot), stop().
class PyArmDriver : public ArmDriver, public py::trampoline_self_life_support {
 public:
  Eigen::VectorXd joints() const override {
    return python_result<Eigen::VectorXd, ArmDriver>(this, "ArmDriver", "joints", "a vector of joints (rad)");
  }
  void joint_velocity(const Eigen::VectorXd& qdot) override {
    py::gil_scoped_acquire gil;
    call_override<ArmDriver>(this, "ArmDriver", "joint_velocity", qdot);
  }
  void stop() override {
    py::gil_scoped_acquire gil;
    call_override<ArmDriver>(this, "ArmDriver", "stop");
  }
};

}  // namespace

void bind_visp(py::module_& m) {
  py::class_<ArmDriver, PyArmDriver, py::smart_holder>(m, "ArmDriver", R"doc(One arm's joint-velocity interface (ViSP's
ARTICULAR_FRAME velocity control): subclass it for a real arm behind its own SDK and override joints() (the measured
joints, rad), joint_velocity(qdot) (rad/s, held until the next call) and stop() (velocity control off, brakes on).)doc")
      .def(py::init<>())
      .def("joints", &ArmDriver::joints)
      .def("joint_velocity", &ArmDriver::joint_velocity, py::arg("qdot"))
      .def("stop", &ArmDriver::stop);
  py::class_<KinematicArmDriver, ArmDriver, py::smart_holder>(
      m, "KinematicArmDriver", "A simulated arm: each joint_velocity() moves the joints by period times it.")
      .def(py::init<Eigen::VectorXd, double, Eigen::VectorXd, Eigen::VectorXd>(), py::arg("q0"), py::arg("period"),
           py::arg("qmin") = Eigen::VectorXd(), py::arg("qmax") = Eigen::VectorXd())
      .def_property_readonly("commands", &KinematicArmDriver::commands)
      .def_property_readonly("stops", &KinematicArmDriver::stops);
  def_keys(py::class_<DotTarget>(m, "DotTarget", R"doc(The calibration target on an effector: a white square plate
facing +z of its frame, four dots of `colour` `spacing` apart, the first larger to fix their order.)doc"))
      .def(kwargs_init<DotTarget>());
  def_keys(
      py::class_<TagTarget>(m, "TagTarget", R"doc(The calibration target as an AprilTag (tag36h11): its black square of
side `size` centred on a white plate of side `side` facing +z of its frame; found by its code (ViSP's vpDetectorAprilTag),
not by colour. Needs a build with AprilTag (have_apriltag()).)doc"))
      .def(kwargs_init<TagTarget>());
  m.def("have_apriltag", &have_apriltag, "Whether this build finds AprilTags (TagTarget).");
  def_keys(py::class_<CaptureOptions>(m, "CaptureOptions",
                                      "How capture_calibration moves an arm to each pose and when it looks."))
      .def(kwargs_init<CaptureOptions>());
  py::class_<CalibrationCapture>(m, "CalibrationCapture",
                                 "A captured session: the pairs fMe, cMo (lists of 4 x 4), kept, skipped, seconds.")
      .def_readonly("fMe", &CalibrationCapture::fMe)
      .def_readonly("cMo", &CalibrationCapture::cMo)
      .def_readonly("kept", &CalibrationCapture::kept)
      .def_readonly("skipped", &CalibrationCapture::skipped)
      .def_readonly("seconds", &CalibrationCapture::seconds);
  py::class_<EyeToHandResult>(m, "EyeToHandResult", R"doc(An eye-to-hand fit: cMf (the arm's base in the camera
frame), eMo (the target on the effector), every pair's position (m) and rotation (rad) residual, their rms over the pairs
kept, and the outliers left out.)doc")
      .def_readonly("cMf", &EyeToHandResult::cMf)
      .def_readonly("eMo", &EyeToHandResult::eMo)
      .def_readonly("position_residuals", &EyeToHandResult::position_residuals)
      .def_readonly("rotation_residuals", &EyeToHandResult::rotation_residuals)
      .def_readonly("rms_position", &EyeToHandResult::rms_position)
      .def_readonly("rms_rotation", &EyeToHandResult::rms_rotation)
      .def_readonly("outliers", &EyeToHandResult::outliers);
  def_keys(py::class_<RigCaptureOptions>(m, "RigCaptureOptions",
                                         "How capture_rig collects the target's poses seen by two cameras at once."))
      .def(kwargs_init<RigCaptureOptions>());
  py::class_<RigCapture>(m, "RigCapture", R"doc(A captured rig session: the target's poses aMo, bMo in each camera's
frame at the same instants, frames taken, seen_a / seen_b (frames each camera saw it in), seconds.)doc")
      .def_readonly("aMo", &RigCapture::aMo)
      .def_readonly("bMo", &RigCapture::bMo)
      .def_readonly("frames", &RigCapture::frames)
      .def_readonly("seen_a", &RigCapture::seen_a)
      .def_readonly("seen_b", &RigCapture::seen_b)
      .def_readonly("seconds", &RigCapture::seconds);
  py::class_<ExtrinsicsResult>(m, "ExtrinsicsResult",
                               "A rig's extrinsics: aMb (camera b in camera a's frame), residuals per pair, their rms.")
      .def_readonly("aMb", &ExtrinsicsResult::aMb)
      .def_readonly("position_residuals", &ExtrinsicsResult::position_residuals)
      .def_readonly("rotation_residuals", &ExtrinsicsResult::rotation_residuals)
      .def_readonly("rms_position", &ExtrinsicsResult::rms_position)
      .def_readonly("rms_rotation", &ExtrinsicsResult::rms_rotation);
  m.def(
      "capture_rig",
      [](Sensor& sensor, const CalibrationTarget& target, const RigCaptureOptions& options,
         const std::optional<CaptureWait>& wait) {
        return capture_rig(sensor, target, options, wait ? *wait : CaptureWait{});
      },
      py::arg("sensor"), py::arg_v("target", CalibrationTarget{DotTarget{}}, "DotTarget()"),
      py::arg_v("options", RigCaptureOptions{}, "RigCaptureOptions()"), py::arg("wait") = py::none(),
      py::call_guard<py::gil_scoped_release>(),
      R"doc(A camera rig's calibration captured: frames taken every period while the target is moved before the
cameras; each frame both see it in, moved or turned enough from the poses kept, gives a pair (aMo, bMo).)doc");
  m.def("camera_extrinsics", &camera_extrinsics, py::arg("aMo"), py::arg("bMo"), py::arg("min_pairs") = 3,
        "Camera b's pose in camera a's frame from the target's poses both saw at the same instants.");
  m.def("viper_flange_pose", &viper_flange_pose, py::arg("model"), py::arg("q"),
        "fMe (4 x 4) of a Viper (viper850 | viper650) at joints q (6, rad).");
  m.def("calibration_joint_poses", &calibration_joint_poses, py::arg("model"), py::arg("q0"), py::arg("poses"),
        py::arg("seed") = 1, "The joints of a calibration motion about q0, within the model's limits.");
  m.def(
      "capture_calibration",
      [](ArmDriver& arm, const FlangePose& flange, const std::vector<Eigen::VectorXd>& poses, Sensor& sensor,
         const CalibrationTarget& target, const CaptureOptions& options, const std::optional<CaptureWait>& wait) {
        return capture_calibration(arm, flange, poses, sensor, target, options, wait ? *wait : CaptureWait{});
      },
      py::arg("arm"), py::arg("flange"), py::arg("poses"), py::arg("sensor"),
      py::arg_v("target", CalibrationTarget{DotTarget{}}, "DotTarget()"),
      py::arg_v("options", CaptureOptions{}, "CaptureOptions()"), py::arg("wait") = py::none(),
      py::call_guard<py::gil_scoped_release>(),
      R"doc(An eye-to-hand calibration session on an arm: driven through `poses` (joints) by joint velocities, held
still, its flange flange(q) read and the target's pose measured in the sensor's colour frame at each. Poses not seen are
left out (skipped says why); the arm is stopped on every way out. wait(seconds): the clock (None: real time).)doc");
  m.def(
      "calibrate_eye_to_hand",
      [](const std::vector<Eigen::Matrix4d>& fMe, const std::vector<Eigen::Matrix4d>& cMo, int min_pairs,
         double min_rotation) { return calibrate_eye_to_hand(fMe, cMo, min_pairs, min_rotation); },
      py::arg("fMe"), py::arg("cMo"), py::arg("min_pairs") = 4, py::arg("min_rotation") = 0.35,
      "cMf and eMo from pairs (fMe_i, cMo_i) by ViSP's vpHandEyeCalibration, outliers left out.");
  m.def(
      "render_target",
      [](const PinholeCamera& camera, const Eigen::Matrix4d& wMo, const CalibrationTarget& target) {
        return colour_array(render_target(camera, wMo, target));
      },
      py::arg("camera"), py::arg("wMo"), py::arg_v("target", CalibrationTarget{DotTarget{}}, "DotTarget()"),
      "What the camera sees of the target alone at pose wMo: an (H, W, 3) uint8 image.");
  m.def(
      "measure_target_pose",
      [](const py::object& colour, const PinholeCamera& camera, const CalibrationTarget& target) {
        return measure_target_pose(colour_image(colour, camera.width, camera.height, "measure_target_pose: colour"),
                                   camera, target);
      },
      py::arg("colour"), py::arg("camera"), py::arg_v("target", CalibrationTarget{DotTarget{}}, "DotTarget()"),
      "The target's pose in the camera's frame (cMo) measured in an (H, W, 3) colour image.");
  m.def(
      "read_calibration_pairs",
      [](const std::string& path) {
        std::vector<Eigen::Matrix4d> fMe, cMo;
        read_calibration_pairs(path, fMe, cMo);
        return py::make_tuple(fMe, cMo);
      },
      py::arg("path"), "(fMe, cMo) as msm_calibrate reads them.");
  m.def("write_transform", &write_transform, py::arg("M"), py::arg("path"), py::arg("comment"),
        "Writes a 4 x 4 matrix as robots.arms[].base_file reads it.");
  m.def("write_calibration_pairs", &write_calibration_pairs, py::arg("path"), py::arg("fMe"), py::arg("cMo"),
        py::arg("comment"), "Writes pairs as msm_calibrate reads them.");
}
#else
void bind_visp(py::module_&) {}
#endif

}  // namespace msm::py_bind
