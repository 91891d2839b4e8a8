#include "msm/visp/arms.hpp"

#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpThetaUVector.h>
#include <visp3/robot/vpViper650.h>
#include <visp3/robot/vpViper850.h>

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <fstream>
#include <random>

#include "msm/core/check.hpp"
#include "msm/sim/world.hpp"

namespace msm {

namespace {

Eigen::Matrix4d to_eigen(const vpHomogeneousMatrix& M) {
  Eigen::Matrix4d m;
  for (unsigned i = 0; i < 4; ++i)
    for (unsigned j = 0; j < 4; ++j) m(i, j) = M[i][j];
  return m;
}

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
    MSM_CHECK_ARG(static_cast<bool>(in >> word), key, ".base_file '", path, "': expected 16 numbers (a 4 x 4 cMf), got ", i);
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

}  // namespace

struct ViperArms::Arm {
  std::unique_ptr<vpViper> model;
  Eigen::Matrix4d cMf, fMc;
  Eigen::VectorXd q, q0, qmin, qmax;
  std::string name;

  Eigen::Matrix4d tip_pose_f(const Eigen::VectorXd& joints) const { return to_eigen(model->get_fMc(to_visp(joints))); }
  Eigen::Vector3d tip_c(const Eigen::VectorXd& joints) const {
    return (cMf * tip_pose_f(joints).col(3)).head<3>();
  }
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
};

ViperArms::ViperArms(std::shared_ptr<SimWorld> world, std::vector<ArmConfig> arms, const Eigen::Matrix3Xd& grasp,
                     double period, double max_joint_speed)
    : world_(std::move(world)), period_(period), max_joint_speed_(max_joint_speed) {
  MSM_CHECK_ARG(world_ != nullptr, "robots.type viper: the simulated arms need the simulated world");
  MSM_CHECK_ARG(!arms.empty() && static_cast<Eigen::Index>(arms.size()) == grasp.cols(), "robots.arms: one arm per "
                "tool is needed (", grasp.cols(), " tools, ", arms.size(), " arms)");
  MSM_CHECK_ARG(period_ > 0 && max_joint_speed_ > 0, "robots.max_joint_speed must be > 0 rad/s, got ", max_joint_speed_);
  for (size_t i = 0; i < arms.size(); ++i) {
    const ArmConfig& a = arms[i];
    const std::string key = "robots.arms[" + std::to_string(i) + "]";
    auto arm = std::make_unique<Arm>();
    if (a.model == "viper850") {
      arm->model = std::make_unique<vpViper850>();
      arm->name = "Viper 850";
    } else {
      MSM_CHECK_ARG(a.model == "viper650", key, ".model: viper850 | viper650, got '", a.model, "'");
      arm->model = std::make_unique<vpViper650>();
      arm->name = "Viper 650";
    }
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
    const vpColVector lo = arm->model->getJointMin(), hi = arm->model->getJointMax();
    arm->qmin.resize(6);
    arm->qmax.resize(6);
    for (unsigned j = 0; j < 6; ++j) {
      arm->qmin[j] = lo[j];
      arm->qmax[j] = hi[j];
    }
    const Eigen::Vector3d point = grasp.col(static_cast<Eigen::Index>(i));
    if (a.joints.size()) {
      MSM_CHECK_ARG(a.joints.size() == 6, key, ".joints: 6 values are needed, got ", a.joints.size());
      for (int j = 0; j < 6; ++j)
        MSM_CHECK_ARG(a.joints[j] >= arm->qmin[j] && a.joints[j] <= arm->qmax[j], key, ".joints[", j, "] = ",
                      a.joints[j], " rad is outside the ", arm->name, "'s limits [", arm->qmin[j], ", ", arm->qmax[j], "]");
      arm->q0 = a.joints;
      const double off = (arm->tip_c(arm->q0) - point).norm();
      MSM_CHECK_ARG(off < 1e-3, key, ".joints put the ", arm->name, "'s tip ", 1e3 * off, " mm from tool ", i,
                    "'s point (", point.transpose(), ")");
    } else {
      // Damped least squares on the tip's pose: at the point, the stick pointing down (-z of c).
      Eigen::Matrix3d cRd;
      cRd << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      const Eigen::Matrix3d fRd = arm->fMc.topLeftCorner<3, 3>() * cRd;
      const Eigen::Vector3d fp = (arm->fMc * point.homogeneous()).head<3>();
      Eigen::VectorXd q(6);
      q << std::atan2(fp.y(), fp.x()), -0.5, 3.0, 0, 1.0, 0;  // elbow up, the wrist over the point
      for (int it = 0; it < 300; ++it) {
        const Eigen::Matrix4d fMt = arm->tip_pose_f(q);
        Eigen::Matrix<double, 6, 1> e;
        e.head<3>() = fp - fMt.topRightCorner<3, 1>();
        const Eigen::AngleAxisd err(fRd * fMt.topLeftCorner<3, 3>().transpose());
        e.tail<3>() = err.angle() * err.axis();
        if (e.norm() < 1e-12) break;
        const Eigen::Matrix<double, 6, 6> J = arm->jacobian_f(q);
        const Eigen::Matrix<double, 6, 6> JJt = J * J.transpose() + 1e-6 * Eigen::Matrix<double, 6, 6>::Identity();
        q += 0.5 * J.transpose() * JJt.ldlt().solve(e);
        q = q.cwiseMax(arm->qmin).cwiseMin(arm->qmax);
      }
      arm->q0 = q;
      const double short_by = (arm->tip_c(q) - point).norm();
      MSM_CHECK_ARG(short_by < 1e-3, key, ": the ", arm->name, " (base at ", arm->cMf.topRightCorner<3, 1>().transpose(),
                    ", stick ", a.stick, " m) cannot reach tool ", i, "'s point (", point.transpose(), ") stick down: ",
                    1e3 * short_by, " mm short; move its base or give robots.arms[", i, "].joints");
    }
    arm->q = arm->q0;
    arms_.push_back(std::move(arm));
  }
  MSM_CHECK_ARG(world_->num_tools() == num_tools(), "robots.arms: ", num_tools(), " arms for ", world_->num_tools(),
                " tools of the simulated world");
}

ViperArms::~ViperArms() = default;

int ViperArms::num_tools() const { return static_cast<int>(arms_.size()); }

void ViperArms::send(const Eigen::Ref<const Eigen::Matrix3Xd>& twists, double /*t*/) {
  MSM_CHECK_SIZE("ViperArms.send twists", twists.rows(), twists.cols(), 3, num_tools());
  MSM_CHECK_ARG(twists.allFinite(), "ViperArms.send: non-finite twist refused");
  Eigen::Matrix3Xd real(3, num_tools());
  bool speed_limited = false, joint_limited = false;
  for (int i = 0; i < num_tools(); ++i) {
    Arm& a = *arms_[static_cast<size_t>(i)];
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
    const Eigen::VectorXd wanted = a.q + period_ * qdot;
    const Eigen::VectorXd q = wanted.cwiseMax(a.qmin).cwiseMin(a.qmax);
    joint_limited |= (q - wanted).cwiseAbs().maxCoeff() > 0;
    real.col(i) = (a.tip_c(q) - a.tip_c(a.q)) / period_;
    a.q = q;
  }
  events_.speed_limited += speed_limited;
  events_.joint_limited += joint_limited;
  world_->command(real);
}

Eigen::Matrix3Xd ViperArms::tool_poses() const {
  Eigen::Matrix3Xd p(3, num_tools());
  for (int i = 0; i < num_tools(); ++i) p.col(i) = arms_[static_cast<size_t>(i)]->tip_c(arms_[static_cast<size_t>(i)]->q);
  return p;
}

Eigen::Matrix3Xd ViperArms::tool_forces() const { return world_->plant().metrics().reaction_forces; }

void ViperArms::reset() {
  for (auto& a : arms_) a->q = a->q0;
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
    Eigen::VectorXd q = a.q0;
    for (int j = 0; j < 6; ++j) q[j] += (j < 3 ? 0.15 : 0.5) * unit(rng);
    q = q.cwiseMax(a.qmin).cwiseMin(a.qmax);
    const Eigen::Matrix4d f = flange_pose(i, q);
    Eigen::Matrix4d c = a.cMf * f * eMo;
    const Eigen::Vector3d w(noise_rad * gauss(rng), noise_rad * gauss(rng), noise_rad * gauss(rng));
    if (w.norm() > 0) c.topLeftCorner<3, 3>() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() *
                                                 c.topLeftCorner<3, 3>();
    c.topRightCorner<3, 1>() += noise_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    fMe.push_back(f);
    cMo.push_back(c);
  }
}

Eigen::VectorXd ViperArms::joints(int i) const { return arms_.at(static_cast<size_t>(i))->q; }

Eigen::Vector3d ViperArms::tip(int i, const Eigen::VectorXd& q) const { return arms_.at(static_cast<size_t>(i))->tip_c(q); }

Eigen::Matrix<double, 3, 6> ViperArms::tip_jacobian(int i, const Eigen::VectorXd& q) const {
  const Arm& a = *arms_.at(static_cast<size_t>(i));
  return a.cMf.topLeftCorner<3, 3>() * a.jacobian_f(q).topRows<3>();
}

}  // namespace msm
