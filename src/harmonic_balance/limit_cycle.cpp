// Limit cycles near the Hopf point: the paper's reduced chain and the full-system
// harmonic balance (issue 4; method.md sections 5-13).

#include "whirl/limit_cycle.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "whirl/continuation.hpp"
#include "whirl/eigen.hpp"
#include "whirl/hopf.hpp"

namespace whirl {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

BivariateSeries derivative(const BivariateSeries& s, bool in_x) {
  BivariateSeries d = BivariateSeries::zero(std::max(0, s.degree() - 1));
  for (int i = 0; i <= d.degree(); ++i)
    for (int j = 0; i + j <= d.degree(); ++j)
      d.coefficients(i, j) = in_x ? static_cast<double>(i + 1) * s.at(i + 1, j) : static_cast<double>(j + 1) * s.at(i, j + 1);
  return d;
}

/// Per-DOF half peak-to-peak, mean offset and harmonic amplitudes of displacement samples (n x N).
void physical_measures(const Eigen::MatrixXd& x, const Eigen::VectorXd& x0, int harmonics, LimitCycleResult& out) {
  out.half_peak_to_peak = 0.5 * (x.rowwise().maxCoeff() - x.rowwise().minCoeff());
  out.mean_offset = x.rowwise().mean() - x0;
  const Eigen::MatrixXd c = samples_to_fourier(x, harmonics);
  out.harmonic_amplitudes.resize(x.rows(), harmonics + 1);
  out.harmonic_amplitudes.col(0) = (c.col(0) - x0).cwiseAbs();
  for (int k = 1; k <= harmonics; ++k)
    out.harmonic_amplitudes.col(k) = (c.col(cosine_column(k)).cwiseAbs2() + c.col(sine_column(k)).cwiseAbs2()).cwiseSqrt();
}

void contact_measures(const MechanicalSystem& s, const Eigen::VectorXd& x0, const Eigen::MatrixXd& x,
                      LimitCycleDiagnostics& d) {
  if (!s.has_contact()) return;
  d.static_contact_stress_pa = s.mean_contact_stress(x0);
  d.min_contact_stress_pa = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < x.cols(); k += 2) d.min_contact_stress_pa = std::min(d.min_contact_stress_pa, s.min_contact_stress(x.col(k)));
  d.contact_margin = d.min_contact_stress_pa / d.static_contact_stress_pa;
  d.contact_lost = d.min_contact_stress_pa < 0.0;
  if (d.contact_lost)
    d.warnings.push_back("the discs separate on the cycle (the polynomial law's least stress " +
                         std::to_string(d.min_contact_stress_pa) + " Pa): " +
                         (s.unilateral_element() ? "the unilateral law applies no force there"
                                                 : "the polynomial law pulls there, the permanent-contact "
                                                   "assumption is violated (--set unilateral=1 for a contact "
                                                   "that opens)"));
}

}  // namespace

// ---------------------------------------------------------------- ReducedSystem

ReducedSystem::ReducedSystem(std::array<BivariateSeries, 2> series) : series_(std::move(series)) {
  for (int a = 0; a < 2; ++a) {
    dx_[static_cast<std::size_t>(a)] = derivative(series_[static_cast<std::size_t>(a)], true);
    dy_[static_cast<std::size_t>(a)] = derivative(series_[static_cast<std::size_t>(a)], false);
  }
}

ReducedSystem::ReducedSystem(std::array<BivariateSeries, 2> series, std::array<PadeApproximant, 2> pade)
    : ReducedSystem(std::move(series)) {
  pade_ = std::move(pade);
}

std::array<std::complex<double>, 3> ReducedSystem::f1(std::complex<double> vc1, std::complex<double> vc2) const {
  if (pade_) {
    const PadeJet j = (*pade_)[0].jet(vc1, vc2);
    return {j.value, j.d_dx, j.d_dy};
  }
  return {series_[0].evaluate(vc1, vc2), dx_[0].evaluate(vc1, vc2), dy_[0].evaluate(vc1, vc2)};
}

void ReducedSystem::rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const {
  const std::complex<double> z(y[0], y[1]);
  const std::complex<double> f = pade_ ? (*pade_)[0].evaluate(z, std::conj(z)) : series_[0].evaluate(z, std::conj(z));
  dydt[0] = f.real();
  dydt[1] = f.imag();
}

void ReducedSystem::jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const {
  const std::complex<double> z(y[0], y[1]);
  const auto [f, fx, fy] = f1(z, std::conj(z));
  // vc1 = a + i b, vc2 = a - i b: d f/da = f_x + f_y, d f/db = i (f_x - f_y).
  const std::complex<double> da = fx + fy, db = std::complex<double>(0, 1) * (fx - fy);
  jac(0, 0) = da.real();
  jac(1, 0) = da.imag();
  jac(0, 1) = db.real();
  jac(1, 1) = db.imag();
}

double ReducedSystem::conjugacy_error(const std::vector<std::complex<double>>& vc1) const {
  double err = 0.0, scale = 0.0;
  for (const auto& z : vc1) {
    const auto f1v = pade_ ? (*pade_)[0].evaluate(z, std::conj(z)) : series_[0].evaluate(z, std::conj(z));
    const auto f2v = pade_ ? (*pade_)[1].evaluate(z, std::conj(z)) : series_[1].evaluate(z, std::conj(z));
    err = std::max(err, std::abs(f2v - std::conj(f1v)));
    scale = std::max(scale, std::abs(f1v));
  }
  return scale > 0 ? err / scale : err;
}

double ReducedSystem::min_denominator(const std::vector<std::complex<double>>& vc1) const {
  if (!pade_) return 1.0;
  double m = std::numeric_limits<double>::infinity();
  for (const auto& z : vc1)
    for (const auto& p : *pade_) m = std::min(m, std::abs(p.denominator_value(z, std::conj(z))));
  return m;
}

// ---------------------------------------------------------------- options

std::string_view to_string(LimitCycleMethod m) noexcept {
  return m == LimitCycleMethod::Reduced ? "reduced" : "hb";
}

LimitCycleMethod parse_limit_cycle_method(std::string_view name) {
  if (name == "hb") return LimitCycleMethod::HarmonicBalance;
  if (name == "reduced") return LimitCycleMethod::Reduced;
  throw std::invalid_argument("unknown limit-cycle method '" + std::string(name) + "' (expected hb or reduced)");
}

std::string pade_text(const std::optional<PadeOptions>& pade) {
  if (!pade) return "none";
  return std::to_string(pade->numerator_degree) + "/" + std::to_string(pade->denominator_degree);
}

std::optional<PadeOptions> parse_pade(const std::string& text) {
  if (text == "none") return std::nullopt;
  const auto slash = text.find('/');
  const auto digits = [](const std::string& t) {
    return !t.empty() && t.size() <= 4 && std::all_of(t.begin(), t.end(), [](unsigned char ch) { return std::isdigit(ch); });
  };
  // Only the canonical spelling: "3/2x", " 3/2" or "3 / 2" are errors, not 3/2.
  if (slash == std::string::npos || !digits(text.substr(0, slash)) || !digits(text.substr(slash + 1)))
    throw std::invalid_argument("--pade expects M/N (two integers, e.g. 3/2) or none, got '" + text + "'");
  PadeOptions po;
  po.numerator_degree = std::stoi(text.substr(0, slash));
  po.denominator_degree = std::stoi(text.substr(slash + 1));
  return po;
}

void LimitCycleOptions::validate() const {
  if (to_factor != 0.0 && !(to_factor > std::max(1.0, factor) && std::isfinite(to_factor)))
    throw std::invalid_argument("LimitCycleOptions::to_factor must be 0 or above max(1, factor), got " +
                                std::to_string(to_factor));
  if (max_points < 1 || max_points > 100000)
    throw std::invalid_argument("LimitCycleOptions::max_points must be in [1, 100000], got " + std::to_string(max_points));
  if (!(factor > 0.0 && std::isfinite(factor)))
    throw std::invalid_argument("LimitCycleOptions::factor must be a positive number, got " + std::to_string(factor));
  if (order < 2) throw std::invalid_argument("LimitCycleOptions::order (m) must be >= 2, got " + std::to_string(order));
  if (harmonics < 0 || harmonics > kMaxHarmonics)
    throw std::invalid_argument("LimitCycleOptions::harmonics must be in [0, " + std::to_string(kMaxHarmonics) +
                                "] (0: default), got " + std::to_string(harmonics));
  if (output_samples < 16) throw std::invalid_argument("LimitCycleOptions::output_samples must be >= 16");
  if (pade) pade->validate();
  if (hopf && (!hopf->ok() || hopf->parameter != parameter))
    throw std::invalid_argument("LimitCycleOptions::hopf must be a converged Hopf point in '" + parameter + "'");
}

namespace {

void fail(LimitCycleResult& out, Status s, const std::string& message) {
  out.status = s;
  out.message = message;
}

/// The centre manifold's near resonances, in words, among the result's warnings.
void resonance_warnings(const CentreManifold& cm, LimitCycleResult& out) {
  out.diagnostics.resonances = cm.warnings;
  for (const auto& w : cm.warnings) {
    std::ostringstream os;
    os << "near-resonance in the centre manifold: stable eigenvalue " << w.stable_eigenvalue.real() << (w.stable_eigenvalue.imag() < 0 ? "" : "+")
       << w.stable_eigenvalue.imag() << "i against (" << w.i << ", " << w.j << ", " << w.l << "), denominator "
       << std::abs(w.denominator) << " rad/s = " << 100 * w.relative_distance << " % of omega0";
    out.diagnostics.warnings.push_back(os.str());
  }
}

/// The reduced right-hand side: the series, or their SOD Pade approximants; empty (`out`
/// failed) where an approximant does not exist.
std::optional<ReducedSystem> reduced_system(const std::array<BivariateSeries, 2>& series, const LimitCycleOptions& o,
                                            LimitCycleResult& out) {
  if (!o.pade) return ReducedSystem(series);
  std::array<PadeApproximant, 2> pa;
  for (std::size_t a = 0; a < 2; ++a) {
    const PadeResult pr = sod_pade(series[a], *o.pade);
    out.diagnostics.pade_condition[a] = pr.condition_number;
    if (pr.status != Status::Converged) {
      fail(out, pr.status, "SOD Pade of f" + std::to_string(a + 1) + ": " + pr.message);
      return std::nullopt;
    }
    pa[a] = pr.approximant;
  }
  return ReducedSystem(series, pa);
}

/// The reduced system's harmonic balance from the normal form's cycle: |vc1| = sqrt(-sigma /
/// Re c1) at omega + Im(c1) r^2. Empty (`out` failed) without a small-amplitude cycle.
std::optional<HarmonicBalanceResult> reduced_harmonic_balance(const ReducedSystem& rs, const BivariateSeries& f1,
                                                              const LimitCycleOptions& o, LimitCycleResult& out) {
  const std::complex<double> c10 = f1.at(1, 0);
  const double re_c1 = out.lyapunov->c1.real();
  if (!(c10.real() > 0.0) || !(re_c1 < 0.0)) {
    std::ostringstream os;
    os << "no small-amplitude cycle to start from: growth rate " << c10.real() << " 1/s and Re(c1) = " << re_c1
       << (re_c1 >= 0 ? " (subcritical Hopf)" : " (below the Hopf point)");
    fail(out, Status::NotFound, os.str());
    return std::nullopt;
  }
  const double r = std::sqrt(-c10.real() / re_c1);
  const int H = o.harmonics ? o.harmonics : 1;
  Eigen::MatrixXd guess = Eigen::MatrixXd::Zero(2, 2 * H + 1);
  guess(0, cosine_column(1)) = r;
  guess(1, sine_column(1)) = r;
  HarmonicBalanceOptions ho;
  ho.harmonics = H;
  ho.time_samples = o.time_samples ? o.time_samples : (o.pade ? std::max(64, default_time_samples(H)) : 0);
  return solve_harmonic_balance(rs, guess, c10.imag() + out.lyapunov->c1.imag() * r * r, ho);
}

/// The invariance residual on the cycle and the Pade denominator's smallest value, with their
/// warnings.
void reduced_diagnostics(const CentreManifold& cm, const ReducedSystem& rs,
                         const std::vector<std::array<std::complex<double>, 2>>& points,
                         const std::vector<std::complex<double>>& vc, double lift_p_hat, const LimitCycleOptions& o,
                         LimitCycleResult& out) {
  // The residual varies smoothly over the cycle (harmonics up to the series degree):
  // 32 samples per period resolve its maximum.
  std::vector<std::array<std::complex<double>, 2>> coarse;
  for (std::size_t k = 0; k < points.size(); k += std::max<std::size_t>(1, points.size() / 32)) coarse.push_back(points[k]);
  out.diagnostics.invariance_residual = cm.max_invariance_residual(coarse, lift_p_hat).max_relative;
  out.diagnostics.out_of_depth = out.diagnostics.invariance_residual > o.invariance_warning;
  if (out.diagnostics.out_of_depth) {
    std::ostringstream os;
    os << "the reduced model is out of its depth: relative invariance residual " << out.diagnostics.invariance_residual
       << " on the cycle (threshold " << o.invariance_warning
       << "); its amplitudes can be far off, use --method hb for an accurate answer";
    out.diagnostics.warnings.push_back(os.str());
  }
  out.diagnostics.conjugacy_error = rs.conjugacy_error(vc);
  out.diagnostics.pade_min_denominator = rs.min_denominator(vc);
  // d_00 = 1: a denominator this small on the cycle means a pole of the approximant nearby.
  if (out.diagnostics.pade_min_denominator < 1e-2)
    out.diagnostics.warnings.push_back("the Pade denominator nearly vanishes on the cycle (min |Q| = " +
                                       std::to_string(out.diagnostics.pade_min_denominator) +
                                       "): the approximant has a pole close to the orbit");
}

/// Back to physical coordinates (method.md 10): y = V [vc; h(vc)] about x0(p0) in the
/// simplified form (pitfall 4), about x0(p) with the unfolding; the cycle's measures,
/// diagnostics and variant into `out`, Converged.
void lift_cycle(const CentreManifold& cm, const ReducedSystem& rs, const HarmonicBalanceResult& hb,
                const HopfResult& hopf, const OperatingPoint& op_p, const LimitCycleOptions& o, double p_hat,
                LimitCycleResult& out) {
  const int N = o.output_samples;
  const Eigen::MatrixXd s = hb.sample(N);
  const Eigen::Index n = op_p.system.size();
  const Eigen::VectorXd& reference = o.unfold ? op_p.equilibrium.q : hopf.equilibrium;
  const double lift_p_hat = o.unfold ? p_hat : 0.0;
  std::vector<std::complex<double>> vc(static_cast<std::size_t>(N));
  std::vector<std::array<std::complex<double>, 2>> points(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k) {
    const std::complex<double> z(s(0, k), s(1, k));
    vc[static_cast<std::size_t>(k)] = z;
    points[static_cast<std::size_t>(k)] = {z, std::conj(z)};
  }
  const LiftedStates lifted = cm.lift(points, lift_p_hat);
  out.diagnostics.lift_imaginary = lifted.imaginary_norm;
  const Eigen::MatrixXd x = lifted.states.topRows(n).colwise() + reference;
  const Eigen::MatrixXd xd = lifted.states.bottomRows(n);
  reduced_diagnostics(cm, rs, points, vc, lift_p_hat, o, out);
  physical_measures(x, op_p.equilibrium.q, std::max(3, 2 * out.harmonics), out);
  out.times_s = Eigen::VectorXd::LinSpaced(N, 0.0, (N - 1) * (2 * std::numbers::pi / out.omega_rad_s) / N);
  out.displacements = x.transpose();
  out.velocities = xd.transpose();
  contact_measures(op_p.system, op_p.equilibrium.q, x, out.diagnostics);
  std::ostringstream v;
  v << "reduced m=" << o.order << (o.unfold ? " unfolded" : " simplified") << " "
    << (o.pade ? "pade[" + std::to_string(o.pade->numerator_degree) + "/" + std::to_string(o.pade->denominator_degree) + "]"
               : std::string("polynomial"))
    << " H=" << out.harmonics;
  out.variant = v.str();
  out.status = Status::Converged;
  out.message = "limit cycle found by the reduced chain";
}

void reduced_chain(const Model& model, const HopfResult& hopf, const OperatingPoint& op_p,
                   const LimitCycleOptions& o, LimitCycleResult& out, Clock::time_point& stage) {
  const double p0 = hopf.critical_value, p_hat = out.value - p0;
  const PolynomialSystem ps = expand_about_branch(model, o.parameter, p0, o.unfold ? o.order : 0);
  out.timings_s["expansion_s"] = seconds_since(stage);
  stage = Clock::now();
  CentreManifoldOptions co;
  co.order = o.order;
  co.unfold = o.unfold;
  co.resonance_threshold = o.resonance_threshold;
  const CentreManifold cm = compute_centre_manifold(ps, co);
  if (cm.status != Status::Converged) return fail(out, cm.status, "centre manifold: " + cm.message);
  out.lyapunov = cm.lyapunov();
  out.criticality = out.lyapunov->supercritical ? "supercritical" : "subcritical";
  resonance_warnings(cm, out);
  // The critical eigenvalue at p, followed from p0 by Newton (refine_eigenpair).
  const Eigen::VectorXcd start = hopf.right_eigenvector.head(op_p.system.size());
  const Eigenpair at_p = refine_eigenpair(op_p.state_matrix, cm.critical_eigenvalue, &start);
  if (!at_p.converged) return fail(out, Status::MaxIterations, "the critical eigenvalue at p could not be followed from p0");
  const auto series = cm.reduced_series(p_hat, at_p.value);
  out.timings_s["centre_manifold_s"] = seconds_since(stage);
  stage = Clock::now();

  const std::optional<ReducedSystem> rs = reduced_system(series, o, out);
  if (!rs) return;
  out.timings_s["pade_s"] = seconds_since(stage);
  stage = Clock::now();

  const std::optional<HarmonicBalanceResult> hb = reduced_harmonic_balance(*rs, series[0], o, out);
  if (!hb) return;
  out.timings_s["harmonic_balance_s"] = seconds_since(stage);
  stage = Clock::now();
  out.diagnostics.newton_iterations = hb->iterations;
  out.diagnostics.final_residual = hb->relative_residual;
  out.diagnostics.step_norm = hb->step_norm;
  out.reduced_coefficients = hb->coefficients;
  if (hb->status != Status::Converged) return fail(out, hb->status, "reduced harmonic balance: " + hb->message);
  out.harmonics = hb->harmonics;
  out.omega_rad_s = hb->omega_rad_s;
  out.frequency_hz = hb->frequency_hz();
  lift_cycle(cm, *rs, *hb, hopf, op_p, o, p_hat, out);
}

/// The continuation window for a cycle at factor f of p0: from the Hopf point past f by a
/// quarter of |f - 1| (and down to 0.5 p0 or below f, for a subcritical branch's fold).
ContinuationOptions branch_options(const LimitCycleOptions& o, int harmonics) {
  ContinuationOptions co;
  co.parameter = o.parameter;
  co.harmonics = harmonics;
  co.time_samples = o.time_samples;
  const double margin = std::max(0.25 * std::abs(o.factor - 1.0), 0.01);
  co.from_factor = std::min(0.5, o.factor - margin);
  co.to_factor = o.to_factor > 0.0 ? o.to_factor : std::max(1.0, o.factor) + margin;
  co.max_points = o.max_points;
  co.check_factors.clear();
  co.compare_reduced = false;
  co.cycle_factors = {o.factor};
  co.floquet_along = false;  // the multipliers of the cycles at o.factor only
  co.start_offset = std::min(co.start_offset, std::max(0.5 * std::abs(o.factor - 1.0), 1e-4));  // start short of p
  co.progress = o.progress;
  return co;
}

/// Max relative change of the DOF amplitudes when the primary cycle is re-solved with
/// H + 2 harmonics (nullopt if that solve fails).
std::optional<double> harmonic_convergence(const Model& model, const LimitCycleOptions& o, const BranchPoint& cycle,
                                           const Eigen::VectorXd& amplitude) {
  ContinuationOptions co = branch_options(o, static_cast<int>(cycle.coefficients.cols() / 2) + 2);
  co.floquet = false;
  ModelFamily family(model, o.parameter);
  BranchStart start;
  start.value = cycle.value;
  start.coefficients = cycle.coefficients;
  start.omega_rad_s = cycle.omega_rad_s;
  const auto finer = solve_cycle(family, start, co);
  if (!finer) return std::nullopt;
  double change = 0.0;
  const double floor = 1e-6 * amplitude.maxCoeff();
  for (Eigen::Index i = 0; i < amplitude.size(); ++i)
    if (amplitude[i] > floor) change = std::max(change, std::abs(finer->half_peak_to_peak[i] - amplitude[i]) / amplitude[i]);
  return change;
}

void full_harmonic_balance(const Model& model, const HopfResult& hopf, const OperatingPoint& op_p,
                           const LimitCycleOptions& o, LimitCycleResult& out, Clock::time_point& stage) {
  const int H = o.harmonics ? o.harmonics : kDefaultBranchHarmonics;
  const BranchResult branch = continue_limit_cycle(model, branch_options(o, H), hopf);
  out.lyapunov = branch.lyapunov;
  out.criticality = branch.criticality;
  out.timings_s["harmonic_balance_s"] = seconds_since(stage);
  // its parts: the branch's points, the cycles at the value (and any bifurcation), Floquet
  for (const auto& [part, name] : {std::pair{"branch_s", "branch_s"}, {"bisection_s", "cycles_s"}, {"floquet_s", "floquet_s"}})
    if (branch.timings_s.count(part)) out.timings_s[std::string("harmonic_balance_") + name] = branch.timings_s.at(part);
  stage = Clock::now();
  if (branch.cycles.empty()) {
    const Status s = branch.points.empty() ? branch.status : Status::NotFound;
    return fail(out, s, "the cycle branch from the Hopf point (" + (branch.criticality.empty() ? "" : branch.criticality + ", ") +
                            std::to_string(branch.points.size()) + " points) does not reach " + o.parameter + " = " +
                            std::to_string(out.value) + ": " + branch.message);
  }
  out.cycles = branch.cycles;
  const BranchPoint& primary = branch.cycles.front().cycle;
  out.diagnostics.newton_iterations = primary.newton_iterations;
  out.diagnostics.final_residual = primary.relative_residual;
  out.harmonics = H;
  out.omega_rad_s = primary.omega_rad_s;
  out.frequency_hz = primary.frequency_hz;
  const int N = o.output_samples;
  const Eigen::Index n = op_p.system.size();
  const Eigen::MatrixXd samples = fourier_to_samples(primary.coefficients, N);
  const Eigen::MatrixXd x = samples.topRows(n);
  physical_measures(x, op_p.equilibrium.q, H, out);
  if (o.convergence_check) {
    out.diagnostics.amplitude_change_h_plus_2 = harmonic_convergence(model, o, primary, out.half_peak_to_peak);
    if (!out.diagnostics.amplitude_change_h_plus_2)
      out.diagnostics.warnings.push_back("the H + 2 convergence check did not converge");
    out.timings_s["convergence_check_s"] = seconds_since(stage);
    stage = Clock::now();
  }
  out.times_s = Eigen::VectorXd::LinSpaced(N, 0.0, (N - 1) * (2 * std::numbers::pi / out.omega_rad_s) / N);
  out.displacements = x.transpose();
  out.velocities = samples.bottomRows(n).transpose();
  contact_measures(op_p.system, op_p.equilibrium.q, x, out.diagnostics);
  std::ostringstream v;
  v << "full HB H=" << H << " (branch of " << branch.points.size() << " points from the "
    << branch.criticality << " Hopf point; cycle " << 1 << " of " << branch.cycles.size() << " at this value)";
  out.variant = v.str();
  out.status = Status::Converged;
  out.message = "limit cycle found by full-system harmonic balance";
}

}  // namespace

LimitCycleResult compute_limit_cycle(Model model, const LimitCycleOptions& options) {
  options.validate();
  const MechanicalSystem assembled = model.assemble();
  if (options.method == LimitCycleMethod::Reduced)
    if (const PolynomialElement* el = assembled.unilateral_element())
      throw std::invalid_argument("the reduced chain (centre manifold and Pade approximants) needs a polynomial "
                                  "contact law, and the contact '" + el->name +
                                  "' is unilateral: use --method hb, or --set unilateral=0 for the polynomial law");
  const auto start = Clock::now();
  auto stage = start;
  LimitCycleResult out;
  out.method = options.method;
  out.parameter = options.parameter;
  HopfOptions hopt;
  hopt.parameter = options.parameter;
  const HopfResult hopf = options.hopf ? *options.hopf : find_hopf(model, hopt);
  out.timings_s["hopf_s"] = seconds_since(stage);
  stage = Clock::now();
  if (!hopf.ok()) {
    fail(out, hopf.status, "Hopf point: " + hopf.message);
    return out;
  }
  out.critical_value = hopf.critical_value;
  out.value = options.factor * hopf.critical_value;
  Model at = model;
  at.set(options.parameter, out.value);
  const OperatingPoint op_p = linearise(at, hopf.equilibrium);
  out.equilibrium = op_p.equilibrium.q;
  out.dof_names = op_p.system.dof_names();
  if (options.method == LimitCycleMethod::Reduced)
    reduced_chain(model, hopf, op_p, options, out, stage);
  else
    full_harmonic_balance(model, hopf, op_p, options, out, stage);
  out.timings_s["physical_s"] = seconds_since(stage);
  out.timings_s["total_s"] = seconds_since(start);
  return check_manifold_validity(std::move(out));
}

std::string LimitCycleResult::report() const {
  std::ostringstream os;
  os << "limit cycle (" << (variant.empty() ? std::string(to_string(method)) : variant) << "): " << message << '\n';
  os << std::setprecision(8) << "  " << parameter << " = " << value << "  (" << value / critical_value << " x "
     << parameter << "0 = " << critical_value << ")\n";
  if (lyapunov)
    os << "  first Lyapunov coefficient l1 = " << lyapunov->l1 << "  (c1 = " << lyapunov->c1.real() << " + "
       << lyapunov->c1.imag() << "i): " << criticality << '\n';
  if (ok()) {
    os << std::setprecision(7) << "  frequency = " << frequency_hz << " Hz, " << harmonics << " harmonic(s)\n"
       << "  DOF     half peak-to-peak     mean offset\n";
    for (std::size_t i = 0; i < dof_names.size(); ++i)
      os << "  " << std::left << std::setw(6) << dof_names[i] << std::right << std::scientific << std::setprecision(5)
         << std::setw(18) << half_peak_to_peak[static_cast<Eigen::Index>(i)] << std::setw(16)
         << mean_offset[static_cast<Eigen::Index>(i)] << '\n';
    const auto& d = diagnostics;
    os << std::setprecision(3) << "  Newton iterations " << d.newton_iterations << ", relative residual "
       << d.final_residual;
    if (method == LimitCycleMethod::Reduced)
      os << ", invariance residual on the cycle " << d.invariance_residual << ", Pade conditioning "
         << d.pade_condition[0] << " / " << d.pade_condition[1];
    if (d.amplitude_change_h_plus_2) os << ", amplitude change H -> H+2: " << *d.amplitude_change_h_plus_2;
    os << '\n';
    if (d.static_contact_stress_pa > 0)
      os << "  contact margin (min stress / static): " << d.contact_margin << (d.contact_lost ? "  SEPARATION" : "")
         << '\n';
  }
  os << std::fixed << std::setprecision(6) << "  timings:";
  for (const auto& [k, v] : timings_s) os << ' ' << k << '=' << v;
  os << '\n';
  for (const auto& w : diagnostics.warnings) os << "  warning: " << w << '\n';
  return os.str();
}

}  // namespace whirl
