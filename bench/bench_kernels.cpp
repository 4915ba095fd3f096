// Google Benchmark micro-benchmarks of the solver's hot kernels:
//   - ShellForces::update: strain rate, return map and internal force over all stress points
//     (one explicit step's force evaluation), elastic and plastic, per particle; the third
//     argument the assembly (0 the per-slot buffer of before, ForceAssembly::kSlotBuffer, with
//     the scalar sums; 1 the direct one): Google Benchmark's CPU time is the A/B on a loaded
//     machine;
//   - returnMap on one thickness point, elastic and plastic.
//
//   build/bench/bench_kernels [--benchmark_filter=...]
// The items-per-second counter of the force kernel counts particles: its inverse is the cost per
// particle per force evaluation (compare bench/run_plate, which times the whole step).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <vector>

#include "../tests/solver/test_helpers.hpp"
#include "j2.hpp"
#include "shape_functions.hpp"
#include "shell_kinematics.hpp"
#include "shell_state.hpp"
#include "stress_points.hpp"

namespace {

shiprk::Material steel(bool plastic) {
  shiprk::Material m;
  m.name = "steel";
  m.youngsModulus = 210e9;
  m.poissonRatio = 0.3;
  m.density = 7800.0;
  if (plastic) m.yieldStress = 235e6;
  return m;
}

// Internal force on a side × side plate bent into a dome, so that the plastic variant yields.
void internalForce(benchmark::State& st, bool plastic) {
  const int side = static_cast<int>(st.range(0));
  omp_set_num_threads(static_cast<int>(st.range(1)));
  const auto model = shiprk::makePlateModel(side, side, 1.0, 1.0, 0.01, steel(plastic));
  const auto points = shiprk::makeStressPoints(model);
  const auto table = shiprk::stressPointShapeFunctions(model, points, 2.0);
  shiprk::ShellForces forces(model, points, table, 3, 0.1);
  forces.setAssembly(st.range(2) == 0 ? shiprk::ForceAssembly::kSlotBuffer
                                      : shiprk::ForceAssembly::kDirect);
  shiprk::ShellState state;
  state.initialise(model, points.size(), 3);
  const std::size_t n = model.numParticles();
  for (std::size_t i = 0; i < n; ++i) {  // a dome-shaped velocity: bending and stretching
    const double x = model.x[i] - 0.5, y = model.y[i] - 0.5;
    state.v[3 * i + 2] = 50.0 * (0.5 - x * x - y * y);
  }
  std::vector<double> force(3 * n), moment(3 * n);
  const double dt = 1e-6;
  for (auto _ : st) {
    for (std::size_t i = 0; i < 3 * n; ++i) state.x[i] += dt * state.v[i];
    state.fiberPrev = state.fiber;
    benchmark::DoNotOptimize(forces.update(state, dt, force, moment));
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<long>(n));
}

void BM_InternalForceElastic(benchmark::State& st) { internalForce(st, false); }
void BM_InternalForcePlastic(benchmark::State& st) { internalForce(st, true); }
BENCHMARK(BM_InternalForceElastic)
    ->ArgsProduct({{100}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_InternalForcePlastic)
    ->ArgsProduct({{100}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

void returnMapBench(benchmark::State& st, double strainIncrement) {
  const shiprk::Material m = steel(true);
  const double d[5] = {strainIncrement, -0.3 * strainIncrement, 0.5 * strainIncrement, 0, 0};
  for (auto _ : st) {
    shiprk::MaterialState s;
    benchmark::DoNotOptimize(shiprk::returnMap(m, d, 1e-6, s));
    benchmark::DoNotOptimize(s.stress[0]);
  }
}
void BM_ReturnMapElastic(benchmark::State& st) { returnMapBench(st, 1e-5); }
void BM_ReturnMapPlastic(benchmark::State& st) { returnMapBench(st, 1e-2); }
BENCHMARK(BM_ReturnMapElastic);
BENCHMARK(BM_ReturnMapPlastic);

}  // namespace

BENCHMARK_MAIN();
