// The limit cycle of the brake at 1.1 mu0 two ways: the paper's reduced chain
// (fast, flagged when out of its depth) and full-system harmonic balance (accurate),
// both from one Hopf search.
#include <iostream>

#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"

int main() {
  const whirl::Model brake = whirl::load_model("brake-sinou2004");
  whirl::LimitCycleOptions options;
  options.factor = 1.1;
  options.hopf = whirl::find_hopf(brake);  // optional: computed by compute_limit_cycle when unset
  options.method = whirl::LimitCycleMethod::Reduced;  // m = 2, simplified, Pade [3/2], H = 1
  std::cout << whirl::compute_limit_cycle(brake, options).report();
  options.method = whirl::LimitCycleMethod::HarmonicBalance;
  std::cout << whirl::compute_limit_cycle(brake, options).report();
  return 0;
}
