// Issues 3 and 4: wall time to the limit cycle of the brake at 1.1 mu0 by every
// route from the Hopf point, as ratios against the full time integration to a
// settled cycle measured in the same run (the reference the paper compares with).
//
//   build/bench/bench_limit_cycle [repeats]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "best_of.hpp"
#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/simulate.hpp"

using whirl::bench::best_of;

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const whirl::Model brake = whirl::Model::from_file(WHIRL_BENCH_MODELS_DIR "/brake-sinou2004.toml");

  struct Row {
    std::string name;
    double seconds;
  };
  std::vector<Row> rows;
  // Every route starts from the Hopf point of the linear analysis (computed once per
  // model, shared by every factor of a study); its own cost is the first row.
  whirl::HopfResult hopf;
  rows.push_back({"Hopf search (find_hopf; shared by every route)", best_of(50 * repeats, [&] { hopf = whirl::find_hopf(brake); })});
  whirl::Model at = brake;
  at.set("mu", 1.1 * hopf.critical_value);
  for (auto method : {whirl::IntegrationMethod::Adaptive, whirl::IntegrationMethod::Implicit,
                      whirl::IntegrationMethod::Rk4}) {
    whirl::SimulationOptions o;
    o.integration.method = method;
    const double t = best_of(method == whirl::IntegrationMethod::Implicit ? 1 : repeats, [&] { (void)whirl::simulate(at, o); });
    rows.push_back({"time integration to a settled cycle (" + std::string(whirl::to_string(method)) + ")", t});
  }
  whirl::LimitCycleOptions reduced;
  reduced.method = whirl::LimitCycleMethod::Reduced;
  reduced.hopf = hopf;
  rows.push_back({"reduced chain (m=2, simplified, Pade [3/2], H=1)", best_of(50 * repeats, [&] {
                    (void)whirl::compute_limit_cycle(brake, reduced);
                  })});
  rows.push_back({"  the same with the Hopf search", rows.front().seconds + rows.back().seconds});
  whirl::LimitCycleOptions full;
  full.convergence_check = false;
  full.hopf = hopf;
  rows.push_back({"full-system harmonic balance (H=7)", best_of(repeats, [&] { (void)whirl::compute_limit_cycle(brake, full); })});

  const double adaptive = rows[1].seconds, rk4 = rows[3].seconds;
  std::printf("brake at 1.1 mu0, best of %d; speed-up against the adaptive (error-controlled, the default) "
              "and the fixed-step RK4 integration\n\n", repeats);
  std::printf("%-58s %12s %12s %12s\n", "route", "wall (s)", "vs adaptive", "vs rk4");
  for (const auto& r : rows)
    std::printf("%-58s %12.6f %11.1fx %11.1fx\n", r.name.c_str(), r.seconds, adaptive / r.seconds, rk4 / r.seconds);
  return 0;
}
