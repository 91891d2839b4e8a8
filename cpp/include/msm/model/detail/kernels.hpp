#pragma once
// Internal hot loops shared by stepping and the tangent Jacobian: one copy of the spring
// force (3.2) and of the integration (3.3)/(4.6). Not part of the API (namespace detail):
// here, not in cpp/src/model, so that the jacobian stage includes it by its msm/ path.
#include <algorithm>
#include <cmath>

#include "msm/core/check.hpp"
#include "msm/model/model.hpp"
#include "msm/model/spring.hpp"

namespace msm::detail {

/// Length of spring (i, j) at positions x (3 x N). The one formula for L: rest lengths are
/// computed with it too, so the rest shape has exactly zero force.
inline double spring_length(const double* x, int i, int j) {
  const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

[[noreturn]] inline void throw_divergence(const Model& model, const SpringSet& set, int count, const double* x) {
  const double limit = model.params().max_stretch;
  for (int s = 0; s < count; ++s) {
    const int i = set.si[s], j = set.sj[s];
    const double L = spring_length(x, i, j), l0 = set.l0[s];
    if (!(L <= limit * l0))
      throw DivergenceError(detail::concat("simulation diverged: spring ", set.mesh_index[s], " (nodes ",
                                           std::min(i, j), ", ", std::max(i, j), ") has length ", L, " m = ", L / l0,
                                           " x its rest length (limit params.max_stretch = ", limit, ")"));
  }
  throw DivergenceError("simulation diverged: non-finite spring geometry");
}

/// Pass 1, vectorised (no writes to shared nodes): a (and b if `with_b`) of the springs
/// [0, count) of `set` at x (3 x N, column-major), times k when the set is isotropic.
/// Throws DivergenceError naming the spring if one is stretched past params.max_stretch or
/// is not finite.
template <bool kIso>
inline void geometry_pass(const Model& model, const SpringSet& set, int count, const double* __restrict x,
                          SpringGeometry& g, bool with_b) {
  const int* __restrict si = set.si.data();
  const int* __restrict sj = set.sj.data();
  const double* __restrict l0 = set.l0.data();
  const double* __restrict k = set.k.data();
  double* __restrict ga = g.a.data();
  double* __restrict gb = g.b.data();
  const double inv_limit = 1.0 / model.params().max_stretch;
  int bad = 0;
#pragma omp simd reduction(| : bad)
  for (int s = 0; s < count; ++s) {
    const int i = si[s], j = sj[s];
    const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
    const double L = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / L;
    const double ratio = l0[s] * inv;  // l0 / L
    bad |= !(ratio >= inv_limit);      // L / l0 > limit, or NaN
    const double scale = kIso ? k[3 * s] : 1.0;
    const SpringCoefficients c = spring_coefficients(L, l0[s], inv);  // (3.2), (3.32)
    ga[s] = scale * c.a;
    if (with_b) gb[s] = scale * c.b;
  }
  if (bad) throw_divergence(model, set, count, x);
}

/// Pass 2: f = sum of the spring forces K a d of rows [0, rows) (f zeroed here). The row
/// node's force is accumulated in registers; only the other ends are scattered.
template <bool kIso>
inline void force_pass(int num_nodes, const SpringSet& set, int rows, const double* __restrict x,
                       const SpringGeometry& g, double* __restrict f) {
  const int* __restrict sj = set.sj.data();
  const int* __restrict row = set.row_start.data();
  const int* __restrict row_node = set.row_node.data();
  const double* __restrict k = set.k.data();
  const double* __restrict ga = g.a.data();
  std::fill(f, f + 3 * static_cast<size_t>(num_nodes), 0.0);
  for (int r = 0; r < rows; ++r) {
    const int i = row_node[r];
    const double xi = x[3 * i], yi = x[3 * i + 1], zi = x[3 * i + 2];
    double ax = 0, ay = 0, az = 0;
    for (int s = row[r]; s < row[r + 1]; ++s) {
      const int j = sj[s];
      const double kx = kIso ? ga[s] : k[3 * s] * ga[s];
      const double ky = kIso ? ga[s] : k[3 * s + 1] * ga[s];
      const double kz = kIso ? ga[s] : k[3 * s + 2] * ga[s];
      const double fx = kx * (x[3 * j] - xi), fy = ky * (x[3 * j + 1] - yi), fz = kz * (x[3 * j + 2] - zi);
      ax += fx;
      ay += fy;
      az += fz;
      f[3 * j] -= fx;
      f[3 * j + 1] -= fy;
      f[3 * j + 2] -= fz;
    }
    f[3 * i] += ax;
    f[3 * i + 1] += ay;
    f[3 * i + 2] += az;
  }
}

/// Spring forces (3.2) of the rows [0, rows) of `set` at x into f, their scalars into g.
/// Exact at every node whose springs all lie in those rows.
inline void spring_pass(const Model& model, const SpringSet& set, int rows, const double* x, double* f,
                        SpringGeometry& g, bool with_b) {
  const int count = set.row_start[rows];
  if (set.isotropic) {
    geometry_pass<true>(model, set, count, x, g, with_b);
    force_pass<true>(model.num_nodes(), set, rows, x, g, f);
  } else {
    geometry_pass<false>(model, set, count, x, g, with_b);
    force_pass<false>(model.num_nodes(), set, rows, x, g, f);
  }
}

/// Pass 3, only for a set with spring damping: adds the dampers c_s (v_j - v_i) of the rows
/// [0, rows), v = (x - xp) / dt, to f (on i; the opposite on j).
inline void damping_pass(const SpringSet& set, int rows, const double* __restrict x, const double* __restrict xp,
                         double dt, double* __restrict f) {
  if (!set.damped) return;
  const double inv_dt = 1.0 / dt;
  const int* __restrict sj = set.sj.data();
  const int* __restrict row = set.row_start.data();
  const int* __restrict row_node = set.row_node.data();
  const double* __restrict c = set.c.data();
  for (int r = 0; r < rows; ++r) {
    const int i = row_node[r];
    for (int s = row[r]; s < row[r + 1]; ++s) {
      const int j = sj[s];
      const double cs = c[s] * inv_dt;
      for (int a = 0; a < 3; ++a) {
        const double fa = cs * ((x[3 * j + a] - xp[3 * j + a]) - (x[3 * i + a] - xp[3 * i + a]));
        f[3 * i + a] += fa;
        f[3 * j + a] -= fa;
      }
    }
  }
}

/// Integration (3.3)/(4.6) of the nodes list[0..count) (all nodes 0..count if list is
/// null). kInPlace: x <- x[k+1], x_prev <- x[k] (buffers keep their roles, as Data needs
/// for stable views); otherwise only x_prev <- x[k+1] and the caller swaps the buffers,
/// which keeps x[k] intact for the tangent. `f`: spring forces at x, `fext`: external
/// forces, `u`: tool velocities, tool l at u + l * u_stride. Records table contacts.
template <bool kInPlace>
inline void integrate(const Model& model, double* __restrict x, double* __restrict xp, const double* __restrict f,
                      const double* __restrict fext, const double* __restrict u, long u_stride,
                      unsigned char* __restrict contact, const int* list, int count) {
  const double* h2m = model.h2m().data();
  const double* c = model.velocity_factor().data();
  const NodeKind* kind = model.kind().data();
  const Eigen::Vector3d& g = model.params().gravity;
  const double dt = model.dt();
  const bool table = model.params().table.has_value();
  const double zt = table ? model.params().table->height : 0.0;
  const double keep = table ? 1.0 - model.params().table->friction : 1.0;
  for (int t = 0; t < count; ++t) {
    const int n = list ? list[t] : t;
    double* xn = x + 3 * n;
    double* pn = xp + 3 * n;
    double next[3];
    if (kind[n] == NodeKind::kFree) {
      for (int a = 0; a < 3; ++a)
        next[a] = xn[a] + c[n] * (xn[a] - pn[a]) + h2m[n] * (f[3 * n + a] + fext[3 * n + a]) + dt * dt * g[a];
      contact[n] = 0;
      if (table && next[2] < zt) {
        contact[n] = 1;
        next[2] = zt;
        next[0] = xn[0] + keep * (next[0] - xn[0]);
        next[1] = xn[1] + keep * (next[1] - xn[1]);
      }
    } else if (kind[n] == NodeKind::kManipulated) {
      const double* ul = u + u_stride * model.manipulated_index(n);
      for (int a = 0; a < 3; ++a) next[a] = xn[a] + dt * ul[a];
    } else {
      for (int a = 0; a < 3; ++a) next[a] = xn[a];
    }
    for (int a = 0; a < 3; ++a) {
      if (kInPlace) {
        pn[a] = xn[a];
        xn[a] = next[a];
      } else {
        pn[a] = next[a];
      }
    }
  }
}

}  // namespace msm::detail
