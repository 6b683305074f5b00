// The fold of cycles in two parameters by the minimally extended system
// (fold_of_cycles.hpp).

#include "whirl/fold_of_cycles.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "arclength.hpp"
#include "whirl/harmonic_balance.hpp"

namespace whirl {

void FoldOfCyclesOptions::validate() const {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("whirl::FoldOfCyclesOptions: " + field + " " + why);
  };
  if (parameter.empty() || along.empty() || parameter == along) fail("parameter/along", "must name two different parameters");
  if (!(from < to) || !std::isfinite(from) || !std::isfinite(to)) fail("from/to", "must be finite with from < to");
  if (hopf_steps < 2 || hopf_steps > kMaxCurveSteps) fail("hopf_steps", "must be in [2, " + std::to_string(kMaxCurveSteps) + "]");
  if (harmonics < 1 || harmonics > kMaxHarmonics) fail("harmonics", "must be in [1, " + std::to_string(kMaxHarmonics) + "]");
  if (time_samples != 0 && time_samples < 2 * harmonics + 1) fail("time_samples", "must be 0 or >= 2 harmonics + 1");
  if (!(min_step > 0.0 && min_step <= initial_step && initial_step <= max_step && max_step <= 1.0))
    fail("min_step/initial_step/max_step", "must satisfy 0 < min_step <= initial_step <= max_step <= 1");
  if (max_points < 1 || max_points > 100000) fail("max_points", "must be in [1, 100000]");
  if (max_newton_iterations < 1 || max_newton_iterations > 1000) fail("max_newton_iterations", "must be in [1, 1000]");
  if (!(newton_tolerance > 0.0 && newton_tolerance < 1.0)) fail("newton_tolerance", "must be in (0, 1)");
  if (!(scale_floor > 0.0 && scale_floor < 1.0)) fail("scale_floor", "must be in (0, 1)");
  if (!(min_relative_amplitude >= 0.0 && min_relative_amplitude < 1.0)) fail("min_relative_amplitude", "must be in [0, 1)");
}

namespace {

/// The minimally extended system at fixed q in X = [z; p] (z = [vec(V); w]).
class FoldSystem {
 public:
  FoldSystem(TwoParameterFamily& family, const FoldOfCyclesOptions& o, Eigen::Index phase, double p_scale)
      : fam_(family),
        o_(o),
        hb_(family, o.harmonics, o.time_samples, phase),
        nc_(hb_.coefficient_count()),
        nz_(hb_.unknown_count()),
        p_scale_(p_scale),
        groups_(family.scale_groups()) {}

  [[nodiscard]] Eigen::Index nz() const { return nz_; }
  [[nodiscard]] const HarmonicBalanceProblem& hb() const { return hb_; }
  [[nodiscard]] double amplitude(const Eigen::VectorXd& x) const { return hb_.oscillation_amplitude(x.head(nz_)); }

  [[nodiscard]] Eigen::VectorXd weights(const Eigen::VectorXd& x) const {
    Eigen::VectorXd w(nz_ + 1);
    w.head(nz_) = detail::fourier_weights(hb_, x.head(nz_), groups_, o_.scale_floor);
    w[nz_] = 1.0 / p_scale_;
    return w;
  }

  /// Borders from a fixed pseudo-random start, then `rounds` of inverse iteration
  /// (reset_borders) at x. False if a bordered matrix is singular.
  bool initial_borders(const Eigen::VectorXd& x, int rounds) {
    std::mt19937_64 rng(20041);
    std::normal_distribution<double> normal;
    const Eigen::VectorXd w = weights(x).head(nz_);
    b_ = Eigen::VectorXd::NullaryExpr(nz_, [&] { return normal(rng); });
    b_ *= equation_scale(x) / b_.norm();
    c_ = Eigen::VectorXd::NullaryExpr(nz_, [&] { return normal(rng); }).cwiseProduct(w);
    for (int r = 0; r < rounds; ++r)
      if (!reset_borders(x)) return false;
    return true;
  }

  /// b, c from the left and right null vectors at x: c = W^2 v / ||W v|| (so c . v = ||W v||),
  /// b along w scaled like a column of J. False if the bordered matrix is singular.
  bool reset_borders(const Eigen::VectorXd& x) {
    double g = 0.0;
    Eigen::VectorXd v, w;
    if (!test_function(x, g, v, w)) return false;
    const Eigen::VectorXd wt = weights(x).head(nz_);
    const double vn = v.cwiseProduct(wt).norm(), wn = w.norm();
    if (!(vn > 0.0) || !(wn > 0.0)) return false;
    c_ = wt.cwiseProduct(wt).cwiseProduct(v) / vn;
    b_ = w * (equation_scale(x) / wn);
    return true;
  }

  /// g at x, with the right (v) and left (w) null vectors of the bordered matrix.
  bool test_function(const Eigen::VectorXd& x, double& g, Eigen::VectorXd& v, Eigen::VectorXd& w) {
    const Eigen::VectorXd z = x.head(nz_);
    fam_.set_parameter(x[nz_]);
    Eigen::MatrixXd C(nc_, 2), B = Eigen::MatrixXd::Zero(nc_, 2), E(2, 2);
    C.col(0) = hb_.frequency_column(z);
    C.col(1) = b_.head(nc_);
    B(hb_.phase_index(), 0) = 1.0;
    B.col(1) = c_.head(nc_);
    E << 0.0, b_[nc_], c_[nc_], 0.0;
    if (test_matrix_.factorise(hb_, z, C, B, E) != Status::Converged) return false;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(nz_ + 1);
    e[nz_] = 1.0;
    const Eigen::VectorXd right = test_matrix_.solve(e), left = test_matrix_.solve_transposed(e);
    if (!right.allFinite() || !left.allFinite()) return false;
    v = right.head(nz_);
    w = left.head(nz_);
    g = right[nz_];
    return true;
  }

  /// The Newton step dX for [R(z; p); g(z, p)] = 0 at x (g returned); nullopt on failure.
  std::optional<Eigen::VectorXd> newton_step(const Eigen::VectorXd& x, double& g) {
    Eigen::VectorXd v, w;
    if (!test_function(x, g, v, w)) return std::nullopt;
    const Eigen::VectorXd z = x.head(nz_);
    const double p = x[nz_];
    const double d = 1e-4 / std::max(v.cwiseProduct(weights(x).head(nz_)).norm(), 1e-300);
    const double h = 1e-6 * std::max(std::abs(p), p_scale_);
    // g_z = -(J(z + d v)^T w - J(z - d v)^T w) / 2d, g_p by the mixed difference of R.
    Eigen::MatrixXd jac(nz_, nz_);
    hb_.jacobian(z + d * v, jac);
    Eigen::VectorXd gz = jac.transpose() * w;
    hb_.jacobian(z - d * v, jac);
    gz = -(gz - jac.transpose() * w) / (2 * d);
    const double gp = -w.dot(mixed_difference(z, v, p, d, h)) / (4 * d * h);
    Eigen::VectorXd rp(nz_), rm(nz_), r(nz_);
    fam_.set_parameter(p + h);
    hb_.residual(z, rp);
    fam_.set_parameter(p - h);
    hb_.residual(z, rm);
    fam_.set_parameter(p);
    hb_.residual(z, r);
    Eigen::MatrixXd C(nc_, 2), B = Eigen::MatrixXd::Zero(nc_, 2), E(2, 2);
    C.col(0) = hb_.frequency_column(z);
    C.col(1) = (rp - rm).head(nc_) / (2 * h);
    B(hb_.phase_index(), 0) = 1.0;
    B.col(1) = gz.head(nc_);
    E << 0.0, 0.0, gz[nc_], gp;
    if (newton_.factorise(hb_, z, C, B, E) != Status::Converged) return std::nullopt;
    Eigen::VectorXd f(nz_ + 1);
    f << r, g;
    Eigen::VectorXd dx = -newton_.solve(f);
    if (!dx.allFinite()) return std::nullopt;
    return dx;
  }

  /// Newton from x0; the converged X with its iterations and |g|, nullopt on failure.
  std::optional<Eigen::VectorXd> correct(Eigen::VectorXd x, int& iterations, double& g_abs) {
    const double amp0 = amplitude(x);
    for (int it = 1; it <= o_.max_newton_iterations; ++it) {
      double g = 0.0;
      const auto dx = newton_step(x, g);
      if (!dx) return std::nullopt;
      const double step = dx->cwiseProduct(weights(x)).norm();
      if (step > 0.5) return std::nullopt;  // a 50 % change of the fold in one step
      x += *dx;
      if (!(x[nz_ - 1] > 0.0) || amplitude(x) < 1e-3 * amp0) return std::nullopt;
      if (step <= o_.newton_tolerance) {
        iterations = it;
        g_abs = std::abs(g);
        return x;
      }
    }
    return std::nullopt;
  }

 private:
  /// R(z + d v, p + h) - R(z - d v, p + h) - R(z + d v, p - h) + R(z - d v, p - h).
  Eigen::VectorXd mixed_difference(const Eigen::VectorXd& z, const Eigen::VectorXd& v, double p, double d, double h) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nz_), r(nz_);
    for (const double sp : {1.0, -1.0}) {
      fam_.set_parameter(p + sp * h);
      for (const double sz : {1.0, -1.0}) {
        hb_.residual(z + sz * d * v, r);
        out += sp * sz * r;
      }
    }
    fam_.set_parameter(p);
    return out;
  }

  /// The size of J's columns for a unit weighted change: ||dR/dw|| w.
  double equation_scale(const Eigen::VectorXd& x) const {
    const double s = hb_.frequency_column(x.head(nz_)).norm() * x[nz_ - 1];
    return s > 0.0 ? s : 1.0;
  }

  TwoParameterFamily& fam_;
  const FoldOfCyclesOptions& o_;
  HarmonicBalanceProblem hb_;
  Eigen::Index nc_, nz_;
  double p_scale_;
  std::vector<int> groups_;
  Eigen::VectorXd b_, c_;
  BorderedNewtonMatrix test_matrix_, newton_;
};

FoldOfCyclesPoint make_point(const FoldSystem& sys, const TwoParameterFamily& fam, const Eigen::VectorXd& x,
                             int iterations, double g_abs) {
  FoldOfCyclesPoint pt;
  const Eigen::Index nz = sys.nz();
  pt.along = fam.second_parameter();
  pt.value = x[nz];
  pt.omega_rad_s = x[nz - 1];
  pt.frequency_hz = pt.omega_rad_s / (2 * std::numbers::pi);
  pt.coefficients = sys.hb().unpack_coefficients(x.head(nz));
  pt.half_peak_to_peak = fourier_half_peak_to_peak(pt.coefficients, fam.reported_states());
  pt.amplitude = sys.amplitude(x);
  pt.newton_iterations = iterations;
  pt.test_function = g_abs;
  return pt;
}

/// Follow the curve from the start x0 (at q0) in the sense `sense` to `bound`.
std::string follow_side(FoldSystem& sys, TwoParameterFamily& fam, const FoldOfCyclesOptions& o, const Eigen::VectorXd& x0,
                        double q0, double sense, double bound, double q_scale, std::vector<FoldOfCyclesPoint>& out) {
  Eigen::VectorXd prev = x0, before;
  double q = q0, q_before = q0, dq = o.initial_step * q_scale;
  const double amp0 = sys.amplitude(x0);
  for (int count = 0; count < o.max_points; ++count) {
    if (sense * (bound - q) <= 0.0) return "bound";
    const double q_new = sense > 0 ? std::min(q + dq, bound) : std::max(q - dq, bound);
    Eigen::VectorXd guess = prev;
    if (before.size()) guess += (prev - before) * ((q_new - q) / (q - q_before));
    fam.set_second_parameter(q_new);
    int iterations = 0;
    double g_abs = 0.0;
    const auto x = sys.correct(guess, iterations, g_abs);
    if (!x || !sys.reset_borders(*x)) {
      dq *= 0.5;
      if (dq < o.min_step * q_scale) return "step collapsed";
      continue;
    }
    out.push_back(make_point(sys, fam, *x, iterations, g_abs));
    if (o.progress) o.progress(q_new, (*x)[sys.nz()]);
    if (sys.amplitude(*x) < o.min_relative_amplitude * amp0) return "generalized-hopf";
    before = prev;
    q_before = q;
    prev = *x;
    q = q_new;
    if (iterations <= 4) dq = std::min(1.5 * dq, o.max_step * q_scale);
  }
  return "max points";
}

}  // namespace

FoldOfCyclesResult continue_fold_of_cycles(TwoParameterFamily& family, const BranchStart& fold, double lower,
                                           double upper, const FoldOfCyclesOptions& options) {
  options.validate();
  const double q0 = family.second_parameter();
  if (!(lower < upper) || q0 < lower || q0 > upper)
    throw std::invalid_argument("whirl::continue_fold_of_cycles: the start q = " + std::to_string(q0) +
                                " must lie in [lower, upper] with lower < upper");
  if (fold.coefficients.rows() != family.dimension() || fold.coefficients.cols() < 3)
    throw std::invalid_argument("whirl::continue_fold_of_cycles: the start's coefficients must have " +
                                std::to_string(family.dimension()) + " rows and at least 3 columns");
  const auto t0 = std::chrono::steady_clock::now();
  FoldOfCyclesResult out;
  out.harmonics = options.harmonics;
  const Eigen::Index phase = fold.phase_coordinate >= 0 ? fold.phase_coordinate
                                                        : detail::largest_first_harmonic(fold.coefficients);
  const double p_scale = std::abs(fold.value) > 0.0 ? std::abs(fold.value) : 1.0;
  FoldSystem sys(family, options, phase, p_scale);
  const Eigen::Index nz = sys.nz();
  Eigen::VectorXd x(nz + 1);
  x.head(nz) = sys.hb().pack(detail::phase_shifted(resize_harmonics(fold.coefficients, options.harmonics), phase,
                                                   options.harmonics),
                             fold.omega_rad_s);
  x[nz] = fold.value;
  int iterations = 0;
  double g_abs = 0.0;
  std::optional<Eigen::VectorXd> start;
  if (sys.initial_borders(x, 3)) start = sys.correct(x, iterations, g_abs);
  if (!start || !sys.reset_borders(*start)) {
    out.status = Status::Diverged;
    out.message = "the fold of cycles did not converge from the start at p = " + std::to_string(fold.value) +
                  ", q = " + std::to_string(q0);
    return out;
  }
  const double q_scale = std::max(std::abs(q0), upper - lower);
  std::vector<FoldOfCyclesPoint> below, above;
  out.lower_end = follow_side(sys, family, options, *start, q0, -1.0, lower, q_scale, below);
  family.set_second_parameter(q0);
  sys.reset_borders(*start);
  FoldOfCyclesPoint first = make_point(sys, family, *start, iterations, g_abs);
  out.upper_end = follow_side(sys, family, options, *start, q0, 1.0, upper, q_scale, above);
  family.set_second_parameter(q0);
  out.points.assign(below.rbegin(), below.rend());
  out.points.push_back(std::move(first));
  out.points.insert(out.points.end(), above.begin(), above.end());
  const bool collapsed = out.lower_end == "step collapsed" || out.upper_end == "step collapsed";
  out.status = collapsed ? Status::Diverged
               : (out.lower_end == "max points" || out.upper_end == "max points") ? Status::MaxIterations
                                                                                  : Status::Converged;
  std::ostringstream msg;
  msg << out.points.size() << " folds for q in [" << out.points.front().along << ", " << out.points.back().along
      << "]; lower end: " << out.lower_end << ", upper end: " << out.upper_end;
  out.message = msg.str();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace whirl
