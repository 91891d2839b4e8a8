#include "msm/safety/safety_filter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "msm/core/check.hpp"

namespace msm {

namespace {
/// A pair of limits on a distance that must stay large: soft above hard.
void check_clearance_pair(double soft, double hard, const char* what) {
  MSM_CHECK_ARG(soft >= 0 && std::isfinite(soft), "safety.", what, "_soft must be >= 0 (0: off), got ", soft);
  MSM_CHECK_ARG(hard >= 0 && std::isfinite(hard), "safety.", what, "_hard must be >= 0 (0: off), got ", hard);
  MSM_CHECK_ARG(soft == 0 || hard == 0 || soft > hard, "safety.", what, "_soft (", soft, ") must be above safety.",
                what, "_hard (", hard, ")");
}

/// Closest distance between segments [p0, p1] and [q0, q1] (Ericson, Real-Time Collision
/// Detection, 5.1.9).
double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                        const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).norm();
}

void check_pair(double soft, double hard, const char* what) {
  MSM_CHECK_ARG(soft >= 0 && std::isfinite(soft), "safety.", what, "_soft must be >= 0 (0: off), got ", soft);
  MSM_CHECK_ARG(hard >= 0 && std::isfinite(hard), "safety.", what, "_hard must be >= 0 (0: off), got ", hard);
  MSM_CHECK_ARG(soft == 0 || hard == 0 || soft < hard, "safety.", what, "_soft (", soft, ") must be below safety.",
                what, "_hard (", hard, ")");
}
}  // namespace

double clearance_factor(double distance, double soft, double hard) {
  if (!(distance == distance)) return 1;  // unknown
  if (hard > 0 && distance <= hard) return 0;
  if (soft > 0 && distance < soft) return std::max(0.0, (distance - hard) / (soft - hard));
  return 1;
}

double polyline_distance(const Eigen::Ref<const Eigen::Matrix3Xd>& a, const Eigen::Ref<const Eigen::Matrix3Xd>& b) {
  MSM_CHECK_ARG(a.cols() >= 2 && b.cols() >= 2, "polyline_distance: each chain needs at least 2 points, got ", a.cols(),
                " and ", b.cols());
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i + 1 < a.cols(); ++i)
    for (Eigen::Index j = 0; j + 1 < b.cols(); ++j)
      best = std::min(best, segment_distance(a.col(i), a.col(i + 1), b.col(j), b.col(j + 1)));
  return best;
}

double protection_factor(double value, double soft, double hard) {
  if (!(value == value)) return 1;  // unknown
  if (hard > 0 && value >= hard) return 0;
  if (soft > 0 && value > soft) return hard > 0 ? (hard - value) / (hard - soft) : 0.5;
  return 1;
}

SafetyFilter::SafetyFilter(SafetyOptions o, const ControlClock& clock, int num_tools)
    : o_(o), clock_(clock), M_(num_tools) {
  MSM_CHECK_ARG(M_ >= 1, "safety: needs at least one tool, got ", M_);
  MSM_CHECK_ARG(o_.max_speed > 0 && o_.max_speed <= SafetyOptions::kHardSpeedCap,
                "tools.max_speed must be > 0 and <= ", SafetyOptions::kHardSpeedCap,
                " m/s (ISO 10218's reduced speed; a config may lower it, not raise it), got ", o_.max_speed);
  check_keys(o_, "SafetyOptions");
  MSM_CHECK_ARG(o_.error_growth == 0 || o_.error_growth > 1,
                "SafetyOptions: error_growth must be > 1 (or 0: off), got ", o_.error_growth);
  MSM_CHECK_ARG(o_.min_feature_condition < 1, "SafetyOptions: min_feature_condition must be in [0, 1) (0: off), got ",
                o_.min_feature_condition);
  check_pair(o_.stretch_soft, o_.stretch_hard, "stretch");
  check_pair(o_.force_soft, o_.force_hard, "force");
  check_pair(o_.condition_soft, o_.condition_hard, "condition");
  check_clearance_pair(o_.joint_margin_soft, o_.joint_margin_hard, "joint_margin");
  check_clearance_pair(o_.clearance_soft, o_.clearance_hard, "clearance");
  MSM_CHECK_ARG(o_.workspace.cols() == 0 || (o_.workspace.cols() == 2 && o_.workspace.allFinite() &&
                                             (o_.workspace.col(0).array() < o_.workspace.col(1).array()).all()),
                "safety.workspace must be [[min x, y, z], [max x, y, z]] with min < max");
  reset();
}

void SafetyFilter::reset() {
  last_ = Eigen::Matrix3Xd::Zero(3, M_);
  last_fresh_stamp_ = -std::numeric_limits<double>::infinity();
  last_fresh_time_ = 0;  // the watchdog counts from the start of the run
  halted_ = false;
  faults_in_row_ = overruns_in_row_ = 0;
  n_ = SafetyCounters{};
  first_error_ = std::numeric_limits<double>::quiet_NaN();
  motions_.clear();
}

std::string SafetyFilter::model_watchdog(const SafetyInput& in) {
  const auto mm = [](double m) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f mm", 1e3 * m);
    return std::string(b);
  };
  if (std::isfinite(in.error_m)) {
    if (!std::isfinite(first_error_)) first_error_ = in.error_m;
    if (o_.error_growth > 0 && in.error_m > o_.error_growth * first_error_ && in.error_m > o_.error_growth_min)
      return "model watchdog: the error grew from " + mm(first_error_) + " to " + mm(in.error_m) +
             " (beyond safety.error_growth x its start and safety.error_growth_min)";
  }
  if (o_.opposite_periods <= 0) return {};
  if (in.measured_motion.size() == 0 || in.measured_motion.size() != in.predicted_motion.size()) {
    motions_.clear();  // no motion known across this period: the window starts again
    return {};
  }
  motions_.emplace_back(in.measured_motion, in.predicted_motion);
  if (static_cast<int>(motions_.size()) > o_.opposite_periods) motions_.erase(motions_.begin());
  if (static_cast<int>(motions_.size()) < o_.opposite_periods) return {};
  Eigen::VectorXd measured = Eigen::VectorXd::Zero(in.measured_motion.size()), predicted = measured;
  for (const auto& [m, p] : motions_) {
    measured += m;
    predicted += p;
  }
  if (measured.norm() > o_.opposite_min_motion && predicted.norm() > o_.opposite_min_motion &&
      measured.dot(predicted) < 0)
    return "model watchdog: over the last " + std::to_string(o_.opposite_periods) + " periods the features moved " +
           mm(measured.norm()) + " against the twin's predicted " + mm(predicted.norm()) +
           " (safety.opposite_periods, safety.opposite_min_motion)";
  return {};
}

void SafetyFilter::count_overrun(bool overrun, SafetyOutcome& out) {
  if (!overrun) {
    overruns_in_row_ = 0;
    return;
  }
  ++n_.overruns;
  ++overruns_in_row_;
  if (o_.max_overruns > 0 && overruns_in_row_ >= o_.max_overruns)
    out.stop = "safety: " + std::to_string(overruns_in_row_) + " periods in a row computed late (safety.max_overruns)";
}

bool SafetyFilter::watch_measurement(const SafetyInput& in) {
  const double period = clock_.period();
  if (in.measured && in.stamp > last_fresh_stamp_) {  // fresh, by its stamp
    last_fresh_stamp_ = in.stamp;
    last_fresh_time_ = in.time;
  }
  return in.time - last_fresh_time_ >= o_.watchdog_periods * period - 1e-9 * period;
}

bool SafetyFilter::check_finite(const Eigen::Matrix3Xd* command, const SafetyInput& in, SafetyOutcome& out) {
  const bool bad_command = command && !command->allFinite();
  if (bad_command || in.non_finite) {
    out.non_finite = true;
    ++n_.non_finite;
    if (++faults_in_row_ >= o_.max_faults && out.stop.empty())
      out.stop = std::string("safety: ") + std::to_string(faults_in_row_) + " periods in a row with a non-finite " +
                 (bad_command ? "command" : "measurement") + " (safety.max_faults)";
  } else if (command) {
    faults_in_row_ = 0;
  }
  return !bad_command;
}

/// Whether the tools are held still this period (out says why), in this order: the model
/// watchdog (9), a starved watchdog (4), an ill-conditioned feature (7), no finite command, the
/// period after a halt (resumed from zero, without a jump).
bool SafetyFilter::hold(const Eigen::Matrix3Xd* command, bool finite, bool starved, const SafetyInput& in,
                        SafetyOutcome& out) {
  const std::string watchdog = model_watchdog(in);
  if (!watchdog.empty()) {
    out.model_watchdog = true;
    if (out.stop.empty()) out.stop = "safety: " + watchdog;
    ++n_.held;
  } else if (starved) {
    out.halted = true;
    ++n_.halted;
    halted_ = true;
  } else if (o_.min_feature_condition > 0 && in.measured && !(in.feature_condition >= o_.min_feature_condition)) {
    out.ill_conditioned = true;  // its interaction matrix, so the command, is not trusted
    ++n_.ill_conditioned;
    ++n_.held;
  } else if (!command || !finite) {
    ++n_.held;
  } else if (halted_) {
    halted_ = false;
    out.resumed = true;
  } else {
    return false;
  }
  out.held = true;
  last_.setZero();  // the tools are still: what follows starts from zero
  return true;
}

double SafetyFilter::object_slowdown(const SafetyInput& in, SafetyOutcome& out) const {
  double slow = 1;
  if (in.twin && (o_.stretch_soft > 0 || o_.stretch_hard > 0)) {
    const double stretch = max_stretch_ratio(in.twin->model(), in.twin->data().x);
    slow = std::min(slow, protection_factor(stretch, o_.stretch_soft, o_.stretch_hard));
    if (o_.stretch_hard > 0 && stretch >= o_.stretch_hard && out.stop.empty())
      out.stop = "safety: a spring of the twin is stretched " + std::to_string(stretch) +
                 " x its rest length (safety.stretch_hard = " + std::to_string(o_.stretch_hard) + ")";
  }
  if (in.tool_forces.size() && (o_.force_soft > 0 || o_.force_hard > 0)) {
    const double f = in.tool_forces.colwise().norm().maxCoeff();
    slow = std::min(slow, protection_factor(f, o_.force_soft, o_.force_hard));
    if (o_.force_hard > 0 && f >= o_.force_hard && out.stop.empty())
      out.stop = "safety: a tool feels " + std::to_string(f) +
                 " N (safety.force_hard = " + std::to_string(o_.force_hard) + " N)";
  }
  return slow;
}

double SafetyFilter::arm_slowdown(const Eigen::Matrix3Xd& u, const SafetyInput& in, SafetyOutcome& out) const {
  double slow = 1;
  const auto stop = [&](const std::string& why) {
    if (out.stop.empty()) out.stop = "safety: " + why;
  };
  // A check with a known direction slows only a command that moves its tool along it (toward
  // the limit); one without (zero) slows any command.
  const auto toward = [&](size_t a, const Eigen::Vector3d& d) {
    return d.isZero() || static_cast<Eigen::Index>(a) >= u.cols() || u.col(static_cast<Eigen::Index>(a)).dot(d) > 0;
  };
  for (size_t a = 0; a < in.arms.size(); ++a) {
    const ArmStatus& arm = in.arms[a];
    const std::string name = "arm " + std::to_string(a);
    if (toward(a, arm.toward_joint_limit))
      slow = std::min(slow, clearance_factor(arm.joint_margin, o_.joint_margin_soft, o_.joint_margin_hard));
    if (o_.joint_margin_hard > 0 && arm.joint_margin <= o_.joint_margin_hard)
      stop(name + "'s joint is " + std::to_string(arm.joint_margin) +
           " rad from its limit (safety.joint_margin_hard = " + std::to_string(o_.joint_margin_hard) + ")");
    if (toward(a, arm.toward_singularity))
      slow = std::min(slow, protection_factor(arm.condition, o_.condition_soft, o_.condition_hard));
    if (o_.condition_hard > 0 && arm.condition >= o_.condition_hard)
      stop(name + " is near a singularity: its Jacobian's condition number is " + std::to_string(arm.condition) +
           " (safety.condition_hard = " + std::to_string(o_.condition_hard) + ")");
    for (size_t b = a + 1; b < in.arms.size(); ++b) {
      if (arm.chain.cols() < 2 || in.arms[b].chain.cols() < 2) continue;
      const double gap = polyline_distance(arm.chain, in.arms[b].chain) - 2 * o_.link_radius;
      slow = std::min(slow, clearance_factor(gap, o_.clearance_soft, o_.clearance_hard));
      if (o_.clearance_hard > 0 && gap <= o_.clearance_hard)
        stop("arms " + std::to_string(a) + " and " + std::to_string(b) + " are " + std::to_string(gap) +
             " m apart (safety.clearance_hard = " + std::to_string(o_.clearance_hard) + " m)");
    }
  }
  if (o_.workspace.cols() == 2 && in.tool_points.size()) {
    for (Eigen::Index l = 0; l < in.tool_points.cols(); ++l) {
      const Eigen::Vector3d p = in.tool_points.col(l);
      const double inside = std::min((p - o_.workspace.col(0)).minCoeff(), (o_.workspace.col(1) - p).minCoeff());
      if (inside < 0) {
        stop("tool " + std::to_string(l) + " left the workspace box by " + std::to_string(-inside) +
             " m (safety.workspace)");
      } else if (inside < o_.workspace_margin) {
        slow = std::min(slow, inside / o_.workspace_margin);
      }
    }
  }
  return slow;
}

void SafetyFilter::limit_speed(Eigen::Matrix3Xd& u, SafetyOutcome& out) {
  if (o_.keep_direction) {  // one factor for the whole command (direction kept)
    const double fastest = u.colwise().norm().maxCoeff();
    if (fastest > o_.max_speed) {
      u *= o_.max_speed / fastest;
      out.saturated = true;
    }
  } else {  // each tool on its own
    for (int l = 0; l < M_; ++l) {
      const double speed = u.col(l).norm();
      if (speed > o_.max_speed) {
        u.col(l) *= o_.max_speed / speed;
        out.saturated = true;
      }
    }
  }
  n_.saturated += out.saturated;
}

void SafetyFilter::limit_acceleration(Eigen::Matrix3Xd& u, SafetyOutcome& out) {
  // The change from the last command limited per tool (direction of the change kept, one
  // factor for all tools).
  if (o_.max_acceleration <= 0) return;
  const double dv_max = o_.max_acceleration * clock_.period();
  const double dv = (u - last_).colwise().norm().maxCoeff();
  if (dv > dv_max) {
    u = last_ + (u - last_) * (dv_max / dv);
    out.accel_limited = true;
    ++n_.accel_limited;
  }
}

SafetyOutcome SafetyFilter::filter(const Eigen::Matrix3Xd* command, const SafetyInput& in) {
  SafetyOutcome out;
  out.command = Eigen::Matrix3Xd::Zero(3, M_);
  count_overrun(in.overrun, out);
  const bool starved = watch_measurement(in);
  const bool finite = check_finite(command, in, out);
  if (hold(command, finite, starved, in, out)) return out;
  Eigen::Matrix3Xd u = *command;
  // The object's protection (5) and the arms' and the workspace's (8): slow down above the
  // soft limits, stop at the hard ones.
  const double object = object_slowdown(in, out);  // first: its hard limit names the stop before the arms'
  const double slow = std::min(object, arm_slowdown(u, in, out));
  if (slow < 1) {
    out.slowdown = slow;
    ++n_.slowed;
    u *= slow;
  }
  limit_speed(u, out);
  limit_acceleration(u, out);
  if (!out.stop.empty()) u.setZero();
  out.command = u;
  last_ = u;
  return out;
}

}  // namespace msm
