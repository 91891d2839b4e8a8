"""The receding-horizon controller's QPs, solved by three well-kept solvers (the choice of
docs/benchmarks.md, "Which QP solver").

    pip install osqp daqp          # bench-only; ProxQP is the controller's own (C++, libproxsuite)
    python bench/bench_qp_solvers.py [--nodes 1542] [--periods 30]

A closed loop of `periods` periods of msmpy.MpcController on the block of Fig. 3.8 (3
tools, 3 features, a target 1 cm away, the tools' springs bounded at 1.3 x their rest
length and their forces at 2 N, a workspace box), then every period's QP
(MpcController.last_qp) solved again by OSQP and DAQP, against ProxQP's own solve (the
controller's report, C++). Then the same QPs with the slack variables removed (their
columns dropped, the soft bounds made hard and tightened until some QP has no solution):
what each solver reports when the limits cannot all hold. Prints a table (median and max
time per QP, objective gap to ProxQP's, statuses).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import msmpy

INF = 1e19  # the controller's "no bound" is 1e20


def closed_loop(nodes: int, periods: int, tolerance: float):
    mesh = msmpy.make_block((0.125, 0.125, 0.0625), nodes)
    tools = [msmpy.nearest_node(mesh, p) for p in ((0, 0, 0.0625), (0.125, 0, 0.0625), (0.0625, 0.125, 0.0625))]
    feats = [
        msmpy.nearest_node(mesh, p) for p in ((0.04, 0.045, 0.0625), (0.085, 0.045, 0.0625), (0.0625, 0.08, 0.0625))
    ]
    twin = msmpy.ModelTwin(msmpy.Model(mesh, msmpy.ModelParams.thesis_sparse(), tools), msmpy.ControlClock())
    feature = msmpy.PointFeature(3, feats)
    x = twin.positions(feature.nodes())
    opts = msmpy.MpcOptions(max_stretch=1.3, max_force=2.0, feedforward=True, tolerance=tolerance)
    opts.workspace = np.array([[-0.05, -0.05, 0.0], [0.175, 0.175, 0.2]])
    mpc = msmpy.MpcController(twin.model, feature, twin.clock, opts)
    target = feature.value(x) + np.tile([0.0, 0.0, 0.01], 3)
    qps, prox = [], []
    for _ in range(periods):
        u = mpc.update(feature.value(twin.positions(feature.nodes())), target, twin, 0.0)
        qps.append(mpc.last_qp())
        r = mpc.report
        prox.append((r.solve_time_s, r.status_name, mpc.plan * 1e3 * twin.clock.period))
        twin.advance(u)
        mpc.applied(u)
    return qps, prox


def objective(qp, z):
    return 0.5 * z @ qp["H"] @ z + qp["g"] @ z


def solve_osqp(qp):
    import osqp
    import scipy.sparse as sp

    n = qp["H"].shape[0]
    A = sp.vstack([sp.csc_matrix(qp["C"]), sp.eye(n, format="csc")], format="csc")
    lo = np.concatenate([qp["l"], qp["lbox"]]).clip(-INF, INF)
    hi = np.concatenate([qp["u"], qp["ubox"]]).clip(-INF, INF)
    lo[lo <= -INF], hi[hi >= INF] = -np.inf, np.inf
    s = osqp.OSQP()
    s.setup(
        sp.csc_matrix(np.triu(qp["H"])),
        qp["g"],
        A,
        lo,
        hi,
        verbose=False,
        eps_abs=1e-6,
        eps_rel=1e-6,
        polishing=True,
        max_iter=20000,
    )
    t = time.perf_counter()
    r = s.solve()
    return time.perf_counter() - t, str(r.info.status), r.x


def solve_daqp(qp):
    import daqp
    from ctypes import c_double

    # DAQP: the first len(bupper) - len(A) constraints are simple bounds on the variables.
    hi = np.concatenate([qp["ubox"], qp["u"]]).clip(-INF, INF).astype(c_double)
    lo = np.concatenate([qp["lbox"], qp["l"]]).clip(-INF, INF).astype(c_double)
    sense = np.zeros(len(hi), dtype=np.int32)
    t = time.perf_counter()
    x, fval, flag, info = daqp.solve(
        np.ascontiguousarray(qp["H"], dtype=c_double),
        qp["g"].astype(c_double),
        np.ascontiguousarray(qp["C"], dtype=c_double),
        hi,
        lo,
        sense,
    )
    return (
        time.perf_counter() - t,
        {1: "solved", 2: "solved", -1: "infeasible"}.get(flag, f"flag {flag}"),
        np.asarray(x),
    )


def without_slack(qp, shrink):
    """The QP with its slack columns dropped and the soft rows made hard, their bounds moved
    inwards by `shrink` (mm or N): a problem that may have no solution."""
    n_u = int(np.sum(qp["ubox"] < 1e19))  # the slacks are the only variables unbounded above
    q = {k: v for k, v in qp.items()}
    soft = np.abs(qp["C"][:, n_u:]).sum(axis=1) > 0
    q["H"], q["g"] = qp["H"][:n_u, :n_u], qp["g"][:n_u]
    q["C"] = qp["C"][:, :n_u]
    q["lbox"], q["ubox"] = qp["lbox"][:n_u], qp["ubox"][:n_u]
    q["l"], q["u"] = qp["l"].copy(), qp["u"].copy()
    q["u"][soft & (q["u"] < 1e19)] -= shrink
    q["l"][soft & (q["l"] > -1e19)] += shrink
    return q


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nodes", type=int, default=1542)
    ap.add_argument("--periods", type=int, default=30)
    ap.add_argument("--tolerance", type=float, default=msmpy.MpcOptions().tolerance, help="ProxQP's (the controller's)")
    args = ap.parse_args()
    qps, prox = closed_loop(args.nodes, args.periods, args.tolerance)
    n, m = qps[0]["H"].shape[0], qps[0]["C"].shape[0]
    print(f"{len(qps)} QPs of the MPC's closed loop: {n} variables, {m} inequality rows + {n} bounds")
    rows = [("ProxQP (C++, the controller's)", [p[0] for p in prox], [0.0] * len(qps), [p[1] for p in prox])]
    for name, solver in (("OSQP", solve_osqp), ("DAQP", solve_daqp)):
        times, gaps, statuses = [], [], []
        for qp, p in zip(qps, prox):
            t, st, z = solver(qp)
            zp = np.concatenate([p[2].reshape(-1), np.zeros(n - p[2].size)])  # ProxQP's (its slack taken as 0)
            times.append(t)
            gaps.append(
                abs(objective(qp, z) - objective(qp, zp)) / max(1.0, abs(objective(qp, zp)))
                if z is not None
                else np.nan
            )
            statuses.append(st)
        rows.append((name, times, gaps, statuses))
    print("| solver | median ms | max ms | max relative objective gap to ProxQP | statuses |")
    print("|---|---|---|---|---|")
    for name, t, g, st in rows:
        vals, counts = np.unique(st, return_counts=True)
        print(
            f"| {name} | {1e3 * np.median(t):.3f} | {1e3 * np.max(t):.3f} | {np.nanmax(g):.1e} | "
            + ", ".join(f"{v} {c}" for v, c in zip(vals, counts))
            + " |"
        )
    # Limits that cannot all hold: the soft rows hard, tightened by 50 mm / 50 N.
    print("\nwithout the slacks, the soft bounds hard and tightened by 50 (infeasible):")
    for name, solver in (("OSQP", solve_osqp), ("DAQP", solve_daqp)):
        st = [solver(without_slack(qp, 50.0))[1] for qp in qps[:5]]
        print(f"  {name}: {', '.join(st)}")


if __name__ == "__main__":
    main()
