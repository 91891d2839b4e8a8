// msm_calibrate PAIRS.txt --out cMf.txt: eye-to-hand calibration of one arm (the camera
// fixed, a marker on the arm's effector) from recorded pairs (fMe, cMo), with ViSP's
// vpHandEyeCalibration; writes cMf as robots.arms[].base_file reads it and prints eMo and
// the residuals.
// msm_calibrate --simulate CONFIG.yaml --arm I [--poses N] [--noise M RAD | --images] --out PAIRS.txt:
// a simulated session: arm I of CONFIG (robots.type viper) moved through N poses, the
// simulated camera seeing a marker 5 cm out on its effector: its pose with noise, or with
// --images measured in the camera's images of a four-dot target there (DotTarget), or of an AprilTag (--tag ID).
// msm_calibrate --cameras CONFIG.yaml [--camera K] [--poses N] [--tag ID] --out c0Mck.txt: a simulated
// session of a camera rig: the four-dot target placed N times above the object, seen by
// camera 0 and camera K of CONFIG's sensor.cameras; camera K's pose in camera 0's frame.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#ifdef MSM_HAVE_VISP
#include <random>

#include "command_line.hpp"
#include "msm/cell/cell.hpp"
#include "msm/cell/config_io.hpp"
#include "msm/core/check.hpp"
#include "msm/sim/depth_camera.hpp"
#include "msm/sim/world.hpp"
#include "msm/visp/arms.hpp"
#include "msm/visp/calibration.hpp"
#include "msm/visp/servo.hpp"
#endif

namespace {
#ifdef MSM_HAVE_VISP
/// --cameras: camera k of the config's rig in camera 0's frame, from the target placed `poses`
/// times above the object (tilted up to 0.3 rad, turned about z), where both cameras see it.
int camera_rig(const std::string& config, int k, int poses, const msm::CalibrationTarget& target,
               const std::string& out) {
  msm::register_visp_stages();
  const msm::CellConfig c = msm::load_config(config);
  MSM_CHECK_ARG(static_cast<int>(c.sensor.cameras.size()) > k, "--cameras: '", config, "' has ",
                c.sensor.cameras.size(), " sensor.cameras, camera ", k, " asked");
  const msm::PinholeCamera a = c.sensor.cameras[0].camera(), b = c.sensor.cameras[static_cast<size_t>(k)].camera();
  const msm::Cell cell = msm::build_cell(c);
  const Eigen::Matrix3Xd x = cell.world->plant().nodes();
  const Eigen::Vector3d lo = x.rowwise().minCoeff(), hi = x.rowwise().maxCoeff();
  const Eigen::Vector3d top(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), hi.z());
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1, 1);
  const auto placed = [&] {  // the target as a hand places it, anew at every frame
    Eigen::Matrix4d wMo = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d axis(unit(rng), unit(rng), 0);
    wMo.topLeftCorner<3, 3>() =
        Eigen::AngleAxisd(0.3 * unit(rng), axis.normalized()).toRotationMatrix() *
        Eigen::AngleAxisd(3.14159265358979 * unit(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    wMo.topRightCorner<3, 1>() = top + Eigen::Vector3d(0.04 * unit(rng), 0.04 * unit(rng), 0.075 + 0.045 * unit(rng));
    return wMo;
  };
  // The capture a real rig runs (capture_rig), on the simulated cameras.
  msm::TargetCamera sensor({a, b}, target, placed);
  msm::RigCaptureOptions options;
  options.poses = poses;
  options.timeout = 10 * poses * options.period;
  const msm::RigCapture s = msm::capture_rig(sensor, target, options, [](double) {});
  const std::vector<Eigen::Matrix4d>& aMo = s.aMo;
  const std::vector<Eigen::Matrix4d>& bMo = s.bMo;
  std::fprintf(stderr, "msm_calibrate: %zu poses seen by both cameras in %d frames (camera 0 saw %d, camera %d %d)\n",
               aMo.size(), s.frames, s.seen_a, k, s.seen_b);
  const msm::ExtrinsicsResult r = msm::camera_extrinsics(aMo, bMo);
  msm::write_transform(r.aMb, out,
                       "camera " + std::to_string(k) + " in camera 0's frame from " + std::to_string(aMo.size()) +
                           " target poses of " + config + " (msm_calibrate --cameras); rms residual " +
                           std::to_string(1e3 * r.rms_position) + " mm");
  const Eigen::Matrix4d truth = (a.pose.inverse() * b.pose).matrix();
  const double angle =
      Eigen::AngleAxisd(Eigen::Matrix3d(r.aMb.topLeftCorner<3, 3>().transpose() * truth.topLeftCorner<3, 3>())).angle();
  std::printf(
      "c0Mc%d written to %s from %zu poses seen by both\nresiduals: rms %.3f mm, %.4f deg\n"
      "against the config's cameras: %.3f mm, %.4f deg\n",
      k, out.c_str(), aMo.size(), 1e3 * r.rms_position, r.rms_rotation * 180 / 3.14159265358979,
      1e3 * (r.aMb.topRightCorner<3, 1>() - truth.topRightCorner<3, 1>()).norm(), angle * 180 / 3.14159265358979);
  return 0;
}
#endif

void usage(FILE* f) {
  std::fprintf(f,
               "usage: msm_calibrate PAIRS.txt --out cMf.txt\n"
               "       msm_calibrate --simulate CONFIG.yaml --arm I [--poses N] [--noise M RAD | --images [--tag ID]]\n"
               "                     --out PAIRS.txt\n"
               "       msm_calibrate --cameras CONFIG.yaml [--camera K] [--poses N] [--tag ID] --out c0McK.txt\n"
               "  PAIRS.txt: per pair the 16 numbers of fMe then the 16 of cMo (rows, '#' comments).\n"
               "  --noise M RAD: the simulated marker's pose noise, m and rad (>= 0; default 0.0005 0.002).\n"
               "  --images: the marker's pose measured in the simulated camera's images of a four-dot\n"
               "    target on the effector (the config's first sensor.cameras, else the cell's default\n"
               "    camera); poses where it is not seen are left out, and said.\n"
               "  --tag ID: the target is AprilTag ID of tag36h11 (8 cm, on a 12 cm plate) instead of the\n"
               "    four dots (a build with AprilTag).\n"
               "  Exit status: 0 done, 2 bad usage or input (one line naming it), 3 a failure while running.\n");
}
}  // namespace

int main([[maybe_unused]] int argc, [[maybe_unused]] char** argv) {
#ifndef MSM_HAVE_VISP
  return msm::app::built_without("msm_calibrate", "ViSP", "MSM_WITH_VISP");
#else
  return msm::app::run("msm_calibrate", argc, argv, usage, [](msm::app::CommandLine& a) {
    const std::string out = a.text("--out"), simulate = a.text("--simulate", ""), rig = a.text("--cameras", "");
    const int camera = a.integer("--camera", 1, 1, 1000);
    const int arm = a.integer("--arm", 0, 0, 1000), poses = a.integer("--poses", 12, 1, 100000);
    const std::vector<double> noise = a.numbers("--noise", 2, {0.0005, 0.002}, 0, 1);
    const bool images = a.flag("--images");
    const int tag_id = a.integer("--tag", -1, 0, 586);  // -1 (not given): the four dots
    msm::CalibrationTarget target = msm::DotTarget{};
    if (tag_id >= 0) {
      msm::TagTarget tag;
      tag.id = tag_id;
      target = tag;
    }
    const double noise_m = noise[0], noise_rad = noise[1];
    const std::string input = a.positional();
    a.done();
    if (int(!input.empty()) + int(!simulate.empty()) + int(!rig.empty()) != 1)
      throw msm::app::UsageError("give one of PAIRS.txt, --simulate CONFIG.yaml or --cameras CONFIG.yaml");
    if (tag_id >= 0 && !images && rig.empty()) throw msm::app::UsageError("--tag: with --images or --cameras");
    if (!rig.empty()) return camera_rig(rig, camera, poses, target, out);
    if (!simulate.empty()) {
      msm::register_visp_stages();
      const msm::CellConfig c = msm::load_config(simulate);
      MSM_CHECK_ARG(c.robots.type == "viper", "--simulate: '", simulate, "' has robots.type ", c.robots.type,
                    ": a simulated session moves a simulated arm (robots.type viper, with robots.arms)");
      MSM_CHECK_ARG(arm < static_cast<int>(c.robots.arms.size()), "--simulate: '", simulate, "' has ",
                    c.robots.arms.size(), " arms (robots.arms), --arm ", arm, " asked");
      const msm::Cell cell = msm::build_cell(c);
      const msm::ViperArms arms(std::make_shared<msm::KinematicTools>(cell.world), c.robots.arms, c.tools.points,
                                cell.clock.period(), c.robots.max_joint_speed);
      Eigen::Matrix4d eMo = Eigen::Matrix4d::Identity();
      eMo.topRightCorner<3, 1>() << 0.05, 0.0, 0.1;  // a marker 5 cm out, 10 cm along the flange
      std::vector<Eigen::Matrix4d> fMe, cMo;
      std::string source = "noise " + std::to_string(noise_m) + " m, " + std::to_string(noise_rad) + " rad";
      if (images) {  // the target facing back up the flange, toward a camera above the cell
        eMo.topLeftCorner<3, 3>() =
            Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()).toRotationMatrix();
        const msm::PinholeCamera camera = c.sensor.cameras.empty() ? msm::default_camera(cell.world->plant().nodes())
                                                                   : c.sensor.cameras.front().camera();
        // The session a real arm runs (capture_calibration), on the simulated arm and camera.
        const msm::CaptureOptions options;
        msm::KinematicArmDriver driver(arms.joints(arm), options.period);
        const auto flange = [&](const Eigen::VectorXd& q) { return arms.flange_pose(arm, q); };
        msm::TargetCamera sensor(camera, target,
                                 [&] { return Eigen::Matrix4d(arms.base(arm) * flange(driver.joints()) * eMo); });
        const msm::CalibrationCapture s = msm::capture_calibration(
            driver, flange,
            msm::calibration_joint_poses(c.robots.arms[static_cast<size_t>(arm)].model, arms.joints(arm), poses),
            sensor, target, options, [](double) {});
        for (const std::string& why : s.skipped) std::fprintf(stderr, "msm_calibrate: left out %s\n", why.c_str());
        fMe = s.fMe;
        cMo = s.cMo;
        source = std::string("measured in the images of ") +
                 (tag_id >= 0 ? "AprilTag " + std::to_string(tag_id) : "a four-dot target") + ", " +
                 std::to_string(s.skipped.size()) + " poses left out, " + std::to_string(s.seconds) +
                 " s of arm motion";
      } else {
        arms.calibration_session(arm, eMo, poses, noise_m, noise_rad, 1, fMe, cMo);
      }
      msm::write_calibration_pairs(out, fMe, cMo,
                                   std::to_string(fMe.size()) + " pairs (fMe, then cMo) of arm " + std::to_string(arm) +
                                       " of " + simulate + ", " + source);
      std::printf("%zu pairs written to %s (true cMf: the config's base of arm %d)\n", fMe.size(), out.c_str(), arm);
      return 0;
    }
    std::vector<Eigen::Matrix4d> fMe, cMo;
    msm::read_calibration_pairs(input, fMe, cMo);
    const msm::EyeToHandResult r = msm::calibrate_eye_to_hand(fMe, cMo);
    msm::write_transform(r.cMf, out,
                         "cMf from " + std::to_string(fMe.size()) + " pairs of " + input +
                             " (msm_calibrate); rms residual " + std::to_string(1e3 * r.rms_position) + " mm, " +
                             std::to_string(r.rms_rotation * 180 / 3.14159265358979) + " deg");
    std::printf(
        "cMf written to %s\neMo translation: %.6f %.6f %.6f m\nresiduals: rms %.3f mm, %.4f deg over %zu pairs\n",
        out.c_str(), r.eMo(0, 3), r.eMo(1, 3), r.eMo(2, 3), 1e3 * r.rms_position,
        r.rms_rotation * 180 / 3.14159265358979, fMe.size() - r.outliers.size());
    for (int k : r.outliers)
      std::printf("pair %d left out as an outlier: %.3f mm, %.4f deg from the fit\n", k,
                  1e3 * r.position_residuals[static_cast<size_t>(k)],
                  r.rotation_residuals[static_cast<size_t>(k)] * 180 / 3.14159265358979);
    return 0;
  });
#endif
}
