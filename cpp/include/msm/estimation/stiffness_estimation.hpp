#pragma once
/// @file Stiffness and damping estimation of thesis 4.1.2 (the msm_estimate app).
///
/// A deformation of the object is recorded (its surface seen at every step; in simulation the
/// plant's own nodes, so the correspondences of (4.1) are exact). The model, a homogeneous
/// MSM on the same mesh, is run beside it:
///  - vision-based: a share of the surface nodes (distribution y_n: n held per free one,
///    spread over the surface) and the tools' nodes are held on the record; the other,
///    free, surface nodes move by the model (3.3);
///  - force-based: the tools' forces (the force sensor's) are applied to the model's tool
///    nodes, which move freely; every other surface node is free.
/// At every recorded step the error (4.1), E = 1 / (2 w) sum |x_bar - p|^2 over the w free
/// surface nodes, of the model's one-step prediction x_bar (4.2) is minimised over K =
/// diag(kx, ky, kz) by `updates_per_step` updates (4.3); the model then takes the step with
/// the new K, and D by (4.4) when damping_rule.
///
/// Two notes (docs/perception.md). (4.2) as printed multiplies by (p - x_bar); the gradient of
/// (4.1) has (x_bar - p): with the printed sign a model that lags the object would get
/// softer. We use the gradient. And the thesis's rate 0.5 has units it does not give; x_bar
/// is linear in each k_a over one step, so E is a quadratic whose curvature H_a is known: each
/// update is k_a -= learning_rate dE/dk_a / sum H_a, the curvature summed over the steps so
/// far (the steps averaged: one step's motion alone is too small to fix K).
/// With position constraints only and no load, a homogeneous MSM's rest shape does not depend
/// on a common factor of K: the vision-based estimate learns from the object's motion (the
/// transients between steps), not from its shapes at rest.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "msm/model/model.hpp"

namespace msm {

/// A recorded deformation, one entry per step of dt.
struct DeformationRecord {
  double dt = 0;                              ///< s between two records (the model's step)
  std::vector<int> tools;                     ///< nodes the tools hold (their forces are measured)
  std::vector<int> fixed;                     ///< nodes held still (clamped to the support)
  std::vector<Eigen::Matrix3Xd> positions;    ///< per record: every node seen (3 x N, m), the first at rest
  std::vector<Eigen::Matrix3Xd> tool_forces;  ///< per step (positions.size() - 1): force of each tool on the object, N
};

/// The deformation of `plant` (an MSM whose manipulated nodes are the tools) driven by one
/// tool command (3 x M, m/s) per step of plant.dt(): positions after each step, and the force
/// each tool applies during it (the force that moves the tool's node, a mass of the object,
/// along the tool's path by (3.3): what a force sensor at the tool reads).
DeformationRecord record_deformation(const Model& plant, const std::vector<Eigen::Matrix3Xd>& commands);

/// The record of `plant_mesh`'s nodes seen at the nodes of another mesh of the object (the
/// model's): each model node moves as the plant node nearest to it at rest does (the
/// correspondences of (4.1)); a model node is fixed when its plant node is, a tool's is the
/// model node nearest each plant tool node (those sharing one have their forces summed).
DeformationRecord observe_on(const DeformationRecord& plant_record, const Mesh& plant_mesh, const Mesh& model_mesh);

/// The commands of the thesis's sequence of growing deformations: each tool moves at
/// constant speed to `displacement` (3 x M, m) over `steps` steps of dt.
std::vector<Eigen::Matrix3Xd> ramp_commands(const Eigen::Matrix3Xd& displacement, int steps, double dt);

struct StiffnessEstimationOptions {
  std::string method = "vision";  ///< vision | force
  int distribution = 2;           ///< y_n (vision): n surface nodes held per free one, n >= 1
  double learning_rate = 0.5;     ///< (4.3)'s rate, on the curvature summed over the steps so far, in (0, 1]
  int updates_per_step = 5;       ///< updates (4.3) per recorded step (the thesis: 5 to 10)
  bool damping_rule = true;       ///< D = 2 sqrt(m k_max) (4.4) with every new K; else D held
  double min_stiffness = 1e-3;    ///< N/m: K is kept in [min_stiffness, the largest K stable at dt]
  /// The compared nodes start every step where they were seen (the error of one step's
  /// motion, an equation-error fit); false: they move by the model alone from the start (the
  /// thesis's wording), and the one-step gradient then ignores what K did to their state.
  bool reseat = true;
};

/// Checks the options (messages name the option).
void check_estimation_options(const StiffnessEstimationOptions& o);

/// The free (compared) surface nodes of distribution y_n: every (n + 1)-th surface node in the
/// order of a sweep of the surface, `exclude` (tools, fixed) left out.
std::vector<int> free_surface_nodes(const Mesh& mesh, int distribution, const std::vector<int>& exclude);

/// E (4.1) of the one-step prediction of `model` from `data` (its manipulated nodes moved by
/// `u`, 3 x M) against `target` (3 x N) over `points`, with its gradient (4.2) over (kx, ky, kz)
/// and the curvature of E along each (E is quadratic in each k_a over one step, D held).
/// The model must be homogeneous (one K for every spring).
double one_step_error(const Model& model, const Data& data, const Eigen::Ref<const Eigen::Matrix3Xd>& u,
                      const std::vector<int>& points, const Eigen::Matrix3Xd& target,
                      Eigen::Vector3d* gradient = nullptr, Eigen::Vector3d* curvature = nullptr);

struct StiffnessEstimate {
  std::vector<Eigen::Vector3d> stiffness;  ///< K after each recorded step, N/m
  std::vector<double> error;               ///< E (4.1) of each step before its updates, m^2
  Eigen::Vector3d final_stiffness = Eigen::Vector3d::Zero();
  double damping = 0;               ///< D by (4.4) from the final K, N s/m
  double max_stable_stiffness = 0;  ///< the bound K was kept under, N/m
  int free_points = 0, held_points = 0;
  /// The curvature of E summed over the record along each k_a; 0 where the record says
  /// nothing of k_a (no step deformed the springs along it), which then keeps its start.
  Eigen::Vector3d curvature = Eigen::Vector3d::Zero();
  bool identified() const { return (curvature.array() > 0).all(); }
};

/// Estimates K (and D by (4.4)) on `mesh` from `start` (its K the initial guess; its mass,
/// damping and dt... the model's; dt is the record's) over `record`. Throws
/// std::invalid_argument naming the problem (sizes, options, a non-homogeneous start).
StiffnessEstimate estimate_stiffness(const Mesh& mesh, const ModelParams& start, const DeformationRecord& record,
                                     const StiffnessEstimationOptions& options = {});

}  // namespace msm
