#include "whirl/hopf.hpp"

#include "brent.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>
#include <tuple>
#include <stdexcept>

#include "whirl/eigen.hpp"

namespace whirl {

void HopfOptions::validate() const {
  if (parameter.empty()) throw std::invalid_argument("HopfOptions::parameter must name a model parameter");
  if (scan_steps < 2) throw std::invalid_argument("HopfOptions::scan_steps must be >= 2, got " + std::to_string(scan_steps));
  if (!(parameter_tolerance > 0.0)) throw std::invalid_argument("HopfOptions::parameter_tolerance must be > 0");
  if (max_iterations < 1) throw std::invalid_argument("HopfOptions::max_iterations must be >= 1");
  if (refinement != "newton" && refinement != "brent")
    throw std::invalid_argument("HopfOptions::refinement must be \"newton\" or \"brent\", got \"" + refinement + "\"");
  if (max_hz && !(*max_hz > 0.0)) throw std::invalid_argument("HopfOptions::max_hz must be > 0");
  if (from && to && !(std::isfinite(*from) && std::isfinite(*to) && *from < *to))
    throw std::invalid_argument("HopfOptions: the range [" + std::to_string(*from) + ", " + std::to_string(*to) +
                                "] must be finite with from < to");
}

namespace {

/// The eigenvalues within options.max_hz (all when unset).
Eigen::VectorXcd in_band(const Eigen::VectorXcd& values, const std::optional<double>& max_hz) {
  if (!max_hz) return values;
  std::vector<std::complex<double>> kept;
  for (const auto& v : values)
    if (std::abs(v.imag()) <= 2.0 * std::numbers::pi * *max_hz) kept.push_back(v);
  return Eigen::Map<const Eigen::VectorXcd>(kept.data(), static_cast<Eigen::Index>(kept.size()));
}

/// Eigenvalues of the state matrix at the model's current parameters (the
/// equilibrium warm-started from `guess`, updated on return).
Eigen::VectorXcd spectrum_at(const Model& model, std::optional<Eigen::VectorXd>& guess,
                             const std::optional<double>& max_hz = {}) {
  const OperatingPoint op = linearise(model, guess);
  guess = op.equilibrium.q;
  return in_band(eigen_decompose(op.state_matrix, false).values, max_hz);
}

}  // namespace

double max_real_part(const Model& model, std::optional<Eigen::VectorXd>& guess) {
  return spectrum_at(model, guess).real().maxCoeff();
}

std::pair<double, double> HopfOptions::range(const Model& model) const {
  const double current = model.parameter(parameter);  // throws for unknown names
  double lo, hi;
  if (from && to) {
    lo = *from;
    hi = *to;
  } else if (parameter == "mu") {
    lo = from.value_or(0.05);
    hi = to.value_or(1.5);
  } else {
    lo = from.value_or(current / 2);
    hi = to.value_or(current * 2);
    if (lo > hi) std::swap(lo, hi);
  }
  if (!(lo < hi)) throw std::invalid_argument("find_hopf: empty search range for '" + parameter + "'");
  return {lo, hi};
}

HopfResult HopfOptions::start(const Model& model) const {
  validate();
  HopfResult out;
  out.parameter = parameter;
  std::tie(out.range_from, out.range_to) = range(model);
  return out;
}

namespace {

/// The scan's bracket of the first sign change of the largest real part.
struct Bracket {
  bool found = false;
  double a = 0.0, fa = 0.0, b = 0.0, fb = 0.0;  ///< [a, b] and the largest real parts there
  Eigen::VectorXcd values_a, values_b;          ///< the spectra at the bracket's ends
  double smin = std::numeric_limits<double>::infinity(), smax = -smin;  ///< the scan's largest real parts
};

/// One dense Hopf search: the state its stages share.
struct DenseSearch {
  Model& model;
  const HopfOptions& options;
  HopfResult& out;
  std::optional<Eigen::VectorXd> guess;  ///< the equilibrium, warm-started along the search
  OperatingPoint op;                     ///< the last linearisation
  Eigenpair tracked;                     ///< the crossing pair, followed by refine_eigenpair
  Eigen::VectorXcd at_p0;                ///< the full spectrum at p0

  /// The full spectrum at p (equilibrium warm-started along the scan).
  Eigen::VectorXcd spectrum(double p) {
    model.set(options.parameter, p);
    ++out.evaluations;
    ++out.full_eigen_problems;
    return spectrum_at(model, guess, options.max_hz);
  }

  /// The first sign change of the largest real part on the scan; throws what the
  /// eigen-analysis throws.
  Bracket scan() {
    Bracket r;
    const double lo = out.range_from, hi = out.range_to;
    r.a = r.b = lo;
    for (int k = 0; k < options.scan_steps; ++k) {
      const double p = lo + (hi - lo) * k / (options.scan_steps - 1);
      Eigen::VectorXcd values = spectrum(p);
      const double s = values.real().maxCoeff();
      r.smin = std::min(r.smin, s);
      r.smax = std::max(r.smax, s);
      const bool crossed = k > 0 && (s > 0) != (r.fb > 0);
      if (crossed) r.a = r.b, r.fa = r.fb, r.values_a = std::move(r.values_b);
      r.b = p, r.fb = s;
      r.values_b = std::move(values);
      if (crossed) {
        r.found = true;
        break;
      }
    }
    return r;
  }

  /// The spectrum of the last linearisation, within the band.
  Eigen::VectorXcd spectrum_of_op() {
    ++out.full_eigen_problems;
    return in_band(eigen_decompose(op.state_matrix, false).values, options.max_hz);
  }

  void linearise_at(double p) {
    model.set(options.parameter, p);
    ++out.evaluations;
    op = linearise(model, guess);
    guess = op.equilibrium.q;
  }

  /// Re lambda(p) of the tracked pair (refine_eigenpair from its last value and vector).
  double track(double p, bool left = false) {
    linearise_at(p);
    const Eigen::Index n = op.system.size();
    const Eigen::VectorXcd start = tracked.vector.size() ? Eigen::VectorXcd(tracked.vector.head(n)) : Eigen::VectorXcd();
    Eigenpair e = refine_eigenpair(op.state_matrix, tracked.value, tracked.vector.size() ? &start : nullptr, left);
    if (!e.converged) throw std::runtime_error("the critical eigenvalue could not be tracked");
    tracked = std::move(e);
    return tracked.value.real();
  }

  /// Brent on the real part of the eigenvalue that sets the largest real part at the unstable
  /// end of the bracket, tracked by Newton (refine_eigenpair) instead of a full
  /// eigen-decomposition per iterate; false if that fails or another mode crosses first.
  bool refine_tracked(const Bracket& r, double& p0) {
    const bool unstable_at_b = r.fb > 0;  // else the crossing restabilises: follow a's unstable mode
    const Eigen::VectorXcd& unstable_end = unstable_at_b ? r.values_b : r.values_a;
    Eigen::Index kb = 0;
    unstable_end.real().maxCoeff(&kb);
    tracked.value = unstable_end[kb];
    if (tracked.value.imag() < 0) tracked.value = std::conj(tracked.value);
    try {
      const double first = track(unstable_at_b ? r.b : r.a);
      const double second = track(unstable_at_b ? r.a : r.b);
      const double fa_t = unstable_at_b ? second : first, fb_t = unstable_at_b ? first : second;
      if ((fa_t > 0) == (fb_t > 0)) return false;
      p0 = detail::brent([&](double p) { return track(p); }, r.a, r.b, fa_t, fb_t, options.parameter_tolerance, 0.0,
                         options.max_iterations, out.iterations);
      (void)track(p0, true);
      // The tracked mode must be the least stable one at p0; otherwise another mode
      // crossed inside the bracket first.
      const Eigen::VectorXcd all = spectrum_of_op();
      const double tol = 1e-8 * std::abs(tracked.value);
      if ((all.array() - tracked.value).abs().minCoeff() > tol || all.real().maxCoeff() > tracked.value.real() + tol)
        return false;
      at_p0 = all;
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }

  /// The safe path: Brent on the largest real part itself, then the least stable pair at p0.
  double refine_safely(const Bracket& r) {
    model.set(options.parameter, r.a);
    guess.reset();
    (void)spectrum(r.a);
    const auto sigma = [&](double p) { return spectrum(p).real().maxCoeff(); };
    const double p0 =
        detail::brent(sigma, r.a, r.b, r.fa, r.fb, options.parameter_tolerance, 0.0, options.max_iterations, out.iterations);
    linearise_at(p0);
    at_p0 = spectrum_of_op();
    Eigen::Index kb = 0;
    at_p0.real().maxCoeff(&kb);
    tracked = refine_eigenpair(op.state_matrix, at_p0[kb].imag() < 0 ? std::conj(at_p0[kb]) : at_p0[kb], nullptr, true);
    return p0;
  }

  /// The crossing at p0 (tracked there): NotFound for a real eigenvalue, else its frequency,
  /// transversality, vectors, margin and condition.
  void characterise(double p0);
};

void DenseSearch::characterise(double p0) {
  out.critical_value = p0;
  const std::complex<double> lambda = tracked.value;
  if (std::abs(lambda.imag()) <= 1e-9 * std::max(1.0, std::abs(lambda))) {
    out.status = Status::NotFound;
    std::ostringstream os;
    os << "the crossing at " << options.parameter << " = " << p0
       << " is by a real eigenvalue (static divergence), not a Hopf bifurcation";
    out.message = os.str();
    return;
  }
  const Eigen::VectorXcd& phi = tracked.vector;
  const Eigen::VectorXcd& w = tracked.left;  // w^T A = lambda w^T, w^T phi = 1
  // Total derivative of A along the equilibrium branch, central differences.
  const double h = 1e-6 * std::max(std::abs(p0), 1e-3);
  model.set(options.parameter, p0 + h);
  const Eigen::MatrixXd A_plus = linearise(model, op.equilibrium.q).state_matrix;
  model.set(options.parameter, p0 - h);
  const Eigen::MatrixXd A_minus = linearise(model, op.equilibrium.q).state_matrix;
  out.evaluations += 2;
  const Eigen::MatrixXd dA = (A_plus - A_minus) / (2.0 * h);
  out.transversality = (w.transpose() * dA * phi).value().real();

  out.omega_rad_s = lambda.imag();
  out.frequency_hz = lambda.imag() / (2.0 * std::numbers::pi);
  out.direction = out.transversality > 0 ? "stable-to-unstable" : "unstable-to-stable";
  out.right_eigenvector = phi;
  out.left_eigenvector = w.conjugate();
  out.equilibrium = op.equilibrium.q;
  out.dof_names = op.system.dof_names();
  out.margin = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < at_p0.size(); ++j) {
    const auto v = at_p0[j];
    if (std::abs(v - lambda) < 1e-6 * std::abs(lambda) || std::abs(v - std::conj(lambda)) < 1e-6 * std::abs(lambda))
      continue;
    if (std::abs(v.real()) < out.margin) {
      out.margin = std::abs(v.real());
      out.nearest_other_eigenvalue = v;
    }
  }
  const Eigen::Index n = op.system.size();
  const Eigen::VectorXd share = phi.head(n).cwiseAbs2();
  for (Eigen::Index i = 0; i < n; ++i)
    out.dominant_dofs.emplace_back(out.dof_names[static_cast<std::size_t>(i)], share[i] / share.sum());
  std::sort(out.dominant_dofs.begin(), out.dominant_dofs.end(), [](auto& x, auto& y) { return x.second > y.second; });
  out.status = Status::Converged;
  std::ostringstream os;
  os << "Hopf point at " << options.parameter << " = " << std::setprecision(10) << p0;
  out.message = os.str();
  // The quadratic's vectors: u = phi's displacements, and M^-H of psi's second half (psi = conj(w)).
  // K_t is the dense system's (a reduction's contact vectors are dense: as triplets, its 432
  // rank-one terms on 473 coordinates took 2 s and 1.5 GB).
  const SparseSystem sparse = SparseSystem::from_dense(op.system);
  const Eigen::VectorXcd left = w.tail(n).conjugate().cwiseQuotient(op.system.mass.cast<std::complex<double>>());
  const SparseMatrix tangent = op.system.tangent_stiffness(op.equilibrium.q).sparseView(0.0, 0.0);
  out.assess_condition(eigenvalue_condition(sparse.mass, sparse.damping, tangent, lambda, phi.head(n), left), lambda,
                       {at_p0.data(), at_p0.data() + at_p0.size()});
}

}  // namespace

HopfResult find_hopf(Model model, const HopfOptions& options) {
  HopfResult out = options.start(model);
  DenseSearch search{model, options, out, {}, {}, {}, {}};
  Bracket bracket;
  try {
    bracket = search.scan();
  } catch (const std::exception& e) {
    if (is_input_error(e)) throw;  // e.g. a derived parameter as -p, a stiffness that evaluates to inf
    out.status = Status::NotFound;
    out.message = std::string("while scanning ") + options.parameter + ": " + e.what();
    return out;
  }
  if (!bracket.found) {
    std::ostringstream os;
    os << "no crossing of the imaginary axis for " << options.parameter << " in [" << out.range_from << ", "
       << out.range_to << "]: the largest real part stays " << (bracket.smax < 0 ? "negative" : "positive")
       << " (between " << bracket.smin << " and " << bracket.smax << " 1/s)";
    out.status = Status::NotFound;
    out.message = os.str();
    return out;
  }
  double p0 = 0.0;
  if (!search.refine_tracked(bracket, p0)) p0 = search.refine_safely(bracket);
  search.characterise(p0);
  return out;
}

void HopfResult::assess_condition(const EigenvalueCondition& c, std::complex<double> lambda,
                                  const std::vector<std::complex<double>>& spectrum) {
  eigenvalue_condition = c.condition;
  critical_value_error = (std::abs(lambda.real()) + c.error) / std::abs(transversality);
  // The nearest other eigenvalue: the spectrum's second nearest (its nearest is lambda's own
  // copy), or the conjugate.
  std::vector<double> distances;
  for (const std::complex<double> v : spectrum) distances.push_back(std::abs(v - lambda));
  std::sort(distances.begin(), distances.end());
  const double nearest = std::min(distances.size() > 1 ? distances[1] : INFINITY, 2.0 * std::abs(omega_rad_s));
  coalescence = c.error / nearest;
  if (!(coalescence > kCoalescenceSingular)) return;
  std::ostringstream os;
  os << std::setprecision(3) << "the critical pair at " << parameter << " = " << std::setprecision(10)
     << critical_value << std::setprecision(3) << " is nearly defective (two modes coalesce): its eigenvalue's error, about "
     << c.error << " 1/s, is " << coalescence << " times its distance to the nearest other eigenvalue (condition number "
     << c.condition << "), so its eigenvectors, the transversality and the normal form cannot be trusted";
  status = Status::Singular;
  message = os.str();
}

std::string HopfResult::report() const {
  std::ostringstream os;
  if (!ok()) {
    os << "Hopf search: " << message << '\n';
    return os.str();
  }
  os << std::setprecision(10);
  os << "Hopf bifurcation (" << evaluations << " eigenvalue problems, " << full_eigen_problems << " of them full, "
     << iterations << " " << refinement << " iterations)\n"
     << "  " << parameter << "0 = " << critical_value << "   (searched [" << range_from << ", " << range_to << "])\n"
     << "  frequency = " << std::setprecision(7) << frequency_hz << " Hz  (omega0 = " << omega_rad_s << " rad/s)\n"
     << "  transversality d(sigma)/d" << parameter << " = " << transversality << " 1/s  -> " << direction
     << " with increasing " << parameter << "\n";
  if (lyapunov)
    os << "  first Lyapunov coefficient l1 = " << lyapunov->l1 << "  (c1 = " << lyapunov->c1.real()
       << (lyapunov->c1.imag() < 0 ? " - " : " + ") << std::abs(lyapunov->c1.imag()) << "i, the full model's normal form): "
       << (lyapunov->supercritical ? "supercritical" : "subcritical") << " (modes above the band not checked)\n";
  os << "  eigenvalue condition number = " << std::setprecision(3) << eigenvalue_condition << "  (relative; "
     << parameter << "0's error about " << critical_value_error
     << "; the eigenvalue's error over its distance to the nearest one " << coalescence << ")\n";
  if (coalescence > kCoalescenceWarning)
    os << "  warning: two modes nearly coalesce: the transversality and the normal form have a relative error of about "
       << coalescence << "\n";
  os << std::setprecision(7);
  os << "  margin to the other eigenvalues = " << margin << " 1/s  (nearest: " << nearest_other_eigenvalue.real()
     << (nearest_other_eigenvalue.imag() < 0 ? " - " : " + ") << std::abs(nearest_other_eigenvalue.imag()) << "i)\n"
     << "  critical mode, dominant DOFs:";
  for (std::size_t k = 0; k < 4 && k < dominant_dofs.size(); ++k)
    os << ' ' << dominant_dofs[k].first << ' ' << std::setprecision(3) << 100 * dominant_dofs[k].second << '%';
  os << "\n  equilibrium at " << parameter << "0:\n" << std::scientific << std::setprecision(6);
  if (dof_names.size() > 30) {  // an FE model: the largest displacement only
    Eigen::Index i = 0;
    const double largest = equilibrium.cwiseAbs().maxCoeff(&i);
    os << "    largest |q| = " << largest << " at DOF " << dof_names[static_cast<std::size_t>(i)] << " (of "
       << dof_names.size() << " DOFs)\n";
    return os.str();
  }
  for (std::size_t i = 0; i < dof_names.size(); ++i)
    os << "    " << std::left << std::setw(6) << dof_names[i] << std::right << std::setw(14)
       << equilibrium[static_cast<Eigen::Index>(i)] << '\n';
  return os.str();
}

}  // namespace whirl
