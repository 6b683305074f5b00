#pragma once
// Brent's root finder, shared by the Hopf search and the Hopf curve (internal).

#include <algorithm>
#include <cmath>
#include <limits>

namespace whirl::detail {

/// Brent's method on f over [a, b] with f(a) f(b) < 0 (Brent 1973, "zero"): returns
/// the root to within rtol |x| + atol, or the first point with |f| <= ftol (the accuracy
/// of f itself, below which its sign is noise), after at most max_iterations evaluations
/// of f (their count in `iterations`).
template <typename F>
double brent(F&& f, double a, double b, double fa, double fb, double rtol, double atol, int max_iterations,
             int& iterations, double ftol = 0.0) {
  double c = a, fc = fa, d = b - a, e = d;
  for (iterations = 0; iterations < max_iterations; ++iterations) {
    if ((fb > 0) == (fc > 0)) { c = a; fc = fa; d = e = b - a; }
    if (std::abs(fc) < std::abs(fb)) { a = b; b = c; c = a; fa = fb; fb = fc; fc = fa; }
    const double tol = 2.0 * std::numeric_limits<double>::epsilon() * std::abs(b) + 0.5 * rtol * std::abs(b) +
                       0.5 * atol + 1e-300;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || std::abs(fb) <= ftol) return b;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      double p, q, r;
      const double s = fb / fa;
      if (a == c) { p = 2.0 * m * s; q = 1.0 - s; }
      else { q = fa / fc; r = fb / fc; p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)); q = (q - 1.0) * (r - 1.0) * (s - 1.0); }
      if (p > 0) q = -q; else p = -p;
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) { e = d; d = p / q; }
      else { d = m; e = m; }
    } else { d = m; e = m; }
    a = b; fa = fb;
    b += std::abs(d) > tol ? d : (m > 0 ? tol : -tol);
    fb = f(b);
  }
  return b;
}

}  // namespace whirl::detail
