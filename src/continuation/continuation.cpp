// Pseudo-arclength continuation of the limit-cycle branch by full-system
// harmonic balance, with Floquet stability, step control on the multipliers and
// bifurcation location (method.md section 12; see continuation.hpp for the
// formulation and scaling).

#include "whirl/continuation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "arclength.hpp"
#include "whirl/harmonic_balance.hpp"

namespace whirl {

namespace detail {

Eigen::VectorXd fourier_weights(const HarmonicBalanceProblem& hb, const Eigen::Ref<const Eigen::VectorXd>& z,
                                const std::vector<int>& groups, double scale_floor) {
  const Eigen::Index n = hb.dimension(), nz = hb.unknown_count();
  const Eigen::MatrixXd V = hb.unpack_coefficients(z);
  Eigen::VectorXd amp(n);
  for (Eigen::Index j = 0; j < n; ++j) amp[j] = V.row(j).tail(V.cols() - 1).norm();
  std::map<int, double> group_max;
  for (Eigen::Index j = 0; j < n; ++j) {
    double& g = group_max[groups[static_cast<std::size_t>(j)]];
    g = std::max(g, amp[j]);
  }
  Eigen::VectorXd w(nz);
  const double root_n = std::sqrt(static_cast<double>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    const double gmax = group_max[groups[static_cast<std::size_t>(j)]];
    double s = std::max(amp[j], scale_floor * gmax);
    if (!(s > 0.0)) s = 1.0;
    for (Eigen::Index c = 0; c < V.cols(); ++c) w[c * n + j] = 1.0 / (s * root_n);
  }
  w[nz - 1] = 1.0 / z[nz - 1];
  return w;
}

Eigen::Index largest_first_harmonic(const Eigen::MatrixXd& coefficients) {
  Eigen::Index phase = 0;
  (coefficients.col(1).cwiseAbs2() + coefficients.col(2).cwiseAbs2()).maxCoeff(&phase);
  return phase;
}

Eigen::MatrixXd phase_shifted(const Eigen::MatrixXd& c0, Eigen::Index phase, int harmonics) {
  const double shift = std::atan2(c0(phase, 2), c0(phase, 1));
  Eigen::MatrixXd rot = c0;
  for (int k = 1; k <= harmonics; ++k) {
    const double ck = std::cos(k * shift), sk = std::sin(k * shift);
    rot.col(cosine_column(k)) = ck * c0.col(cosine_column(k)) + sk * c0.col(sine_column(k));
    rot.col(sine_column(k)) = -sk * c0.col(cosine_column(k)) + ck * c0.col(sine_column(k));
  }
  return rot;
}

}  // namespace detail


// ---------------------------------------------------------------- families

std::vector<int> ParametrizedSystem::scale_groups() const {
  return std::vector<int>(static_cast<std::size_t>(dimension()), 0);
}

ModelFamily::ModelFamily(Model model, std::string parameter, std::string second)
    : model_(std::move(model)), name_(std::move(parameter)), second_(std::move(second)) {
  for (const std::string* name : {&name_, &second_})
    if (!name->empty() && !model_.has_parameter(*name))
      throw std::invalid_argument("whirl::ModelFamily: the model '" + model_.name() + "' has no parameter '" + *name + "'");
  value_ = model_.parameter(name_);
  if (!second_.empty()) second_value_ = model_.parameter(second_);
  system_ = std::make_unique<StateSpaceSystem>(model_.assemble());
}

void ModelFamily::set_second_parameter(double q) {
  if (second_.empty()) throw std::logic_error("whirl::ModelFamily: no second parameter");
  if (q == second_value_) return;
  model_.set(second_, q);
  system_ = std::make_unique<StateSpaceSystem>(model_.assemble());
  second_value_ = q;
  for (auto& r : recent_) r.second.reset();  // assembled at the former q
}

void ModelFamily::set_parameter(double p) {
  if (p == value_) return;
  model_.set(name_, p);
  std::unique_ptr<StateSpaceSystem> next;
  if (recent_[0].second && recent_[0].first == p) {
    next = std::move(recent_[0].second);
  } else {
    if (recent_[1].second && recent_[1].first == p) next = std::move(recent_[1].second);
    recent_[1] = std::move(recent_[0]);
  }
  recent_[0] = {value_, std::move(system_)};
  system_ = next ? std::move(next) : std::make_unique<StateSpaceSystem>(model_.assemble());
  value_ = p;
}

std::vector<int> ModelFamily::scale_groups() const {
  const Eigen::Index n = dimension();
  std::vector<int> g(static_cast<std::size_t>(n), 0);
  for (Eigen::Index i = n / 2; i < n; ++i) g[static_cast<std::size_t>(i)] = 1;
  return g;
}

// ---------------------------------------------------------------- options

IntegrationOptions ContinuationOptions::default_check_integration() {
  IntegrationOptions io;
  io.method = IntegrationMethod::Adaptive;
  io.rtol = 1e-9;
  io.atol = 1e-15;
  io.settle_tolerance = 1e-6;
  io.settle_periods = 8;
  io.measure_periods = 5;
  io.max_output_points = 0;
  return io;
}

void ContinuationOptions::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("whirl::ContinuationOptions::" + what); };
  auto in_window = [&](const std::vector<double>& factors, const char* name) {
    for (double f : factors)
      if (!(f >= from_factor && f <= to_factor))
        bad(std::string(name) + " contains " + std::to_string(f) + ", expected in [from_factor, to_factor]");
  };
  if (parameter.empty()) bad("parameter is empty");
  if (!(from_factor < 1.0 && to_factor > 1.0))
    bad("from_factor = " + std::to_string(from_factor) + ", to_factor = " + std::to_string(to_factor) +
        ", expected from_factor < 1 < to_factor");
  if (!(start_offset > 0.0 && start_offset < 0.1)) bad("start_offset = " + std::to_string(start_offset) + ", expected in (0, 0.1)");
  in_window(check_factors, "check_factors");
  in_window(cycle_factors, "cycle_factors");
  if (harmonics < 1 || harmonics > kMaxHarmonics)
    bad("harmonics = " + std::to_string(harmonics) + ", expected in [1, " + std::to_string(kMaxHarmonics) + "]");
  if (time_samples != 0 && (time_samples < 2 * harmonics + 1 || time_samples > 64 * (2 * harmonics + 1)))
    bad("time_samples = " + std::to_string(time_samples) + ", expected 0 or in [2H+1, 64 (2H+1)]");
  if (!(min_step > 0.0)) bad("min_step = " + std::to_string(min_step) + ", expected > 0");
  if (!(max_step >= min_step)) bad("max_step = " + std::to_string(max_step) + ", expected >= min_step");
  if (!(initial_step >= min_step && initial_step <= max_step))
    bad("initial_step = " + std::to_string(initial_step) + ", expected in [min_step, max_step]");
  if (max_points < 2 || max_points > 100000) bad("max_points = " + std::to_string(max_points) + ", expected in [2, 100000]");
  if (!(max_multiplier_step > 0.0 && max_multiplier_step <= 1.0))
    bad("max_multiplier_step = " + std::to_string(max_multiplier_step) + ", expected in (0, 1]");
  if (max_newton_iterations < 2) bad("max_newton_iterations = " + std::to_string(max_newton_iterations) + ", expected >= 2");
  if (target_newton_iterations < 1 || target_newton_iterations > max_newton_iterations)
    bad("target_newton_iterations = " + std::to_string(target_newton_iterations) + ", expected in [1, max_newton_iterations]");
  if (!(newton_tolerance > 0.0 && newton_tolerance < 1e-2)) bad("newton_tolerance = " + std::to_string(newton_tolerance) + ", expected in (0, 1e-2)");
  if (!(scale_floor > 0.0 && scale_floor <= 1.0)) bad("scale_floor = " + std::to_string(scale_floor) + ", expected in (0, 1]");
  if (!(parameter_scale >= 0.0)) bad("parameter_scale = " + std::to_string(parameter_scale) + ", expected >= 0");
  if (!(min_relative_amplitude >= 0.0 && min_relative_amplitude < 1.0))
    bad("min_relative_amplitude = " + std::to_string(min_relative_amplitude) + ", expected in [0, 1)");
  if (!(bifurcation_tolerance > 0.0 && bifurcation_tolerance < 0.1))
    bad("bifurcation_tolerance = " + std::to_string(bifurcation_tolerance) + ", expected in (0, 0.1)");
  if (max_bisections < 1) bad("max_bisections = " + std::to_string(max_bisections) + ", expected >= 1");
  if (!(check_perturbation >= 0.0 && check_perturbation < 1.0))
    bad("check_perturbation = " + std::to_string(check_perturbation) + ", expected in [0, 1)");
  if (!(check_periods >= 20)) bad("check_periods = " + std::to_string(check_periods) + ", expected >= 20");
  if (check_samples_per_period < 16) bad("check_samples_per_period = " + std::to_string(check_samples_per_period) + ", expected >= 16");
  floquet_options.validate();
}

Eigen::VectorXd BranchPoint::initial_state() const {
  Eigen::VectorXd y = coefficients.col(0);
  for (Eigen::Index c = 1; c < coefficients.cols(); c += 2) y += coefficients.col(c);  // cos(0) = 1, sin(0) = 0
  return y;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// Real multiplier test (LAPACK returns real eigenvalues of a real matrix with
/// an exactly zero imaginary part; the margin covers balancing round-off).
bool is_real(std::complex<double> m) { return std::abs(m.imag()) <= 1e-9 * std::max(1.0, std::abs(m)); }

/// What the multipliers of one point say about PD and NS: the counts that
/// detect a crossing, and continuous test functions that change sign exactly at
/// it and vary linearly across it (for the regula falsi):
///   g_pd = (-1)^(#real mu < -1) * min_k |mu_k + 1|   (mu_k non-trivial; a real
///          multiplier through -1 flips the sign, a complex pair meeting the real
///          axis keeps it and keeps g continuous),
///   g_ns = (-1)^(#complex pairs outside) * min_complex ||mu| - 1|.
struct MultiplierSignature {
  int real_below_minus_one = 0;   ///< non-trivial real multipliers < -1
  int real_above_one = 0;         ///< non-trivial real multipliers > 1
  int complex_outside = 0;        ///< non-trivial complex multipliers with modulus > 1 (both of a pair)
  double g_pd = std::numeric_limits<double>::quiet_NaN();
  double g_ns = std::numeric_limits<double>::quiet_NaN();  ///< NaN without complex multipliers
  std::complex<double> pd_multiplier, ns_multiplier;  ///< the multipliers that set |g|
};

MultiplierSignature signature(const Eigen::VectorXcd& mult, Eigen::Index trivial) {
  MultiplierSignature s;
  double best_pd = std::numeric_limits<double>::infinity(), best_ns = best_pd;
  for (Eigen::Index k = 0; k < mult.size(); ++k) {
    if (k == trivial) continue;
    const std::complex<double> m = mult[k];
    if (std::abs(m + 1.0) < best_pd) {
      best_pd = std::abs(m + 1.0);
      s.pd_multiplier = m;
    }
    if (is_real(m)) {
      if (m.real() < -1.0) ++s.real_below_minus_one;
      if (m.real() > 1.0) ++s.real_above_one;
    } else {
      if (std::abs(m) > 1.0) ++s.complex_outside;
      if (std::abs(std::abs(m) - 1.0) < best_ns) {
        best_ns = std::abs(std::abs(m) - 1.0);
        s.ns_multiplier = m;
      }
    }
  }
  if (std::isfinite(best_pd)) s.g_pd = (s.real_below_minus_one % 2 ? -1.0 : 1.0) * best_pd;
  if (std::isfinite(best_ns)) s.g_ns = ((s.complex_outside / 2) % 2 ? -1.0 : 1.0) * best_ns;
  return s;
}

/// A located Neimark-Sacker point whose pair is further than this from the unit circle
/// is not one (see detect_bifurcations).
constexpr double kTorusModulusTolerance = 0.05;
/// ... and one whose pair is closer than this angle (rad) to +1 is the fold's
/// Jordan block (the 20-bar branch's torus points lie at 0.025 rad and beyond, AUTO's too).
constexpr double kTorusMinimumAngle = 5e-3;

/// "fold", "period-doubling", "torus" or their '+'-joined combination, from the signature.
std::string instability_of(const MultiplierSignature& s) {
  std::string out;
  auto add = [&](bool on, const char* what) {
    if (on) out += (out.empty() ? "" : "+") + std::string(what);
  };
  add(s.real_above_one > 0, "fold");
  add(s.real_below_minus_one > 0, "period-doubling");
  add(s.complex_outside > 0, "torus");
  return out;
}

/// The non-trivial multipliers of a point, for the step control.
std::vector<std::complex<double>> nontrivial(const BranchPoint& p) {
  std::vector<std::complex<double>> out;
  for (Eigen::Index k = 0; k < p.multipliers.size(); ++k)
    if (k != p.trivial_index) out.push_back(p.multipliers[k]);
  return out;
}

/// Pairs each multiplier of `b` with the nearest unused one of `a` (greedy over the
/// pairs in increasing distance): matched[i] is the index in a of b's i-th multiplier.
std::vector<std::size_t> match_multipliers(const std::vector<std::complex<double>>& a,
                                           const std::vector<std::complex<double>>& b) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < b.size(); ++i)
    for (std::size_t j = 0; j < a.size(); ++j) pairs.emplace_back(std::abs(b[i] - a[j]), i, j);
  std::sort(pairs.begin(), pairs.end());
  std::vector<std::size_t> matched(b.size(), a.size());
  std::vector<bool> used(a.size(), false);
  for (const auto& [d, i, j] : pairs)
    if (matched[i] == a.size() && !used[j]) {
      matched[i] = j;
      used[j] = true;
    }
  return matched;
}

/// Whether the chord from a to b crosses the unit circle twice (both roots of
/// |a + s (b - a)|^2 = 1 in (0, 1)): a crossing and its return hidden in one step.
bool crosses_circle_twice(std::complex<double> a, std::complex<double> b) {
  const std::complex<double> d = b - a;
  const double qa = std::norm(d), qb = 2.0 * (std::conj(a) * d).real(), qc = std::norm(a) - 1.0;
  const double disc = qb * qb - 4.0 * qa * qc;
  if (!(qa > 0.0) || disc <= 0.0) return false;
  const double s1 = (-qb - std::sqrt(disc)) / (2.0 * qa), s2 = (-qb + std::sqrt(disc)) / (2.0 * qa);
  return s1 > 0.0 && s2 < 1.0;
}

/// Why the step from `prev` to `next` resolves the multipliers too coarsely (empty:
/// it does not). For every multiplier of modulus > 0.5, matched to its nearest
/// predecessor: its modulus may change by at most max_step; while it approaches the
/// unit circle, by at most its new distance to the circle when that exceeds a tenth of
/// max_step (the steps shrink towards a crossing, so that a crossing and its return
/// cannot hide inside one step); and its chord may not cross the circle twice. A step
/// across which the count of multipliers outside changes is accepted: that crossing
/// is located afterwards. Motion along the circle (the phase of a lightly damped fast
/// mode turns quickly with the period) is free.
std::string multiplier_step_problem(const BranchPoint& prev, const BranchPoint& next, double max_step) {
  if (!prev.floquet_computed || !next.floquet_computed) return {};
  const auto a = nontrivial(prev), b = nontrivial(next);
  if (a.size() != b.size()) return {};
  const MultiplierSignature sa = signature(prev.multipliers, prev.trivial_index);
  const MultiplierSignature sb = signature(next.multipliers, next.trivial_index);
  const bool crossed = sa.real_below_minus_one != sb.real_below_minus_one || sa.real_above_one != sb.real_above_one ||
                       sa.complex_outside != sb.complex_outside;
  const auto m = match_multipliers(a, b);
  for (std::size_t i = 0; i < b.size(); ++i) {
    const std::complex<double> mb = b[i], ma = a[m[i]];
    if (std::max(std::abs(ma), std::abs(mb)) < 0.5) continue;
    const double radial = std::abs(std::abs(mb) - std::abs(ma));
    const double da = std::abs(std::abs(ma) - 1.0), db = std::abs(std::abs(mb) - 1.0);
    if (radial > max_step) return "a multiplier's modulus changed by " + std::to_string(radial);
    if (crossed) continue;
    if (db < da && radial > std::max(db, 0.1 * max_step))
      return "a multiplier's modulus changed by " + std::to_string(radial) + " towards the unit circle, now " +
             std::to_string(db) + " from it";
    if (crosses_circle_twice(ma, mb)) return "a multiplier crossed the unit circle and back";
  }
  return {};
}

/// An accepted point in the unknowns of the continuation, with the weights and
/// unit tangent used from it.
struct Node {
  Eigen::VectorXd x;  ///< [vec(V); w; p]
  Eigen::VectorXd t;  ///< unit tangent (weighted norm)
  Eigen::VectorXd w;  ///< weights W
};

/// The harmonic-balance continuation problem: residual, the condensed bordered
/// Newton matrix (BorderedNewtonMatrix) and the corrector, tangent, points and
/// Floquet multipliers built on them.
class Continuer {
 public:
  Continuer(ParametrizedSystem& family, const ContinuationOptions& o, Eigen::Index phase)
      : fam_(family),
        o_(o),
        hb_(family, o.harmonics, o.time_samples, phase),
        n_(family.dimension()),
        nc_(hb_.coefficient_count()),
        nz_(hb_.unknown_count()),
        nx_(nz_ + 1),
        groups_(family.scale_groups()),
        rp_(nz_),
        rm_(nz_),
        c_(nc_, 2),
        b_(nc_, 2),
        e_(2, 2) {
    if (static_cast<Eigen::Index>(groups_.size()) != n_)
      throw std::invalid_argument("whirl::continue_branch: scale_groups() has " + std::to_string(groups_.size()) +
                                  " entries, the system has dimension " + std::to_string(n_));
  }

  HarmonicBalanceProblem& hb() { return hb_; }
  Eigen::Index nx() const { return nx_; }
  Eigen::Index nz() const { return nz_; }
  int newton_iterations = 0;
  int factorisations = 0;
  int dense_factorisations = 0;  ///< of which not condensed (no linear split, or a resonant harmonic)
  int floquet_evaluations = 0;
  double floquet_s = 0.0;
  double parameter_scale = 1.0;
  bool damped = false;  ///< limit Newton steps to 0.3 in the weighted norm instead of failing

  double amplitude(const Eigen::VectorXd& x) const { return hb_.oscillation_amplitude(x.head(nz_)); }

  /// W from the amplitudes of x (see the file comment of continuation.hpp).
  Eigen::VectorXd weights(const Eigen::VectorXd& x) const {
    Eigen::VectorXd w(nx_);
    w.head(nz_) = detail::fourier_weights(hb_, x.head(nz_), groups_, o_.scale_floor);
    w[nx_ - 1] = 1.0 / parameter_scale;
    return w;
  }

  /// [R_hb; R_phase; b . x - c] at x (the family is left at x's p).
  Eigen::VectorXd residual(const Eigen::VectorXd& x, const Eigen::VectorXd& b, double c) {
    Eigen::VectorXd f(nx_);
    fam_.set_parameter(x[nx_ - 1]);
    hb_.residual(x.head(nz_), f.head(nz_));
    f[nz_] = b.dot(x) - c;
    return f;
  }

  /// Factorise the Newton matrix of [R_hb; R_phase; b . x] at x: the Fourier block
  /// bordered by the frequency and parameter columns (dR/dp by central differences
  /// in p) and the phase and b rows.
  bool factorise(const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
    const Eigen::VectorXd z = x.head(nz_);
    c_.col(0) = hb_.frequency_column(z);
    c_.col(1) = parameter_column(z, x[nx_ - 1]).head(nc_);
    b_.setZero();
    b_(hb_.phase_index(), 0) = 1.0;
    b_.col(1) = b.head(nc_);
    e_ << 0.0, 0.0, b[nz_ - 1], b[nx_ - 1];
    ++factorisations;
    border_ = b;
    factored_ = newton_.factorise(hb_, z, c_, b_, e_) == Status::Converged;
    if (!newton_.condensed()) ++dense_factorisations;
    return factored_;
  }

  /// dR_hb/dp at (z, p) by central differences in p (each re-assembles the model); the
  /// family is left at p.
  Eigen::VectorXd parameter_column(const Eigen::VectorXd& z, double p) {
    const double h = 1e-6 * std::max(std::abs(p), parameter_scale);
    fam_.set_parameter(p + h);
    hb_.residual(z, rp_);
    fam_.set_parameter(p - h);
    hb_.residual(z, rm_);
    fam_.set_parameter(p);
    return (rp_ - rm_) / (2 * h);
  }

  /// The unit tangent (normalised in w) from the current factorisation:
  /// [J; b^T] t = [0; 1] with the border row b it was made with.
  std::optional<Eigen::VectorXd> tangent_from_factors(const Eigen::VectorXd& w) const {
    if (!factored_) return std::nullopt;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nx_);
    rhs[nz_] = 1.0;
    const Eigen::VectorXd t = newton_.solve(rhs);
    const double norm = t.cwiseProduct(w).norm();
    if (!t.allFinite() || !(norm > 0.0)) return std::nullopt;
    return Eigen::VectorXd(t / norm);
  }

  /// The unit tangent at x: factorise with the row b, then tangent_from_factors.
  std::optional<Eigen::VectorXd> tangent(const Eigen::VectorXd& x, const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
    if (!factorise(x, b)) return std::nullopt;
    return tangent_from_factors(w);
  }

  /// The unit tangent at x from the corrector's last factorisation, made with the same
  /// border row b at an iterate near x: iterative refinement of [J; b^T] t = [0; 1]
  /// against J at x itself, applied as central differences of the residual along t (in
  /// p through dR/dp at x, computed once: the model is assembled three times, not per
  /// correction).
  /// It stops when a correction is below kTangentRefinement of t (in w: the differences'
  /// own floor is about 1e-7 on the FE brake's reductions, set by the equilibrium's share of
  /// the residual); where that is not reached in four corrections, each halving the
  /// last, x is factorised afresh.
  std::optional<Eigen::VectorXd> refined_tangent(const Eigen::VectorXd& x, const Eigen::VectorXd& b,
                                                 const Eigen::VectorXd& w) {
    constexpr double kTangentRefinement = 1e-6, kDifference = 1e-6;
    if (!factored_ || border_.size() != b.size() || border_ != b) return tangent(x, b, w);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx_);
    e[nz_] = 1.0;
    Eigen::VectorXd t = newton_.solve(e);
    const Eigen::VectorXd dp = parameter_column(x.head(nz_), x[nx_ - 1]);
    double last = std::numeric_limits<double>::infinity();
    for (int it = 0; it < 4 && t.allFinite(); ++it) {
      const double scale = t.cwiseProduct(w).norm();
      if (!(scale > 0.0)) break;
      const double h = kDifference / scale;  // a relative change of 1e-6 of the cycle along t
      Eigen::VectorXd tz = t;
      tz[nx_ - 1] = 0.0;
      Eigen::VectorXd kt = (residual(x + h * tz, b, 0.0) - residual(x - h * tz, b, 0.0)) / (2.0 * h);
      kt.head(nz_) += t[nx_ - 1] * dp;
      kt[nz_] += b[nx_ - 1] * t[nx_ - 1];
      const Eigen::VectorXd dt = newton_.solve(e - kt);
      const double step = dt.cwiseProduct(w).norm();
      if (!dt.allFinite() || step > 0.5 * last) break;
      t += dt;
      last = step;
      if (step <= kTangentRefinement * scale) return Eigen::VectorXd(t / t.cwiseProduct(w).norm());
    }
    return tangent(x, b, w);
  }

  struct Corrected {
    Eigen::VectorXd x;
    int iterations = 0;
    double relative_residual = 0.0;
  };

  /// Newton on [R(z; p); b . x - c] = 0 from x0 (chord steps on the current
  /// factorisation while they contract fourfold, else a fresh one).
  std::optional<Corrected> correct(Eigen::VectorXd x, const Eigen::VectorXd& b, double c, const Eigen::VectorXd& w,
                                   const Eigen::VectorXd* reference = nullptr, double max_distance = 0.0) {
    const double amp0 = amplitude(x);
    bool fresh = !factored_ || border_.size() != b.size() || border_ != b;
    double last_step = std::numeric_limits<double>::infinity();
    for (int it = 1; it <= o_.max_newton_iterations; ++it) {
      ++newton_iterations;
      if (fresh && !factorise(x, b)) return std::nullopt;
      const Eigen::VectorXd f = residual(x, b, c);
      if (!f.allFinite()) return std::nullopt;
      const Eigen::VectorXd dx = -newton_.solve(f);
      const double step = dx.cwiseProduct(w).norm();
      if (!dx.allFinite()) return std::nullopt;
      if (!fresh && step > 0.25 * last_step) {  // the chord is not contracting: refactorise here
        fresh = true;
        --newton_iterations;
        continue;
      }
      double fraction = 1.0;
      if (step > 0.5) {
        // A 50 % change of the cycle in one Newton step: the corrector is not
        // converging (halve ds), unless damped (the start from a rough guess).
        if (!damped) return std::nullopt;
        fraction = 0.3 / step;
      }
      x += fraction * dx;
      if (!(x[nz_ - 1] > 0.0)) return std::nullopt;
      if (amplitude(x) < 1e-6 * amp0) return std::nullopt;  // fell onto the equilibrium
      if (fraction == 1.0 && step <= o_.newton_tolerance) {
        const double rel = relative_residual(x);
        if (rel > 1e3 * o_.newton_tolerance && it < o_.max_newton_iterations) continue;
        if (reference && (x - *reference).cwiseProduct(w).norm() > max_distance) return std::nullopt;
        return Corrected{x, it, rel};
      }
      last_step = step;
      fresh = fraction != 1.0;  // after a damped step the chord matrix is far away
    }
    return std::nullopt;
  }

  double relative_residual(const Eigen::VectorXd& x) {
    fam_.set_parameter(x[nx_ - 1]);
    Eigen::VectorXd r(nz_);
    hb_.residual(x.head(nz_), r);
    const Eigen::VectorXd z = x.head(nz_);
    const Eigen::VectorXd dv = z[nz_ - 1] * hb_.frequency_column(z);  // D(w) V, D linear in w
    return r.head(nc_).norm() / std::max(dv.norm(), 1e-300);
  }

  Eigen::MatrixXd coefficients(const Eigen::VectorXd& x) const { return hb_.unpack_coefficients(x.head(nz_)); }

  /// A BranchPoint from x (without Floquet data).
  BranchPoint point(const Eigen::VectorXd& x, const Eigen::VectorXd& t) const {
    BranchPoint bp;
    bp.value = x[nx_ - 1];
    bp.omega_rad_s = x[nz_ - 1];
    bp.frequency_hz = bp.omega_rad_s / (2 * std::numbers::pi);
    bp.period_s = 2 * std::numbers::pi / bp.omega_rad_s;
    bp.coefficients = coefficients(x);
    const Eigen::Index k = fam_.reported_states();
    bp.half_peak_to_peak = fourier_half_peak_to_peak(bp.coefficients, k);
    bp.mean = bp.coefficients.col(0).head(k);
    bp.tangent_parameter = t.size() == nx_ ? t[nx_ - 1] : 0.0;
    return bp;
  }

  /// Floquet multipliers of the cycle in bp (the family is set to bp.value).
  void floquet(BranchPoint& bp, const Eigen::VectorXd& x) {
    const auto start = Clock::now();
    fam_.set_parameter(bp.value);
    FloquetResult fr;
    switch (o_.floquet_method) {
      case FloquetMethod::Hill: fr = hill_floquet(hb_, x.head(nz_), o_.floquet_options); break;
      case FloquetMethod::Monodromy:
        fr = floquet_multipliers(fam_, bp.initial_state(), bp.period_s, o_.floquet_options);
        break;
      case FloquetMethod::Collocation:
        fr = floquet_on_orbit(fam_, bp.coefficients, bp.omega_rad_s, o_.floquet_options);
        break;
    }
    ++floquet_evaluations;
    floquet_s += seconds_since(start);
    bp.floquet_computed = fr.status == Status::Converged;
    if (!bp.floquet_computed) return;
    bp.multipliers = fr.multipliers;
    bp.floquet_moduli = fr.moduli;
    bp.trivial_index = fr.trivial_index;
    bp.trivial_error = fr.trivial_error;
    bp.stable = fr.stable;
    bp.unstable_count = fr.unstable_count;
    bp.instability = bp.stable ? std::string() : instability_of(signature(fr.multipliers, fr.trivial_index));
  }

  ParametrizedSystem& family() { return fam_; }

 private:
  ParametrizedSystem& fam_;
  const ContinuationOptions& o_;
  HarmonicBalanceProblem hb_;
  Eigen::Index n_, nc_, nz_, nx_;
  std::vector<int> groups_;
  Eigen::VectorXd rp_, rm_;
  Eigen::MatrixXd c_, b_, e_;  ///< the borders of the Newton matrix
  BorderedNewtonMatrix newton_;
  Eigen::VectorXd border_;     ///< the row b of the current factorisation
  bool factored_ = false;
};

/// A unit vector selecting p (the row of a solve at fixed p).
Eigen::VectorXd parameter_row(Eigen::Index nx) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
  e[nx - 1] = 1.0;
  return e;
}

/// Locate the bifurcation of `type` between nodes a and b (regula falsi with the
/// Illinois modification, safeguarded by bisection, on the arclength from a).
Bifurcation locate(Continuer& cont, const ContinuationOptions& o, const std::string& type, const Node& na,
                   const Node& nb, const BranchPoint& pa, const BranchPoint& pb, std::size_t after) {
  const Eigen::Index nx = cont.nx();
  Bifurcation bif;
  bif.type = type;
  bif.after_point = after;
  const MultiplierSignature sa = signature(pa.multipliers, pa.trivial_index);
  const MultiplierSignature sb = signature(pb.multipliers, pb.trivial_index);
  // Continuous test function where it exists at both ends, else the sign of the count change.
  bool continuous = true;
  auto g_of = [&](const BranchPoint& bp, const MultiplierSignature& s) -> double {
    if (type == "fold") return bp.tangent_parameter * na.w[nx - 1];  // dimensionless p-component of the unit tangent
    if (type == "period-doubling") {
      if (continuous) return s.g_pd;
      return s.real_below_minus_one == sa.real_below_minus_one ? 1.0 : -1.0;
    }
    if (continuous) return s.g_ns;
    return s.complex_outside == sa.complex_outside ? 1.0 : -1.0;
  };
  double ga = g_of(pa, sa), gb = g_of(pb, sb);
  if (!std::isfinite(ga) || !std::isfinite(gb) || ga * gb > 0.0) {
    continuous = false;
    ga = g_of(pa, sa);
    gb = g_of(pb, sb);
  }
  // First guess: linear interpolation of p by the test function.
  const double pa_v = pa.value, pb_v = pb.value;
  const double theta0 = ga / (ga - gb);
  bif.value = pa_v + theta0 * (pb_v - pa_v);
  bif.frequency_hz = pa.frequency_hz + theta0 * (pb.frequency_hz - pa.frequency_hz);
  bif.half_peak_to_peak = pa.half_peak_to_peak + theta0 * (pb.half_peak_to_peak - pa.half_peak_to_peak);
  bif.multiplier = type == "period-doubling" ? sb.pd_multiplier : sb.ns_multiplier;
  bif.bracket = std::abs(pb_v - pa_v) / std::max(std::abs(bif.value), 1e-300);
  bif.coefficients = pa.coefficients;
  bif.omega_rad_s = pa.omega_rad_s;
  if (!o.locate_bifurcations) return bif;

  const Eigen::VectorXd& w = na.w;
  const Eigen::VectorXd bvec = na.t.cwiseProduct(w).cwiseProduct(w);
  const double sigma_b = bvec.dot(nb.x - na.x);
  double lo = 0.0, hi = sigma_b, glo = ga, ghi = gb;
  double p_lo = pa_v, p_hi = pb_v;
  int side = 0;
  for (int it = 0; it < o.max_bisections; ++it) {
    const double width = hi - lo;
    double sigma = (lo * ghi - hi * glo) / (ghi - glo);
    if (!std::isfinite(sigma) || sigma < lo + 0.05 * width || sigma > hi - 0.05 * width) sigma = 0.5 * (lo + hi);
    const Eigen::VectorXd pred = na.x + (sigma / sigma_b) * (nb.x - na.x);
    const auto c = cont.correct(pred, bvec, bvec.dot(na.x) + sigma, w);
    ++bif.bisections;
    if (!c) break;
    BranchPoint bp;
    double g = 0.0;
    if (type == "fold") {
      const auto t = cont.tangent(c->x, bvec, w);
      if (!t) break;
      bp = cont.point(c->x, *t);
      g = g_of(bp, MultiplierSignature{});
    } else {
      bp = cont.point(c->x, Eigen::VectorXd());
      cont.floquet(bp, c->x);
      if (!bp.floquet_computed) break;
      const MultiplierSignature s = signature(bp.multipliers, bp.trivial_index);
      g = g_of(bp, s);
      if (!std::isfinite(g)) {
        continuous = false;
        g = g_of(bp, s);
      }
      bif.multiplier = type == "period-doubling" ? s.pd_multiplier : s.ns_multiplier;
    }
    bif.value = bp.value;
    bif.frequency_hz = bp.frequency_hz;
    bif.half_peak_to_peak = bp.half_peak_to_peak;
    bif.coefficients = bp.coefficients;
    bif.omega_rad_s = bp.omega_rad_s;
    if ((g > 0.0) == (glo > 0.0)) {
      lo = sigma;
      glo = g;
      p_lo = bp.value;
      if (side == -1) ghi *= 0.5;
      side = -1;
    } else {
      hi = sigma;
      ghi = g;
      p_hi = bp.value;
      if (side == +1) glo *= 0.5;
      side = +1;
    }
    const double scale = std::max(std::abs(bif.value), 1e-300);
    bif.bracket = std::abs(p_hi - p_lo) / scale;
    if (type == "fold") {
      // p is stationary at the fold: |dp/ds| small means p is within O(g^2) of the turning value.
      if (std::abs(g) <= o.bifurcation_tolerance) {
        bif.located = true;
        break;
      }
    } else if (bif.bracket <= o.bifurcation_tolerance) {
      if (continuous && glo != ghi) bif.value = p_lo + (p_hi - p_lo) * glo / (glo - ghi);
      bif.located = true;
      break;
    }
  }
  return bif;
}

/// The state of one run of continue_branch: the continuer, the nodes and the result.
struct Run {
  Continuer& cont;
  const ContinuationOptions& o;
  BranchResult& out;
  std::vector<Node> nodes;
  double amp_start = 0.0;
};

/// The cycle at fixed p = start.value by the damped corrector (column scaling by the
/// weights makes it insensitive to the units of the state) from the start's
/// coefficients, time-shifted onto the phase condition. nullopt (with why) on failure.
std::optional<Continuer::Corrected> converge_fixed(Continuer& cont, ParametrizedSystem& family,
                                                   const ContinuationOptions& o, const BranchStart& start,
                                                   Eigen::Index phase, std::string& why) {
  const Eigen::Index nx = cont.nx(), nz = cont.nz();
  const Eigen::MatrixXd c0 = resize_harmonics(start.coefficients, o.harmonics);
  Eigen::VectorXd x(nx);
  x.head(nz) = cont.hb().pack(detail::phase_shifted(c0, phase, o.harmonics), start.omega_rad_s);
  x[nx - 1] = start.value;
  if (!(cont.amplitude(x) > 0.0)) {
    why = "the starting coefficients have no oscillating part";
    return std::nullopt;
  }
  ContinuationOptions relaxed = o;
  relaxed.max_newton_iterations = std::max(o.max_newton_iterations, 40);
  Continuer starter(family, relaxed, phase);
  starter.parameter_scale = cont.parameter_scale;
  starter.damped = true;
  auto c = starter.correct(x, parameter_row(nx), start.value, starter.weights(x));
  cont.newton_iterations += starter.newton_iterations;
  cont.factorisations += starter.factorisations;
  cont.dense_factorisations += starter.dense_factorisations;
  if (!c) why = "the starting cycle did not converge at p = " + std::to_string(start.value);
  return c;
}

/// The phase coordinate of a start: given, or the state with the largest first harmonic.
Eigen::Index start_phase(const BranchStart& start) {
  if (start.phase_coordinate >= 0) return start.phase_coordinate;
  return detail::largest_first_harmonic(start.coefficients);
}

/// 1. Converge the start at fixed p and take the first point, its tangent oriented by
/// start.direction. False (out.status set) on failure.
bool converge_start(Run& run, ParametrizedSystem& family, const BranchStart& start, Eigen::Index phase) {
  Continuer& cont = run.cont;
  const Eigen::Index nx = cont.nx(), nz = cont.nz();
  std::string why;
  const auto c = converge_fixed(cont, family, run.o, start, phase, why);
  if (!c) {
    run.out.status = Status::NotFound;
    run.out.message = why;
    return false;
  }
  Node nd;
  nd.x = c->x;
  nd.w = cont.weights(nd.x);
  auto t = cont.tangent(nd.x, parameter_row(nx), nd.w);
  if (!t) {
    run.out.status = Status::Singular;
    run.out.message = "singular extended Jacobian at the starting cycle";
    return false;
  }
  // Sense: of p, or (direction 0) the one in which the oscillation grows.
  Eigen::VectorXd osc = nd.x.head(nz - 1);
  osc.head(cont.hb().dimension()).setZero();  // the mean a_0 is not oscillation
  const double growth = start.direction == 0.0 ? osc.dot(t->head(nz - 1)) : start.direction * (*t)[nx - 1];
  if (growth < 0.0) *t = -*t;
  nd.t = *t;
  run.amp_start = cont.amplitude(nd.x);
  BranchPoint bp = cont.point(nd.x, nd.t);
  bp.newton_iterations = c->iterations;
  bp.relative_residual = c->relative_residual;
  if (run.o.floquet && run.o.floquet_along) cont.floquet(bp, nd.x);
  run.nodes.push_back(nd);
  run.out.points.push_back(bp);
  if (run.o.progress) run.o.progress(run.out.points.back());
  return true;
}

/// The corrected point past the end of the window, re-solved at exactly the bound.
void clamp_to_bound(Run& run, const Node& last, Node& nd, double lower, double upper, int& iterations, double& rel) {
  const Eigen::Index nx = run.cont.nx();
  const double p_new = nd.x[nx - 1];
  const double bound = p_new > upper ? upper : lower;
  const double theta = (bound - last.x[nx - 1]) / (p_new - last.x[nx - 1]);
  const auto cb = run.cont.correct(last.x + theta * (nd.x - last.x), parameter_row(nx), bound, last.w);
  if (cb) {
    nd.x = cb->x;
    iterations += cb->iterations;
    rel = cb->relative_residual;
  }
  run.out.status = Status::Converged;
  run.out.message = "reached " + std::string(bound == upper ? "the upper" : "the lower") + " end of the range, p = " +
                    std::to_string(nd.x[nx - 1]);
}

/// 2. Pseudo-arclength steps until the window, the budget or the equilibrium stops them.
void march(Run& run, double lower, double upper) {
  Continuer& cont = run.cont;
  const ContinuationOptions& o = run.o;
  const Eigen::Index nx = cont.nx(), nz = cont.nz();
  double ds = o.initial_step;
  run.out.status = Status::MaxIterations;
  run.out.message = "max_points = " + std::to_string(o.max_points) + " reached";
  auto reject = [&](const std::string& why) {
    ++run.out.rejected_steps;
    ds *= 0.5;
    if (ds >= o.min_step) return false;
    run.out.status = Status::Diverged;
    std::ostringstream os;
    os << "the step fell below min_step = " << o.min_step << " at p = " << run.nodes.back().x[nx - 1] << " (" << why << ")";
    run.out.message = os.str();
    return true;
  };
  bool done = false;
  while (!done && static_cast<int>(run.out.points.size()) < o.max_points) {
    const Node& last = run.nodes.back();
    const Eigen::VectorXd b = last.t.cwiseProduct(last.w).cwiseProduct(last.w);
    const Eigen::VectorXd pred = last.x + ds * last.t;
    auto c = cont.correct(pred, b, b.dot(last.x) + ds, last.w, &pred, 0.5 * ds + 10 * o.newton_tolerance);
    if (!c) {
      if (reject("the corrector did not converge")) break;
      continue;
    }
    Node nd;
    nd.x = c->x;
    int iterations = c->iterations;
    double rel = c->relative_residual;
    const bool beyond = nd.x[nx - 1] > upper || nd.x[nx - 1] < lower;
    if (beyond) clamp_to_bound(run, last, nd, lower, upper, iterations, rel);
    nd.w = cont.weights(nd.x);
    auto t = cont.refined_tangent(nd.x, b, nd.w);
    if (!t) {
      run.out.status = Status::Singular;
      run.out.message = "singular extended Jacobian at p = " + std::to_string(nd.x[nx - 1]);
      break;
    }
    if (b.dot(*t) < 0.0) *t = -*t;  // keep the sense of the branch
    nd.t = *t;
    BranchPoint bp = cont.point(nd.x, nd.t);
    bp.newton_iterations = iterations;
    bp.relative_residual = rel;
    bp.arclength = run.out.points.back().arclength + std::abs(b.dot(nd.x - last.x));
    if (o.floquet && o.floquet_along) cont.floquet(bp, nd.x);
    const std::string coarse = multiplier_step_problem(run.out.points.back(), bp, o.max_multiplier_step);
    if (!coarse.empty() && ds > 2 * o.min_step) {
      if (beyond) run.out.status = Status::MaxIterations;
      reject(coarse);
      continue;
    }
    done = beyond;
    run.nodes.push_back(nd);
    run.out.points.push_back(bp);
    if (o.progress) o.progress(run.out.points.back());
    if (cont.amplitude(nd.x) < o.min_relative_amplitude * run.amp_start) {
      done = true;
      run.out.status = Status::Converged;
      run.out.message = "the cycle shrank back onto the equilibrium at p = " + std::to_string(nd.x[nx - 1]);
    }
    const double factor = std::sqrt(static_cast<double>(o.target_newton_iterations) / std::max(1, iterations));
    ds = std::clamp(ds * std::clamp(factor, 0.5, 2.0), o.min_step, o.max_step);
  }
  (void)nz;
}

/// 3. Bifurcations between consecutive points: a sign change of dp/ds (fold), a
/// change of the count of real multipliers below -1 (period doubling) or of
/// complex ones outside the circle (Neimark-Sacker).
void detect_bifurcations(Run& run) {
  const std::vector<BranchPoint>& pts = run.out.points;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const BranchPoint &pa = pts[k], &pb = pts[k + 1];
    if ((pa.tangent_parameter > 0.0) != (pb.tangent_parameter > 0.0) && pa.tangent_parameter != 0.0 &&
        pb.tangent_parameter != 0.0)
      run.out.bifurcations.push_back(locate(run.cont, run.o, "fold", run.nodes[k], run.nodes[k + 1], pa, pb, k));
    if (!pa.floquet_computed || !pb.floquet_computed) continue;
    const MultiplierSignature sa = signature(pa.multipliers, pa.trivial_index);
    const MultiplierSignature sb = signature(pb.multipliers, pb.trivial_index);
    // Two real multipliers that meet outside the circle and leave the real axis (or a
    // complex pair that lands on it) change the kinds, not the count outside: that is
    // no bifurcation. A crossing at -1 changes the count below -1 by one; a pair
    // crossing the circle changes the complex count without the real ones making up for it.
    const int d_complex = sb.complex_outside - sa.complex_outside;
    const int d_real = (sb.real_above_one + sb.real_below_minus_one) - (sa.real_above_one + sa.real_below_minus_one);
    if (std::abs(sb.real_below_minus_one - sa.real_below_minus_one) % 2 == 1)
      run.out.bifurcations.push_back(locate(run.cont, run.o, "period-doubling", run.nodes[k], run.nodes[k + 1], pa, pb, k));
    if (d_complex != 0 && d_complex + d_real != 0) {
      Bifurcation ns = locate(run.cont, run.o, "neimark-sacker", run.nodes[k], run.nodes[k + 1], pa, pb, k);
      // A located torus point has its pair on the circle; one that is not was a
      // collision met together with another crossing. A pair at +1 is a fold, whose
      // multiplier and the trivial one form a Jordan block that the numerics split
      // into 1 +- i eps: the fold is reported by the tangent.
      const bool on_circle = std::abs(std::abs(ns.multiplier) - 1.0) < kTorusModulusTolerance;
      const bool at_one = std::abs(std::arg(ns.multiplier)) < kTorusMinimumAngle;
      if (!ns.located || (on_circle && !at_one)) run.out.bifurcations.push_back(std::move(ns));
    }
  }
}

/// The cycle at exactly p = v between nodes k and k + 1 (corrector at fixed p from
/// the linear interpolation), or nullopt.
std::optional<Eigen::VectorXd> solve_between(Run& run, std::size_t k, double v) {
  const Eigen::Index nx = run.cont.nx();
  const Node &na = run.nodes[k], &nb = run.nodes[k + 1];
  const double pa = na.x[nx - 1], pb = nb.x[nx - 1];
  const double theta = pb != pa ? (v - pa) / (pb - pa) : 0.0;
  const auto c = run.cont.correct(na.x + theta * (nb.x - na.x), parameter_row(nx), v, na.w);
  if (!c) return std::nullopt;
  return c->x;
}

/// Every crossing of each cycle value along the branch, solved exactly, with Floquet.
void solve_cycles(Run& run) {
  const std::vector<BranchPoint>& pts = run.out.points;
  for (double v : run.o.cycle_values)
    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
      const double a = pts[k].value - v, b = pts[k + 1].value - v;
      if (!(a * b <= 0.0) || (b == 0.0 && k + 2 < pts.size())) continue;  // a node on v counts once
      const auto x = solve_between(run, k, v);
      if (!x) continue;
      BranchCycle bc;
      bc.value = v;
      bc.after_point = k;
      bc.cycle = run.cont.point(*x, Eigen::VectorXd());
      if (run.o.floquet) run.cont.floquet(bc.cycle, *x);
      run.out.cycles.push_back(std::move(bc));
    }
  std::stable_sort(run.out.cycles.begin(), run.out.cycles.end(),
                   [](const BranchCycle& a, const BranchCycle& b) { return a.after_point < b.after_point; });
}

/// One check point: the branch's cycle at v against the settled time integration
/// started on it (on a stable segment only).
BranchCheck check_point(Run& run, ParametrizedSystem& family, double v) {
  BranchCheck chk;
  chk.value = v;
  const auto t_one = Clock::now();
  const std::vector<BranchPoint>& pts = run.out.points;
  std::size_t k = pts.size();
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const bool stable = !(run.o.floquet && run.o.floquet_along) || (pts[i].stable && pts[i + 1].stable);
    if ((pts[i].value - v) * (pts[i + 1].value - v) <= 0.0 && stable) {
      k = i;
      break;
    }
  }
  if (k == pts.size()) {
    chk.status = Status::NotFound;
    chk.message = "no stable segment of the branch contains p = " + std::to_string(v);
    return chk;
  }
  const auto x = solve_between(run, k, v);
  if (!x) {
    chk.status = Status::MaxIterations;
    chk.message = "the harmonic balance did not converge at p = " + std::to_string(v);
    return chk;
  }
  const BranchPoint bp = run.cont.point(*x, Eigen::VectorXd());
  chk.branch_half_peak_to_peak = bp.half_peak_to_peak;
  chk.branch_frequency_hz = bp.frequency_hz;
  family.set_parameter(v);
  const Eigen::VectorXd y0c = bp.initial_state();
  const Eigen::VectorXd y0 = bp.coefficients.col(0) + (1.0 + run.o.check_perturbation) * (y0c - bp.coefficients.col(0));
  IntegrationOptions io = run.o.check_integration;
  io.t_start_s = 0.0;
  io.t_end_s = run.o.check_periods * bp.period_s;
  io.sample_dt_s = bp.period_s / run.o.check_samples_per_period;
  io.monitor.clear();
  const Eigen::Index m = family.reported_states();
  for (Eigen::Index i = 0; i < m; ++i) io.monitor.push_back(i);
  const IntegrationResult ir = integrate(family, y0, io);
  chk.status = ir.status;
  chk.message = ir.message;
  if (ir.cycle_measured) {
    chk.integration_half_peak_to_peak.resize(m);
    for (Eigen::Index i = 0; i < m; ++i)
      chk.integration_half_peak_to_peak[i] = ir.components[static_cast<std::size_t>(i)].half_peak_to_peak;
    chk.integration_frequency_hz = ir.frequency_hz;
    const double floor = 1e-3 * bp.half_peak_to_peak.maxCoeff();
    for (Eigen::Index i = 0; i < m; ++i)
      if (bp.half_peak_to_peak[i] >= floor)
        chk.max_relative_difference =
            std::max(chk.max_relative_difference,
                     std::abs(chk.integration_half_peak_to_peak[i] - bp.half_peak_to_peak[i]) / bp.half_peak_to_peak[i]);
  }
  chk.wall_s = seconds_since(t_one);
  return chk;
}

void check_start(const ParametrizedSystem& family, const BranchStart& start, double lower, double upper) {
  const Eigen::Index n = family.dimension();
  if (!(lower < upper))
    throw std::invalid_argument("whirl::continue_branch: lower = " + std::to_string(lower) + " must be < upper = " +
                                std::to_string(upper));
  if (!(start.value >= lower && start.value <= upper))
    throw std::invalid_argument("whirl::continue_branch: start.value = " + std::to_string(start.value) +
                                " is outside [" + std::to_string(lower) + ", " + std::to_string(upper) + "]");
  if (start.coefficients.rows() != n || start.coefficients.cols() % 2 == 0)
    throw std::invalid_argument("whirl::continue_branch: start.coefficients is " +
                                std::to_string(start.coefficients.rows()) + " x " +
                                std::to_string(start.coefficients.cols()) + ", expected " + std::to_string(n) +
                                " x (2H+1)");
  if (!(start.omega_rad_s > 0.0)) throw std::invalid_argument("whirl::continue_branch: start.omega_rad_s must be > 0");
  if (start.direction != 1.0 && start.direction != -1.0 && start.direction != 0.0)
    throw std::invalid_argument("whirl::continue_branch: start.direction must be +1, -1 or 0");
  if (start.phase_coordinate >= n) throw std::invalid_argument("whirl::continue_branch: start.phase_coordinate out of range");
}

}  // namespace

// ---------------------------------------------------------------- core

BranchResult continue_branch(ParametrizedSystem& family, const BranchStart& start, double lower, double upper,
                             const ContinuationOptions& o) {
  o.validate();
  check_start(family, start, lower, upper);
  const auto t0 = Clock::now();
  BranchResult out;
  out.parameter = "p";
  out.harmonics = o.harmonics;
  const Eigen::Index phase = start_phase(start);
  for (Eigen::Index i = 0; i < family.reported_states(); ++i) out.dof_names.push_back("y" + std::to_string(i));

  family.set_parameter(start.value);
  Continuer cont(family, o, phase);
  cont.parameter_scale = o.parameter_scale > 0.0 ? o.parameter_scale : (start.value != 0.0 ? std::abs(start.value) : 1.0);
  Run run{cont, o, out, {}, 0.0};
  if (!converge_start(run, family, start, phase)) return out;
  out.timings_s["start_s"] = seconds_since(t0);

  // Each stage's time without its Floquet multipliers, which floquet_s sums over all.
  const auto without_floquet = [&](Clock::time_point since, double floquet_before) {
    return seconds_since(since) - (cont.floquet_s - floquet_before);
  };
  const auto t_branch = Clock::now();
  const double floquet_at_branch = cont.floquet_s;
  march(run, lower, upper);
  out.timings_s["branch_s"] = without_floquet(t_branch, floquet_at_branch);

  const auto t_bis = Clock::now();
  const double floquet_at_bisection = cont.floquet_s;
  detect_bifurcations(run);
  solve_cycles(run);
  out.timings_s["bisection_s"] = without_floquet(t_bis, floquet_at_bisection);
  out.timings_s["floquet_s"] = cont.floquet_s;

  const auto t_chk = Clock::now();
  for (double v : o.check_values) out.checks.push_back(check_point(run, family, v));
  out.timings_s["checks_s"] = seconds_since(t_chk);

  out.newton_iterations = cont.newton_iterations;
  out.factorisations = cont.factorisations;
  out.dense_factorisations = cont.dense_factorisations;
  out.floquet_evaluations = cont.floquet_evaluations;
  for (const auto& p : out.points)
    if (p.floquet_computed) out.max_trivial_error = std::max(out.max_trivial_error, p.trivial_error);
  out.timings_s["total_s"] = seconds_since(t0);
  return out;
}

std::optional<BranchPoint> solve_cycle(ParametrizedSystem& family, const BranchStart& start,
                                       const ContinuationOptions& options) {
  options.validate();
  check_start(family, start, start.value, std::nextafter(start.value, std::numeric_limits<double>::infinity()));
  const Eigen::Index phase = start_phase(start);
  family.set_parameter(start.value);
  Continuer cont(family, options, phase);
  cont.parameter_scale = options.parameter_scale > 0.0 ? options.parameter_scale
                                                       : (start.value != 0.0 ? std::abs(start.value) : 1.0);
  std::string why;
  const auto c = converge_fixed(cont, family, options, start, phase, why);
  if (!c) return std::nullopt;
  BranchPoint bp = cont.point(c->x, Eigen::VectorXd());
  bp.newton_iterations = c->iterations;
  bp.relative_residual = c->relative_residual;
  if (options.floquet) cont.floquet(bp, c->x);
  return bp;
}

std::string BranchResult::report() const {
  std::ostringstream os;
  os << "limit-cycle branch in " << parameter << ": " << to_string(status) << " - " << message << '\n';
  if (critical_value != 0.0) {
    os << std::setprecision(8) << "  Hopf point " << parameter << "0 = " << critical_value;
    if (lyapunov) os << ", " << criticality << " (Re c1 = " << std::setprecision(4) << lyapunov->c1.real() << ")";
    os << '\n';
  }
  os << "  " << points.size() << " points, H = " << harmonics << ", " << rejected_steps << " rejected steps, "
     << newton_iterations << " Newton iterations, " << factorisations << " factorisations (" << dense_factorisations
     << " dense), " << floquet_evaluations << " Floquet evaluations"
     << std::setprecision(3) << ", worst |trivial multiplier - 1| " << max_trivial_error << '\n';
  os << "  " << std::setw(12) << parameter << std::setw(12) << "p/p0" << std::setw(14) << "freq (Hz)" << std::setw(16)
     << "max amplitude" << std::setw(14) << "max |mu|" << "  stability\n";
  for (const auto& p : points) {
    double maxmod = 0.0;
    for (Eigen::Index k = 0; k < p.floquet_moduli.size(); ++k)
      if (k != p.trivial_index) maxmod = std::max(maxmod, p.floquet_moduli[k]);
    os << "  " << std::setprecision(7) << std::setw(12) << p.value << std::setw(12)
       << (critical_value != 0.0 ? p.value / critical_value : 0.0) << std::setw(14) << p.frequency_hz
       << std::scientific << std::setprecision(4) << std::setw(16)
       << (p.half_peak_to_peak.size() ? p.half_peak_to_peak.maxCoeff() : 0.0) << std::defaultfloat
       << std::setprecision(6) << std::setw(14) << maxmod << "  "
       << (!p.floquet_computed ? std::string("?")
                               : p.stable ? std::string("stable")
                                          : std::to_string(p.unstable_count) + " out (" + p.instability + ")")
       << '\n';
  }
  if (bifurcations.empty()) os << "  no bifurcation of the cycle on the branch\n";
  for (const auto& b : bifurcations)
    os << "  " << b.type << " at " << parameter << " = " << std::setprecision(8) << b.value
       << (critical_value != 0.0 ? " (" + std::to_string(b.value / critical_value) + " p0)" : std::string()) << ", "
       << b.frequency_hz << " Hz" << (b.located ? "" : " (not refined)") << '\n';
  for (const auto& c : checks) {
    os << "  check at " << parameter << " = " << std::setprecision(6) << c.value << ": integration "
       << to_string(c.status) << ", max relative amplitude difference " << std::setprecision(3)
       << c.max_relative_difference;
    if (c.reduced_half_peak_to_peak) os << "; reduced chain vs branch " << c.reduced_max_relative_difference;
    os << '\n';
  }
  os << std::fixed << std::setprecision(3) << "  timings:";
  for (const auto& [k, v] : timings_s) os << ' ' << k << '=' << v;
  os << '\n';
  return os.str();
}

}  // namespace whirl
