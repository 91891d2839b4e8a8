#include "msm/visp/arms.hpp"
#include "msm/visp/driver.hpp"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpViper650.h>
#include <visp3/robot/vpViper850.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>

#include "conversions.hpp"
#include "msm/core/check.hpp"

namespace msm {

namespace {

using detail::to_eigen;

vpColVector to_visp(const Eigen::VectorXd& q) {
  vpColVector v(static_cast<unsigned>(q.size()));
  for (Eigen::Index i = 0; i < q.size(); ++i) v[static_cast<unsigned>(i)] = q[i];
  return v;
}

/// cMf from a base_file: 4 rows of 4 numbers, a rigid transform.
Eigen::Matrix4d read_base(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  MSM_CHECK_ARG(in.good(), key, ".base_file: cannot open '", path, "'");
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    std::string word;
    MSM_CHECK_ARG(static_cast<bool>(in >> word), key, ".base_file '", path,
                  "': expected 16 numbers (a 4 x 4 cMf), got ", i);
    if (word == "#") {  // a comment line
      std::getline(in, word);
      --i;
      continue;
    }
    try {
      m(i / 4, i % 4) = std::stod(word);
    } catch (const std::exception&) {
      MSM_CHECK_ARG(false, key, ".base_file '", path, "': '", word, "' is not a number");
    }
  }
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  MSM_CHECK_ARG(m.allFinite(), key, ".base_file '", path, "': a non-finite entry");
  MSM_CHECK_ARG((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0, key,
                ".base_file '", path, "': the rotation is not orthonormal with det +1 (|R^T R - I| = ",
                (R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), ", det ", R.determinant(), ")");
  MSM_CHECK_ARG(m.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-12), key, ".base_file '", path,
                "': the last row must be 0 0 0 1");
  return m;
}

/// sigma_max / sigma_min of a Jacobian (infinite when singular).
double condition_number(const Eigen::Matrix<double, 6, 6>& J) {
  const Eigen::Matrix<double, 6, 1> sv = Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(J).singularValues();
  return sv[5] > 0 ? sv[0] / sv[5] : std::numeric_limits<double>::infinity();
}

/// A Viper model whose link offsets (protected in ViSP) are read for the link chain.
template <typename V>
struct WithLinks : V {
  /// The shoulder's radial offset a1 and height d1, the upper arm's length a2, m.
  Eigen::Vector3d links() const { return {this->a1, this->d1, this->a2}; }
};

}  // namespace

struct ViperArms::Arm {
  std::unique_ptr<vpViper> model;
  std::unique_ptr<ArmDriver> driver;  ///< the real arm (robots.type viper_hw); null: simulated
  Eigen::Matrix4d cMf, fMc;
  Eigen::VectorXd q, q0, qmin, qmax;
  Eigen::Vector3d links = Eigen::Vector3d::Zero();  ///< a1, d1, a2 of the model
  std::string name;

  Eigen::Matrix4d tip_pose_f(const Eigen::VectorXd& joints) const { return to_eigen(model->get_fMc(to_visp(joints))); }
  Eigen::Vector3d tip_c(const Eigen::VectorXd& joints) const { return (cMf * tip_pose_f(joints).col(3)).head<3>(); }
  /// The tip's 6 x 6 Jacobian in f (linear rows first): fJe moved from the flange to the tip.
  Eigen::Matrix<double, 6, 6> jacobian_f(const Eigen::VectorXd& joints) const {
    vpMatrix J;
    model->get_fJe(to_visp(joints), J);
    Eigen::Matrix<double, 6, 6> fJe;
    for (unsigned i = 0; i < 6; ++i)
      for (unsigned j = 0; j < 6; ++j) fJe(i, j) = J[i][j];
    vpHomogeneousMatrix fMe;
    model->get_fMe(to_visp(joints), fMe);
    const Eigen::Vector3d d = tip_pose_f(joints).col(3).head<3>() - to_eigen(fMe).col(3).head<3>();
    Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Identity();
    S.topRightCorner<3, 3>() << 0, d.z(), -d.y(), -d.z(), 0, d.x(), d.y(), -d.x(), 0;  // v_tip = v_e - d x w
    return S * fJe;
  }

  /// The arm of `a` (its model, stick, base and joint limits), errors named by `key`.
  static std::unique_ptr<Arm> make(const ArmConfig& a, const std::string& key);
  /// Its first joints q0 for its tip on the tool's `point`: the real arm's measured ones
  /// (which must put it there), the config's, or solved (reach).
  void place(const ArmConfig& a, const std::string& key, size_t tool, const Eigen::Vector3d& point,
             const ArmDriverFactory& drivers);
  /// Damped least squares on the tip's pose: at the point, the stick pointing down (-z of c),
  /// its flange leaning back toward the arm's base by a.tilt; from several elbow-up seeds, the
  /// solution farthest from the joint limits.
  Eigen::VectorXd reach(const ArmConfig& a, const std::string& key, size_t tool, const Eigen::Vector3d& point) const;
};

namespace {

/// The Viper model `model` (viper850 | viper650) with its link offsets and its display name,
/// or refused naming `key`.
std::unique_ptr<vpViper> make_viper(const std::string& model, const std::string& key, Eigen::Vector3d* links = nullptr,
                                    std::string* name = nullptr) {
  const auto made = [&](auto m, const char* display) -> std::unique_ptr<vpViper> {
    if (links) *links = m->links();
    if (name) *name = display;
    return m;
  };
  if (model == "viper850") return made(std::make_unique<WithLinks<vpViper850>>(), "Viper 850");
  MSM_CHECK_ARG(model == "viper650", key, ": viper850 | viper650, got '", model, "'");
  return made(std::make_unique<WithLinks<vpViper650>>(), "Viper 650");
}

Eigen::VectorXd joint_vector(const vpColVector& v) {
  Eigen::VectorXd q(v.size());
  for (unsigned j = 0; j < v.size(); ++j) q[j] = v[j];
  return q;
}

/// q0 plus one calibration offset (up to 0.15 rad on the first three joints, 0.5 rad on the
/// wrist's), drawn from `unit`, within [qmin, qmax].
Eigen::VectorXd calibration_offset(const Eigen::VectorXd& q0, const Eigen::VectorXd& qmin, const Eigen::VectorXd& qmax,
                                   std::mt19937& rng, std::uniform_real_distribution<double>& unit) {
  Eigen::VectorXd q = q0;
  for (int j = 0; j < 6; ++j) q[j] += (j < 3 ? 0.15 : 0.5) * unit(rng);
  return q.cwiseMax(qmin).cwiseMin(qmax);
}

}  // namespace

Eigen::Matrix4d viper_flange_pose(const std::string& model, const Eigen::VectorXd& q) {
  MSM_CHECK_ARG(q.size() == 6 && q.allFinite(), "viper_flange_pose: 6 finite joints are needed, got ", q.size());
  vpHomogeneousMatrix fMe;
  make_viper(model, "viper_flange_pose: model")->get_fMe(to_visp(q), fMe);
  return to_eigen(fMe);
}

std::vector<Eigen::VectorXd> calibration_joint_poses(const std::string& model, const Eigen::VectorXd& q0, int poses,
                                                     unsigned seed) {
  MSM_CHECK_ARG(poses >= 1, "calibration_joint_poses: poses must be >= 1, got ", poses);
  MSM_CHECK_ARG(q0.size() == 6 && q0.allFinite(), "calibration_joint_poses: 6 finite joints are needed, got ",
                q0.size());
  const std::unique_ptr<vpViper> viper = make_viper(model, "calibration_joint_poses: model");
  const Eigen::VectorXd qmin = joint_vector(viper->getJointMin()), qmax = joint_vector(viper->getJointMax());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k < poses; ++k) out.push_back(calibration_offset(q0, qmin, qmax, rng, unit));
  return out;
}

std::unique_ptr<ViperArms::Arm> ViperArms::Arm::make(const ArmConfig& a, const std::string& key) {
  auto arm = std::make_unique<Arm>();
  arm->model = make_viper(a.model, key + ".model", &arm->links, &arm->name);
  MSM_CHECK_ARG(a.stick > 0, key, ".stick must be > 0 m, got ", a.stick);
  vpHomogeneousMatrix eMt;  // the stick along the flange's z
  eMt[2][3] = a.stick;
  arm->model->set_eMc(eMt);
  if (!a.base_file.empty()) {
    arm->cMf = read_base(a.base_file, key);
  } else {
    arm->cMf.setIdentity();
    const double angle = a.rotation.norm();
    if (angle > 0) arm->cMf.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, a.rotation / angle).toRotationMatrix();
    arm->cMf.topRightCorner<3, 1>() = a.position;
  }
  arm->fMc = arm->cMf.inverse();
  arm->qmin = joint_vector(arm->model->getJointMin());
  arm->qmax = joint_vector(arm->model->getJointMax());
  return arm;
}

void ViperArms::Arm::place(const ArmConfig& a, const std::string& key, size_t tool, const Eigen::Vector3d& point,
                           const ArmDriverFactory& drivers) {
  if (drivers) {  // the arm is where it is: its tip must already be on the tool's point
    driver = drivers(a, key);
    MSM_CHECK_ARG(driver != nullptr, key, ": no driver opened for the ", name);
    q0 = driver->joints();
    const double off = (tip_c(q0) - point).norm();
    MSM_CHECK_ARG(off < 5e-3, key, ": the ", name, "'s tip (its measured joints, base ",
                  cMf.topRightCorner<3, 1>().transpose(), ") is ", 1e3 * off, " mm from tool ", tool, "'s point (",
                  point.transpose(), "): grasp the object there first, or correct tools.points or the base");
  } else if (a.joints.size()) {
    MSM_CHECK_ARG(a.joints.size() == 6, key, ".joints: 6 values are needed, got ", a.joints.size());
    for (int j = 0; j < 6; ++j)
      MSM_CHECK_ARG(a.joints[j] >= qmin[j] && a.joints[j] <= qmax[j], key, ".joints[", j, "] = ", a.joints[j],
                    " rad is outside the ", name, "'s limits [", qmin[j], ", ", qmax[j], "]");
    q0 = a.joints;
    const double off = (tip_c(q0) - point).norm();
    MSM_CHECK_ARG(off < 1e-3, key, ".joints put the ", name, "'s tip ", 1e3 * off, " mm from tool ", tool, "'s point (",
                  point.transpose(), ")");
  } else {
    q0 = reach(a, key, tool, point);
  }
  q = q0;
}

Eigen::VectorXd ViperArms::Arm::reach(const ArmConfig& a, const std::string& key, size_t tool,
                                      const Eigen::Vector3d& point) const {
  // Damped least squares on the tip's pose: at the point, the stick pointing down (-z of
  // c), its flange leaning back toward the arm's base by `tilt`.
  Eigen::Vector3d toward = cMf.topRightCorner<3, 1>() - point;
  toward.z() = 0;
  toward = toward.norm() > 1e-9 ? Eigen::Vector3d(toward.normalized()) : Eigen::Vector3d::UnitX();
  const double tilt = a.tilt * 3.14159265358979323846 / 180;
  const Eigen::Vector3d z = -std::cos(tilt) * Eigen::Vector3d::UnitZ() - std::sin(tilt) * toward;  // flange to tip
  const Eigen::Vector3d fz = fMc.topLeftCorner<3, 3>() * z;  // the stick's direction in f
  const Eigen::Vector3d fp = (fMc * point.homogeneous()).head<3>();
  // From several elbow-up seeds; of the solutions, the one farthest from the joint limits.
  const auto solve = [&](Eigen::VectorXd q) {
    for (int it = 0; it < 300; ++it) {
      const Eigen::Matrix4d fMt = tip_pose_f(q);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = fp - fMt.topRightCorner<3, 1>();
      e.tail<3>() = fMt.block<3, 1>(0, 2).cross(fz);  // the stick's direction; its roll is free
      if (e.norm() < 1e-12) break;
      const Eigen::Matrix<double, 6, 6> J = jacobian_f(q);
      const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
      q += 0.5 * J.transpose() * JJt.ldlt().solve(e);
      q = q.cwiseMax(qmin).cwiseMin(qmax);
    }
    return q;
  };
  const auto pose_error = [&](const Eigen::VectorXd& q) {
    const Eigen::Matrix4d fMt = tip_pose_f(q);
    return (fp - fMt.topRightCorner<3, 1>()).norm() + 0.1 * (fMt.block<3, 1>(0, 2) - fz).norm();
  };
  const auto margin = [&](const Eigen::VectorXd& q) { return std::min((q - qmin).minCoeff(), (qmax - q).minCoeff()); };
  Eigen::VectorXd q;
  double best_error = std::numeric_limits<double>::infinity(), best_margin = -1;
  for (double q2 : {-0.5, -1.0})
    for (double q3 : {3.0, 2.5})
      for (double q4 : {0.0, 3.0, -3.0})
        for (double q5 : {1.0, -1.0}) {
          Eigen::VectorXd seed(6);
          seed << std::atan2(fp.y(), fp.x()), q2, q3, q4, q5, 0;
          const Eigen::VectorXd found = solve(seed);
          const double err = pose_error(found), m = margin(found);
          const bool exact = err < 1e-9, best_exact = best_error < 1e-9;
          if ((exact && (!best_exact || m > best_margin)) || (!exact && !best_exact && err < best_error)) {
            q = found;
            best_error = err;
            best_margin = m;
          }
        }
  const double short_by = (tip_c(q) - point).norm();
  MSM_CHECK_ARG(short_by < 1e-3, key, ": the ", name, " (base at ", cMf.topRightCorner<3, 1>().transpose(), ", stick ",
                a.stick, " m) cannot reach tool ", tool, "'s point (", point.transpose(), ") with its stick ", a.tilt,
                " degrees from the vertical: ", 1e3 * short_by, " mm short; move its base or give robots.arms[", tool,
                "].joints");
  return q;
}

ViperArms::ViperArms(std::shared_ptr<Robot> tools, std::vector<ArmConfig> arms, const Eigen::Matrix3Xd& grasp,
                     double period, double max_joint_speed, const ArmDriverFactory& drivers)
    : tools_(std::move(tools)), period_(period), max_joint_speed_(max_joint_speed) {
  MSM_CHECK_ARG(drivers || tools_ != nullptr, "robots.type viper: the simulated arms need the tools they move");
  MSM_CHECK_ARG(!arms.empty() && static_cast<Eigen::Index>(arms.size()) == grasp.cols(),
                "robots.arms: one arm per "
                "tool is needed (",
                grasp.cols(), " tools, ", arms.size(), " arms)");
  MSM_CHECK_ARG(period_ > 0 && max_joint_speed_ > 0, "robots.max_joint_speed must be > 0 rad/s, got ",
                max_joint_speed_);
  for (size_t i = 0; i < arms.size(); ++i) {
    const ArmConfig& a = arms[i];
    const std::string key = "robots.arms[" + std::to_string(i) + "]";
    std::unique_ptr<Arm> arm = Arm::make(a, key);
    arm->place(a, key, i, grasp.col(static_cast<Eigen::Index>(i)), drivers);
    arms_.push_back(std::move(arm));
  }
  MSM_CHECK_ARG(!tools_ || tools_->num_tools() == num_tools(), "robots.arms: ", num_tools(), " arms for ",
                tools_->num_tools(), " tools of the simulated world");
}

ViperArms::~ViperArms() { stop_drivers(); }

void ViperArms::stop_drivers() {
  for (auto& a : arms_)
    if (a->driver) a->driver->stop();
}

void ViperArms::stop(double t) {
  if (hardware()) {
    stop_drivers();  // every arm, at once
    if (tools_) tools_->stop(t);
  } else {
    Robot::stop(t);  // the simulated arms: a zero twist, integrated like any other
  }
}

bool ViperArms::hardware() const { return !arms_.empty() && arms_.front()->driver != nullptr; }

int ViperArms::num_tools() const { return static_cast<int>(arms_.size()); }

void ViperArms::send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double t) {
  MSM_CHECK_SIZE("ViperArms.send twists", twists.rows(), twists.cols(), 3, num_tools());
  MSM_CHECK_ARG(twists.allFinite(), "ViperArms.send: non-finite twist refused");
  Eigen::Matrix3Xd real(3, num_tools());
  bool speed_limited = false, joint_limited = false;
  for (int i = 0; i < num_tools(); ++i) {
    Arm& a = *arms_[static_cast<size_t>(i)];
    if (a.driver) a.q = a.driver->joints();                               // the real arm: where it is now
    Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();  // the tip's twist in f, no rotation
    v.head<3>() = a.fMc.topLeftCorner<3, 3>() * twists.col(i);
    Eigen::VectorXd qdot = Eigen::VectorXd::Zero(6);
    if (v.head<3>().squaredNorm() > 0) {
      Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(a.jacobian_f(a.q), Eigen::ComputeFullU | Eigen::ComputeFullV);
      svd.setThreshold(1e-6);
      qdot = svd.solve(v);
    }
    const double fastest = qdot.cwiseAbs().maxCoeff();
    if (fastest > max_joint_speed_) {  // one factor for every joint: the tip's direction kept
      qdot *= max_joint_speed_ / fastest;
      speed_limited = true;
    }
    // The joint limits: the whole joint motion scaled so that no joint passes its limit (the
    // first to reach it stops there), so the tip's direction is kept and never sped up.
    double reach = 1;
    for (int j = 0; j < 6; ++j) {
      const double step = period_ * qdot[j];
      if (step > 0) reach = std::min(reach, (a.qmax[j] - a.q[j]) / step);
      if (step < 0) reach = std::min(reach, (a.qmin[j] - a.q[j]) / step);
    }
    reach = std::max(0.0, reach);
    joint_limited |= reach < 1;
    if (a.driver) {  // the arm moves by itself until the next period
      a.driver->joint_velocity(reach * qdot);
      real.col(i) = a.cMf.topLeftCorner<3, 3>() * (a.jacobian_f(a.q).topRows<3>() * (reach * qdot));
      continue;
    }
    const Eigen::VectorXd q = (a.q + reach * period_ * qdot).cwiseMax(a.qmin).cwiseMin(a.qmax);
    real.col(i) = (a.tip_c(q) - a.tip_c(a.q)) / period_;
    a.q = q;
  }
  events_.speed_limited += speed_limited;
  events_.joint_limited += joint_limited;
  if (tools_) tools_->send(real, t);
}

Eigen::Matrix3Xd ViperArms::tool_poses() const {
  Eigen::Matrix3Xd p(3, num_tools());
  for (int i = 0; i < num_tools(); ++i) {
    const Arm& a = *arms_[static_cast<size_t>(i)];
    p.col(i) = a.tip_c(a.driver ? a.driver->joints() : a.q);
  }
  return p;
}

Eigen::Matrix3Xd ViperArms::tool_forces() const { return tools_ ? tools_->tool_forces() : Eigen::Matrix3Xd(); }

void ViperArms::reset() {
  for (auto& a : arms_) a->q = a->driver ? a->driver->joints() : a->q0;  // a real arm stays where it is
  events_ = ArmEvents{};
}

Eigen::Matrix4d ViperArms::flange_pose(int i, const Eigen::VectorXd& q) const {
  vpHomogeneousMatrix fMe;
  arms_.at(static_cast<size_t>(i))->model->get_fMe(to_visp(q), fMe);
  return to_eigen(fMe);
}

const Eigen::Matrix4d& ViperArms::base(int i) const { return arms_.at(static_cast<size_t>(i))->cMf; }

void ViperArms::calibration_session(int i, const Eigen::Matrix4d& eMo, int poses, double noise_m, double noise_rad,
                                    unsigned seed, std::vector<Eigen::Matrix4d>& fMe,
                                    std::vector<Eigen::Matrix4d>& cMo) const {
  MSM_CHECK_ARG(poses >= 1, "calibration session: poses must be >= 1, got ", poses);
  const Arm& a = *arms_.at(static_cast<size_t>(i));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::normal_distribution<double> gauss(0, 1);
  fMe.clear();
  cMo.clear();
  for (int k = 0; k < poses; ++k) {
    const Eigen::VectorXd q = calibration_offset(a.q0, a.qmin, a.qmax, rng, unit);
    const Eigen::Matrix4d f = flange_pose(i, q);
    Eigen::Matrix4d c = a.cMf * f * eMo;
    const Eigen::Vector3d w(noise_rad * gauss(rng), noise_rad * gauss(rng), noise_rad * gauss(rng));
    if (w.norm() > 0)
      c.topLeftCorner<3, 3>() =
          Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * c.topLeftCorner<3, 3>();
    c.topRightCorner<3, 1>() += noise_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    fMe.push_back(f);
    cMo.push_back(c);
  }
}

std::vector<ArmStatus> ViperArms::arm_status() const {
  std::vector<ArmStatus> out;
  for (const auto& a : arms_) {
    ArmStatus s;
    const Eigen::Matrix<double, 6, 6> J = a->jacobian_f(a->q);
    const Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix<double, 6, 1> sv = svd.singularValues();
    s.condition = sv[5] > 0 ? sv[0] / sv[5] : std::numeric_limits<double>::infinity();
    // The directions toward the limits, for a tip velocity u (control frame): the joints move
    // at qdot = J^+ [R_fc u; 0] (as send() commands them), so along the columns of
    // G = J^+[:, :3] R_fc; the worst joint's margin shrinks along -/+ its row, the condition
    // number grows along its gradient (finite differences over 0.1 mm of tip motion).
    const Eigen::Matrix<double, 6, 3> G = svd.solve(Eigen::Matrix<double, 6, 3>(
        (Eigen::Matrix<double, 6, 3>() << a->fMc.topLeftCorner<3, 3>(), Eigen::Matrix3d::Zero()).finished()));
    int worst = 0;
    double margin = std::numeric_limits<double>::infinity(), side = 0;
    for (int j = 0; j < 6; ++j) {
      if (a->q[j] - a->qmin[j] < margin) margin = a->q[j] - a->qmin[j], worst = j, side = 1;   // grows with q_j
      if (a->qmax[j] - a->q[j] < margin) margin = a->qmax[j] - a->q[j], worst = j, side = -1;  // shrinks with q_j
    }
    s.joint_margin = margin;
    const Eigen::Vector3d shrink = -side * G.row(worst).transpose();
    if (shrink.norm() > 0) s.toward_joint_limit = shrink.normalized();
    const double h = 1e-4;
    Eigen::Vector3d grow;
    for (int k = 0; k < 3; ++k) grow[k] = (condition_number(a->jacobian_f(a->q + h * G.col(k))) - s.condition) / h;
    if (grow.allFinite() && grow.norm() > 0) s.toward_singularity = grow.normalized();
    // Base, shoulder (joint 2's axis), elbow (joint 3's), wrist, flange, by ViSP's Viper
    // kinematics (fMw: the shoulder a1, d1 turned by q1, the upper arm a2 by q2 in its vertical
    // plane); the stick, thin and meeting the other at the object, is not a link.
    vpHomogeneousMatrix fMw, fMe;
    a->model->get_fMw(to_visp(a->q), fMw);
    a->model->get_fMe(to_visp(a->q), fMe);
    const double c1 = std::cos(a->q[0]), s1 = std::sin(a->q[0]), reach = a->links[0] + a->links[2] * std::cos(a->q[1]);
    const Eigen::Vector3d shoulder(a->links[0] * c1, a->links[0] * s1, a->links[1]);
    const Eigen::Vector3d elbow(reach * c1, reach * s1, a->links[1] - a->links[2] * std::sin(a->q[1]));
    const Eigen::Vector3d f_points[] = {Eigen::Vector3d::Zero(), shoulder, elbow, to_eigen(fMw).col(3).head<3>(),
                                        to_eigen(fMe).col(3).head<3>()};
    s.chain.resize(3, 5);
    for (int k = 0; k < 5; ++k) s.chain.col(k) = (a->cMf * f_points[k].homogeneous()).head<3>();
    out.push_back(std::move(s));
  }
  return out;
}

Eigen::VectorXd ViperArms::joints(int i) const { return arms_.at(static_cast<size_t>(i))->q; }

Eigen::Vector3d ViperArms::tip(int i, const Eigen::VectorXd& q) const {
  return arms_.at(static_cast<size_t>(i))->tip_c(q);
}

Eigen::Matrix<double, 3, 6> ViperArms::tip_jacobian(int i, const Eigen::VectorXd& q) const {
  const Arm& a = *arms_.at(static_cast<size_t>(i));
  return a.cMf.topLeftCorner<3, 3>() * a.jacobian_f(q).topRows<3>();
}

}  // namespace msm
