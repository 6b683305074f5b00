// Issue 9: the whole cycle branch of the brake at 10 bar (mu0 to 1.5 mu0, Floquet
// multipliers at every point, every fold / period doubling / torus point located),
// as a ratio against the adaptive time integration to one settled cycle at 1.1 mu0
// measured in the same run; and the fold-of-cycles curve in (mu, P).
//
//   build/bench/bench_branch [repeats]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>

#include "best_of.hpp"
#include "whirl/continuation.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/hopf.hpp"
#include "whirl/simulate.hpp"

using whirl::bench::best_of;

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const whirl::Model brake = whirl::Model::from_file(WHIRL_BENCH_MODELS_DIR "/brake-sinou2004.toml");
  const whirl::HopfResult hopf = whirl::find_hopf(brake);
  whirl::Model at = brake;
  at.set("mu", 1.1 * hopf.critical_value);
  const double integration = best_of(repeats, [&] { (void)whirl::simulate(at, whirl::SimulationOptions{}); });

  whirl::ContinuationOptions o;
  o.to_factor = 1.5;
  o.check_factors.clear();
  o.compare_reduced = false;
  whirl::BranchResult branch;
  const double b = best_of(repeats, [&] { branch = whirl::continue_limit_cycle(brake, o, hopf); });
  whirl::FoldOfCyclesResult folds;
  const double f = best_of(repeats, [&] { folds = whirl::fold_of_cycles(brake, whirl::FoldOfCyclesOptions{}); });

  std::printf("brake, best of %d; ratios against the adaptive time integration to a settled cycle at 1.1 mu0, "
              "10 bar (%.3f s here)\n\n", repeats, integration);
  std::printf("%-66s %10s %14s\n", "computation", "wall (s)", "vs integration");
  std::printf("%-66s %10.3f %13.2fx\n", "one time integration (adaptive, settled at 1.1 mu0)", integration, 1.0);
  std::printf("%-66s %10.3f %13.2fx\n", "branch mu0 -> 1.5 mu0 with Floquet and located bifurcations", b, b / integration);
  std::printf("%-66s %10.3f %13.2fx\n", "fold of cycles in (mu, P), 5-30 bar, with the Hopf curve", f, f / integration);
  std::printf("\nbranch: %zu points, %zu bifurcations, %d factorisations (%d dense), %d Floquet evaluations\n",
              branch.points.size(), branch.bifurcations.size(), branch.factorisations, branch.dense_factorisations,
              branch.floquet_evaluations);
  std::printf("fold of cycles: %zu points, %s\n", folds.points.size(), folds.message.c_str());
  return 0;
}
