// The Hopf point followed in a second parameter, with its first Lyapunov
// coefficient, and the generalised Hopf points (hopf_curve.hpp).

#include "whirl/hopf_curve.hpp"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "brent.hpp"
#include "whirl/polynomial_system.hpp"

namespace whirl {

void HopfCurveOptions::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("whirl::HopfCurveOptions::" + what); };
  if (parameter.empty() || along.empty()) bad("parameter and along must name parameters");
  if (parameter == along) bad("along = parameter = '" + parameter + "': expected two different parameters");
  if (!(std::isfinite(from) && std::isfinite(to) && from != to))
    bad("from = " + std::to_string(from) + ", to = " + std::to_string(to) + ": expected two different finite values");
  if (steps < 2 || steps > kMaxCurveSteps)
    bad("steps = " + std::to_string(steps) + ", expected in [2, " + std::to_string(kMaxCurveSteps) + "]");
  if (!(tolerance > 0.0 && tolerance < 1e-2)) bad("tolerance = " + std::to_string(tolerance) + ", expected in (0, 1e-2)");
  hopf.validate();
}

namespace {

/// The Hopf point in p at q and its first Lyapunov coefficient.
HopfCurvePoint point_at(Model model, const HopfCurveOptions& o, double q) {
  HopfCurvePoint pt;
  pt.along = q;
  model.set(o.along, q);
  HopfOptions ho = o.hopf;
  ho.parameter = o.parameter;
  const HopfResult h = find_hopf(model, ho);
  pt.status = h.status;
  pt.message = h.message;
  pt.eigenvalue_condition = h.eigenvalue_condition;
  pt.coalescence = h.coalescence;
  if (!h.ok()) return pt;
  pt.critical_value = h.critical_value;
  pt.frequency_hz = h.frequency_hz;
  const CentreManifold cm = compute_centre_manifold(expand_about_branch(model, o.parameter, h.critical_value, 0), {});
  if (cm.status != Status::Converged) {
    pt.status = cm.status;
    pt.message = "centre manifold at the Hopf point: " + cm.message;
    return pt;
  }
  pt.lyapunov = cm.lyapunov();
  pt.criticality = pt.lyapunov->supercritical ? "supercritical" : "subcritical";
  return pt;
}

/// The generalised Hopf point between two converged points of opposite criticality.
GeneralizedHopf locate_bautin(const Model& model, const HopfCurveOptions& o, const HopfCurvePoint& a,
                              const HopfCurvePoint& b) {
  GeneralizedHopf gh;
  bool failed = false;
  auto re_c1 = [&](double q) {
    const HopfCurvePoint p = point_at(model, o, q);
    ++gh.evaluations;
    if (!p.lyapunov) failed = true;
    return p.lyapunov ? p.lyapunov->c1.real() : 0.0;
  };
  const double scale = std::max(std::abs(a.along) + std::abs(b.along), std::abs(o.to - o.from));
  int iterations = 0;
  const double q = detail::brent(re_c1, a.along, b.along, a.lyapunov->c1.real(), b.lyapunov->c1.real(), 0.0,
                                 o.tolerance * scale, 200, iterations);
  const HopfCurvePoint at = point_at(model, o, q);
  gh.along = q;
  gh.critical_value = at.critical_value;
  gh.frequency_hz = at.frequency_hz;
  gh.located = !failed && at.lyapunov.has_value() && iterations < 200;
  gh.subcritical_side = (b.along > a.along) == (b.lyapunov->c1.real() > 0.0) ? +1 : -1;
  return gh;
}

}  // namespace

HopfCurveResult hopf_curve(const Model& model, const HopfCurveOptions& o) {
  o.validate();
  (void)model.parameter(o.parameter);  // throws std::invalid_argument for unknown names
  (void)model.parameter(o.along);
  const auto start = std::chrono::steady_clock::now();
  HopfCurveResult out;
  out.parameter = o.parameter;
  out.along = o.along;
  for (int k = 0; k < o.steps; ++k)
    out.points.push_back(point_at(model, o, o.from + (o.to - o.from) * k / (o.steps - 1)));
  int failed = 0;
  for (std::size_t k = 0; k < out.points.size(); ++k) {
    const HopfCurvePoint &a = out.points[k];
    if (!a.lyapunov) ++failed;
    if (k + 1 == out.points.size()) break;
    const HopfCurvePoint& b = out.points[k + 1];
    if (a.lyapunov && b.lyapunov && (a.lyapunov->c1.real() > 0.0) != (b.lyapunov->c1.real() > 0.0))
      out.generalized_hopf.push_back(locate_bautin(model, o, a, b));
  }
  out.status = failed == 0 ? Status::Converged : Status::NotFound;
  std::ostringstream os;
  os << out.points.size() - static_cast<std::size_t>(failed) << " of " << out.points.size() << " Hopf points found, "
     << out.generalized_hopf.size() << " generalised Hopf point(s)";
  out.message = os.str();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

std::string HopfCurveResult::report() const {
  std::ostringstream os;
  os << "Hopf curve of " << parameter << " along " << along << ": " << message << '\n';
  os << "  " << std::setw(14) << along << std::setw(16) << parameter + "0" << std::setw(12) << "freq (Hz)"
     << std::setw(16) << "l1" << "  criticality\n";
  for (const auto& p : points) {
    os << "  " << std::setprecision(7) << std::setw(14) << p.along;
    if (p.lyapunov) {
      os << std::setw(16) << std::setprecision(9) << p.critical_value << std::setw(12) << std::setprecision(6)
         << p.frequency_hz << std::setw(16) << std::setprecision(4) << p.lyapunov->l1 << "  " << p.criticality;
      if (p.coalescence > kCoalescenceWarning)
        os << "  (warning: two modes nearly coalesce: l1's relative error about " << std::setprecision(2)
           << p.coalescence << ")";
      os << '\n';
    } else
      os << "  (" << to_string(p.status) << ": " << p.message << ")\n";
  }
  for (const auto& g : generalized_hopf)
    os << "  generalised Hopf point at " << along << " = " << std::setprecision(10) << g.along << ", " << parameter
       << " = " << g.critical_value << ", " << std::setprecision(6) << g.frequency_hz << " Hz; subcritical "
       << (g.subcritical_side > 0 ? "above" : "below") << " it" << (g.located ? "" : " (not refined)") << '\n';
  return os.str();
}

}  // namespace whirl
