#pragma once
// Internal hot loops shared by stepping and the tangent Jacobian: one copy of the spring
// force (3.2) and of the integration (3.3)/(4.6).
#include <cmath>

#include "msm/core/check.hpp"
#include "msm/model/model.hpp"

namespace msm::detail {

/// Length of spring (i, j) at positions x (3 x N). The one formula for L: rest lengths are
/// computed with it too, so the rest shape has exactly zero force.
inline double spring_length(const double* x, int i, int j) {
  const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

/// Spring forces at x (3 x N, column-major) into f (zeroed here). Stores the geometry when
/// `geom` is not null. Throws DivergenceError naming the spring if one is stretched past
/// model.params().max_stretch or its length is not finite; f is then unspecified.
inline void spring_pass(const Model& model, const double* __restrict x, double* __restrict f,
                        SpringGeometry* __restrict geom) {
  const int S = model.num_springs();
  const int* si = model.spring_i().data();
  const int* sj = model.spring_j().data();
  const double* l0 = model.rest_length().data();
  const double* k = model.spring_stiffness().data();
  const double limit = model.params().max_stretch;
  std::fill(f, f + 3 * static_cast<size_t>(model.num_nodes()), 0.0);
  bool bad = false;
  for (int s = 0; s < S; ++s) {
    const int i = si[s], j = sj[s];
    const double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
    const double L = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / L;
    const double ratio = l0[s] * inv;  // l0 / L
    const double a = (L - l0[s]) * inv;  // 1 - l0/L, exactly 0 at rest
    bad |= !(ratio * limit >= 1.0);  // L / l0 > limit, or NaN
    const double fx = k[3 * s] * a * dx, fy = k[3 * s + 1] * a * dy, fz = k[3 * s + 2] * a * dz;
    f[3 * i] += fx;
    f[3 * i + 1] += fy;
    f[3 * i + 2] += fz;
    f[3 * j] -= fx;
    f[3 * j + 1] -= fy;
    f[3 * j + 2] -= fz;
    if (geom) geom[s] = {dx, dy, dz, a, ratio * inv * inv};
  }
  if (bad) {  // find and name the first offending spring (off the hot path)
    for (int s = 0; s < S; ++s) {
      const int i = si[s], j = sj[s];
      const double L = spring_length(x, i, j);
      if (!(L <= limit * l0[s]))
        throw DivergenceError(detail::concat("simulation diverged: spring ", s, " (nodes ", i, ", ", j,
                                             ") has length ", L, " m = ", L / l0[s],
                                             " x its rest length (limit params.max_stretch = ", limit, ")"));
    }
  }
}

/// Integration (3.3)/(4.6) in place: x <- x_next, x_prev <- x. `f`: spring forces at x,
/// `fext`: external forces, `u`: tool velocities, tool l at u + l * u_stride. Records table
/// contacts.
inline void integrate(const Model& model, double* __restrict x, double* __restrict xp, const double* __restrict f,
                      const double* __restrict fext, const double* __restrict u, long u_stride,
                      unsigned char* __restrict contact) {
  const int N = model.num_nodes();
  const double* h2m = model.h2m().data();
  const double* c = model.velocity_factor().data();
  const NodeKind* kind = model.kind().data();
  const Eigen::Vector3d& g = model.params().gravity;
  const double dt = model.dt();
  const bool table = model.params().table.has_value();
  const double zt = table ? model.params().table->height : 0.0;
  const double keep = table ? 1.0 - model.params().table->friction : 1.0;
  for (int n = 0; n < N; ++n) {
    double* xn = x + 3 * n;
    double* pn = xp + 3 * n;
    if (kind[n] == NodeKind::kFree) {
      double next[3];
      for (int a = 0; a < 3; ++a)
        next[a] = xn[a] + c[n] * (xn[a] - pn[a]) + h2m[n] * (f[3 * n + a] + fext[3 * n + a]) + dt * dt * g[a];
      contact[n] = 0;
      if (table && next[2] < zt) {
        contact[n] = 1;
        next[2] = zt;
        next[0] = xn[0] + keep * (next[0] - xn[0]);
        next[1] = xn[1] + keep * (next[1] - xn[1]);
      }
      for (int a = 0; a < 3; ++a) {
        pn[a] = xn[a];
        xn[a] = next[a];
      }
    } else if (kind[n] == NodeKind::kManipulated) {
      const double* ul = u + u_stride * model.manipulated_index(n);
      for (int a = 0; a < 3; ++a) {
        pn[a] = xn[a];
        xn[a] += dt * ul[a];
      }
    } else {
      for (int a = 0; a < 3; ++a) pn[a] = xn[a];
    }
  }
}

}  // namespace msm::detail
