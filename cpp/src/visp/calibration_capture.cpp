// An eye-to-hand calibration session captured on an arm (msm/visp/calibration.hpp): the arm
// driven through its poses, a frame at each, the target measured in it. Free of ViSP's
// headers: the measurement is measure_target_pose's (calibration.cpp).
#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <thread>

#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"
#include "msm/visp/calibration.hpp"
#include "tag_target.hpp"

namespace msm {

namespace {

/// Stops the arm on every way out of the session (an exception included).
struct StopOnExit {
  ArmDriver& arm;
  ~StopOnExit() {
    try {
      arm.stop();
    } catch (...) {  // a stop must not throw out of a destructor
    }
  }
};

/// Drives the arm to q* by qdot = gain (q* - q), the fastest joint at most max_joint_speed,
/// one command every period, until every joint is within tolerance; throws naming pose k and
/// its farthest joint after timeout. Returns the time it took.
double move_to(ArmDriver& arm, const Eigen::VectorXd& goal, int k, const CaptureOptions& o, const CaptureWait& wait) {
  double t = 0;
  for (;;) {
    throw_if_stopped("calibration capture");
    const Eigen::VectorXd q = arm.joints();
    MSM_CHECK_ARG(q.size() == goal.size() && q.allFinite(), "capture_calibration: the arm reported ", q.size(),
                  " joints (finite: ", q.allFinite() ? "yes" : "no", "), pose ", k, " has ", goal.size());
    const Eigen::VectorXd e = goal - q;
    Eigen::Index worst = 0;
    const double far = e.cwiseAbs().maxCoeff(&worst);
    if (far <= o.tolerance) return t;
    if (t >= o.timeout)
      throw std::runtime_error(detail::concat("capture_calibration: pose ", k, " not reached within ", o.timeout,
                                              " s (joint ", worst, " still ", far, " rad off)"));
    const double speed = o.gain * far;
    arm.joint_velocity(o.gain * e * (speed > o.max_joint_speed ? o.max_joint_speed / speed : 1.0));
    wait(o.period);
    t += o.period;
  }
}

void write_rows(std::ostream& out, const Eigen::Matrix4d& M) {
  for (int i = 0; i < 4; ++i) out << M(i, 0) << ' ' << M(i, 1) << ' ' << M(i, 2) << ' ' << M(i, 3) << '\n';
}

}  // namespace

CalibrationCapture capture_calibration(ArmDriver& arm, const FlangePose& flange,
                                       const std::vector<Eigen::VectorXd>& poses, Sensor& sensor,
                                       const CalibrationTarget& target, const CaptureOptions& options,
                                       const CaptureWait& wait_for) {
  check_keys(options, "CaptureOptions");
  detail::check_calibration_target(target);  // before the arm moves
  MSM_CHECK_ARG(!poses.empty(), "capture_calibration: no poses");
  MSM_CHECK_ARG(static_cast<bool>(flange), "capture_calibration: no flange pose function");
  for (size_t k = 0; k < poses.size(); ++k)
    MSM_CHECK_ARG(poses[k].size() > 0 && poses[k].allFinite(), "capture_calibration: pose ", k,
                  " is not a finite joint vector");
  const CaptureWait wait =
      wait_for ? wait_for : [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  const StopOnExit stop{arm};
  CalibrationCapture out;
  for (size_t k = 0; k < poses.size(); ++k) {
    out.seconds += move_to(arm, poses[k], static_cast<int>(k), options, wait);
    arm.joint_velocity(Eigen::VectorXd::Zero(poses[k].size()));  // held still while it settles and is seen
    wait(options.settle);
    out.seconds += options.settle;
    const Eigen::Matrix4d fMe = flange(arm.joints());
    const Measurement m = sensor.acquire(out.seconds);
    const auto skip = [&](const std::string& why) { out.skipped.push_back(detail::concat("pose ", k, ": ", why)); };
    if (!m.valid) {
      skip("the sensor gave no frame");
      continue;
    }
    if (options.camera >= static_cast<int>(m.frames.size()) || m.frames[options.camera].colour.empty()) {
      skip(detail::concat("no colour image from camera ", options.camera, " (", m.frames.size(), " frames)"));
      continue;
    }
    const DepthFrame& frame = m.frames[options.camera];
    try {
      out.cMo.push_back(frame.camera.pose.matrix() * measure_target_pose(frame.colour, frame.camera, target));
    } catch (const std::runtime_error& e) {
      skip(e.what());
      continue;
    }
    out.fMe.push_back(fMe);
    out.kept.push_back(static_cast<int>(k));
  }
  return out;
}

namespace {

/// The target's pose in frame k of m (its camera's frame), or nothing when it is not seen.
std::optional<Eigen::Matrix4d> seen_in(const Measurement& m, int k, const CalibrationTarget& target) {
  if (!m.valid || k >= static_cast<int>(m.frames.size()) || m.frames[static_cast<size_t>(k)].colour.empty()) return {};
  const DepthFrame& f = m.frames[static_cast<size_t>(k)];
  try {
    return measure_target_pose(f.colour, f.camera, target);
  } catch (const std::runtime_error&) {
    return {};
  }
}

/// Whether pose P moved at least `motion` m or turned `turn` rad from every pose of `kept`.
bool new_pose(const Eigen::Matrix4d& P, const std::vector<Eigen::Matrix4d>& kept, double motion, double turn) {
  for (const Eigen::Matrix4d& K : kept) {
    const double moved = (P.topRightCorner<3, 1>() - K.topRightCorner<3, 1>()).norm();
    const double turned =
        Eigen::AngleAxisd(Eigen::Matrix3d(K.topLeftCorner<3, 3>().transpose() * P.topLeftCorner<3, 3>())).angle();
    if (moved < motion && turned < turn) return false;
  }
  return true;
}

}  // namespace

RigCapture capture_rig(Sensor& sensor, const CalibrationTarget& target, const RigCaptureOptions& o,
                       const CaptureWait& wait_for) {
  check_keys(o, "RigCaptureOptions");
  detail::check_calibration_target(target);
  MSM_CHECK_ARG(o.camera_a != o.camera_b, "RigCaptureOptions: camera_a and camera_b are both ", o.camera_a);
  const CaptureWait wait =
      wait_for ? wait_for : [](double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); };
  RigCapture out;
  while (static_cast<int>(out.aMo.size()) < o.poses) {
    throw_if_stopped("rig calibration capture");
    if (out.seconds >= o.timeout)
      throw std::runtime_error(detail::concat("capture_rig: ", out.aMo.size(), " of ", o.poses, " poses within ",
                                              o.timeout, " s (", out.frames, " frames: camera ", o.camera_a,
                                              " saw the target in ", out.seen_a, ", camera ", o.camera_b, " in ",
                                              out.seen_b, "); move it where both cameras see it"));
    const Measurement m = sensor.acquire(out.seconds);
    ++out.frames;
    const std::optional<Eigen::Matrix4d> a = seen_in(m, o.camera_a, target), b = seen_in(m, o.camera_b, target);
    out.seen_a += a.has_value();
    out.seen_b += b.has_value();
    if (a && b && new_pose(*a, out.aMo, o.min_motion, o.min_turn)) {
      out.aMo.push_back(*a);
      out.bMo.push_back(*b);
    }
    wait(o.period);
    out.seconds += o.period;
  }
  return out;
}

Measurement TargetCamera::acquire(double t) {
  Measurement m;
  m.stamp = t;
  m.valid = true;
  const Eigen::Matrix4d wMo = wMo_();
  for (const PinholeCamera& c : cameras_) m.frames.emplace_back(c, DepthImage{}, render_target(c, wMo, target_));
  return m;
}

void write_calibration_pairs(const std::string& path, const std::vector<Eigen::Matrix4d>& fMe,
                             const std::vector<Eigen::Matrix4d>& cMo, const std::string& comment) {
  MSM_CHECK_ARG(fMe.size() == cMo.size(), "write_calibration_pairs: ", fMe.size(), " fMe and ", cMo.size(), " cMo");
  std::ofstream f(path);
  MSM_CHECK_ARG(f.good(), "cannot write '", path, "'");
  f.precision(17);
  f << "# " << comment << "\n";
  for (size_t k = 0; k < fMe.size(); ++k) {
    write_rows(f, fMe[k]);
    write_rows(f, cMo[k]);
    f << '\n';
  }
  MSM_CHECK_ARG(f.good(), "writing '", path, "' failed");
}

void write_transform(const Eigen::Matrix4d& M, const std::string& path, const std::string& comment) {
  std::ofstream out(path);
  MSM_CHECK_ARG(out.good(), "cannot write '", path, "'");
  out.precision(17);
  out << "# " << comment << "\n";
  write_rows(out, M);
  MSM_CHECK_ARG(out.good(), "writing '", path, "' failed");
}

}  // namespace msm
