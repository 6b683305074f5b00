// Pseudo-arclength continuation of the limit-cycle branch by full-system
// harmonic balance, with Floquet stability and bifurcation location
// (method.md section 12; see continuation.hpp for the formulation and scaling).

#include "whirl/continuation.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "whirl/harmonic_balance.hpp"
#include "whirl/limit_cycle.hpp"

namespace whirl {

// ---------------------------------------------------------------- families

std::vector<int> ParametrizedSystem::scale_groups() const {
  return std::vector<int>(static_cast<std::size_t>(dimension()), 0);
}

ModelFamily::ModelFamily(Model model, std::string parameter) : model_(std::move(model)), name_(std::move(parameter)) {
  if (!model_.has_parameter(name_))
    throw std::invalid_argument("whirl::ModelFamily: the model '" + model_.name() + "' has no parameter '" + name_ + "'");
  value_ = model_.parameter(name_);
  system_ = std::make_unique<StateSpaceSystem>(model_.assemble());
}

void ModelFamily::set_parameter(double p) {
  if (p == value_) return;
  model_.set(name_, p);
  system_ = std::make_unique<StateSpaceSystem>(model_.assemble());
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
  if (parameter.empty()) bad("parameter is empty");
  if (!(start_factor > 1.0)) bad("start_factor = " + std::to_string(start_factor) + ", expected > 1");
  if (!(to_factor > start_factor)) bad("to_factor = " + std::to_string(to_factor) + ", expected > start_factor = " + std::to_string(start_factor));
  for (double f : check_factors)
    if (!(f >= start_factor && f <= to_factor))
      bad("check_factors contains " + std::to_string(f) + ", expected in [start_factor, to_factor]");
  if (harmonics < 1) bad("harmonics = " + std::to_string(harmonics) + ", expected >= 1");
  if (time_samples != 0 && time_samples < 2 * harmonics + 1)
    bad("time_samples = " + std::to_string(time_samples) + ", expected 0 or >= 2H+1 = " + std::to_string(2 * harmonics + 1));
  if (!(min_step > 0.0)) bad("min_step = " + std::to_string(min_step) + ", expected > 0");
  if (!(max_step >= min_step)) bad("max_step = " + std::to_string(max_step) + ", expected >= min_step");
  if (!(initial_step >= min_step && initial_step <= max_step))
    bad("initial_step = " + std::to_string(initial_step) + ", expected in [min_step, max_step]");
  if (max_points < 2) bad("max_points = " + std::to_string(max_points) + ", expected >= 2");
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

Eigen::MatrixXd resize_harmonics(const Eigen::MatrixXd& c, int H) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(c.rows(), 2 * H + 1);
  const Eigen::Index cols = std::min(c.cols(), out.cols());
  out.leftCols(cols) = c.leftCols(cols);
  return out;
}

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

/// An accepted point in the unknowns of the continuation, with the weights and
/// unit tangent used from it.
struct Node {
  Eigen::VectorXd x;  ///< [vec(V); w; p]
  Eigen::VectorXd t;  ///< unit tangent (weighted norm)
  Eigen::VectorXd w;  ///< weights W
};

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
        r_(nz_),
        rp_(nz_),
        rm_(nz_),
        jz_(nz_, nz_) {
    if (static_cast<Eigen::Index>(groups_.size()) != n_)
      throw std::invalid_argument("whirl::continue_branch: scale_groups() has " + std::to_string(groups_.size()) +
                                  " entries, the system has dimension " + std::to_string(n_));
  }

  HarmonicBalanceProblem& hb() { return hb_; }
  Eigen::Index nx() const { return nx_; }
  Eigen::Index nz() const { return nz_; }
  int newton_iterations = 0;
  int floquet_evaluations = 0;
  double floquet_s = 0.0;
  double parameter_scale = 1.0;
  bool damped = false;  ///< limit Newton steps to 0.3 in the weighted norm instead of failing

  /// W from the amplitudes of x (see the file comment of continuation.hpp).
  Eigen::VectorXd weights(const Eigen::VectorXd& x) const {
    const Eigen::MatrixXd V = hb_.unpack_coefficients(x.head(nz_));
    Eigen::VectorXd amp(n_);
    for (Eigen::Index j = 0; j < n_; ++j) amp[j] = V.row(j).tail(V.cols() - 1).norm();
    std::map<int, double> group_max;
    for (Eigen::Index j = 0; j < n_; ++j) {
      double& g = group_max[groups_[static_cast<std::size_t>(j)]];
      g = std::max(g, amp[j]);
    }
    Eigen::VectorXd w(nx_);
    const double root_n = std::sqrt(static_cast<double>(n_));
    for (Eigen::Index j = 0; j < n_; ++j) {
      const double gmax = group_max[groups_[static_cast<std::size_t>(j)]];
      double s = std::max(amp[j], o_.scale_floor * gmax);
      if (!(s > 0.0)) s = 1.0;
      for (Eigen::Index c = 0; c < V.cols(); ++c) w[c * n_ + j] = 1.0 / (s * root_n);
    }
    w[nz_ - 1] = 1.0 / x[nz_ - 1];
    w[nx_ - 1] = 1.0 / parameter_scale;
    return w;
  }

  /// R(z; p) and [dR/dz, dR/dp] at x (dR/dp by central differences in p).
  void evaluate(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& j) {
    const double p = x[nx_ - 1];
    const Eigen::VectorXd z = x.head(nz_);
    fam_.set_parameter(p);
    r.resize(nz_);
    hb_.residual_and_jacobian(z, r, jz_);
    j.resize(nz_, nx_);
    j.leftCols(nz_) = jz_;
    const double h = 1e-6 * std::max(std::abs(p), parameter_scale);
    fam_.set_parameter(p + h);
    hb_.residual(z, rp_);
    fam_.set_parameter(p - h);
    hb_.residual(z, rm_);
    j.col(nz_) = (rp_ - rm_) / (2 * h);
    fam_.set_parameter(p);
  }

  double relative_residual(const Eigen::VectorXd& x, const Eigen::VectorXd& r) const {
    const Eigen::VectorXd z = x.head(nz_);
    const Eigen::VectorXd dv = hb_.derivative_matrix(z[nz_ - 1]) * z.head(nc_);
    return r.head(nc_).norm() / std::max(dv.norm(), 1e-300);
  }

  /// Unit tangent at x: [J; b^T] t = [0; 1], normalised in W, so <b, t> > 0.
  std::optional<Eigen::VectorXd> tangent(const Eigen::VectorXd& x, const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
    Eigen::VectorXd r;
    Eigen::MatrixXd j;
    evaluate(x, r, j);
    Eigen::MatrixXd a(nx_, nx_);
    a.topRows(nz_) = j;
    a.row(nz_) = b.transpose();
    a = a * w.cwiseInverse().asDiagonal();
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(a);
    if (!(lu.rcond() > 1e-15)) return std::nullopt;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nx_);
    rhs[nz_] = 1.0;
    Eigen::VectorXd ts = lu.solve(rhs);
    if (!ts.allFinite()) return std::nullopt;
    ts /= ts.norm();
    return Eigen::VectorXd(ts.cwiseQuotient(w));
  }

  struct Corrected {
    Eigen::VectorXd x;
    int iterations = 0;
    double relative_residual = 0.0;
  };

  /// Newton on [R(z; p); b . x - c] = 0 from x0, in the W-scaled unknowns.
  std::optional<Corrected> correct(Eigen::VectorXd x, const Eigen::VectorXd& b, double c, const Eigen::VectorXd& w,
                                   const Eigen::VectorXd* reference = nullptr, double max_distance = 0.0) {
    Eigen::VectorXd r;
    Eigen::MatrixXd j;
    Eigen::VectorXd f(nx_);
    Eigen::MatrixXd a(nx_, nx_);
    const double amp0 = hb_.oscillation_amplitude(x.head(nz_));
    for (int it = 1; it <= o_.max_newton_iterations; ++it) {
      ++newton_iterations;
      evaluate(x, r, j);
      f.head(nz_) = r;
      f[nz_] = b.dot(x) - c;
      a.topRows(nz_) = j;
      a.row(nz_) = b.transpose();
      a = a * w.cwiseInverse().asDiagonal();
      lu_.compute(a);
      lu_weights_ = w;
      const Eigen::VectorXd ds = -lu_.solve(f);
      if (!ds.allFinite()) return std::nullopt;
      const double step = ds.norm();
      double fraction = 1.0;
      if (step > 0.5) {
        // A 50 % change of the cycle in one Newton step: the corrector is not
        // converging (halve ds), unless damped (the start from a rough guess).
        if (!damped) return std::nullopt;
        fraction = 0.3 / step;
      }
      x += fraction * ds.cwiseQuotient(w);
      if (!(x[nz_ - 1] > 0.0)) return std::nullopt;
      if (hb_.oscillation_amplitude(x.head(nz_)) < 1e-6 * amp0) return std::nullopt;  // fell onto the equilibrium
      if (fraction == 1.0 && step <= o_.newton_tolerance) {
        // The residual before this (tiny) step bounds the one after it.
        const double rel = relative_residual(x, r);
        if (rel > 1e3 * o_.newton_tolerance && it < o_.max_newton_iterations) continue;
        if (reference && (x - *reference).cwiseProduct(w).norm() > max_distance) return std::nullopt;
        return Corrected{x, it, rel};
      }
    }
    return std::nullopt;
  }

  /// The unit tangent (normalised in w_new) from the factorisation of the last
  /// corrector iteration: [J; b^T] t = [0; 1] with that iteration's border row b.
  /// The Jacobian is taken one step of norm <= newton_tolerance before the
  /// converged point, which changes the tangent by O(newton_tolerance).
  std::optional<Eigen::VectorXd> last_tangent(const Eigen::VectorXd& w_new) const {
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nx_);
    rhs[nz_] = 1.0;
    const Eigen::VectorXd t = lu_.solve(rhs).cwiseQuotient(lu_weights_);
    const double norm = t.cwiseProduct(w_new).norm();
    if (!t.allFinite() || !(norm > 0.0)) return std::nullopt;
    return Eigen::VectorXd(t / norm);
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
    const Eigen::MatrixXd y = fourier_to_samples(bp.coefficients, std::max(256, 8 * o_.harmonics));
    bp.half_peak_to_peak = 0.5 * (y.topRows(k).rowwise().maxCoeff() - y.topRows(k).rowwise().minCoeff());
    bp.mean = bp.coefficients.col(0).head(k);
    bp.tangent_parameter = t.size() == nx_ ? t[nx_ - 1] : 0.0;
    return bp;
  }

  /// Floquet multipliers of the cycle in bp (the family is set to bp.value).
  void floquet(BranchPoint& bp, const Eigen::VectorXd& x) {
    const auto start = Clock::now();
    fam_.set_parameter(bp.value);
    const FloquetResult fr = o_.floquet_method == FloquetMethod::Hill
                                 ? hill_floquet(hb_, x.head(nz_), o_.floquet_options)
                                 : floquet_multipliers(fam_, bp.initial_state(), bp.period_s, o_.floquet_options);
    ++floquet_evaluations;
    floquet_s += seconds_since(start);
    bp.floquet_computed = fr.status == Status::Converged;
    if (!bp.floquet_computed) return;
    bp.multipliers = fr.multipliers;
    bp.floquet_moduli = fr.moduli;
    bp.trivial_index = fr.trivial_index;
    bp.trivial_error = fr.trivial_error;
    bp.stable = fr.stable;
  }

  ParametrizedSystem& family() { return fam_; }

 private:
  ParametrizedSystem& fam_;
  const ContinuationOptions& o_;
  HarmonicBalanceProblem hb_;
  Eigen::Index n_, nc_, nz_, nx_;
  std::vector<int> groups_;
  Eigen::VectorXd r_, rp_, rm_;
  Eigen::MatrixXd jz_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;  ///< of the last corrector iteration
  Eigen::VectorXd lu_weights_;
};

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
    if (type == "fold") {
      // p is stationary at the fold: |dp/ds| small means p is within O(g^2) of the turning value.
      bif.bracket = std::abs(p_hi - p_lo) / scale;
      if (std::abs(g) <= o.bifurcation_tolerance) {
        bif.located = true;
        break;
      }
    } else {
      bif.bracket = std::abs(p_hi - p_lo) / scale;
      if (bif.bracket <= o.bifurcation_tolerance) {
        if (continuous && glo != ghi) {
          bif.value = p_lo + (p_hi - p_lo) * glo / (glo - ghi);
        }
        bif.located = true;
        break;
      }
    }
  }
  return bif;
}

}  // namespace

// ---------------------------------------------------------------- core

BranchResult continue_branch(ParametrizedSystem& family, const BranchStart& start, double lower, double upper,
                             const ContinuationOptions& o) {
  o.validate();
  const auto t0 = Clock::now();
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
  if (start.direction != 1.0 && start.direction != -1.0)
    throw std::invalid_argument("whirl::continue_branch: start.direction must be +1 or -1");
  if (start.phase_coordinate >= n) throw std::invalid_argument("whirl::continue_branch: start.phase_coordinate out of range");

  BranchResult out;
  out.parameter = "p";
  out.harmonics = o.harmonics;
  const Eigen::MatrixXd c0 = resize_harmonics(start.coefficients, o.harmonics);
  Eigen::Index phase = start.phase_coordinate;
  if (phase < 0) {
    (c0.col(1).cwiseAbs2() + c0.col(2).cwiseAbs2()).maxCoeff(&phase);
  }
  for (Eigen::Index i = 0; i < family.reported_states(); ++i) out.dof_names.push_back("y" + std::to_string(i));

  // 1. Converge the start at fixed p: the same W-scaled Newton as the corrector
  // (column scaling by the weights makes it insensitive to the units of the state,
  // which the brake mixes over ten decades), with the arclength row replaced by p = p_start.
  family.set_parameter(start.value);
  Continuer cont(family, o, phase);
  cont.parameter_scale = o.parameter_scale > 0.0 ? o.parameter_scale : (start.value != 0.0 ? std::abs(start.value) : 1.0);
  const Eigen::Index nx = cont.nx(), nz = cont.nz();
  Eigen::VectorXd x(nx);
  x.head(nz) = cont.hb().pack(c0, start.omega_rad_s);
  x[nx - 1] = start.value;
  if (!(cont.hb().oscillation_amplitude(x.head(nz)) > 0.0)) {
    out.status = Status::NotFound;
    out.message = "the starting coefficients have no oscillating part";
    return out;
  }
  // Time shift so that the phase condition b_1[phase] = 0 holds for the guess.
  {
    const double a1 = c0(phase, 1), b1 = c0(phase, 2);
    const double shift = std::atan2(b1, a1);  // rotate harmonic k by k * shift
    Eigen::MatrixXd rot = c0;
    for (int k = 1; k <= o.harmonics; ++k) {
      const double ck = std::cos(k * shift), sk = std::sin(k * shift);
      rot.col(cosine_column(k)) = ck * c0.col(cosine_column(k)) + sk * c0.col(sine_column(k));
      rot.col(sine_column(k)) = -sk * c0.col(cosine_column(k)) + ck * c0.col(sine_column(k));
    }
    x.head(nz) = cont.hb().pack(rot, start.omega_rad_s);
  }
  int start_iterations = 0;
  double start_residual = 0.0;
  {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
    e[nx - 1] = 1.0;
    ContinuationOptions relaxed = o;
    relaxed.max_newton_iterations = std::max(o.max_newton_iterations, 40);
    Continuer starter(family, relaxed, phase);
    starter.parameter_scale = cont.parameter_scale;
    starter.damped = true;
    const auto c = starter.correct(x, e, start.value, starter.weights(x));
    if (!c) {
      out.status = Status::NotFound;
      out.message = "the starting cycle did not converge at p = " + std::to_string(start.value);
      return out;
    }
    x = c->x;
    start_iterations = c->iterations;
    start_residual = c->relative_residual;
    cont.newton_iterations += starter.newton_iterations;
  }
  const double amp_start = cont.hb().oscillation_amplitude(x.head(nz));

  std::vector<Node> nodes;
  {
    Node nd;
    nd.x = x;
    nd.w = cont.weights(x);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(nx);
    b[nx - 1] = start.direction;
    const auto t = cont.tangent(x, b, nd.w);
    if (!t) {
      out.status = Status::Singular;
      out.message = "singular extended Jacobian at the starting cycle";
      return out;
    }
    nd.t = *t;
    nodes.push_back(nd);
    BranchPoint bp = cont.point(x, nd.t);
    bp.newton_iterations = start_iterations;
    bp.relative_residual = start_residual;
    if (o.floquet) cont.floquet(bp, x);
    out.points.push_back(bp);
    if (o.progress) o.progress(out.points.back());
  }
  out.timings_s["start_s"] = seconds_since(t0);

  // 2. Pseudo-arclength steps.
  const auto t_branch = Clock::now();
  double ds = o.initial_step;
  bool done = false;
  out.status = Status::MaxIterations;
  out.message = "max_points = " + std::to_string(o.max_points) + " reached";
  while (!done && static_cast<int>(out.points.size()) < o.max_points) {
    const Node& last = nodes.back();
    const Eigen::VectorXd b = last.t.cwiseProduct(last.w).cwiseProduct(last.w);
    const Eigen::VectorXd pred = last.x + ds * last.t;
    auto c = cont.correct(pred, b, b.dot(last.x) + ds, last.w, &pred, 0.5 * ds + 10 * o.newton_tolerance);
    if (!c) {
      ++out.rejected_steps;
      ds *= 0.5;
      if (ds < o.min_step) {
        out.status = Status::Diverged;
        std::ostringstream os;
        os << "the step fell below min_step = " << o.min_step << " at p = " << last.x[nx - 1];
        out.message = os.str();
        break;
      }
      continue;
    }
    Node nd;
    nd.x = c->x;
    const double p_new = nd.x[nx - 1];
    int iterations = c->iterations;
    double rel = c->relative_residual;
    // Crossed the end of the range: re-solve at exactly the bound.
    if (p_new > upper || p_new < lower) {
      const double bound = p_new > upper ? upper : lower;
      const double theta = (bound - last.x[nx - 1]) / (p_new - last.x[nx - 1]);
      Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
      e[nx - 1] = 1.0;
      const auto cb = cont.correct(last.x + theta * (nd.x - last.x), e, bound, last.w);
      if (cb) {
        nd.x = cb->x;
        iterations += cb->iterations;
        rel = cb->relative_residual;
      }
      done = true;
      out.status = Status::Converged;
      out.message = "reached " + std::string(bound == upper ? "the upper" : "the lower") + " end of the range, p = " +
                    std::to_string(nd.x[nx - 1]);
    }
    nd.w = cont.weights(nd.x);
    auto t = done ? cont.tangent(nd.x, b, nd.w) : cont.last_tangent(nd.w);
    if (t && b.dot(*t) < 0.0) *t = -*t;  // keep the sense of the branch
    if (!t) {
      out.status = Status::Singular;
      out.message = "singular extended Jacobian at p = " + std::to_string(nd.x[nx - 1]);
      break;
    }
    nd.t = *t;
    BranchPoint bp = cont.point(nd.x, nd.t);
    bp.newton_iterations = iterations;
    bp.relative_residual = rel;
    bp.arclength = out.points.back().arclength + std::abs(b.dot(nd.x - last.x));
    if (o.floquet) cont.floquet(bp, nd.x);
    nodes.push_back(nd);
    out.points.push_back(bp);
    if (o.progress) o.progress(out.points.back());
    if (cont.hb().oscillation_amplitude(nd.x.head(nz)) < o.min_relative_amplitude * amp_start) {
      done = true;
      out.status = Status::Converged;
      out.message = "the cycle shrank back onto the equilibrium at p = " + std::to_string(nd.x[nx - 1]);
    }
    const double factor = std::sqrt(static_cast<double>(o.target_newton_iterations) / std::max(1, c->iterations));
    ds = std::clamp(ds * std::clamp(factor, 0.5, 2.0), o.min_step, o.max_step);
  }
  out.timings_s["branch_s"] = seconds_since(t_branch) - cont.floquet_s;

  // 3. Bifurcations between consecutive points.
  const auto t_bis = Clock::now();
  const double floquet_before = cont.floquet_s;
  for (std::size_t k = 0; k + 1 < out.points.size(); ++k) {
    const BranchPoint &pa = out.points[k], &pb = out.points[k + 1];
    if ((pa.tangent_parameter > 0.0) != (pb.tangent_parameter > 0.0) && pa.tangent_parameter != 0.0 &&
        pb.tangent_parameter != 0.0)
      out.bifurcations.push_back(locate(cont, o, "fold", nodes[k], nodes[k + 1], pa, pb, k));
    if (!pa.floquet_computed || !pb.floquet_computed) continue;
    const MultiplierSignature sa = signature(pa.multipliers, pa.trivial_index);
    const MultiplierSignature sb = signature(pb.multipliers, pb.trivial_index);
    if (sa.real_below_minus_one != sb.real_below_minus_one)
      out.bifurcations.push_back(locate(cont, o, "period-doubling", nodes[k], nodes[k + 1], pa, pb, k));
    if (sa.complex_outside != sb.complex_outside)
      out.bifurcations.push_back(locate(cont, o, "neimark-sacker", nodes[k], nodes[k + 1], pa, pb, k));
  }
  out.timings_s["bisection_s"] = seconds_since(t_bis);
  out.timings_s["floquet_s"] = floquet_before;

  // 4. Check points against the time integration.
  const auto t_chk = Clock::now();
  for (double v : o.check_values) {
    BranchCheck chk;
    chk.value = v;
    const auto t_one = Clock::now();
    std::size_t k = out.points.size();
    for (std::size_t i = 0; i + 1 < out.points.size(); ++i) {
      const double a = out.points[i].value - v, bb = out.points[i + 1].value - v;
      const bool stable = !o.floquet || (out.points[i].stable && out.points[i + 1].stable);
      if (a * bb <= 0.0 && stable) {
        k = i;
        break;
      }
    }
    if (k == out.points.size()) {
      chk.status = Status::NotFound;
      chk.message = "no stable segment of the branch contains p = " + std::to_string(v);
      out.checks.push_back(chk);
      continue;
    }
    const Node &na = nodes[k], &nb = nodes[k + 1];
    const double pa = na.x[nx - 1], pb = nb.x[nx - 1];
    const double theta = pb != pa ? (v - pa) / (pb - pa) : 0.0;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nx);
    e[nx - 1] = 1.0;
    const auto c = cont.correct(na.x + theta * (nb.x - na.x), e, v, na.w);
    if (!c) {
      chk.status = Status::MaxIterations;
      chk.message = "the harmonic balance did not converge at p = " + std::to_string(v);
      out.checks.push_back(chk);
      continue;
    }
    const BranchPoint bp = cont.point(c->x, Eigen::VectorXd());
    chk.branch_half_peak_to_peak = bp.half_peak_to_peak;
    chk.branch_frequency_hz = bp.frequency_hz;
    family.set_parameter(v);
    const Eigen::VectorXd y0c = bp.initial_state();
    const Eigen::VectorXd y0 = bp.coefficients.col(0) + (1.0 + o.check_perturbation) * (y0c - bp.coefficients.col(0));
    IntegrationOptions io = o.check_integration;
    io.t_start_s = 0.0;
    io.t_end_s = o.check_periods * bp.period_s;
    io.sample_dt_s = bp.period_s / o.check_samples_per_period;
    io.monitor.clear();
    for (Eigen::Index i = 0; i < family.reported_states(); ++i) io.monitor.push_back(i);
    const IntegrationResult ir = integrate(family, y0, io);
    chk.status = ir.status;
    chk.message = ir.message;
    if (ir.cycle_measured) {
      const Eigen::Index m = family.reported_states();
      chk.integration_half_peak_to_peak.resize(m);
      for (Eigen::Index i = 0; i < m; ++i)
        chk.integration_half_peak_to_peak[i] = ir.components[static_cast<std::size_t>(i)].half_peak_to_peak;
      chk.integration_frequency_hz = ir.frequency_hz;
      const double floor = 1e-3 * bp.half_peak_to_peak.maxCoeff();
      for (Eigen::Index i = 0; i < m; ++i)
        if (bp.half_peak_to_peak[i] >= floor)
          chk.max_relative_difference =
              std::max(chk.max_relative_difference, std::abs(chk.integration_half_peak_to_peak[i] - bp.half_peak_to_peak[i]) /
                                                        bp.half_peak_to_peak[i]);
    }
    chk.wall_s = seconds_since(t_one);
    out.checks.push_back(chk);
  }
  out.timings_s["checks_s"] = seconds_since(t_chk);

  out.newton_iterations = cont.newton_iterations;
  out.floquet_evaluations = cont.floquet_evaluations;
  for (const auto& p : out.points)
    if (p.floquet_computed) out.max_trivial_error = std::max(out.max_trivial_error, p.trivial_error);
  out.timings_s["total_s"] = seconds_since(t0);
  return out;
}

// ---------------------------------------------------------------- model level

BranchResult continue_limit_cycle(const Model& model, const ContinuationOptions& options) {
  options.validate();
  const auto t0 = Clock::now();
  BranchResult out;
  out.parameter = options.parameter;
  if (!model.has_parameter(options.parameter)) {
    out.status = Status::InvalidInput;
    out.message = "the model has no parameter '" + options.parameter + "'";
    return out;
  }
  LimitCycleOptions lco;
  lco.method = LimitCycleMethod::HarmonicBalance;
  lco.parameter = options.parameter;
  lco.factor = options.start_factor;
  lco.harmonics = options.harmonics;
  lco.time_samples = options.time_samples;
  lco.convergence_check = false;
  lco.output_samples = std::max(256, 8 * options.harmonics);
  LimitCycleResult lc = compute_limit_cycle(model, lco);
  std::string start_note;
  if (!lc.ok() && lc.critical_value != 0.0) {
    // The full HB from the normal form failed: start instead from the paper's
    // reduced chain at the same p (accurate this close to the Hopf point), which
    // the continuation's own scaled Newton then converges on the full system.
    start_note = " (start from the reduced chain: the full-HB start failed: " + lc.message + ")";
    LimitCycleOptions ro;
    ro.method = LimitCycleMethod::Reduced;
    ro.parameter = options.parameter;
    ro.factor = options.start_factor;
    ro.output_samples = lco.output_samples;
    lc = compute_limit_cycle(model, ro);
  }
  if (!lc.ok()) {
    out.status = lc.status;
    out.message = "starting cycle at " + std::to_string(options.start_factor) + " x p0: " + lc.message;
    out.critical_value = lc.critical_value;
    return out;
  }
  const double p0 = lc.critical_value;
  // State coefficients from the displacement samples: q by the DFT, q' by the
  // spectral derivative (a_k' = k w b_k, b_k' = -k w a_k).
  const Eigen::MatrixXd qc = samples_to_fourier(lc.displacements.transpose(), options.harmonics);
  const Eigen::Index nd = qc.rows();
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2 * nd, qc.cols());
  c.topRows(nd) = qc;
  for (int k = 1; k <= options.harmonics; ++k) {
    const double kw = k * lc.omega_rad_s;
    c.col(cosine_column(k)).tail(nd) = kw * qc.col(sine_column(k));
    c.col(sine_column(k)).tail(nd) = -kw * qc.col(cosine_column(k));
  }
  ModelFamily family(model, options.parameter);
  BranchStart start;
  start.value = lc.value;
  start.coefficients = c;
  start.omega_rad_s = lc.omega_rad_s;
  start.direction = 1.0;
  // Phase on the DOF with the largest first harmonic (the largest displacement of the critical mode).
  Eigen::Index phase = 0;
  (qc.col(1).cwiseAbs2() + qc.col(2).cwiseAbs2()).maxCoeff(&phase);
  start.phase_coordinate = phase;
  ContinuationOptions o = options;
  if (o.parameter_scale == 0.0) o.parameter_scale = std::abs(p0);
  o.check_values.clear();
  for (double f : options.check_factors) o.check_values.push_back(f * p0);
  const double start_s = seconds_since(t0);
  const double lo = std::min(p0, options.to_factor * p0), hi = std::max(p0, options.to_factor * p0);
  out = continue_branch(family, start, lo, hi, o);
  out.parameter = options.parameter;
  out.critical_value = p0;
  out.dof_names = lc.dof_names;
  out.message += start_note;
  out.timings_s["start_s"] += start_s;
  if (options.compare_reduced) {
    const auto t_red = Clock::now();
    for (std::size_t i = 0; i < out.checks.size(); ++i) {
      BranchCheck& chk = out.checks[i];
      LimitCycleOptions ro;
      ro.method = LimitCycleMethod::Reduced;
      ro.parameter = options.parameter;
      ro.factor = options.check_factors[i];
      ro.output_samples = 256;
      const LimitCycleResult red = compute_limit_cycle(model, ro);
      if (!red.ok() || chk.branch_half_peak_to_peak.size() != red.half_peak_to_peak.size()) continue;
      chk.reduced_half_peak_to_peak = red.half_peak_to_peak;
      const double floor = 1e-3 * chk.branch_half_peak_to_peak.maxCoeff();
      for (Eigen::Index k = 0; k < red.half_peak_to_peak.size(); ++k)
        if (chk.branch_half_peak_to_peak[k] >= floor)
          chk.reduced_max_relative_difference =
              std::max(chk.reduced_max_relative_difference,
                       std::abs(red.half_peak_to_peak[k] - chk.branch_half_peak_to_peak[k]) / chk.branch_half_peak_to_peak[k]);
    }
    out.timings_s["reduced_s"] = seconds_since(t_red);
  }
  out.timings_s["total_s"] = seconds_since(t0);
  return out;
}

std::string BranchResult::report() const {
  std::ostringstream os;
  os << "limit-cycle branch in " << parameter << ": " << to_string(status) << " - " << message << '\n';
  if (critical_value != 0.0) os << std::setprecision(8) << "  Hopf point " << parameter << "0 = " << critical_value << '\n';
  os << "  " << points.size() << " points, H = " << harmonics << ", " << rejected_steps << " rejected steps, "
     << newton_iterations << " Newton iterations, " << floquet_evaluations << " Floquet evaluations"
     << std::setprecision(3) << ", worst |trivial multiplier - 1| " << max_trivial_error << '\n';
  os << "  " << std::setw(12) << parameter << std::setw(12) << "p/p0" << std::setw(14) << "freq (Hz)" << std::setw(16)
     << "max amplitude" << std::setw(14) << "max |mu|" << "  stable\n";
  for (const auto& p : points) {
    double maxmod = 0.0;
    for (Eigen::Index k = 0; k < p.floquet_moduli.size(); ++k)
      if (k != p.trivial_index) maxmod = std::max(maxmod, p.floquet_moduli[k]);
    os << "  " << std::setprecision(7) << std::setw(12) << p.value << std::setw(12)
       << (critical_value != 0.0 ? p.value / critical_value : 0.0) << std::setw(14) << p.frequency_hz
       << std::scientific << std::setprecision(4) << std::setw(16)
       << (p.half_peak_to_peak.size() ? p.half_peak_to_peak.maxCoeff() : 0.0) << std::defaultfloat
       << std::setprecision(6) << std::setw(14) << maxmod << "  "
       << (p.floquet_computed ? (p.stable ? "yes" : "no") : "?") << '\n';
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
