#pragma once
// The benchmarks' timer: the best wall time of `repeats` runs (the least disturbed
// by the other jobs of a shared machine).

#include <algorithm>
#include <chrono>
#include <functional>

namespace whirl::bench {

inline double best_of(int repeats, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

}  // namespace whirl::bench
