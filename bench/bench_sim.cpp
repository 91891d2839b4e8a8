// The FEM plant (sim/fem_plant): one control period (30 ms of real time) of the thesis's
// block meshed at 1542 and 7710 nodes, with gravity, a table and three tools holding
// patches, in a moving state. Real time means a period in under 30 ms.
//   build/bench/bench_sim --benchmark_min_time=0.5   (or ./bench/run.sh)
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "msm/sim/fem_plant.hpp"

namespace {

using namespace msm;

constexpr double kPeriod = 0.03;

FemPlant& plant(int nodes) {
  static std::map<int, std::unique_ptr<FemPlant>> cache;
  auto it = cache.find(nodes);
  if (it != cache.end()) return *it->second;
  const Mesh mesh = make_block({0.125, 0.125, 0.0625}, nodes);
  FemParams p;
  p.dt = kPeriod / fem_stable_substeps(mesh, p.material, kPeriod);
  p.gravity = {0, 0, -9.81};
  p.table = TablePlane{0.0, 0.5};
  std::vector<std::vector<int>> tools;
  for (const Eigen::Vector3d& t : {Eigen::Vector3d(0.03, 0.03, 0.0625), Eigen::Vector3d(0.095, 0.03, 0.0625),
                                   Eigen::Vector3d(0.0625, 0.095, 0.0625)})
    tools.push_back(grasped_nodes(mesh, t, 0.006));
  auto pl = std::make_unique<FemPlant>(mesh, p, tools, std::vector<int>{nearest_node(mesh, {0.06, 0.06, 0.0625})});
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 3);
  u.col(0) << 0.01, 0, 0.01;
  for (int k = 0; k < 10; ++k) pl->step(u, kPeriod);
  return *cache.emplace(nodes, std::move(pl)).first->second;
}

void BM_FemPeriod(benchmark::State& state) {
  FemPlant& pl = plant(static_cast<int>(state.range(0)));
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, 3);
  double sign = 1;
  for (auto _ : state) {
    u(2, 1) = 0.005 * sign;
    sign = -sign;
    benchmark::DoNotOptimize(pl.step(u, kPeriod));
  }
  state.counters["substeps"] = kPeriod / pl.params().dt;
  state.counters["tets"] = static_cast<double>(pl.mesh().tetrahedra.cols());
}
BENCHMARK(BM_FemPeriod)->Arg(1542)->Arg(7710)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
