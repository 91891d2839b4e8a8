#pragma once
/// @file The controller interface shared by the proposed approach, the baselines and the
/// shape controllers, and the proposed approach (PA) itself, (3.70).
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "msm/jacobian/deformation_jacobian.hpp"
#include "msm/model/model.hpp"

namespace msm {

/// What the camera gives at the start of a control period.
struct Measurement {
  double time = 0;            ///< s
  Eigen::Matrix3Xd features;  ///< 3 x Q measured feature positions, m, control (camera) frame
};

/// Per-period diagnostics of a controller (NaN / -1 when not applicable).
struct ControllerDiagnostics {
  int rank = -1;                                                  ///< rank of A
  double sigma_min = std::numeric_limits<double>::quiet_NaN();    ///< smallest singular value of A
  double condition = std::numeric_limits<double>::quiet_NaN();    ///< condition number of A
  Eigen::MatrixXd A_pinv;  ///< the (damped) pseudo-inverse used, (dim M) x (dim Q); empty if none
};

/// A controller turns measurements into tool velocities, one control period at a time:
///   u = update(measurement)  -> 3 x M tool velocities (m/s) for the coming period
///   applied(u_sent)          -> what was really sent (after saturation; zero on a fault)
/// It never sees the plant's state. Targets are set with set_target (3 x Q, m).
class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  virtual int num_tools() const = 0;
  virtual int num_features() const = 0;
  virtual void set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) = 0;
  virtual Eigen::Matrix3Xd update(const Measurement& measurement) = 0;
  virtual void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) = 0;
  virtual ControllerDiagnostics diagnostics() const { return {}; }
};

struct PAOptions {
  double gain = 0.9;          ///< lambda of (3.70), 1/s
  bool feedforward = true;    ///< include -A^+ b (off: the ablation of Fig. 3.24)
  double pinv_damping = 0.0;  ///< mu of the damped pseudo-inverse A^T (A A^T + mu^2 I)^-1 (0: Moore-Penrose)
  double pinv_rel_tol = 1e-6; ///< singular values below rel_tol * sigma_max are dropped (mu = 0)
  JacobianOptions jacobian;   ///< rho (sub-steps per period), locality, threads
  bool finite_difference = false;  ///< A and b by finite differences of the model (ablation "pa_fd")
  /// A and b predict over this many control periods (rho x prediction_periods model steps)
  /// while the command is still recomputed every period. 1 is the thesis's (3.70); more is
  /// our extension for tools far from the features, where the one-period response is too
  /// small to invert (docs/comparison.md).
  int prediction_periods = 1;
};

/// The proposed approach (3.70): u = -lambda A^+ (x_f - x_f*) - A^+ b, with A and b from the
/// controller's own MSM (tangent rollout). The model is advanced with the commands actually
/// applied (applied()) and never reads the plant.
class ProposedController : public Controller {
 public:
  /// `model` has the tools as its manipulated nodes; `features` are its feature nodes.
  ProposedController(std::shared_ptr<const Model> model, std::vector<int> features, PAOptions options = {});

  std::string name() const override {
    return options_.finite_difference ? "pa_fd" : options_.feedforward ? "pa" : "pa_no_b";
  }
  int num_tools() const override { return model_->num_manipulated(); }
  int num_features() const override { return static_cast<int>(features_.size()); }
  void set_target(const Eigen::Ref<const Eigen::Matrix3Xd>& target) override;
  Eigen::Matrix3Xd update(const Measurement& measurement) override;
  void applied(const Eigen::Ref<const Eigen::Matrix3Xd>& u) override;
  ControllerDiagnostics diagnostics() const override { return diag_; }

  const Model& model() const { return *model_; }
  const Data& data() const { return data_; }
  /// Constraint forces f_c (4.6)-(4.7) on the model (N, 3 x N), held until replaced: the
  /// hook through which perception corrects the model.
  void set_constraint_forces(const Eigen::Ref<const Eigen::Matrix3Xd>& f) { data_.set_external_force(f); }

 private:
  std::shared_ptr<const Model> model_;
  Data data_;
  std::vector<int> features_;
  PAOptions options_;
  TangentJacobian jacobian_;
  Eigen::Matrix3Xd target_;
  bool has_target_ = false;
  ControllerDiagnostics diag_;
};

/// (Damped) pseudo-inverse of A by SVD: sigma / (sigma^2 + mu^2) on each singular value,
/// singular values below rel_tol * sigma_max treated as zero when mu == 0.
Eigen::MatrixXd pseudo_inverse(const Eigen::Ref<const Eigen::MatrixXd>& A, double mu = 0.0, double rel_tol = 1e-6);

/// Smallest eigenvalue of the symmetric part of A_true A^+: the sufficient stability
/// condition (3.72) holds when it is > 0 (A^+ A_true for an under-actuated system).
double stability_margin(const Eigen::Ref<const Eigen::MatrixXd>& A_true, const Eigen::Ref<const Eigen::MatrixXd>& A_pinv);

}  // namespace msm
