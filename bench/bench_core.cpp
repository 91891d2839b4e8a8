// Hot paths of one control period (rho = 20, dt = 1.5 ms, 30 ms of real time) on the
// thesis's blocks: a model step, and a whole positioning period (20 model steps with the
// applied command + the Jacobian A and b) for the three methods.
//   build/bench/bench_core --benchmark_min_time=0.5   (or ./bench/run.sh)
// The sparse parameters are used on both meshes: the cost does not depend on their values,
// and the dense ones are unstable at dt = 1.5 ms (see docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>

#include "msm/controller/controller.hpp"
#include "msm/controller/mpc.hpp"
#include "msm/features/feature.hpp"
#include "msm/features/shape.hpp"
#include "msm/jacobian/deformation_jacobian.hpp"
#include "msm/model/model.hpp"
#include "msm/model/stiffness.hpp"
#include "msm/model/twin.hpp"

namespace {

using namespace msm;

struct Scene {
  std::unique_ptr<Model> model;
  std::unique_ptr<Data> data;
  std::vector<int> features;
  Eigen::Matrix3Xd u;
};

/// The block of `nodes` nodes, three tools and three features as in Fig. 3.8, in a
/// deformed moving state.
Scene& scene(int nodes) {
  static std::map<int, Scene> cache;
  auto it = cache.find(nodes);
  if (it != cache.end()) return it->second;
  Scene s;
  Mesh mesh = make_block({0.125, 0.125, 0.0625}, nodes);
  std::vector<int> tools;
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0.0625), Eigen::Vector3d(0.125, 0, 0.0625), Eigen::Vector3d(0.0625, 0.125, 0.0625)})
    tools.push_back(nearest_node(mesh, p));
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0.06, 0.06, 0.0625), Eigen::Vector3d(0.03, 0.09, 0.03), Eigen::Vector3d(0.1, 0.1, 0.0)})
    s.features.push_back(nearest_node(mesh, p));
  s.model = std::make_unique<Model>(std::move(mesh), ModelParams::thesis_sparse(), tools);
  s.data = std::make_unique<Data>(*s.model);
  s.u.resize(3, 3);
  s.u << 0.01, -0.01, 0.0, 0.0, 0.01, 0.01, 0.01, 0.0, -0.01;
  advance(*s.model, *s.data, s.u, 200);  // 0.3 s of pulling
  return cache.emplace(nodes, std::move(s)).first->second;
}

void set_counters(benchmark::State& st, const Model& m) {
  st.counters["nodes"] = m.num_nodes();
  st.counters["springs"] = m.num_springs();
}

void BM_Step(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  Data d = *s.data;
  const Eigen::Matrix3Xd u = 1e-4 * s.u;
  for (auto _ : st) {
    step(*s.model, d, u);
    benchmark::DoNotOptimize(d.x.data());
  }
  set_counters(st, *s.model);
  // About 21 flops per spring (3.2) + 12 per node (3.3).
  st.counters["GFLOP/s"] =
      benchmark::Counter(21.0 * s.model->num_springs() + 12.0 * s.model->num_nodes(),
                         benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
}

/// A positioning control period: advance the model 20 steps with the applied command, then
/// A and b for the nodes of interest by the tangent rollout.
void period_tangent(benchmark::State& st, bool all_surface, int threads) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  const std::vector<int>& nodes = all_surface ? s.model->mesh().surface_nodes : s.features;
  JacobianOptions opt;
  opt.num_threads = threads;
  TangentJacobian jac(*s.model, nodes, opt);
  Data d = *s.data;
  const Eigen::Matrix3Xd u = 1e-4 * s.u;
  for (auto _ : st) {
    advance(*s.model, d, u, opt.rho);
    benchmark::DoNotOptimize(jac.compute(d).A.data());
  }
  set_counters(st, *s.model);
  st.counters["Q"] = static_cast<double>(nodes.size());
  st.counters["work_fraction"] = jac.work_fraction();
}
void BM_PeriodTangent_Q3(benchmark::State& st) { period_tangent(st, false, 1); }
void BM_PeriodTangent_AllSurface(benchmark::State& st) { period_tangent(st, true, 1); }
void BM_PeriodTangent_AllSurface_2threads(benchmark::State& st) { period_tangent(st, true, 2); }
/// A shape-servoing period of chapter 5 on every surface node: the positioning period's
/// model advance and tangent A, b, then the 3D moments s (5.25), ds/dx and A_s = (ds/dx) A,
/// b_s = (ds/dx) b (5.31).
void BM_PeriodMoments_AllSurface(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  const std::vector<int>& nodes = s.model->mesh().surface_nodes;
  JacobianOptions opt;
  TangentJacobian jac(*s.model, nodes, opt);
  MomentsFeature feature(nodes);
  Data d = *s.data;
  Eigen::Matrix3Xd x(3, nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = d.x.col(nodes[i]);
  feature.target(x);
  const Eigen::Matrix3Xd u = 1e-4 * s.u;
  for (auto _ : st) {
    advance(*s.model, d, u, opt.rho);
    const DeformationJacobian& J = jac.compute(d);
    for (size_t i = 0; i < nodes.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = d.x.col(nodes[i]);
    feature.track(x);
    benchmark::DoNotOptimize(feature.value(x).data());
    const FeatureJacobian Jx = feature.jacobian(x);
    const Eigen::MatrixXd As = Jx * J.A;
    const Eigen::VectorXd bs = Jx * J.b;
    benchmark::DoNotOptimize(As.data());
    benchmark::DoNotOptimize(bs.data());
  }
  set_counters(st, *s.model);
  st.counters["Q"] = static_cast<double>(nodes.size());
}

void BM_PeriodTangent_Q3_NoLocality(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  JacobianOptions opt;
  opt.locality = false;
  TangentJacobian jac(*s.model, s.features, opt);
  Data d = *s.data;
  for (auto _ : st) {
    advance(*s.model, d, 1e-4 * s.u, opt.rho);
    benchmark::DoNotOptimize(jac.compute(d).A.data());
  }
  set_counters(st, *s.model);
}

void BM_PeriodFiniteDifference_Q3(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  Data d = *s.data;
  for (auto _ : st) {
    advance(*s.model, d, 1e-4 * s.u, 20);
    benchmark::DoNotOptimize(jacobian_finite_difference(*s.model, d, s.features).A.data());
  }
  set_counters(st, *s.model);
}

/// The literal recursion with a one-period history window (its cost grows with the window).
void BM_PeriodRecursion_Q3(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  Data d(*s.model);  // the recursion starts at rest
  PropagationRecursion rec(*s.model, d, s.features, 20, 1);
  rec.advance(d, s.u);
  for (auto _ : st) {
    rec.advance(d, 1e-4 * s.u);
    benchmark::DoNotOptimize(rec.compute(d).A.data());
  }
  set_counters(st, *s.model);
}

}  // namespace

/// The quasi-static A (controller.quasi_static) as it was computed until 2026-12-18, the
/// reference of the ratios in docs/benchmarks.md: the stiffness assembled, the free nodes'
/// block analysed and factorised by Eigen's SimplicialLDLT and solved, at every call.
void BM_QuasiStatic_Q3(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  QuasiStaticOptions o;
  o.backend = QuasiStaticBackend::kEigenLDLT;
  for (auto _ : st) {
    QuasiStaticSolver reference(o);
    benchmark::DoNotOptimize(jacobian_quasi_static(*s.model, *s.data, s.features, true, &reference).data());
  }
  set_counters(st, *s.model);
}

/// The quasi-static A as the controller now gets it every period, amortised over a run: the
/// twin's solver (CHOLMOD, the analysis kept, the last factor preconditioning CG on the new
/// state) while the tools move at 1 cm/s per axis, reversing every 50 periods (the period's 20
/// model steps are not timed). Counters: factorisations and CG iterations per period.
/// Arguments: nodes and the mode: 0 a factorisation every period, 1 CG refreshes (relative
/// residual 1e-6), 2 the default: first order between factorisations (residual <= 10 %; its
/// relative error against the exact A of each period, computed untimed, in the counters),
/// with the residual bound (linearisation_tolerance) in percent as the third argument (0: the
/// default; 5: the default until 2026-12-24).
void BM_QuasiStaticPeriod_Q3(benchmark::State& st) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  Data d = *s.data;
  QuasiStaticOptions o;  // mode 2: the default
  if (st.range(1) < 2) o.linearisation_tolerance = 0;
  if (st.range(1) == 2 && st.range(2) > 0) o.linearisation_tolerance = 1e-2 * static_cast<double>(st.range(2));
  if (st.range(1) == 0) o.max_cg_iterations = 0;
  QuasiStaticSolver solver(o);
  QuasiStaticOptions exact_options;
  exact_options.linearisation_tolerance = 0;
  exact_options.max_cg_iterations = 0;
  QuasiStaticSolver exact(exact_options);
  long period = 0;
  double max_error = 0, sum_error = 0;
  for (auto _ : st) {
    st.PauseTiming();
    advance(*s.model, d, ((period++ / 50) % 2 ? -1.0 : 1.0) * s.u, 20);
    const bool check = st.range(1) == 2;  // the first order's error against the exact A
    const Eigen::MatrixXd truth =
        check ? jacobian_quasi_static(*s.model, d, s.features, true, &exact) : Eigen::MatrixXd();
    st.ResumeTiming();
    const Eigen::MatrixXd A = jacobian_quasi_static(*s.model, d, s.features, true, &solver);
    if (check) {
      st.PauseTiming();
      const double e = (A - truth).norm() / truth.norm();
      max_error = std::max(max_error, e);
      sum_error += e;
      st.ResumeTiming();
    }
  }
  st.counters["max_rel_error"] = max_error;
  st.counters["mean_rel_error"] = sum_error / static_cast<double>(st.iterations());
  set_counters(st, *s.model);
  const double periods = static_cast<double>(st.iterations());
  st.counters["factorisations_per_period"] = static_cast<double>(solver.stats().factorisations) / periods;
  st.counters["cg_iterations_per_period"] = static_cast<double>(solver.stats().cg_iterations) / periods;
  st.counters["linearised_share"] = static_cast<double>(solver.stats().linearised) / periods;
}

/// A controller's period on the 1542/7710-node block (3 tools, 3 features), its twin pulled
/// and moving: the twin's 20 steps (untimed), then update(): the PA of (3.70) (tangent A and
/// b) or the MPC (H periods, the step response every `refresh` periods + the QP), in one binary
/// so that docs/benchmarks.md gives their ratio. `quasi_static`: both with the twin's
/// quasi-static response instead (the PA's A, the MPC's prediction) and the cell's energy
/// weight (5); the PA is then the cell's default law, PAOptions::robust() (the A every 2nd
/// period: the time is its amortised period). Counters: the MPC's prediction and QP times per
/// period, its QP iterations.
void controller_period(benchmark::State& st, bool mpc, bool quasi_static) {
  Scene& s = scene(static_cast<int>(st.range(0)));
  auto model = std::make_shared<const Model>(*s.model);
  const ControlClock clock(model->dt(), 20);
  ModelTwin twin(model, clock);
  twin.set_state(s.data->x, s.data->x_prev);
  auto feature = std::make_shared<PointFeature>(3, s.features);
  std::unique_ptr<Controller> c;
  MpcOptions mo;
  const PAOptions po = quasi_static ? PAOptions::robust() : PAOptions();
  mo.quasi_static = quasi_static;
  if (quasi_static) mo.energy_weight = po.energy_weight;
  mo.refresh = mpc ? static_cast<int>(st.range(1)) : 1;
  if (mpc && st.range(2) > 0) mo.horizon = static_cast<int>(st.range(2));
  if (mpc)
    c = std::make_unique<MpcController>(model, feature, clock, mo);
  else
    c = std::make_unique<ProposedController>(model, feature, clock, po);
  const Eigen::VectorXd s0 = feature->value(twin.positions(s.features));
  Eigen::VectorXd target = s0;
  target.array() += 0.005;
  // The tools at a tenth of the pull (0.1 cm/s on two axes each), or for the PA of the cell's
  // defaults at the percentage of it that its second argument gives (100: the pull of
  // BM_QuasiStaticPeriod_Q3).
  const double speed = quasi_static && !mpc ? 1e-2 * static_cast<double>(st.range(1)) : 1e-1;
  double predict = 0, solve = 0, iterations = 0;
  long period = 0;
  for (auto _ : st) {
    st.PauseTiming();
    const Eigen::Matrix3Xd u = ((period++ / 50) % 2 ? -speed : speed) * s.u;
    twin.advance(u);
    c->applied(u);
    const Eigen::VectorXd now = feature->value(twin.positions(s.features));
    st.ResumeTiming();
    benchmark::DoNotOptimize(c->update(now, target, twin, 0).data());
    if (const auto q = c->diagnostics().qp) {
      predict += q->predict_time_s;
      solve += q->solve_time_s;
      iterations += q->iterations;
    }
  }
  set_counters(st, *model);
  const double n = static_cast<double>(st.iterations());
  if (mpc) {
    st.counters["predict_ms"] = 1e3 * predict / n;
    st.counters["qp_ms"] = 1e3 * solve / n;
    st.counters["qp_iterations"] = iterations / n;
  }
}
void BM_ControllerPeriod_PA(benchmark::State& st) { controller_period(st, false, false); }
void BM_ControllerPeriod_MPC(benchmark::State& st) { controller_period(st, true, false); }
void BM_ControllerPeriod_PA_QuasiStatic(benchmark::State& st) { controller_period(st, false, true); }
void BM_ControllerPeriod_MPC_QuasiStatic(benchmark::State& st) { controller_period(st, true, true); }

BENCHMARK(BM_Step)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PeriodTangent_Q3)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PeriodTangent_Q3_NoLocality)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PeriodTangent_AllSurface)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PeriodTangent_AllSurface_2threads)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PeriodMoments_AllSurface)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PeriodFiniteDifference_Q3)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_QuasiStatic_Q3)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_QuasiStaticPeriod_Q3)
    ->Args({1542, 0, 0})
    ->Args({1542, 1, 0})
    ->Args({1542, 2, 0})
    ->Args({1542, 2, 5})
    ->Args({1542, 2, 20})
    ->Args({7710, 0, 0})
    ->Args({7710, 1, 0})
    ->Args({7710, 2, 0})
    ->Args({7710, 2, 5})
    ->Args({7710, 2, 20})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(100);
BENCHMARK(BM_PeriodRecursion_Q3)->Arg(1542)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ControllerPeriod_PA)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);
// 100 periods each: the quasi-static A's factorisations are amortised over a motion.
// Arguments: nodes, the tools' speed in percent of the pull (10: 1.4 mm/s per tool, 100: 1.4 cm/s).
BENCHMARK(BM_ControllerPeriod_PA_QuasiStatic)
    ->Args({1542, 10})
    ->Args({7710, 10})
    ->Args({1542, 100})
    ->Args({7710, 100})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(100);
// Arguments: nodes, refresh, H.
BENCHMARK(BM_ControllerPeriod_MPC_QuasiStatic)
    ->Args({1542, 1, 10})
    ->Args({7710, 1, 10})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(100);
// Arguments: nodes, refresh, H (0: the default).
BENCHMARK(BM_ControllerPeriod_MPC)
    ->Args({1542, 1, 10})
    ->Args({1542, 5, 10})
    ->Args({1542, 1, 3})
    ->Args({1542, 1, 0})
    ->Args({7710, 1, 10})
    ->Args({7710, 1, 0})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
