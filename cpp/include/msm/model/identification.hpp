#pragma once
/// @file Identification of the model's dynamic parameters from the object's measured response
/// (issue "An honest simulated world"; thesis 4.1.2 estimates the stiffness only, 6.2.1.1
/// names the damping as future work).
///
/// A short excitation of the tools (every tool axis a sine of its own whole number of
/// cycles over the excitation, so that every tool is back where it started, then a still
/// settling phase) is applied to the object and its feature points are measured every
/// period. The model, started from its own rest, is driven by the same commands; its
/// stiffness (a factor on every spring's k), its absolute damping D and its spring damping c
/// are fitted (Levenberg-Marquardt on log-parameters, Eigen's) so that its feature
/// trajectory, displacement from the start, matches the measured one, with the one-period
/// motions weighted in too. Reported: the one-period and the trajectory RMS errors before
/// and after.
#include <Eigen/Core>
#include <vector>

#include "msm/model/model.hpp"

namespace msm {

/// Coarse starting values from the material (documented in docs/numerics.md): the springs
/// store the material's energy under a uniform strain, k = E V / sum_s l_s^2 (V the mesh's
/// volume or area times 1 m, l_s the rest lengths); m = rho V / N per node; D = 2 sqrt(m k)
/// by (4.4); no spring damping. Throws std::invalid_argument on E, rho <= 0.
ModelParams params_from_material(const Mesh& mesh, double young, double density);

/// The excitation: tool l, axis a (index i = 3 l + a) moves at speed sin(2 pi (i + 1) t / T)
/// for t in [0, T) (T = `periods` control periods), so every tool returns to its start;
/// then `settle_periods` still periods. One 3 x M command per period.
std::vector<Eigen::Matrix3Xd> excitation_commands(int num_tools, double speed, int periods, int settle_periods,
                                                  double period, int dim = 3);

struct IdentifyOptions {
  bool fit_stiffness = true;
  bool fit_damping = true;
  bool fit_spring_damping = true;
  double one_period_weight = 3.0;  ///< weight of the one-period motion residuals beside the trajectory's
  int max_iterations = 12;         ///< Levenberg-Marquardt trial steps (each iteration adds a Jacobian)
  double settle = 0.0;             ///< s the model settles (under its gravity) before the excitation
};

struct IdentificationResult {
  ModelParams params;                  ///< the fitted parameters (dt as given)
  double one_period_before = 0, one_period_after = 0;  ///< RMS one-period motion error per point, m
  double trajectory_before = 0, trajectory_after = 0;  ///< RMS displacement error per point, m
  int evaluations = 0;                 ///< model rollouts
};

/// Fits `start`'s stiffness / damping / spring damping (those enabled) so that the model on
/// `mesh` (tools and fixed nodes as given, features at `features`) driven by `commands`
/// (one 3 x M per period of `period` s, each period `substeps_for(params)` model steps of
/// period / that) reproduces `measured` (3 x Q per period, the first taken before the first
/// command: commands.size() + 1 of them). A candidate the scheme cannot step stably at the
/// sub-step of `start` is sub-stepped further. Throws std::invalid_argument on bad sizes.
IdentificationResult identify_dynamics(const Mesh& mesh, const ModelParams& start, const std::vector<int>& tools,
                                       const std::vector<int>& fixed, const std::vector<int>& features, double period,
                                       int steps_per_period, const std::vector<Eigen::Matrix3Xd>& commands,
                                       const std::vector<Eigen::Matrix3Xd>& measured, const IdentifyOptions& options);

}  // namespace msm
