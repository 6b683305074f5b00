// The Hopf point of a sparse model (docs/fe-models.md "Sparse path"): a scan of the band's
// largest real part (on a reduction of an FE model), then Newton's method from the
// reduction's prediction, or Brent's on a bracket, on the real part of the critical pair,
// followed from value to value on the quadratic eigenproblem (refine_quadratic_eigenpair:
// one sparse LU each).

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "brent.hpp"
#include "whirl/hopf.hpp"
#include "whirl/lyapunov.hpp"
#include "whirl/modal_reduction.hpp"

namespace whirl {
namespace {

/// The critical pair followed along the parameter: equilibrium and eigenpair warm-started.
struct Tracker {
  Model& model;
  const std::string& parameter;
  std::optional<Eigen::VectorXd> guess;
  QuadraticEigenpair pair;
  SparseSystem system;
  EquilibriumResult equilibrium;
  int evaluations = 0;
  const std::function<void(const std::string&)>* stage = nullptr;
  double at = std::numeric_limits<double>::quiet_NaN();  ///< the parameter of the state above
  /// The last equilibrium's LU: the next, at a nearby value, starts with chord steps on it.
  std::shared_ptr<SparseTangentLU> tangent = make_sparse_tangent_lu();
  /// The pair's last LU and the parameter of its pencil: a value within kNearValue of it
  /// refines its pair on it (Newton's last values, a step of 1e-5 or less, skip their LUs).
  std::shared_ptr<PencilLU> pencil_lu{};
  double pencil_at = std::numeric_limits<double>::quiet_NaN();
  static constexpr double kNearValue = 1e-3;  ///< relative to |p|

  /// The sparse system and its equilibrium at p (warm-started from `guess`, updated).
  void settle(double p) {
    at = std::numeric_limits<double>::quiet_NaN();
    model.set(parameter, p);
    system = model.assemble_sparse();
    EquilibriumOptions eo;
    eo.initial_guess = guess;
    eo.tangent = tangent;
    equilibrium = solve_equilibrium(system, eo);
    if (!equilibrium.ok()) throw std::runtime_error("equilibrium at " + parameter + " = " + std::to_string(p) + ": " + equilibrium.message);
    guess = equilibrium.q;
  }

  void release_pencil() {
    pencil_lu.reset();
    pencil_at = std::numeric_limits<double>::quiet_NaN();
  }

  double operator()(double p) {
    if (stage && *stage) (*stage)("Hopf: following the critical mode at " + parameter + " = " + std::to_string(p));
    ++evaluations;
    settle(p);
    if (!(std::abs(p - pencil_at) <= kNearValue * std::abs(p))) pencil_lu = make_pencil_lu();
    QuadraticEigenpair next = refine_quadratic_eigenpair(system, system.tangent_stiffness(equilibrium.q), pair.value,
                                                         pair.u, true, pencil_lu);
    if (next.factorisations > 0) pencil_at = p;
    if (!next.converged) throw std::runtime_error("the critical eigenvalue could not be followed");
    pair = std::move(next);
    at = p;
    return pair.value.real();
  }

  /// d lambda / dp of the pair at `at`: lambda' = -w^H (dQ/dp) u with its left vector w
  /// (w^H Q'(lambda) u = 1), dQ/dp u the central difference of Q(lambda) u between the
  /// equilibria at at -+ h, h = 1e-5 |at| (two warm-started equilibria, no eigenproblem:
  /// the equilibrium's shift and any parameter of M, C or K count). The state stays at `at`.
  std::complex<double> slope() {
    if (pair.left.size() == 0) throw std::runtime_error("the critical pair's left eigenvector was not found");
    const double p = at, h = 1e-5 * std::max(std::abs(p), 1e-3);
    SparseSystem kept_system = std::move(system);
    EquilibriumResult kept_equilibrium = std::move(equilibrium);
    const std::optional<Eigen::VectorXd> kept_guess = guess;
    const std::complex<double> l = pair.value;
    const auto q_u = [&](double x) -> Eigen::VectorXcd {
      settle(x);
      return quadratic_pencil_times(system.mass, system.damping, system.tangent_stiffness(equilibrium.q), l, pair.u);
    };
    const Eigen::VectorXcd derivative = (q_u(p + h) - q_u(p - h)) / (2.0 * h);
    system = std::move(kept_system), equilibrium = std::move(kept_equilibrium), guess = kept_guess;
    model.set(parameter, p);
    at = p;
    return -pair.left.dot(derivative);
  }
};

/// Relative accuracy of a followed eigenvalue (refine_quadratic_eigenpair's last step, 1e-13).
constexpr double kEigenvalueAccuracy = 1e-12;

/// Normal modes of the scan's reduction (with the contact pairs' static residual modes).
constexpr int kPredictorModes = 60;

/// The reduction's modes at p within the band (dense), the state vectors in reduced
/// coordinates; with `vectors` false their eigenvalues only: the scan and its Brent need no
/// more, and the decomposition then takes about half as long (on the 99,090-DOF brake the
/// reduction has 493 coordinates, and its scan took 80 s with the vectors).
StabilityResult predict(Reduction& reduction, const std::string& parameter, double p, const BandOptions& band,
                        bool vectors = true) {
  reduction.model.set(parameter, p);
  StabilityResult st = analyse_stability(linearise(reduction.model), vectors);
  std::erase_if(st.modes, [&](const Mode& m) { return m.frequency_hz > band.max_hz || m.eigenvalue.imag() <= 0.0; });
  if (st.modes.empty()) {
    st.status = Status::NotFound;
    st.message = "the reduction has no mode in the band";
    return st;
  }
  st.least_stable = 0;
  for (std::size_t i = 0; i < st.modes.size(); ++i)
    if (st.modes[i].real_part > st.modes[st.least_stable].real_part) st.least_stable = i;
  st.max_real_part = st.modes[st.least_stable].real_part;
  return st;
}

/// The reduction's crossing p_r in [a, b] (Brent on its band's largest real part). `track`'s
/// pair is the reduction's critical pair there lifted to the full model (u = T u_r), for
/// refine_quadratic_eigenpair to take to the full model's pair, and its equilibrium guess
/// the reduction's equilibrium there lifted (q = T z: the basis holds the static shape).
double predict_crossing(Reduction& reduction, const BandOptions& band, Tracker& track, const HopfOptions& options,
                        double a, double b) {
  int iterations = 0;
  auto sigma = [&](double p) { return predict(reduction, options.parameter, p, band, false).max_real_part; };
  const double pr = detail::brent(sigma, a, b, sigma(a), sigma(b), 1e-10, 0.0, 100, iterations);
  const StabilityResult predicted = predict(reduction, options.parameter, pr, band);
  const Mode& mode = predicted.modes[predicted.least_stable];
  track.pair.value = mode.eigenvalue;
  track.pair.u = reduction.basis * mode.state_vector.head(reduction.size());
  if (predicted.equilibrium.ok()) track.guess = reduction.basis * predicted.equilibrium.q;
  return pr;
}

/// Newton's method on Re lambda(p) = 0 for `track`'s pair from p, the slope from its left
/// vector (Tracker::slope): d lambda / dp at the crossing p0, `track` there, once |Re lambda|
/// is within the eigenvalue's accuracy (Brent's stop too); empty when a step leaves [lo, hi]
/// or does not shrink, or after 8 steps (the caller brackets the crossing then).
std::optional<std::complex<double>> newton_crossing(Tracker& track, double p, double lo, double hi, double& p0,
                                                    int& iterations) {
  double previous = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 8; ++it) {
    ++iterations;
    const double s = track(p);
    if (track.pair.left.size() == 0) return {};
    const std::complex<double> slope = track.slope();
    if (std::abs(s) <= kEigenvalueAccuracy * std::abs(track.pair.value)) {
      p0 = p;
      return slope;
    }
    const double step = -s / slope.real();
    if (!std::isfinite(step) || !(std::abs(step) < previous) || p + step < lo || p + step > hi) return {};
    previous = std::abs(step);
    p += step;
  }
  return {};
}

/// A bracket of the crossing of the pair `start` at p_r: followed to p_r -+ d, d doubling
/// from a hundredth of the range until its real part changes sign. On return [a, b]
/// brackets the crossing of `track`'s mode, with its real parts ta, tb (equal signs when none
/// was found).
void bracket_crossing(Tracker& track, const QuadraticEigenpair& start, double pr, double lo, double hi,
                      const std::optional<Eigen::VectorXd>& guess, double& a, double& b, double& ta, double& tb) {
  for (double d = 0.01 * (hi - lo); d <= hi - lo; d *= 2.0) {
    a = std::max(lo, pr - d);
    b = std::min(hi, pr + d);
    track.guess = guess;
    track.pair = start;
    ta = track(a);
    track.pair = start;
    tb = track(b);
    if ((ta > 0) != (tb > 0)) return;
  }
}

/// The band of `band` with modes_per_shift set to what the reduction's spectrum at p
/// predicts its shifts must return (modes_to_cover; the spectrum to twice the band's top,
/// which the shifts' discs reach past): a shift asked for too few restarts Arnoldi with
/// twice as many, and one asked for too many spends solves on them. A hint only: the
/// band's own coverage test still decides.
BandOptions sized_band(Reduction& reduction, const std::string& parameter, double p, const BandOptions& band) {
  BandOptions wide = band;
  wide.max_hz *= 2.0;
  const StabilityResult predicted = predict(reduction, parameter, p, wide, false);
  std::vector<std::complex<double>> spectrum;
  for (const Mode& m : predicted.modes) spectrum.push_back(m.eigenvalue);
  BandOptions sized = band;
  sized.modes_per_shift = std::clamp(modes_to_cover(band, spectrum), 8, 500);
  return sized;
}

/// Whether the full model's band has the sign `predicted` of the largest real part at both
/// ends of the range, as the reduction's scan found everywhere in it: a reduction too small
/// for the model (the two-DOF model's has one mode) can miss a crossing entirely.
bool full_model_agrees(Model& model, const std::string& parameter, double lo, double hi, double predicted,
                       const BandOptions& band, std::optional<Eigen::VectorXd>& guess, HopfResult& out) {
  for (const double p : {lo, hi}) {
    model.set(parameter, p);
    const StabilityResult st = analyse_stability_sparse(model, band, &guess);
    ++out.evaluations;
    ++out.full_eigen_problems;
    if (st.status != Status::Converged || (st.max_real_part > 0) != (predicted > 0)) return false;
  }
  return true;
}

/// The scan of a range for the first sign change of the band's largest real part.
struct Scan {
  bool bracketed = false;
  double a = 0.0, b = 0.0, fb = 0.0;  ///< the bracket [a, b] and the largest real part at b
  double smin = std::numeric_limits<double>::infinity(), smax = -smin;  ///< the scan's largest real parts
  Mode mode_a, mode_b;  ///< the least stable modes at the bracket's ends
  std::string failure;  ///< why an eigenproblem of the scan failed (empty if none did)
};

/// One sparse Hopf search: the state its stages share. The scan runs on a reduction of an FE
/// model (its dense spectrum within the band), the refinement on the full model: a wrong
/// bracket is caught by the refinement or the check at p0, and the search then scans the
/// full model.
struct Search {
  Model& model;
  const HopfOptions& options;
  const BandOptions& band;
  HopfResult& out;
  Tracker track;
  std::optional<Reduction> predictor{};    ///< the scan's reduction (FE models)
  std::optional<Eigen::VectorXd> guess{};  ///< the equilibrium at the last full-model value
  StabilityResult at_p0{};                 ///< the band at p0
  std::optional<std::complex<double>> slope{};  ///< d lambda / dp at p0, from Newton's method
  double p0 = 0.0;

  /// The reduction for the scan, where the model has matrices (typed elements are not
  /// projectable: the scan is then on the full model).
  void reduce_for_scan() {
    if (!model.has_matrices()) return;
    try {
      ReductionOptions ro;
      ro.modes = kPredictorModes;
      ro.static_modes = true;
      ro.stage = band.stage;
      ro.tangent = track.tangent;  // the first followed value's equilibrium starts on its LU
      if (band.stage) band.stage("Hopf: reduction for the scan (60 modes and the contact residual modes)");
      predictor = reduce(model, ro);
    } catch (const std::invalid_argument&) {
      // typed elements: not projectable, the full scan it is
    }
  }

  Scan scan(double from, double to) {
    if (predictor && band.stage)
      band.stage("Hopf: scanning " + options.parameter + " on the reduction (" + std::to_string(options.scan_steps) +
                 " points)");
    Scan s;
    s.a = s.b = from;
    for (int k = 0; k < options.scan_steps && !s.bracketed; ++k) {
      const double p = from + (to - from) * k / (options.scan_steps - 1);
      model.set(options.parameter, p);
      const StabilityResult st = predictor ? predict(*predictor, options.parameter, p, band, false)
                                           : analyse_stability_sparse(model, band, &guess);
      ++out.evaluations;
      if (!predictor) ++out.full_eigen_problems;
      if (st.status != Status::Converged) {
        s.failure = "while scanning " + options.parameter + " at " + std::to_string(p) + ": " + st.message;
        return s;
      }
      const double sigma = st.max_real_part;
      s.smin = std::min(s.smin, sigma), s.smax = std::max(s.smax, sigma);
      s.bracketed = k > 0 && (sigma > 0) != (s.fb > 0);
      if (s.bracketed) s.a = s.b, s.mode_a = std::move(s.mode_b);
      s.b = p, s.fb = sigma;
      s.mode_b = st.modes[st.least_stable];  // its vector is used on the full model only (below)
    }
    return s;
  }

  [[nodiscard]] std::string no_crossing(const Scan& s, double from, double to) const {
    std::ostringstream os;
    os << "no crossing of the imaginary axis in 0-" << band.max_hz << " Hz for " << options.parameter << " in ["
       << from << ", " << to << "]: the band's largest real part stays " << (s.fb < 0 ? "negative" : "positive")
       << " (between " << s.smin << " and " << s.smax << " 1/s"
       << (predictor ? " on the reduction; the full model's has the same sign at both ends)" : ")");
    return os.str();
  }

  /// [a, b]'s crossing: Newton from the reduction's prediction (Brent on a bracket around it
  /// where that fails), or Brent on the full model's bracket. Then p0, at_p0 and track are at
  /// the crossing; empty on success, else why not (`s` holds the last bracket).
  std::string refine(Scan& s) {
    track.guess = guess;
    if (!predictor) {  // the reduction's bracket is corrected from its own prediction
      const Mode& unstable = s.fb > 0 ? s.mode_b : s.mode_a;
      track.pair.value = unstable.eigenvalue;
      track.pair.u = unstable.state_vector.head(model.dof_count());
    }
    try {
      slope.reset();
      double ta = 0.0, tb = 0.0;
      if (predictor) {  // Newton from the reduction's crossing; if it fails, Brent on a bracket around it
        const double pr = predict_crossing(*predictor, band, track, options, s.a, s.b);
        guess = track.guess;
        const QuadraticEigenpair start = track.pair;
        out.iterations = 0;
        if (options.refinement == "newton")
          slope = newton_crossing(track, pr, out.range_from, out.range_to, p0, out.iterations);
        out.refinement = slope ? "Newton" : "Brent";
        if (!slope) bracket_crossing(track, start, pr, out.range_from, out.range_to, guess, s.a, s.b, ta, tb);
      } else {
        const double first = track(s.fb > 0 ? s.b : s.a);
        const double second = track(s.fb > 0 ? s.a : s.b);
        ta = s.fb > 0 ? second : first, tb = s.fb > 0 ? first : second;
      }
      if (!slope) {
        if ((ta > 0) == (tb > 0)) throw std::runtime_error("the followed mode does not cross in the bracket");
        // Stop once the real part is within the eigenvalue's own accuracy: below that its sign
        // is round-off, and Brent would bisect to parameter_tolerance for nothing.
        const double noise = kEigenvalueAccuracy * std::abs(track.pair.value);
        p0 = detail::brent(track, s.a, s.b, ta, tb, options.parameter_tolerance, 0.0, options.max_iterations,
                           out.iterations, noise);
        if (track.at != p0) (void)track(p0);
      }
      track.release_pencil();  // its complex LU's memory, before the band's own LU
      // The followed mode must be the least stable one of the band at p0.
      at_p0 = analyse_stability(track.system, track.equilibrium,
                                predictor ? sized_band(*predictor, options.parameter, p0, band) : band);
      ++out.full_eigen_problems;
      const std::complex<double> l = track.pair.value;
      const bool seen = std::any_of(at_p0.modes.begin(), at_p0.modes.end(),
                                    [&](const Mode& m) { return std::abs(m.eigenvalue - l) <= 1e-6 * std::abs(l); });
      if (!seen || at_p0.max_real_part > l.real() + 1e-8 * std::abs(l))
        return "another mode crosses before " + options.parameter + " = " + std::to_string(p0);
      return {};
    } catch (const std::exception& e) {
      if (is_input_error(e)) throw;
      p0 = s.b;
      return e.what();
    }
  }

  /// The Hopf point at p0 (track there): its frequency, transversality, vectors, margin,
  /// condition and normal form; NotFound for a real eigenvalue, Singular without a left vector.
  void characterise();
};

void Search::characterise() {
  const Eigen::Index n = model.dof_count();
  model.set(options.parameter, p0);
  out.evaluations += track.evaluations;
  out.critical_value = p0;
  const std::complex<double> lambda = track.pair.value;
  if (std::abs(lambda.imag()) <= 1e-9 * std::max(1.0, std::abs(lambda))) {
    out.status = Status::NotFound;
    out.message = "the crossing at " + options.parameter + " = " + std::to_string(p0) +
                  " is by a real eigenvalue (static divergence), not a Hopf bifurcation";
    return;
  }
  if (track.pair.left.size() == 0) {  // refine_quadratic_eigenpair's adjoint iteration failed
    out.status = Status::Singular;
    out.message = "the crossing at " + options.parameter + " = " + std::to_string(p0) +
                  ": the critical pair's left eigenvector was not found (no transversality, no normal form)";
    return;
  }
  out.transversality = (slope ? *slope : track.slope()).real();
  Eigen::VectorXcd state(2 * n);
  state << track.pair.u, lambda * track.pair.u;
  out.omega_rad_s = lambda.imag();
  out.frequency_hz = lambda.imag() / (2.0 * std::numbers::pi);
  out.direction = out.transversality > 0 ? "stable-to-unstable" : "unstable-to-stable";
  out.right_eigenvector = normalise_eigenvector(state);
  // The first-order form's left vector from the quadratic's w: psi = ((lambda M + C)^H w,
  // M^H w), for which psi^H (u, lambda u) = w^H Q'(lambda) u; scaled to psi^H phi = 1.
  const Eigen::VectorXcd& w = track.pair.left;
  Eigen::VectorXcd psi(2 * n);
  psi << track.system.damping.transpose() * w + std::conj(lambda) * (track.system.mass.transpose() * w),
      track.system.mass.transpose() * w;
  out.left_eigenvector = psi / std::conj(psi.dot(out.right_eigenvector));
  out.equilibrium = track.equilibrium.q;
  out.dof_names = track.system.dof_names();
  out.margin = std::numeric_limits<double>::infinity();
  const auto critical = std::find_if(at_p0.modes.begin(), at_p0.modes.end(), [&](const Mode& m) {
    return std::abs(m.eigenvalue - lambda) <= 1e-6 * std::abs(lambda);
  });
  if (critical != at_p0.modes.end()) out.dominant_dofs = critical->dominant_dofs;
  std::vector<std::complex<double>> spectrum;
  for (const Mode& m : at_p0.modes) {
    spectrum.push_back(m.eigenvalue);
    if (std::abs(m.eigenvalue - lambda) < 1e-6 * std::abs(lambda)) continue;
    if (std::abs(m.real_part) < out.margin) {
      out.margin = std::abs(m.real_part);
      out.nearest_other_eigenvalue = m.eigenvalue;
    }
  }
  out.status = Status::Converged;
  std::ostringstream os;
  os << "Hopf point at " << options.parameter << " = " << std::setprecision(10) << p0;
  out.message = os.str();
  out.assess_condition(eigenvalue_condition(track.system.mass, track.system.damping,
                                            track.system.tangent_stiffness(track.equilibrium.q), lambda, track.pair.u,
                                            track.pair.left),
                       lambda, spectrum);
  if (!out.ok()) return;
  try {  // the criticality from the full model's own normal form
    if (band.stage) band.stage("Hopf: first Lyapunov coefficient (two sparse LUs)");
    out.lyapunov = sparse_lyapunov(track.system, track.equilibrium.q, lambda, track.pair.u, track.pair.left);
  } catch (const std::runtime_error& e) {
    os << "; no first Lyapunov coefficient: " << e.what();
  }
  out.message = os.str();
}

}  // namespace

HopfResult find_hopf(Model model, const HopfOptions& options, const BandOptions& band) {
  band.validate();
  HopfResult out = options.start(model);
  Search search{model, options, band, out, {model, options.parameter, {}, {}, {}, {}, 0, &band.stage}};
  search.reduce_for_scan();
  // Scan the range for the first sign change of the band's largest real part, follow the
  // unstable end's least stable mode to its crossing; when another mode turns out to cross
  // first (two crossings in one scan interval), scan again up to the crossing found.
  double scan_lo = out.range_from, scan_hi = out.range_to;
  for (int attempt = 0;; ++attempt) {
    Scan s = search.scan(scan_lo, scan_hi);
    if (!s.failure.empty()) {
      out.status = Status::NotFound;
      out.message = s.failure;
      return out;
    }
    if (!s.bracketed && search.predictor &&
        !full_model_agrees(model, options.parameter, scan_lo, scan_hi, s.fb, band, search.guess, out)) {
      search.predictor.reset();  // the reduction missed a crossing that the full model has: scan the full model
      continue;
    }
    if (!s.bracketed) {
      out.status = Status::NotFound;
      out.message = search.no_crossing(s, scan_lo, scan_hi);
      return out;
    }
    const std::string failure = search.refine(s);
    if (failure.empty()) break;
    if (attempt == 5) {
      out.status = Status::NotFound;
      out.message = "refining the crossing in [" + std::to_string(s.a) + ", " + std::to_string(s.b) + "]: " + failure;
      return out;
    }
    if (search.predictor) {  // the reduction misled the bracket: scan the full model over the whole range
      search.predictor.reset();
      continue;
    }
    scan_lo = s.a;  // scan again, finer, up to where the failed refinement ended
    scan_hi = search.p0;
  }
  search.characterise();
  return out;
}

}  // namespace whirl
