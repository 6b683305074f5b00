// Issues 3 and 4: wall time to the limit cycle of the brake at 1.1 mu0 by every
// route, as ratios against the full time integration to a settled cycle measured
// in the same run (the reference the paper compares with).
//
//   build/bench/bench_limit_cycle [repeats]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "whirl/limit_cycle.hpp"
#include "whirl/simulate.hpp"

namespace {

double best_of(int repeats, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const whirl::Model brake = whirl::Model::from_file(WHIRL_BENCH_MODELS_DIR "/brake-sinou2004.toml");

  struct Row {
    std::string name;
    double seconds;
  };
  std::vector<Row> rows;
  for (auto method : {whirl::IntegrationMethod::Adaptive, whirl::IntegrationMethod::Implicit,
                      whirl::IntegrationMethod::Rk4}) {
    whirl::SimulationOptions o;
    o.factor = 1.1;
    o.integration.method = method;
    const double t = best_of(method == whirl::IntegrationMethod::Adaptive ? repeats : 1,
                             [&] { (void)whirl::simulate(brake, o); });
    rows.push_back({"time integration to a settled cycle (" + std::string(whirl::to_string(method)) + ")", t});
  }
  whirl::LimitCycleOptions reduced;
  reduced.method = whirl::LimitCycleMethod::Reduced;
  double hopf_s = 0.0;
  rows.push_back({"reduced chain (m=2, simplified, Pade [3/2], H=1)", best_of(20 * repeats, [&] {
                    hopf_s = whirl::compute_limit_cycle(brake, reduced).timings_s.at("hopf_s");
                  })});
  rows.push_back({"  of which after the Hopf point (expansion to amplitudes)", rows.back().seconds - hopf_s});
  whirl::LimitCycleOptions full;
  full.convergence_check = false;
  rows.push_back({"full-system harmonic balance (H=7)", best_of(repeats, [&] { (void)whirl::compute_limit_cycle(brake, full); })});

  const double baseline = rows.front().seconds;
  std::printf("brake at 1.1 mu0, best of %d; baseline = %s\n\n", repeats, rows.front().name.c_str());
  std::printf("%-62s %12s %14s\n", "route", "wall (s)", "speed-up");
  for (const auto& r : rows) std::printf("%-62s %12.6f %13.1fx\n", r.name.c_str(), r.seconds, baseline / r.seconds);
  return 0;
}
