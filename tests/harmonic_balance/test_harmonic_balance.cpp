/// Tests of the AFT harmonic balance (paper eqs. 61-66, Appendix D; docs/method.md section 9).
/// Every reference is independent of the code under test: closed forms (Hopf
/// normal form), perturbation series and literature values (Van der Pol),
/// central finite differences (Jacobian), an RK4 shooting residual (periodicity
/// of the computed orbit under the true flow).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "whirl/harmonic_balance.hpp"

namespace {

using whirl::HarmonicBalanceOptions;
using whirl::HarmonicBalanceProblem;
using whirl::HarmonicBalanceResult;
using whirl::Status;

// ---------------------------------------------------------------------------
// Test systems
// ---------------------------------------------------------------------------

/// Hopf normal form in real coordinates:
/// x' = p x - w y + (x^2+y^2)(a x - b y), y' = w x + p y + (x^2+y^2)(b x + a y).
/// Polar form r' = p r + a r^3, theta' = w + b r^2: for a < 0 < p the cycle is the
/// circle r = sqrt(-p/a) run at frequency w + b r^2, exactly one harmonic.
class HopfNormalForm final : public whirl::FirstOrderSystem {
 public:
  HopfNormalForm(double p, double w, double a, double b) : p_(p), w_(w), a_(a), b_(b) {}
  [[nodiscard]] Eigen::Index dimension() const override { return 2; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override {
    const double x = y(0), v = y(1), r2 = x * x + v * v;
    f(0) = p_ * x - w_ * v + r2 * (a_ * x - b_ * v);
    f(1) = w_ * x + p_ * v + r2 * (b_ * x + a_ * v);
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    const double x = y(0), v = y(1), r2 = x * x + v * v;
    j(0, 0) = p_ + r2 * a_ + 2 * x * (a_ * x - b_ * v);
    j(0, 1) = -w_ - r2 * b_ + 2 * v * (a_ * x - b_ * v);
    j(1, 0) = w_ + r2 * b_ + 2 * x * (b_ * x + a_ * v);
    j(1, 1) = p_ + r2 * a_ + 2 * v * (b_ * x + a_ * v);
  }

 private:
  double p_, w_, a_, b_;
};

/// Van der Pol x'' - eps (1 - x^2) x' + x = 0 as y = (x, x').
class VanDerPol final : public whirl::FirstOrderSystem {
 public:
  explicit VanDerPol(double eps) : eps_(eps) {}
  [[nodiscard]] Eigen::Index dimension() const override { return 2; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override {
    f(0) = y(1);
    f(1) = -y(0) + eps_ * (1.0 - y(0) * y(0)) * y(1);
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    j(0, 0) = 0.0;
    j(0, 1) = 1.0;
    j(1, 0) = -1.0 - 2.0 * eps_ * y(0) * y(1);
    j(1, 1) = eps_ * (1.0 - y(0) * y(0));
  }

 private:
  double eps_;
};

/// A dense cubic system y' = A y + B (y (x) y) + C (y (x) y (x) y) with random
/// coefficients: every entry of the Jacobian depends on the state.
class RandomCubic final : public whirl::FirstOrderSystem {
 public:
  RandomCubic(Eigen::Index n, unsigned seed) : n_(n) {
    std::mt19937 gen(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    a_ = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return u(gen); });
    b_ = Eigen::MatrixXd::NullaryExpr(n, n * n, [&] { return 0.5 * u(gen); });
    c_ = Eigen::MatrixXd::NullaryExpr(n, n * n * n, [&] { return 0.3 * u(gen); });
  }
  [[nodiscard]] Eigen::Index dimension() const override { return n_; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override {
    f = a_ * y;
    for (Eigen::Index i = 0; i < n_; ++i)
      for (Eigen::Index j = 0; j < n_; ++j) {
        f += b_.col(i * n_ + j) * (y(i) * y(j));
        for (Eigen::Index k = 0; k < n_; ++k) f += c_.col((i * n_ + j) * n_ + k) * (y(i) * y(j) * y(k));
      }
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override {
    jac = a_;
    for (Eigen::Index i = 0; i < n_; ++i)
      for (Eigen::Index j = 0; j < n_; ++j) {
        jac.col(j) += b_.col(i * n_ + j) * y(i);
        jac.col(i) += b_.col(i * n_ + j) * y(j);
        for (Eigen::Index k = 0; k < n_; ++k) {
          const Eigen::VectorXd t = c_.col((i * n_ + j) * n_ + k);
          jac.col(i) += t * (y(j) * y(k));
          jac.col(j) += t * (y(i) * y(k));
          jac.col(k) += t * (y(i) * y(j));
        }
      }
  }

 private:
  Eigen::Index n_;
  Eigen::MatrixXd a_, b_, c_;
};

/// Classical RK4 over one period from y0 with `steps` steps: an independent
/// check that a harmonic-balance orbit is a periodic orbit of the true flow.
Eigen::VectorXd rk4_flow(const whirl::FirstOrderSystem& s, Eigen::VectorXd y, double duration, int steps) {
  const double dt = duration / steps;
  Eigen::VectorXd k1(y.size()), k2(y.size()), k3(y.size()), k4(y.size());
  for (int i = 0; i < steps; ++i) {
    s.rhs(y, k1);
    s.rhs(y + 0.5 * dt * k1, k2);
    s.rhs(y + 0.5 * dt * k2, k3);
    s.rhs(y + dt * k3, k4);
    y += dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return y;
}

/// Initial guess for Van der Pol: x = 2 cos t, x' = -2 sin t (the eps -> 0 cycle).
Eigen::MatrixXd van_der_pol_guess(int harmonics) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2 * harmonics + 1);
  c(0, whirl::cosine_column(1)) = 2.0;
  c(1, whirl::sine_column(1)) = -2.0;
  return c;
}

// ---------------------------------------------------------------------------
// Fourier helpers
// ---------------------------------------------------------------------------

// The real DFT pair is exact up to rounding: a few ulps times log N.
constexpr double kRoundTripTolerance = 1e-13;

TEST(FourierTransform, RoundTripRandomCoefficients) {
  std::mt19937 gen(12345);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int h : {1, 4, 9}) {
    for (int samples : {2 * h + 1, 2 * h + 2, 64, 100}) {
      const Eigen::MatrixXd c = Eigen::MatrixXd::NullaryExpr(5, 2 * h + 1, [&] { return g(gen); });
      const Eigen::MatrixXd y = whirl::fourier_to_samples(c, samples);
      ASSERT_EQ(y.cols(), samples);
      const Eigen::MatrixXd back = whirl::samples_to_fourier(y, h);
      EXPECT_LT((back - c).cwiseAbs().maxCoeff(), kRoundTripTolerance) << "H = " << h << ", N = " << samples;
    }
  }
}

TEST(FourierTransform, SamplesMatchTheSeriesEvaluatedDirectly) {
  std::mt19937 gen(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const int h = 6, samples = 40;
  const Eigen::MatrixXd c = Eigen::MatrixXd::NullaryExpr(3, 2 * h + 1, [&] { return g(gen); });
  const Eigen::MatrixXd y = whirl::fourier_to_samples(c, samples);
  for (int j = 0; j < samples; ++j) {
    const double theta = 2.0 * std::numbers::pi * j / samples;
    Eigen::VectorXd direct = c.col(0);
    for (int k = 1; k <= h; ++k)
      direct += c.col(2 * k - 1) * std::cos(k * theta) + c.col(2 * k) * std::sin(k * theta);
    EXPECT_LT((y.col(j) - direct).cwiseAbs().maxCoeff(), kRoundTripTolerance);
  }
}

TEST(FourierTransform, SampleCountsAreChecked) {
  const Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 7);  // H = 3
  EXPECT_THROW((void)whirl::fourier_to_samples(c, 6), std::invalid_argument);
  EXPECT_THROW((void)whirl::fourier_to_samples(Eigen::MatrixXd::Zero(2, 6), 64), std::invalid_argument);
  EXPECT_THROW((void)whirl::samples_to_fourier(Eigen::MatrixXd::Zero(2, 6), 3), std::invalid_argument);
  EXPECT_EQ(whirl::minimum_time_samples(5, 3), 21);
  EXPECT_GE(whirl::default_time_samples(15), 4 * 31);
  EXPECT_EQ(whirl::default_time_samples(1), 64);
}

// ---------------------------------------------------------------------------
// The exact AFT Jacobian
// ---------------------------------------------------------------------------

// Central differences have truncation error ~ h^2 |R'''| and rounding ~ eps |R| / h;
// with h = 1e-5 both are below 1e-8 relative, far under the required 1e-6.
constexpr double kFiniteDifferenceStep = 1e-5;
constexpr double kJacobianTolerance = 1e-6;

void check_jacobian_by_central_differences(int samples) {
  const RandomCubic system(3, 2024);
  const int h = 4;
  HarmonicBalanceProblem problem(system, h, samples, 1);
  std::mt19937 gen(99);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd c(3, 2 * h + 1);
  for (Eigen::Index col = 0; col < c.cols(); ++col)
    for (Eigen::Index i = 0; i < 3; ++i) c(i, col) = g(gen) / (1.0 + static_cast<double>(col));
  const Eigen::VectorXd z = problem.pack(c, 1.3);
  const Eigen::Index size = problem.unknown_count();

  Eigen::MatrixXd jac(size, size);
  problem.jacobian(z, jac);
  Eigen::MatrixXd fd(size, size);
  Eigen::VectorXd rp(size), rm(size);
  for (Eigen::Index k = 0; k < size; ++k) {
    Eigen::VectorXd zp = z, zm = z;
    zp(k) += kFiniteDifferenceStep;
    zm(k) -= kFiniteDifferenceStep;
    problem.residual(zp, rp);
    problem.residual(zm, rm);
    fd.col(k) = (rp - rm) / (2 * kFiniteDifferenceStep);
  }
  const double rel = (jac - fd).norm() / fd.norm();
  EXPECT_LT(rel, kJacobianTolerance) << "N = " << samples;

  // residual_and_jacobian must agree with the separate calls.
  Eigen::VectorXd r1(size), r2(size);
  Eigen::MatrixXd jac2(size, size);
  problem.residual(z, r1);
  problem.residual_and_jacobian(z, r2, jac2);
  EXPECT_EQ((r1 - r2).norm(), 0.0);
  EXPECT_EQ((jac - jac2).norm(), 0.0);
}

TEST(AftJacobian, MatchesCentralDifferencesWithoutAliasing) {
  check_jacobian_by_central_differences(whirl::minimum_time_samples(4, 3));  // N = 17
}

TEST(AftJacobian, MatchesCentralDifferencesWhenAliased) {
  // N = 2H+1 = 9: cubic products alias, the Jacobian must still be the exact
  // derivative of the discrete residual (indices beyond N/2 via conjugate symmetry).
  check_jacobian_by_central_differences(9);
  check_jacobian_by_central_differences(12);
}

TEST(AftJacobian, NonlinearJacobianOfALinearSystemIsBlockDiagonal) {
  // f(y) = A y: dF_NL/dV = I_(2H+1) (x) A exactly, and R = (D(w) - I (x) A) V.
  const RandomCubic cubic(2, 5);
  struct Linear final : whirl::FirstOrderSystem {
    Eigen::Matrix2d a;
    [[nodiscard]] Eigen::Index dimension() const override { return 2; }
    void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override { f = a * y; }
    void jacobian(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd> j) const override { j = a; }
  } lin;
  lin.a << 0.3, -2.0, 1.5, -0.1;
  const int h = 3;
  HarmonicBalanceProblem problem(lin, h, 0, 0);
  const Eigen::MatrixXd c = Eigen::MatrixXd::Random(2, 2 * h + 1);
  Eigen::MatrixXd jn(problem.coefficient_count(), problem.coefficient_count());
  problem.nonlinear_jacobian(c, jn);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(jn.rows(), jn.cols());
  for (int b = 0; b < 2 * h + 1; ++b) expected.block(2 * b, 2 * b, 2, 2) = lin.a;
  EXPECT_LT((jn - expected).cwiseAbs().maxCoeff(), 1e-14);

  Eigen::MatrixXd f(2, 2 * h + 1);
  problem.aft(lin, c, f);
  EXPECT_LT((f - lin.a * c).cwiseAbs().maxCoeff(), 1e-14);
  const Eigen::VectorXd z = problem.pack(c, 0.7);
  Eigen::VectorXd r(problem.unknown_count());
  problem.residual(z, r);
  const Eigen::VectorXd v = z.head(problem.coefficient_count());
  const Eigen::VectorXd expected_r = (problem.derivative_matrix(0.7) - expected) * v;
  EXPECT_LT((r.head(v.size()) - expected_r).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(r(problem.omega_index()), c(0, whirl::sine_column(1)));
}

// ---------------------------------------------------------------------------
// Hopf normal form: exact cycle for every H >= 1
// ---------------------------------------------------------------------------

// The cycle is a pure first harmonic, so HB is exact: only Newton's tolerance
// (1e-10 relative) and rounding remain.
constexpr double kExactCycleTolerance = 1e-9;

TEST(HopfNormalForm, ExactRadiusAndFrequency) {
  const double p = 0.2, w = 1.7, a = -0.8, b = 0.35;
  const HopfNormalForm system(p, w, a, b);
  const double radius = std::sqrt(-p / a);
  const double frequency = w + b * radius * radius;
  for (int h : {1, 3}) {
    // Linear mode of the Jacobian at 0 for eigenvalue p + i w: phi = (1, -i) / sqrt(2),
    // deliberately rotated; start at half the radius and the linear frequency.
    const Eigen::VectorXcd phi =
        Eigen::Vector2cd(1.0, std::complex<double>(0.0, -1.0)) * std::polar(1.0 / std::sqrt(2.0), 0.9);
    const Eigen::MatrixXd guess = whirl::linear_mode_guess(Eigen::Vector2d::Zero(), phi, 0.5 * radius, h, 0);
    HarmonicBalanceOptions opt;
    opt.harmonics = h;
    const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, guess, w, opt);
    ASSERT_EQ(res.status, Status::Converged) << res.report();
    EXPECT_NEAR(res.omega_rad_s, frequency, kExactCycleTolerance * frequency);
    // x = r cos(W t), y = r sin(W t) with the phase condition on x.
    EXPECT_NEAR(res.coefficients(0, whirl::cosine_column(1)), radius, kExactCycleTolerance);
    EXPECT_NEAR(res.coefficients(1, whirl::sine_column(1)), radius, kExactCycleTolerance);
    EXPECT_NEAR(res.coefficients(0, whirl::sine_column(1)), 0.0, kExactCycleTolerance);
    const Eigen::VectorXd amp = res.half_peak_to_peak(360);  // 360 samples hit the extrema exactly
    EXPECT_NEAR(amp(0), radius, kExactCycleTolerance);
    EXPECT_NEAR(amp(1), radius, kExactCycleTolerance);
    EXPECT_LT(res.mean().norm(), kExactCycleTolerance);
    if (h > 1) {
      EXPECT_LT(res.harmonic_amplitudes().rightCols(h - 1).maxCoeff(), kExactCycleTolerance);
    }
    EXPECT_GE(res.aliasing_residual, 0.0);
    EXPECT_LT(res.aliasing_residual, 1e-12);
    EXPECT_FALSE(res.history.empty());
    EXPECT_FALSE(res.report().empty());
  }
}

TEST(HopfNormalForm, HillMatrixGivesTheFloquetExponents) {
  // Reuse of the frequency-domain Jacobian for Floquet/Hill analysis: the
  // eigenvalues of dF_NL/dV - D(w) contain the exponents of the cycle, here
  // exactly 0 (phase) and p + 3 a r^2 = -2p (radial, from r' = p r + a r^3).
  const double p = 0.2, w = 1.7, a = -0.8, b = 0.35;
  const HopfNormalForm system(p, w, a, b);
  HarmonicBalanceOptions opt;
  opt.harmonics = 4;
  const double radius = std::sqrt(-p / a);
  const Eigen::MatrixXd guess = whirl::linear_mode_guess(Eigen::Vector2d::Zero(),
                                                         Eigen::Vector2cd(1.0, std::complex<double>(0.0, -1.0)),
                                                         radius, opt.harmonics, 0);
  const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, guess, w, opt);
  ASSERT_EQ(res.status, Status::Converged) << res.report();
  HarmonicBalanceProblem problem(system, opt.harmonics, res.time_samples, 0);
  Eigen::MatrixXd hill(problem.coefficient_count(), problem.coefficient_count());
  problem.nonlinear_jacobian(res.coefficients, hill);
  hill -= problem.derivative_matrix(res.omega_rad_s);
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(hill).eigenvalues();
  auto closest = [&](std::complex<double> target) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < lambda.size(); ++i) best = std::min(best, std::abs(lambda(i) - target));
    return best;
  };
  // The cycle is one harmonic and J(t) two: the central Hill blocks are exact.
  EXPECT_LT(closest({0.0, 0.0}), 1e-9);
  EXPECT_LT(closest({-2.0 * p, 0.0}), 1e-9);
}

TEST(HopfNormalForm, LinearModeGuessFixesThePhase) {
  const Eigen::VectorXd eq = Eigen::Vector3d(0.1, -0.2, 0.3);
  const Eigen::VectorXcd phi = Eigen::Vector3cd({0.3, 0.4}, {-1.0, 0.2}, {0.0, 0.5});
  const Eigen::MatrixXd c0 = whirl::linear_mode_guess(eq, phi, 2.0, 2, 1);
  // Any rotation of phi is the same orbit shifted in time: the same guess.
  const Eigen::MatrixXd c1 = whirl::linear_mode_guess(eq, phi * std::polar(1.0, 2.1), 2.0, 2, 1);
  EXPECT_LT((c0 - c1).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ(c0(1, whirl::sine_column(1)), 0.0);
  EXPECT_GT(c0(1, whirl::cosine_column(1)), 0.0);
  EXPECT_NEAR(c0(1, whirl::cosine_column(1)), 2.0 * std::abs(phi(1)), 1e-14);
  EXPECT_EQ(c0.col(0), eq);
  EXPECT_EQ(c0.rightCols(2).norm(), 0.0);
  // Samples of the guess are y_eq + r Re(phi' e^{i theta}) for the rotated phi'.
  const std::complex<double> rot = std::conj(phi(1)) / std::abs(phi(1));
  const Eigen::MatrixXd y = whirl::fourier_to_samples(c0, 16);
  for (int j = 0; j < 16; ++j) {
    const std::complex<double> e = std::polar(1.0, 2.0 * std::numbers::pi * j / 16);
    const Eigen::VectorXd direct = eq + 2.0 * (phi * rot * e).real();
    EXPECT_LT((y.col(j) - direct).cwiseAbs().maxCoeff(), 1e-14);
  }
  EXPECT_THROW((void)whirl::linear_mode_guess(eq, phi, 1.0, 2, 3), std::invalid_argument);
  EXPECT_THROW((void)whirl::linear_mode_guess(eq, phi, 1.0, 0, 0), std::invalid_argument);
  const Eigen::VectorXcd zero_at_0 = Eigen::Vector3cd({0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0});
  EXPECT_THROW((void)whirl::linear_mode_guess(eq, zero_at_0, 1.0, 2, 0), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Van der Pol
// ---------------------------------------------------------------------------

TEST(VanDerPol, WeaklyNonlinearMatchesPerturbationSeries) {
  const double eps = 0.1;
  const VanDerPol system(eps);
  HarmonicBalanceOptions opt;
  opt.harmonics = 11;
  const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, van_der_pol_guess(11), 1.0, opt);
  ASSERT_EQ(res.status, Status::Converged) << res.report();
  // Lindstedt series: w = 1 - eps^2/16 + 17 eps^4/3072 + O(eps^6) (next term
  // 35 eps^6/884736 ~ 4e-11); harmonics decay like eps^k, so H = 11 is far below.
  const double omega_series = 1.0 - eps * eps / 16.0 + 17.0 * std::pow(eps, 4) / 3072.0;
  EXPECT_NEAR(res.omega_rad_s, omega_series, 1e-9);
  // Amplitude 2 + O(eps^2) (about 2 + eps^2/96... within 1e-3 at eps = 0.1).
  EXPECT_NEAR(res.half_peak_to_peak(2048)(0), 2.0, 1e-3);
}

// Literature values for eps = 1, quoted to six figures (2.00862, 6.66329), so
// they hold to 5e-6; the tolerance allows that rounding plus the HB truncation.
constexpr double kVdpAmplitude = 2.00862;
constexpr double kVdpPeriod = 6.66329;
constexpr double kVdpLiteratureTolerance = 1e-5;

TEST(VanDerPol, StronglyNonlinearAgainstLiteratureAndShooting) {
  const VanDerPol system(1.0);
  HarmonicBalanceOptions opt;
  // H = 31: the truncation error of the state (~ the last harmonic, ~1e-9) must be
  // below the shooting tolerance; H = 21 leaves ~1e-6.
  opt.harmonics = 31;
  const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, van_der_pol_guess(31), 1.0, opt);
  ASSERT_EQ(res.status, Status::Converged) << res.report();
  EXPECT_NEAR(res.period_s(), kVdpPeriod, kVdpLiteratureTolerance);
  // The extremum of x lies between samples: 8192 samples put it within
  // ~(2 pi / 8192)^2 |x''| / 2 ~ 1e-6 of the true maximum.
  EXPECT_NEAR(res.half_peak_to_peak(8192)(0), kVdpAmplitude, kVdpLiteratureTolerance);
  EXPECT_LT(res.aliasing_residual, 1e-10);

  // Independent check: the true flow (RK4, 20000 steps, error ~ 1e-12) maps the
  // HB state at t = 0 back onto itself after one HB period.
  const Eigen::VectorXd y0 = res.sample(res.time_samples).col(0);
  const Eigen::VectorXd y1 = rk4_flow(system, y0, res.period_s(), 20000);
  EXPECT_LT((y1 - y0).norm(), 1e-7);
}

TEST(VanDerPol, SpectralConvergenceInH) {
  const VanDerPol system(1.0);
  // Reference: H = 31 (its own truncation error is ~1e-14, below every error measured).
  HarmonicBalanceOptions ref_opt;
  ref_opt.harmonics = 31;
  const HarmonicBalanceResult ref = whirl::solve_harmonic_balance(system, van_der_pol_guess(31), 1.0, ref_opt);
  ASSERT_EQ(ref.status, Status::Converged) << ref.report();
  EXPECT_NEAR(ref.period_s(), kVdpPeriod, kVdpLiteratureTolerance);

  std::vector<double> omega_error, amplitude_change;
  Eigen::MatrixXd seed = van_der_pol_guess(3);
  double seed_omega = 1.0;
  double previous_amplitude = 0.0;
  for (int h = 3; h <= 15; h += 2) {
    HarmonicBalanceOptions opt;
    opt.harmonics = h;
    // Seed each H with the previous solution (padded with zeros).
    const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, seed, seed_omega, opt);
    ASSERT_EQ(res.status, Status::Converged) << "H = " << h << "\n" << res.report();
    omega_error.push_back(std::abs(res.omega_rad_s - ref.omega_rad_s));
    const double amplitude = res.half_peak_to_peak(4096)(0);
    if (h > 3) amplitude_change.push_back(std::abs(amplitude - previous_amplitude));
    previous_amplitude = amplitude;
    seed = res.coefficients;
    seed_omega = res.omega_rad_s;
  }
  // Spectral (geometric) convergence: every step H -> H+2 reduces the frequency
  // error by a factor, and the total gain over H = 3..15 is at least 1e5.
  for (std::size_t i = 1; i < omega_error.size(); ++i) EXPECT_LT(omega_error[i], 0.5 * omega_error[i - 1]) << i;
  EXPECT_LT(omega_error.back(), 1e-5 * omega_error.front());
  for (std::size_t i = 1; i < amplitude_change.size(); ++i)
    EXPECT_LT(amplitude_change[i], amplitude_change[i - 1]) << i;
}

// ---------------------------------------------------------------------------
// Failure paths
// ---------------------------------------------------------------------------

TEST(FailurePaths, ZeroInitialGuessIsNotFound) {
  const VanDerPol system(0.5);
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(2, 11);
  const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, zero, 1.0);
  EXPECT_EQ(res.status, Status::NotFound);
  EXPECT_FALSE(res.message.empty());
}

TEST(FailurePaths, NoCycleNeverConvergesToTheTrivialSolution) {
  // Subcritical-free, stable focus: p < 0, a < 0, no limit cycle at all.
  const HopfNormalForm system(-0.3, 1.0, -1.0, 0.2);
  const Eigen::MatrixXd guess =
      whirl::linear_mode_guess(Eigen::Vector2d::Zero(), Eigen::Vector2cd(1.0, std::complex<double>(0.0, -1.0)), 0.5,
                               3, 0);
  for (bool scaled : {true, false}) {
    HarmonicBalanceOptions opt;
    opt.harmonics = 3;
    opt.amplitude_scaled_residual = scaled;
    opt.max_iterations = 30;
    const HarmonicBalanceResult res = whirl::solve_harmonic_balance(system, guess, 1.0, opt);
    EXPECT_NE(res.status, Status::Converged) << res.report();
    if (!scaled) {
      EXPECT_EQ(res.status, Status::NotFound) << res.report();
    }
  }
}

TEST(FailurePaths, StartFarBelowTheCycle) {
  // Start at 1 % of the radius (pitfall 2). Plain Newton on R sees an almost
  // linear problem and jumps onto V = 0: that must be NotFound, never Converged.
  // Newton on R / amplitude (the default) must climb to the exact cycle.
  const double p = 0.2, w = 1.0, a = -0.8, b = 0.2;
  const HopfNormalForm system(p, w, a, b);
  const double radius = std::sqrt(-p / a);
  const Eigen::MatrixXd guess = whirl::linear_mode_guess(
      Eigen::Vector2d::Zero(), Eigen::Vector2cd(1.0, std::complex<double>(0.0, -1.0)), 0.01 * radius, 2, 0);
  HarmonicBalanceOptions opt;
  opt.harmonics = 2;
  const HarmonicBalanceResult scaled = whirl::solve_harmonic_balance(system, guess, w, opt);
  ASSERT_EQ(scaled.status, Status::Converged) << scaled.report();
  EXPECT_NEAR(scaled.coefficients(0, whirl::cosine_column(1)), radius, kExactCycleTolerance);
  EXPECT_NEAR(scaled.omega_rad_s, w + b * radius * radius, kExactCycleTolerance);
  opt.amplitude_scaled_residual = false;
  const HarmonicBalanceResult plain = whirl::solve_harmonic_balance(system, guess, w, opt);
  EXPECT_EQ(plain.status, Status::NotFound) << plain.report();
}

TEST(FailurePaths, BadOptionsThrowNamingTheField) {
  auto expect_field = [](HarmonicBalanceOptions o, const std::string& field) {
    try {
      o.validate();
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  HarmonicBalanceOptions o;
  EXPECT_NO_THROW(o.validate());
  o = {};
  o.harmonics = 0;
  expect_field(o, "harmonics");
  o = {};
  o.time_samples = 10;  // < 2*5+1
  expect_field(o, "time_samples");
  o = {};
  o.phase_coordinate = -1;
  expect_field(o, "phase_coordinate");
  o = {};
  o.residual_tolerance = 0.0;
  expect_field(o, "residual_tolerance");
  o = {};
  o.step_tolerance = -1.0;
  expect_field(o, "step_tolerance");
  o = {};
  o.max_iterations = 0;
  expect_field(o, "max_iterations");
  o = {};
  o.min_amplitude = -1.0;
  expect_field(o, "min_amplitude");
  o = {};
  o.max_step_ratio = 0.0;
  expect_field(o, "max_step_ratio");
  o = {};
  o.max_backtracks = -1;
  expect_field(o, "max_backtracks");

  const VanDerPol system(1.0);
  HarmonicBalanceOptions bad;
  bad.harmonics = 0;
  EXPECT_THROW((void)whirl::solve_harmonic_balance(system, van_der_pol_guess(3), 1.0, bad), std::invalid_argument);
  HarmonicBalanceOptions far;
  far.phase_coordinate = 2;  // system has 2 states
  EXPECT_THROW((void)whirl::solve_harmonic_balance(system, van_der_pol_guess(3), 1.0, far), std::invalid_argument);
  EXPECT_THROW((void)whirl::solve_harmonic_balance(system, van_der_pol_guess(3), 0.0), std::invalid_argument);
  EXPECT_THROW((void)whirl::solve_harmonic_balance(system, Eigen::MatrixXd::Zero(3, 7), 1.0), std::invalid_argument);
  EXPECT_THROW((void)whirl::solve_harmonic_balance(system, Eigen::MatrixXd::Zero(2, 6), 1.0), std::invalid_argument);
  EXPECT_THROW(HarmonicBalanceProblem(system, 3, 6, 0), std::invalid_argument);
  EXPECT_THROW(HarmonicBalanceProblem(system, 3, 0, 5), std::invalid_argument);
}

}  // namespace
