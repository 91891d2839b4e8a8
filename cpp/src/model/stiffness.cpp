#include "msm/model/stiffness.hpp"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <stdexcept>
#include <vector>

#include "msm/core/check.hpp"
#include "msm/model/spring.hpp"

namespace msm {

Eigen::SparseMatrix<double> stiffness_matrix(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x, bool psd) {
  MSM_CHECK_SIZE("stiffness_matrix x", x.rows(), x.cols(), 3, model.num_nodes());
  MSM_CHECK_ARG(x.allFinite(), "stiffness_matrix: non-finite positions");
  const int N = model.num_nodes(), S = model.num_springs();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<size_t>(S) * 36);
  for (int s = 0; s < S; ++s) {
    const int i = model.spring_i()[s], j = model.spring_j()[s];
    const Eigen::Vector3d d = x.col(j) - x.col(i);
    const double L = d.norm();
    MSM_CHECK_ARG(L > 0, "stiffness_matrix: spring ", model.spring_mesh_index()[s], " (nodes ", i, ", ", j,
                  ") has zero length");
    SpringCoefficients c = spring_coefficients(L, model.rest_length()[s]);
    if (psd) c.a = std::max(c.a, 0.0);
    const Eigen::Matrix3d H =
        model.spring_stiffness().col(s).mean() * (c.a * Eigen::Matrix3d::Identity() + c.b * d * d.transpose());
    for (int r = 0; r < 3; ++r)
      for (int q = 0; q < 3; ++q) {
        const double h = H(r, q);
        t.emplace_back(3 * i + r, 3 * i + q, h);
        t.emplace_back(3 * j + r, 3 * j + q, h);
        t.emplace_back(3 * i + r, 3 * j + q, -h);
        t.emplace_back(3 * j + r, 3 * i + q, -h);
      }
  }
  Eigen::SparseMatrix<double> K(3 * N, 3 * N);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}


QuasiStaticResponse quasi_static_response(const Model& model, const Eigen::Ref<const Eigen::Matrix3Xd>& x,
                                          const std::vector<int>& driven, const std::vector<unsigned char>& on_plane,
                                          const char* who, bool psd) {
  const int N = model.num_nodes();
  MSM_CHECK_ARG(on_plane.empty() || static_cast<int>(on_plane.size()) == N, who, ": ", on_plane.size(),
                " contact flags for ", N, " nodes");
  // Per node: -1 held (a tool's or fixed, not driven), -2 free, else its slot among the driven.
  std::vector<int> slot(N, -2);
  for (int n = 0; n < N; ++n)
    if (model.kind()[n] != NodeKind::kFree) slot[n] = -1;
  const int D = static_cast<int>(driven.size());
  for (int d = 0; d < D; ++d) {
    const int n = driven[d];
    MSM_CHECK_ARG(n >= 0 && n < N, who, ": node ", n, " out of range [0, ", N, ")");
    MSM_CHECK_ARG(slot[n] < 0, who, ": node ", n, " is driven twice");
    slot[n] = d;
  }
  QuasiStaticResponse r;
  r.free_index.assign(N, -1);
  for (int n = 0; n < N; ++n)
    if (slot[n] == -2) {
      r.free_index[n] = static_cast<int>(r.free_nodes.size());
      r.free_nodes.push_back(n);
    }
  const int F = static_cast<int>(r.free_nodes.size());
  r.influence = Eigen::MatrixXd::Zero(3 * F, 3 * D);
  r.schur = Eigen::MatrixXd::Zero(3 * D, 3 * D);
  if (D == 0) return r;
  // The unknowns: the free coordinates, less the z of the nodes on the plane.
  std::vector<int> unknown(3 * static_cast<size_t>(F), -1);
  int U = 0;
  for (int f = 0; f < F; ++f)
    for (int a = 0; a < 3; ++a)
      if (!(a == 2 && !on_plane.empty() && on_plane[r.free_nodes[f]])) unknown[3 * f + a] = U++;
  const Eigen::SparseMatrix<double> K = stiffness_matrix(model, x, psd);
  const double eps = 1e-9 * K.diagonal().cwiseAbs().maxCoeff();
  std::vector<Eigen::Triplet<double>> ff, fd, df;
  for (int col = 0; col < K.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K, col); it; ++it) {
      const int rn = static_cast<int>(it.row()) / 3, cn = col / 3, ra = static_cast<int>(it.row()) % 3, ca = col % 3;
      const int ru = slot[rn] == -2 ? unknown[3 * r.free_index[rn] + ra] : -1;
      const int cu = slot[cn] == -2 ? unknown[3 * r.free_index[cn] + ca] : -1;
      if (ru >= 0) {
        if (cu >= 0)
          ff.emplace_back(ru, cu, it.value());
        else if (slot[cn] >= 0)
          fd.emplace_back(ru, 3 * slot[cn] + ca, it.value());
      } else if (slot[rn] >= 0) {
        if (cu >= 0)
          df.emplace_back(3 * slot[rn] + ra, cu, it.value());
        else if (slot[cn] >= 0)
          r.schur(3 * slot[rn] + ra, 3 * slot[cn] + ca) += it.value();
      }
    }
  if (U == 0) return r;
  for (int u = 0; u < U; ++u) ff.emplace_back(u, u, eps);
  Eigen::SparseMatrix<double> Kff(U, U), Kfd(U, 3 * D), Kdf(3 * D, U);
  Kff.setFromTriplets(ff.begin(), ff.end());
  Kfd.setFromTriplets(fd.begin(), fd.end());
  Kdf.setFromTriplets(df.begin(), df.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(Kff);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error(detail::concat(who, ": the stiffness matrix (", U, " free coordinates) could not be factorised"));
  const Eigen::MatrixXd Gu = -solver.solve(Eigen::MatrixXd(Kfd));
  r.schur += Kdf * Gu;
  for (int f = 0; f < 3 * F; ++f)
    if (unknown[f] >= 0) r.influence.row(f) = Gu.row(unknown[f]);
  if (!r.influence.allFinite() || !r.schur.allFinite())
    throw std::runtime_error(detail::concat(who, ": non-finite quasi-static displacements"));
  return r;
}

}  // namespace msm
