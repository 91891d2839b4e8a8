#include "msm/sim/fem_plant.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <utility>

#include "msm/core/check.hpp"
#include "msm/core/stop.hpp"

namespace msm {

namespace {

/// The rotation of the polar decomposition F = R S (det F > 0), by Newton's iteration
/// R <- (R + R^-T) / 2 from R = F, with R^-T = [r1 x r2, r2 x r0, r0 x r1] / det R:
/// quadratic, three iterations at the strains of a soft object; stops when a step moves R
/// by less than 1e-8 (the strain then errs by ~1e-16).
Eigen::Matrix3d polar_rotation(const Eigen::Matrix3d& F) {
  Eigen::Matrix3d R = F, inv_t;
  for (int it = 0; it < 30; ++it) {
    inv_t.col(0) = R.col(1).cross(R.col(2));
    inv_t.col(1) = R.col(2).cross(R.col(0));
    inv_t.col(2) = R.col(0).cross(R.col(1));
    const Eigen::Matrix3d step = 0.5 * (inv_t / R.col(0).dot(inv_t.col(0)) - R);
    R += step;
    if (step.squaredNorm() < 1e-16) break;
  }
  return R;
}

/// The rotation of an inverted (or flat) element's F = U Sigma V^T with U and V kept proper
/// (Irving, Teran and Fedkiw 2004, "Invertible finite elements"): the smallest singular value
/// takes the sign of det F, so R^T F = V Sigma V^T has a negative stretch and the corotated
/// stress pushes the element back through its flat state. Equal to polar_rotation() for det F > 0.
Eigen::Matrix3d invertible_rotation(const Eigen::Matrix3d& F) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0) U.col(2) *= -1;  // the singular values are sorted: column 2 is the smallest
  if (V.determinant() < 0) V.col(2) *= -1;
  return U * V.transpose();
}

/// Corotated linear stress in the element's frame: 2 mu sym(S - I) + lambda tr(S - I) I for
/// S = R^T F (or, for the damping, of R^T Fdot without the identity).
Eigen::Matrix3d linear_stress(const Eigen::Matrix3d& strain, double mu, double lambda) {
  return 2 * mu * strain + lambda * strain.trace() * Eigen::Matrix3d::Identity();
}

Eigen::Matrix3d symmetric(const Eigen::Matrix3d& m) { return 0.5 * (m + m.transpose()); }

Eigen::Matrix3d edge_matrix(const Eigen::Matrix3Xd& x, const Eigen::Vector4i& t) {
  Eigen::Matrix3d d;
  d.col(0) = x.col(t[1]) - x.col(t[0]);
  d.col(1) = x.col(t[2]) - x.col(t[0]);
  d.col(2) = x.col(t[3]) - x.col(t[0]);
  return d;
}

/// The nodal forces (3 x 4, the element's node order) of the stress P (first Piola, world
/// frame) on an element of rest volume V: -V P D_m^-T on nodes 1..3, minus their sum on 0.
Eigen::Matrix<double, 3, 4> nodal_forces(const Eigen::Matrix3d& P, double volume, const Eigen::Matrix3d& dm_inv) {
  Eigen::Matrix<double, 3, 4> f;
  f.rightCols<3>() = -volume * P * dm_inv.transpose();
  f.col(0) = -f.rightCols<3>().rowwise().sum();
  return f;
}

void scatter(Eigen::Matrix3Xd& f, const Eigen::Vector4i& t, const Eigen::Matrix<double, 3, 4>& local) {
  for (int a = 0; a < 4; ++a) f.col(t[a]) += local.col(a);
}

/// Tetrahedra grouped so that no two of a group share a node (greedy colouring): the force
/// pass runs a group's elements in parallel without races, and every node receives its
/// contributions in the same order whatever the thread count (bitwise reproducible).
/// Returns the element order and the group starts.
std::pair<std::vector<int>, std::vector<int>> colour_elements(const Mesh& mesh) {
  const int T = static_cast<int>(mesh.tetrahedra.cols());
  constexpr int kWords = 4;  // up to 256 colours; beyond, one last group run serially
  std::vector<std::array<std::uint64_t, kWords>> used(static_cast<size_t>(mesh.num_nodes()));
  for (auto& u : used) u.fill(0);
  std::vector<int> colour(static_cast<size_t>(T));
  int colours = 0;
  for (int e = 0; e < T; ++e) {
    std::array<std::uint64_t, kWords> busy{};
    for (int a = 0; a < 4; ++a)
      for (int w = 0; w < kWords; ++w) busy[w] |= used[mesh.tetrahedra(a, e)][w];
    int c = 0;
    while (c < 64 * kWords && (busy[c / 64] >> (c % 64) & 1u)) ++c;
    if (c < 64 * kWords)
      for (int a = 0; a < 4; ++a) used[mesh.tetrahedra(a, e)][c / 64] |= std::uint64_t{1} << (c % 64);
    colour[e] = c;
    colours = std::max(colours, c + 1);
  }
  std::vector<int> order(static_cast<size_t>(T)), start(static_cast<size_t>(colours) + 1, 0);
  for (int e = 0; e < T; ++e) ++start[colour[e] + 1];
  for (int c = 0; c < colours; ++c) start[c + 1] += start[c];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int e = 0; e < T; ++e) order[fill[colour[e]]++] = e;
  return {order, start};
}

/// The force pass runs kLanes elements at once (one SIMD register of doubles with AVX-512;
/// Eigen's fixed arrays compile to what the target has): the same arithmetic as the
/// element-wise helpers above, lane by lane.
constexpr int kLanes = 8;
#if defined(__GNUC__)
#define MSM_LANE_INLINE [[gnu::always_inline]] inline  // whole-chunk code: a call would spill the lanes
#else
#define MSM_LANE_INLINE inline
#endif
using Lane = Eigen::Array<double, kLanes, 1>;

/// A 3 x 3 matrix per lane: a[r][c].
struct Mat3L {
  Lane a[3][3];
};

/// A B, A^T B and A B^T, lane by lane.
MSM_LANE_INLINE Mat3L mul(const Mat3L& A, const Mat3L& B) {
  Mat3L C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C.a[r][c] = A.a[r][0] * B.a[0][c] + A.a[r][1] * B.a[1][c] + A.a[r][2] * B.a[2][c];
  return C;
}
MSM_LANE_INLINE Mat3L mul_tn(const Mat3L& A, const Mat3L& B) {
  Mat3L C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C.a[r][c] = A.a[0][r] * B.a[0][c] + A.a[1][r] * B.a[1][c] + A.a[2][r] * B.a[2][c];
  return C;
}
MSM_LANE_INLINE Mat3L mul_nt(const Mat3L& A, const Mat3L& B) {
  Mat3L C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C.a[r][c] = A.a[r][0] * B.a[c][0] + A.a[r][1] * B.a[c][1] + A.a[r][2] * B.a[c][2];
  return C;
}

/// polar_rotation() lane by lane: each lane iterates until its own step is below the bound.
Mat3L polar_rotation(const Mat3L& F) {
  Mat3L R = F, inv_t;
  Lane active = Lane::Ones();
  for (int it = 0; it < 30; ++it) {
    for (int c = 0; c < 3; ++c) {  // column c of R^-T det R: the cross of the other two columns
      const int p = (c + 1) % 3, q = (c + 2) % 3;
      for (int r = 0; r < 3; ++r) {
        const int r1 = (r + 1) % 3, r2 = (r + 2) % 3;
        inv_t.a[r][c] = R.a[r1][p] * R.a[r2][q] - R.a[r2][p] * R.a[r1][q];
      }
    }
    const Lane det = R.a[0][0] * inv_t.a[0][0] + R.a[1][0] * inv_t.a[1][0] + R.a[2][0] * inv_t.a[2][0];
    const Lane half_inv_det = 0.5 / det;
    Lane moved = Lane::Zero();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        const Lane step = (inv_t.a[r][c] * half_inv_det - 0.5 * R.a[r][c]) * active;
        R.a[r][c] += step;
        moved += step * step;
      }
    active = (moved >= 1e-16).select(active, Lane::Zero());
    if (!(active > 0).any()) break;
  }
  return R;
}

/// linear_stress(sym(m) - I or sym(m)) lane by lane, `identity`: subtract I.
MSM_LANE_INLINE Mat3L linear_stress(const Mat3L& m, double mu, double lambda, bool identity) {
  const Lane trace = m.a[0][0] + m.a[1][1] + m.a[2][2] - (identity ? 3.0 : 0.0);
  Mat3L s;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s.a[r][c] = mu * (m.a[r][c] + m.a[c][r]);
  for (int d = 0; d < 3; ++d) s.a[d][d] += lambda * trace - (identity ? 2 * mu : 0.0);
  return s;
}

}  // namespace

/// kLanes elements of one colour group and their rest data, lane by lane; the lanes past
/// `count` are padding (identity, no volume).
struct FemPlant::ElementChunk {
  int count = 0;
  std::array<int, kLanes> element{};
  std::array<std::array<int, kLanes>, 4> node{};
  Mat3L dm_inv;
  Lane volume = Lane::Zero();
};

namespace {

/// The elements of `order` in chunks of kLanes, each colour group starting a chunk: the chunks
/// and each group's first chunk.
std::pair<std::vector<FemPlant::ElementChunk>, std::vector<int>> chunk_elements(
    const Mesh& mesh, const std::vector<int>& order, const std::vector<int>& group_start,
    const std::vector<Eigen::Matrix3d>& dm_inv, const std::vector<double>& volume) {
  std::vector<FemPlant::ElementChunk> chunks;
  std::vector<int> chunk_start{0};
  for (size_t g = 0; g + 1 < group_start.size(); ++g) {
    for (int k = group_start[g]; k < group_start[g + 1]; k += kLanes) {
      FemPlant::ElementChunk ch;
      ch.count = std::min(kLanes, group_start[g + 1] - k);
      for (int l = 0; l < kLanes; ++l) {
        const int e = order[static_cast<size_t>(k + std::min(l, ch.count - 1))];
        ch.element[l] = e;
        for (int a = 0; a < 4; ++a) ch.node[a][l] = mesh.tetrahedra(a, e);
        const Eigen::Matrix3d m = l < ch.count ? dm_inv[e] : Eigen::Matrix3d::Identity();
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) ch.dm_inv.a[r][c][l] = m(r, c);
        ch.volume[l] = l < ch.count ? volume[e] : 0.0;
      }
      chunks.push_back(ch);
    }
    chunk_start.push_back(static_cast<int>(chunks.size()));
  }
  return {std::move(chunks), std::move(chunk_start)};
}

/// The chunk's edge matrices [x1 - x0, x2 - x0, x3 - x0] at positions (or velocities) x; the
/// padding lanes the identity (`pad`) or zero.
MSM_LANE_INLINE Mat3L edge_matrix(const Eigen::Matrix3Xd& x, const FemPlant::ElementChunk& ch, double pad) {
  Mat3L d;
  for (int l = 0; l < kLanes; ++l) {
    const bool real = l < ch.count;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r)
        d.a[r][c][l] = real ? x(r, ch.node[c + 1][l]) - x(r, ch.node[0][l]) : (r == c ? pad : 0.0);
  }
  return d;
}

MSM_LANE_INLINE Lane determinant(const Mat3L& F) {
  const auto& a = F.a;
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

struct RestElements {
  std::vector<Eigen::Matrix3d> dm_inv;
  std::vector<double> volume;
  Eigen::VectorXd mass;
};

RestElements rest_elements(const Mesh& mesh, const FemMaterial& material) {
  MSM_CHECK_ARG(mesh.dim == 3 && mesh.tetrahedra.cols() > 0,
                "plant.physics fem needs a volumetric mesh (tetrahedra): the object is ", mesh.dim, "D with ",
                mesh.tetrahedra.cols(), " tetrahedra");
  validate(material);
  RestElements r;
  const int T = static_cast<int>(mesh.tetrahedra.cols());
  r.dm_inv.resize(T);
  r.volume.resize(T);
  r.mass = Eigen::VectorXd::Zero(mesh.num_nodes());
  for (int e = 0; e < T; ++e) {
    const Eigen::Vector4i t = mesh.tetrahedra.col(e);
    const Eigen::Matrix3d dm = edge_matrix(mesh.nodes, t);
    r.volume[e] = dm.determinant() / 6.0;
    MSM_CHECK_ARG(r.volume[e] > 0, "fem: tetrahedron ", e, " has volume ", r.volume[e], " m^3 at rest");
    r.dm_inv[e] = dm.inverse();
    for (int a = 0; a < 4; ++a) r.mass[t[a]] += material.density * r.volume[e] / 4;
  }
  for (int n = 0; n < mesh.num_nodes(); ++n)
    MSM_CHECK_ARG(r.mass[n] > 0, "fem: node ", n, " belongs to no tetrahedron");
  return r;
}

}  // namespace

double FemMaterial::mu() const { return young / (2 * (1 + poisson)); }
double FemMaterial::lambda() const { return young * poisson / ((1 + poisson) * (1 - 2 * poisson)); }

void validate(const FemMaterial& m) {
  check_keys(m, "FemMaterial");  // E, nu, density in their declared ranges (plant.* in a config)
  for (const auto& [value, name] : {std::pair{m.rayleigh_alpha, "rayleigh_alpha (mass-proportional damping, 1/s)"},
                                    std::pair{m.rayleigh_beta, "rayleigh_beta (stiffness-proportional damping, s)"}})
    MSM_CHECK_ARG(std::isfinite(value) && value >= 0, "FemMaterial: ", name, " must be >= 0, got ", value);
}

namespace {

/// The largest stable step for elements already set up (the plant's constructor has them).
double max_stable_step(const Mesh& mesh, const RestElements& r, const FemMaterial& material) {
  const double mu = material.mu(), lambda = material.lambda();
  const int N = mesh.num_nodes(), T = static_cast<int>(mesh.tetrahedra.cols());
  // K u at rest (the linear elastic force, R = I), element by element.
  const auto stiffness_times = [&](const Eigen::Matrix3Xd& u) {
    Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, N);
    for (int e = 0; e < T; ++e) {
      const Eigen::Vector4i t = mesh.tetrahedra.col(e);
      const Eigen::Matrix3d grad = edge_matrix(u, t) * r.dm_inv[e];
      scatter(f, t, nodal_forces(linear_stress(symmetric(grad), mu, lambda), r.volume[e], r.dm_inv[e]));
    }
    return Eigen::Matrix3Xd(-f);
  };
  // lambda_max(M^-1 K) by power iteration on M^-1/2 K M^-1/2 from a checkerboard of signs
  // (rich in the highest modes); the Rayleigh quotient approaches it from below, so 5 % is
  // added. Gershgorin's bound max_row sum |K_row| / m caps it.
  const Eigen::RowVectorXd inv_sqrt_m = r.mass.cwiseSqrt().cwiseInverse().transpose();
  Eigen::Matrix3Xd w(3, N);
  for (int n = 0; n < N; ++n)
    for (int i = 0; i < 3; ++i) w(i, n) = ((n * 7 + i * 3) % 5 < 2) ? 1.0 : -1.0;
  w /= w.norm();
  double w2 = 0;
  for (int it = 0; it < 80; ++it) {
    const Eigen::Matrix3Xd z =
        stiffness_times(w.array().rowwise() * inv_sqrt_m.array()).array().rowwise() * inv_sqrt_m.array();
    w2 = (w.array() * z.array()).sum();
    w = z / z.norm();
  }
  w2 *= 1.05;
  Eigen::Matrix3Xd row_sum = Eigen::Matrix3Xd::Zero(3, N);
  for (int e = 0; e < T; ++e) {
    const Eigen::Vector4i t = mesh.tetrahedra.col(e);
    for (int a = 0; a < 4; ++a)
      for (int i = 0; i < 3; ++i) {  // column (a, i) of the element's K
        Eigen::Matrix<double, 3, 4> u = Eigen::Matrix<double, 3, 4>::Zero();
        u(i, a) = 1;
        const Eigen::Matrix3d grad = (u.rightCols<3>().colwise() - u.col(0)) * r.dm_inv[e];
        const Eigen::Matrix<double, 3, 4> f =
            nodal_forces(linear_stress(symmetric(grad), mu, lambda), r.volume[e], r.dm_inv[e]);
        for (int b = 0; b < 4; ++b) row_sum.col(t[b]) += f.col(b).cwiseAbs();  // K symmetric
      }
  }
  double gershgorin = 0;
  for (int n = 0; n < N; ++n) gershgorin = std::max(gershgorin, row_sum.col(n).maxCoeff() / r.mass[n]);
  w2 = std::min(w2, gershgorin);
  // dt^2 w^2 + 2 dt c < 4 with c = alpha + beta w^2, at the largest w.
  const double c = material.rayleigh_alpha + material.rayleigh_beta * w2;
  const double dt = (-c + std::sqrt(c * c + 4 * w2)) / w2;
  return 0.9 * dt;
}

}  // namespace

double fem_max_stable_time_step(const Mesh& mesh, const FemMaterial& material) {
  return max_stable_step(mesh, rest_elements(mesh, material), material);
}

int fem_stable_substeps(const Mesh& mesh, const FemMaterial& material, double dt) {
  MSM_CHECK_ARG(std::isfinite(dt) && dt > 0, "fem_stable_substeps: dt must be > 0 s, got ", dt);
  return std::max(1, static_cast<int>(std::ceil(dt / fem_max_stable_time_step(mesh, material) - 1e-12)));
}

FemPlant::FemPlant(const Mesh& mesh, const FemParams& params, std::vector<std::vector<int>> tools,
                   std::vector<int> features, const std::vector<Perturbation>& perturbations, std::vector<int> fixed)
    : mesh_(mesh),
      params_(params),
      mu_(params.material.mu()),
      lambda_(params.material.lambda()),
      layout_(mesh, std::move(tools), std::move(features), perturbations),
      fixed_(std::move(fixed)) {
  RestElements r = rest_elements(mesh_, params_.material);
  const double dt_max = max_stable_step(mesh_, r, params_.material);
  dm_inv_ = std::move(r.dm_inv);
  volume_ = std::move(r.volume);
  mass_ = std::move(r.mass);
  std::tie(order_, group_start_) = colour_elements(mesh_);
  overflow_group_ = group_start_.size() > 257;  // colour 256: the elements that found no free colour
  auto [chunks, chunk_start] = chunk_elements(mesh_, order_, group_start_, dm_inv_, volume_);
  chunks_ = std::make_shared<const std::vector<ElementChunk>>(std::move(chunks));
  chunk_start_ = std::move(chunk_start);
  MSM_CHECK_ARG(params_.gravity.allFinite(), "plant.gravity must be finite");
  MSM_CHECK_ARG(std::isfinite(params_.settle) && params_.settle >= 0, "plant.settle must be >= 0 s, got ",
                params_.settle);
  if (params_.table) {
    MSM_CHECK_ARG(std::isfinite(params_.table->height), "plant.table.height must be finite");
    MSM_CHECK_ARG(std::isfinite(params_.table->friction) && params_.table->friction >= 0,
                  "plant.table.friction (Coulomb's coefficient for the FEM plant) must be >= 0, got ",
                  params_.table->friction);
  }
  MSM_CHECK_ARG(std::isfinite(params_.dt) && params_.dt > 0, "plant.dt must be > 0 s for the FEM plant, got ",
                params_.dt);
  MSM_CHECK_ARG(params_.dt <= dt_max, "fem: plant.dt = ", params_.dt, " s is unstable for E = ", params_.material.young,
                " Pa, density ", params_.material.density, " kg/m^3 on this mesh; the largest stable dt is ", dt_max,
                " s (plant.dt: 0 sub-steps automatically)");
  kinematic_.assign(static_cast<size_t>(mesh_.num_nodes()), 0);
  for (int n : layout_.held) kinematic_[n] = 1;
  for (int n : layout_.perturbers) kinematic_[n] = 1;
  for (int n : fixed_) {
    MSM_CHECK_ARG(n >= 0 && n < mesh_.num_nodes(), "plant: fixed node ", n, " out of range");
    kinematic_[n] = 1;
  }
  x_ = mesh_.nodes;
  v_ = Eigen::Matrix3Xd::Zero(3, mesh_.num_nodes());
  f_ = Eigen::Matrix3Xd::Zero(3, mesh_.num_nodes());
  const Eigen::Matrix3Xd still = Eigen::Matrix3Xd::Zero(3, layout_.held.size());
  const int settle_steps = static_cast<int>(std::lround(params_.settle / params_.dt));
  recover_ = false;  // an object that inverts under its own weight is refused in either mode
  try {
    for (int k = 0; k < settle_steps; ++k) {
      throw_if_stopped("settle");
      one_step(still, false);  // the perturbations start after it
    }
  } catch (const PlantFault& e) {
    throw std::invalid_argument(std::string("the object does not settle: ") + e.what());
  }
  time_ = 0;
  recover_ = params_.inversion == FemInversion::kRecover;
  settled_ = state();
}

void FemPlant::restore(const State& s) {
  x_ = s.x;
  v_ = s.v;
  time_ = s.time;
  inversions_ = s.inversions;
}

void FemPlant::reset() { restore(settled_); }

Eigen::Matrix3Xd FemPlant::features() const { return layout_.gather_features(x_); }

void FemPlant::set_state(const Eigen::Ref<const Eigen::Matrix3Xd>& x, const Eigen::Ref<const Eigen::Matrix3Xd>& v) {
  MSM_CHECK_SIZE("FemPlant.set_state x", x.rows(), x.cols(), 3, mesh_.num_nodes());
  MSM_CHECK_SIZE("FemPlant.set_state v", v.rows(), v.cols(), 3, mesh_.num_nodes());
  for (int n = 0; n < mesh_.num_nodes(); ++n)
    MSM_CHECK_ARG(x.col(n).allFinite() && v.col(n).allFinite(), "FemPlant.set_state: node ", n, " is not finite");
  x_ = x;
  v_ = v;
}

void FemPlant::inverted_forces(const ElementChunk& ch, int l, double beta) {
  const Eigen::Vector4i t(ch.node[0][l], ch.node[1][l], ch.node[2][l], ch.node[3][l]);
  const Eigen::Matrix3d& dm_inv = dm_inv_[static_cast<size_t>(ch.element[l])];
  const Eigen::Matrix3d F = edge_matrix(x_, t) * dm_inv;
  const Eigen::Matrix3d R = invertible_rotation(F);
  Eigen::Matrix3d stress = linear_stress(symmetric(R.transpose() * F) - Eigen::Matrix3d::Identity(), mu_, lambda_);
  if (beta > 0) stress += beta * linear_stress(symmetric(R.transpose() * edge_matrix(v_, t) * dm_inv), mu_, lambda_);
  scatter(f_, t, nodal_forces(R * stress, ch.volume[l], dm_inv));
}

unsigned FemPlant::chunk_forces(const ElementChunk& ch, double beta, int& recovered) {
  Mat3L F = mul(edge_matrix(x_, ch, 1.0), ch.dm_inv);
  const Lane J = determinant(F);
  unsigned failed = 0;
  std::array<bool, kLanes> apart{};  // lanes whose forces inverted_forces() gave
  if (!(J > 0).all()) {
    for (int l = 0; l < ch.count; ++l) {
      if (J[l] > 0) continue;
      if (!recover_) {
        failed |= 1u << l;
        continue;
      }
      inverted_forces(ch, l, beta);
      apart[l] = true;
      ++recovered;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) F.a[r][c][l] = r == c ? 1.0 : 0.0;  // the lane path skips it
    }
    if (failed) return failed;  // the step fails: no forces needed
  }
  const Mat3L R = polar_rotation(F);
  Mat3L stress = linear_stress(mul_tn(R, F), mu_, lambda_, true);
  if (beta > 0) {
    const Mat3L damping = linear_stress(mul_tn(R, mul(edge_matrix(v_, ch, 0.0), ch.dm_inv)), mu_, lambda_, false);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) stress.a[r][c] += beta * damping.a[r][c];
  }
  // Nodal forces (nodal_forces()): -V P D_m^-T on nodes 1..3, minus their sum on node 0.
  const Mat3L H = mul_nt(mul(R, stress), ch.dm_inv);
  for (int l = 0; l < ch.count; ++l)
    for (int r = 0; r < 3 && !apart[l]; ++r) {
      const double v = ch.volume[l];
      const double f1 = -v * H.a[r][0][l], f2 = -v * H.a[r][1][l], f3 = -v * H.a[r][2][l];
      f_(r, ch.node[1][l]) += f1;
      f_(r, ch.node[2][l]) += f2;
      f_(r, ch.node[3][l]) += f3;
      f_(r, ch.node[0][l]) -= f1 + f2 + f3;
    }
  return 0;
}

void FemPlant::internal_forces() {
  f_.setZero();
  const double beta = params_.material.rayleigh_beta;
  int inverted = -1;   // the first inverted element, in element order
  long recovered = 0;  // inverted elements given their restoring forces
  const std::vector<ElementChunk>& chunks = *chunks_;
  const auto chunk = [&](const ElementChunk& ch) {
    int pushed_back = 0;
    const unsigned failed = chunk_forces(ch, beta, pushed_back);
    if (pushed_back) {
#ifdef MSM_HAVE_OPENMP
#pragma omp atomic
#endif
      recovered += pushed_back;
    }
    if (!failed) return;
#ifdef MSM_HAVE_OPENMP
#pragma omp critical(msm_fem_inverted)
#endif
    for (int l = 0; l < ch.count; ++l)
      if ((failed >> l & 1u) && (inverted < 0 || ch.element[l] < inverted)) inverted = ch.element[l];
  };
  const int groups = static_cast<int>(chunk_start_.size()) - 1;
#ifdef MSM_HAVE_OPENMP
  // Worth the threads' wake-ups from a few hundred elements a group.
  const bool parallel = params_.threads > 1 && mesh_.tetrahedra.cols() >= 2000;
#pragma omp parallel if (parallel) num_threads(params_.threads)
#endif
  for (int g = 0; g < groups; ++g) {
    const int begin = chunk_start_[g], end = chunk_start_[g + 1];
    const bool last_serial = g == groups - 1 && overflow_group_;
#ifdef MSM_HAVE_OPENMP
    if (last_serial) {
#pragma omp single
      for (int k = begin; k < end; ++k) chunk(chunks[k]);
    } else {
#pragma omp for schedule(static)
      for (int k = begin; k < end; ++k) chunk(chunks[k]);
    }
#else
    (void)last_serial;
    for (int k = begin; k < end; ++k) chunk(chunks[k]);
#endif
  }
  inversions_ += recovered;
  if (inverted >= 0) {
    const Eigen::Vector4i t = mesh_.tetrahedra.col(inverted);
    const double det = (edge_matrix(x_, t) * dm_inv_[static_cast<size_t>(inverted)]).determinant();
    throw PlantFault(detail::concat("fem: element ", inverted, " (nodes ", t[0], ", ", t[1], ", ", t[2], ", ", t[3],
                                    ") inverted (det F = ", det, ") at t = ", time_, " s"));
  }
}

void FemPlant::one_step(const Eigen::Matrix3Xd& u_held, bool perturb) {
  const double dt = params_.dt, alpha = params_.material.rayleigh_alpha;
  internal_forces();
  for (int n = 0; n < mesh_.num_nodes(); ++n)
    if (!kinematic_[n]) v_.col(n) += dt * (f_.col(n) / mass_[n] + params_.gravity - alpha * v_.col(n));
  for (size_t k = 0; k < layout_.held.size(); ++k) v_.col(layout_.held[k]) = u_held.col(k);
  for (int n : fixed_) v_.col(n).setZero();
  for (size_t p = 0; p < layout_.perturbers.size(); ++p)
    v_.col(layout_.perturbers[p]) = perturb ? layout_.perturbation_velocity(p, time_, dt) : Eigen::Vector3d::Zero();
  if (params_.table) {
    const double h = params_.table->height, mu = params_.table->friction;
    for (int n = 0; n < mesh_.num_nodes(); ++n) {
      if (kinematic_[n] || x_(2, n) + dt * v_(2, n) >= h) continue;
      // Lands on the table: the normal velocity that puts it there, and Coulomb friction
      // removing at most mu times that normal velocity change from the tangential one.
      const double vz = (h - x_(2, n)) / dt;
      const double dvn = vz - v_(2, n);
      const double vt = std::hypot(v_(0, n), v_(1, n));
      const double scale = vt > 0 ? std::max(0.0, vt - mu * dvn) / vt : 0.0;
      v_(0, n) *= scale;
      v_(1, n) *= scale;
      v_(2, n) = vz;
    }
  }
  x_ += dt * v_;
  time_ += dt;
}

Eigen::Matrix3Xd FemPlant::step(const Eigen::Matrix3Xd& u, double duration) {
  MSM_CHECK_SIZE("plant u", u.rows(), u.cols(), 3, num_tools());
  MSM_CHECK_ARG(u.allFinite(), "plant: non-finite tool velocity");
  const int steps = whole_steps(duration, params_.dt);
  const Eigen::Matrix3Xd un = layout_.node_velocities(u);
  const State before = state();
  try {
    for (int k = 0; k < steps; ++k) one_step(un, true);
    if (!x_.allFinite() || !v_.allFinite())
      throw PlantFault(detail::concat("fem: non-finite state at t = ", time_, " s"));
  } catch (const PlantFault&) {
    restore(before);
    throw;
  }
  return features();
}

PlantMetrics FemPlant::metrics() const {
  PlantMetrics m;
  Eigen::Matrix3Xd on_held(3, layout_.held.size());
  for (size_t k = 0; k < layout_.held.size(); ++k) on_held.col(k) = f_.col(layout_.held[k]);
  m.reaction_forces = layout_.per_tool(on_held);
  double stretch = 0;
  for (int s = 0; s < mesh_.num_springs(); ++s) {
    const int i = mesh_.springs(0, s), j = mesh_.springs(1, s);
    stretch = std::max(stretch, (x_.col(j) - x_.col(i)).norm() / (mesh_.nodes.col(j) - mesh_.nodes.col(i)).norm());
  }
  m.max_stretch = stretch;
  m.inversions = inversions_;
  return m;
}

Eigen::MatrixXd FemPlant::true_jacobian(double duration) {
  const double eps = 1e-3;  // m/s: 30 um over a 30 ms period
  const State base = state();
  const Eigen::Matrix3Xd f_base = f_;
  Eigen::MatrixXd A(3 * num_features(), 3 * num_tools());
  for (int c = 0; c < A.cols(); ++c) {
    Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, num_tools());
    u(c % 3, c / 3) = eps;
    const Eigen::Matrix3Xd plus = step(u, duration);
    restore(base);
    const Eigen::Matrix3Xd minus = step(-u, duration);
    restore(base);
    const Eigen::Matrix3Xd diff = (plus - minus) / (2 * eps);
    A.col(c) = Eigen::Map<const Eigen::VectorXd>(diff.data(), A.rows());
  }
  f_ = f_base;
  return A;
}

double FemPlant::kinetic_energy() const {
  double e = 0;
  for (int n = 0; n < mesh_.num_nodes(); ++n) e += 0.5 * mass_[n] * v_.col(n).squaredNorm();
  return e;
}

double FemPlant::elastic_energy() const {
  double e = 0;
  for (int k = 0; k < static_cast<int>(mesh_.tetrahedra.cols()); ++k) {
    const Eigen::Matrix3d F = edge_matrix(x_, mesh_.tetrahedra.col(k)) * dm_inv_[k];
    const Eigen::Matrix3d R = F.determinant() > 0 ? polar_rotation(F) : invertible_rotation(F);
    const Eigen::Matrix3d eps = symmetric(R.transpose() * F) - Eigen::Matrix3d::Identity();
    e += volume_[k] * (mu_ * eps.squaredNorm() + 0.5 * lambda_ * eps.trace() * eps.trace());
  }
  return e;
}

double FemPlant::potential_energy() const {
  double e = 0;
  for (int n = 0; n < mesh_.num_nodes(); ++n) e -= mass_[n] * params_.gravity.dot(x_.col(n));
  return e;
}

}  // namespace msm
