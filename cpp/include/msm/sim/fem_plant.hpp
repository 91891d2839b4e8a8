#pragma once
/// @file A plant of other physics than the model's: a volumetric finite-element object
/// (corotational linear elasticity on linear tetrahedra, lumped masses, Rayleigh damping),
/// with gravity, a table with Coulomb friction and tools that hold patches of nodes.
///
/// Per tetrahedron e with rest edge matrix D_m and volume V: F = D_s D_m^-1, R its polar
/// rotation (Newton's iteration), the strain
/// eps = sym(R^T F) - I and the first Piola stress P = R (2 mu eps + lambda tr(eps) I),
/// the gradient of the energy V (mu |eps|^2 + lambda/2 tr(eps)^2); the nodal forces are
/// -V P D_m^-T. Rayleigh damping C = alpha M + beta K adds alpha m v per node and
/// beta R (2 mu sym(R^T Fdot) + lambda tr(R^T Fdot) I) to P, Fdot = D_v D_m^-1.
/// Stepping is symplectic Euler: v += dt M^-1 f(x, v), then the kinematic nodes and the
/// table contact set v, then x += dt v. Written here (not an engine) so that the plant is an
/// Eigen-only, tested, deterministic part of the simulated cell; docs/numerics.md says why.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "msm/core/keys.hpp"
#include "msm/model/mesh.hpp"
#include "msm/model/model.hpp"
#include "msm/sim/plant.hpp"

namespace msm {

/// An isotropic linear-elastic material with Rayleigh damping. Defaults: a very soft
/// polyurethane foam (the thesis's MSM, k = 13 N/m on ~1 cm springs, is as soft: k ~ E l).
/// Stiffness-proportional damping shrinks the explicit step (fem_max_stable_time_step):
/// keep beta well under the step.
struct FemMaterial {
  double young = 5.0e3;         ///< Young's modulus E, Pa
  double poisson = 0.3;         ///< Poisson's ratio nu, in [0, 0.5)
  double density = 200.0;       ///< kg/m^3
  double rayleigh_alpha = 5.0;  ///< mass-proportional damping, 1/s
  double rayleigh_beta = 0.0;   ///< stiffness-proportional damping, s

  double mu() const;      ///< Lame's second parameter E / (2 (1 + nu)), Pa
  double lambda() const;  ///< Lame's first parameter E nu / ((1 + nu)(1 - 2 nu)), Pa

  /// Its keys, in the order of their YAML section (msm/core/keys.hpp).
  template <typename V>
  static void keys(V& v) {
    v.number("young", &FemMaterial::young, kPositive, "Pa", "fem: Young's modulus E");
    v.number("poisson", &FemMaterial::poisson, {0, 0.4999, false}, "", "fem: Poisson's ratio nu (< 0.5)");
    v.number("density", &FemMaterial::density, kPositive, "kg/m^3", "fem: density (lumped on the nodes)");
    v.custom("rayleigh", "[alpha, beta]", "1/s, s", ">= 0",
             "fem: Rayleigh damping C = alpha M + beta K (beta shrinks the explicit step)");
  }
};

/// Throws std::invalid_argument naming the bad field (E > 0, 0 <= nu <= 0.4999,
/// density > 0, alpha >= 0, beta >= 0, all finite).
void validate(const FemMaterial& material);

/// What the plant does when an element inverts (det F <= 0): end the step with a PlantFault
/// (the state as before it), or give the element the restoring forces of Irving, Teran and
/// Fedkiw's invertible corotated elements (2004) and go on, counting it (PlantMetrics::inversions).
enum class FemInversion { kFault, kRecover };

struct FemParams {
  FemMaterial material;
  FemInversion inversion = FemInversion::kFault;
  double dt = 0;                                      ///< step, s (must be stable)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  ///< m/s^2
  /// A table z = height the free nodes rest on; here `friction` is Coulomb's coefficient mu.
  std::optional<TablePlane> table;
  double settle = 0;  ///< s: at construction (and reset) the plant settles this long, tools still
  /// Threads of the force pass (used only from 2000 elements). 1 by default: the pass runs
  /// every plant step, and a team that waits at a barrier per colour group collapses when
  /// another process holds a core (issue "Robust by default": 504 s against 11 s).
  int threads = 1;
};

/// Largest stable step of the scheme on this mesh and material (10 % margin), s. A mode of
/// angular frequency w and damping c = alpha + beta w^2 is stable iff dt^2 w^2 + 2 dt c < 4;
/// w_max is bounded by Gershgorin on M^-1 K at rest.
double fem_max_stable_time_step(const Mesh& mesh, const FemMaterial& material);
/// Sub-steps n >= 1 such that dt / n is stable.
int fem_stable_substeps(const Mesh& mesh, const FemMaterial& material, double dt);

/// The FEM object as a Plant: the same tools (patches of held nodes), features (nodes),
/// perturbations and fixed nodes as SimulatedPlant.
class FemPlant : public Plant {
 public:
  /// Throws std::invalid_argument naming the problem: a material out of range, a mesh
  /// without tetrahedra, a dt above the largest stable one (named), bad node indices.
  FemPlant(const Mesh& mesh, const FemParams& params, std::vector<std::vector<int>> tools, std::vector<int> features,
           const std::vector<Perturbation>& perturbations = {}, std::vector<int> fixed = {});
  int num_tools() const override { return layout_.num_tools(); }
  int num_features() const override { return static_cast<int>(layout_.features.size()); }
  /// Back to the settled rest state (the mesh's rest shape after params.settle s of gravity).
  void reset() override;
  Eigen::Matrix3Xd features() const override;
  /// Throws PlantFault (state as before the call) on a non-finite state or, with
  /// FemInversion::kFault, an inverted element.
  Eigen::Matrix3Xd step(const Eigen::Matrix3Xd& u, double duration) override;
  PlantMetrics metrics() const override;
  Eigen::Matrix3Xd nodes() const override { return x_; }
  /// Finite differences on the plant: each tool axis moved at 1 mm/s for one period.
  Eigen::MatrixXd true_jacobian(double duration) override;

  const Mesh& mesh() const { return mesh_; }
  const FemParams& params() const { return params_; }
  double time() const { return time_; }
  const Eigen::Matrix3Xd& velocities() const { return v_; }
  const Eigen::VectorXd& masses() const { return mass_; }
  /// Sets positions and velocities (tests, restarts); checked for size and finiteness.
  void set_state(const Eigen::Ref<const Eigen::Matrix3Xd>& x, const Eigen::Ref<const Eigen::Matrix3Xd>& v);
  double kinetic_energy() const;
  /// Elastic energy sum V (mu |eps|^2 + lambda/2 tr(eps)^2), J.
  double elastic_energy() const;
  /// Gravitational potential energy sum -m g . x, J.
  double potential_energy() const;

 private:
  struct State {
    Eigen::Matrix3Xd x, v;
    double time = 0;
    long inversions = 0;
  };
  State state() const { return {x_, v_, time_, inversions_}; }
  void restore(const State& s);
  /// One step; `perturb`: the perturbation points follow their motion (else they are still).
  void one_step(const Eigen::Matrix3Xd& u_held, bool perturb);
  /// Elastic + damping forces into f_; throws PlantFault on
  /// an inverted element (FemInversion::kFault).
  void internal_forces();

 public:
  struct ElementChunk;  ///< a few elements of one colour group side by side, for the force pass (fem_plant.cpp)

 private:
  /// The forces of the inverted element in lane `l` of `ch` (FemInversion::kRecover) into f_.
  void inverted_forces(const ElementChunk& ch, int l, double beta);
  /// The forces of one chunk's elements into f_, its inverted ones by inverted_forces() when
  /// recovering (counted in `recovered`); else returns the inverted lanes as bits (none: 0)
  /// and adds nothing.
  unsigned chunk_forces(const ElementChunk& ch, double beta, int& recovered);

 private:
  Mesh mesh_;
  FemParams params_;
  double mu_, lambda_;
  PlantNodes layout_;
  std::vector<int> fixed_;
  std::vector<Eigen::Matrix3d> dm_inv_;
  std::vector<double> volume_;
  std::vector<int> order_, group_start_;                     ///< elements by colour group (no shared node within one)
  bool overflow_group_ = false;                              ///< the last group shares nodes: run serially
  std::shared_ptr<const std::vector<ElementChunk>> chunks_;  ///< order_ in chunks (immutable rest data)
  std::vector<int> chunk_start_;                             ///< each colour group's first chunk
  Eigen::VectorXd mass_;
  std::vector<unsigned char> kinematic_;  ///< 1: held, fixed or perturbed (velocity prescribed)
  Eigen::Matrix3Xd x_, v_, f_;
  double time_ = 0;
  long inversions_ = 0;   ///< inverted element steps recovered since the settled rest
  bool recover_ = false;  ///< FemInversion::kRecover, once settled (settling refuses an inversion)
  State settled_;
};

}  // namespace msm
