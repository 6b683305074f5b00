// Issue 2 benchmarks: one Hopf point of the brake after the model is loaded, and
// stability-map throughput, each beside the baseline of one linearisation plus
// eigenvalue problem (equilibrium + 30 x 30 eigenvalues) measured in the same run.
//
//   build/bench/bench_linear --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"
#include "whirl/map.hpp"

namespace {

const whirl::Model& brake() {
  static const whirl::Model m = whirl::Model::from_file(WHIRL_BENCH_MODELS_DIR "/brake-sinou2004.toml");
  return m;
}

/// Baseline: assemble, solve the equilibrium, eigenvalues of the state matrix.
void BM_LinearisationBaseline(benchmark::State& state) {
  std::optional<Eigen::VectorXd> guess;
  whirl::Model m = brake();
  double mu = 0.3;
  for (auto _ : state) {
    m.set("mu", mu);
    mu = mu < 0.5 ? mu + 1e-4 : 0.3;  // a new parameter each time, warm-started as in a scan
    benchmark::DoNotOptimize(whirl::max_real_part(m, guess));
  }
}
BENCHMARK(BM_LinearisationBaseline)->Unit(benchmark::kMicrosecond);

/// One Hopf point in mu with the default options (scan + Brent + characterisation).
void BM_HopfPoint(benchmark::State& state) {
  const whirl::Model m = brake();
  int evaluations = 0, full = 0;
  for (auto _ : state) {
    const whirl::HopfResult h = whirl::find_hopf(m);
    evaluations = h.evaluations;
    full = h.full_eigen_problems;
    benchmark::DoNotOptimize(h.critical_value);
  }
  state.counters["eigen_problems"] = evaluations;
  state.counters["full_eigen_problems"] = full;
}
BENCHMARK(BM_HopfPoint)->Unit(benchmark::kMillisecond);

/// The (mu, P) map on a 50 x 50 grid with both cores, without the boundary trace.
void BM_StabilityMap(benchmark::State& state) {
  whirl::MapOptions o;
  o.x_steps = o.y_steps = 50;
  o.trace_boundary = false;
  o.threads = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(whirl::stability_map(brake(), o).max_real_part(0, 0));
  state.counters["points_per_s"] =
      benchmark::Counter(static_cast<double>(o.x_steps * o.y_steps), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_StabilityMap)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
