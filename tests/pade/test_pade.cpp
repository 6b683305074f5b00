/// \file test_pade.cpp
/// SOD Pade approximants [M/N] (paper eqs. 52-58, errata 15, Appendix D).
/// References: rational functions P/Q whose Taylor series is computed here by
/// independent series division (the approximant must return P and Q), direct
/// power-sum evaluation, central finite differences, and the mirror / conjugate
/// symmetry of the SOD equations.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "whirl/pade.hpp"

namespace {

using whirl::BivariateSeries;
using whirl::PadeApproximant;
using whirl::PadeOptions;
using whirl::PadeResult;
using whirl::Status;
using cd = std::complex<double>;

/// Recovering P, Q from the exact series of P/Q: the denominator systems of these
/// random cases have condition numbers of 1e1-1e4, so 1e-10 leaves a wide margin
/// over the ~1e-16 * cond rounding error.
constexpr double kExactTolerance = 1e-10;
/// Transposition / conjugation only permutes the (square, SVD-solved) system;
/// the results agree to rounding, ~cond * 1e-16.
constexpr double kSymmetryTolerance = 1e-11;
/// Central differences with h = 1e-5: truncation h^2 |f'''| / 6 ~ 1e-11 and
/// cancellation 1e-16 |f| / h ~ 1e-11 on these O(1) functions.
constexpr double kFdStep = 1e-5;
constexpr double kFdTolerance = 1e-7;
/// The observed order log2(err(h) / err(h/2)) from two scales: the next term
/// of the error shifts it by O(h), about 0.2 of an order at h = 0.08.
constexpr double kOrderSlack = 0.5;

/// Uniform complex numbers in the square [-scale, scale]^2.
Eigen::MatrixXcd random_matrix(std::mt19937& rng, int rows, int cols, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::MatrixXcd out(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) out(i, j) = cd(u(rng), u(rng));
  return out;
}

/// A random series of total degree `degree` (triangular storage).
BivariateSeries random_series(std::mt19937& rng, int degree, double scale = 1.0) {
  BivariateSeries s = BivariateSeries::zero(degree);
  const Eigen::MatrixXcd r = random_matrix(rng, degree + 1, degree + 1, scale);
  for (int i = 0; i <= degree; ++i)
    for (int j = 0; i + j <= degree; ++j) s.coefficients(i, j) = r(i, j);
  return s;
}

/// Taylor coefficients of P/Q to total degree `degree` by series division
/// Q c = P, i.e. c_ab = (p_ab - sum_{(i,j) != (0,0)} q_ij c_{a-i,b-j}) / q_00,
/// computed degree by degree (independent of the code under test).
BivariateSeries series_of_rational(const Eigen::MatrixXcd& p, const Eigen::MatrixXcd& q, int degree) {
  BivariateSeries c = BivariateSeries::zero(degree);
  const auto pc = [&](int i, int j) { return (i < p.rows() && j < p.cols()) ? p(i, j) : cd(0.0, 0.0); };
  for (int total = 0; total <= degree; ++total)
    for (int a = 0; a <= total; ++a) {
      const int b = total - a;
      cd sum = pc(a, b);
      for (int i = 0; i < q.rows() && i <= a; ++i)
        for (int j = 0; j < q.cols() && j <= b; ++j)
          if (i != 0 || j != 0) sum -= q(i, j) * c.coefficients(a - i, b - j);
      c.coefficients(a, b) = sum / q(0, 0);
    }
  return c;
}

/// sum a_ij x^i y^j by explicit powers (not Horner: an independent evaluation).
cd power_sum(const Eigen::MatrixXcd& a, cd x, cd y) {
  cd sum{0.0, 0.0};
  for (int i = 0; i < a.rows(); ++i)
    for (int j = 0; j < a.cols(); ++j) sum += a(i, j) * std::pow(x, i) * std::pow(y, j);
  return sum;
}

double max_abs(const Eigen::MatrixXcd& a) { return a.cwiseAbs().maxCoeff(); }

/// A random [M/N] rational with Q(0,0) = 1 and small enough other d_ij that the
/// Taylor coefficients stay O(1) to degree 8.
struct Rational {
  Eigen::MatrixXcd p, q;
};
Rational random_rational(std::mt19937& rng, int m, int n, bool vanishing_at_origin) {
  Rational r{random_matrix(rng, m + 1, m + 1, 1.0), random_matrix(rng, n + 1, n + 1, 0.5)};
  r.q(0, 0) = 1.0;
  if (vanishing_at_origin) r.p(0, 0) = 0.0;  // like the reduced right-hand side, f(0, 0) = 0
  return r;
}

PadeOptions degrees(int m, int n) {
  PadeOptions o;
  o.numerator_degree = m;
  o.denominator_degree = n;
  return o;
}

// ---------------------------------------------------------------------------
// Exactness: [M/N] of the series of P/Q is P/Q.

struct Degrees {
  int m, n;
};
class PadeExactness : public ::testing::TestWithParam<Degrees> {};

TEST_P(PadeExactness, ReproducesRationalFunction) {
  const auto [m, n] = GetParam();
  std::mt19937 rng(1234u + static_cast<unsigned>(10 * m + n));
  for (const bool vanishing : {false, true}) {
    const Rational r = random_rational(rng, m, n, vanishing);
    // Two extra degrees: coefficients above the required degree must not matter.
    const BivariateSeries f = series_of_rational(r.p, r.q, whirl::required_series_degree(m, n) + 2);
    const PadeResult res = whirl::sod_pade(f, degrees(m, n));
    ASSERT_EQ(res.status, Status::Converged) << res.report();
    EXPECT_EQ(res.unknowns, (n + 1) * (n + 1) - 1);
    EXPECT_EQ(res.equations, res.unknowns);
    EXPECT_TRUE(std::isfinite(res.condition_number));
    EXPECT_GE(res.condition_number, 1.0);
    EXPECT_LT(res.linear_residual, 1e-14) << res.report();
    ASSERT_EQ(res.approximant.numerator_degree(), m);
    ASSERT_EQ(res.approximant.denominator_degree(), n);
    EXPECT_EQ(res.approximant.denominator()(0, 0), cd(1.0, 0.0));  // eq. 54
    EXPECT_LT(max_abs(res.approximant.denominator() - r.q), kExactTolerance) << res.report();
    EXPECT_LT(max_abs(res.approximant.numerator() - r.p), kExactTolerance * std::max(1.0, max_abs(r.p))) << res.report();
  }
}

INSTANTIATE_TEST_SUITE_P(Degrees, PadeExactness,
                         ::testing::Values(Degrees{3, 2}, Degrees{2, 2}, Degrees{1, 1}, Degrees{4, 3},
                                           Degrees{4, 2}, Degrees{5, 2}, Degrees{3, 3}, Degrees{3, 0},
                                           Degrees{0, 0}),
                         [](const auto& info) {
                           return "M" + std::to_string(info.param.m) + "N" + std::to_string(info.param.n);
                         });

TEST(Pade, EquationCountIsSquareExactlyWhenMAtLeastN) {
  std::mt19937 rng(7u);
  for (int m = 0; m <= 6; ++m)
    for (int n = 0; n <= 6; ++n) {
      const int degree = std::max(whirl::required_series_degree(m, n), m + n + 1);
      const PadeResult res = whirl::sod_pade(random_series(rng, degree), degrees(m, n));
      EXPECT_EQ(res.unknowns, (n + 1) * (n + 1) - 1);
      if (m >= n) {
        EXPECT_EQ(res.equations, res.unknowns) << "M = " << m << ", N = " << n;
        EXPECT_EQ(res.status, Status::Converged) << res.report();
      } else {
        // Independent count: (N+1)^2 - 1 - (N-M)(N-M+1) rows (pade.hpp file comment).
        EXPECT_EQ(res.equations, (n + 1) * (n + 1) - 1 - (n - m) * (n - m + 1));
        EXPECT_EQ(res.status, Status::InvalidInput);
        EXPECT_NE(res.message.find("M = " + std::to_string(m)), std::string::npos) << res.message;
        EXPECT_NE(res.message.find("N = " + std::to_string(n)), std::string::npos) << res.message;
      }
    }
}

TEST(Pade, RequiredDegreeIsTight) {
  // [2/2]: eq. 58 reads c_{1,4} (total degree M+N+1 = 5 > 2M): it must change d.
  std::mt19937 rng(99u);
  BivariateSeries f = random_series(rng, 5);
  const PadeResult a = whirl::sod_pade(f, degrees(2, 2));
  f.coefficients(1, 4) += 0.3;
  const PadeResult b = whirl::sod_pade(f, degrees(2, 2));
  ASSERT_EQ(a.status, Status::Converged);
  ASSERT_EQ(b.status, Status::Converged);
  EXPECT_GT(max_abs(a.approximant.denominator() - b.approximant.denominator()), 1e-6);

  // [4/2]: eq. 55 reads c_{4,4} (total degree 2M = 8 > M+N+1): it must change n_44.
  BivariateSeries g = random_series(rng, 8);
  const PadeResult c = whirl::sod_pade(g, degrees(4, 2));
  g.coefficients(4, 4) += 0.3;
  const PadeResult d = whirl::sod_pade(g, degrees(4, 2));
  ASSERT_EQ(c.status, Status::Converged);
  EXPECT_NEAR(std::abs(d.approximant.numerator()(4, 4) - c.approximant.numerator()(4, 4)), 0.3, 1e-12);

  // One degree less is refused.
  EXPECT_THROW((void)whirl::sod_pade(random_series(rng, 4), degrees(2, 2)), std::invalid_argument);
  EXPECT_THROW((void)whirl::sod_pade(random_series(rng, 7), degrees(4, 2)), std::invalid_argument);
  EXPECT_EQ(whirl::required_series_degree(3, 2), 6);  // the paper's [3/2] on the degree-6 series (eq. 59)
}

// ---------------------------------------------------------------------------
// Symmetry.

TEST(Pade, MirrorSeriesGivesMirrorApproximant) {
  std::mt19937 rng(2024u);
  for (const Degrees dg : {Degrees{3, 2}, Degrees{2, 2}, Degrees{4, 3}}) {
    const BivariateSeries f = random_series(rng, whirl::required_series_degree(dg.m, dg.n));
    BivariateSeries g{f.coefficients.transpose()};  // g(x, y) = f(y, x)
    const PadeResult rf = whirl::sod_pade(f, degrees(dg.m, dg.n));
    const PadeResult rg = whirl::sod_pade(g, degrees(dg.m, dg.n));
    ASSERT_EQ(rf.status, Status::Converged) << rf.report();
    ASSERT_EQ(rg.status, Status::Converged) << rg.report();
    const auto& nf = rf.approximant.numerator();
    const auto& df = rf.approximant.denominator();
    const double scale = kSymmetryTolerance * rf.condition_number;
    EXPECT_LT(max_abs(rg.approximant.numerator() - nf.transpose()), scale * max_abs(nf));
    EXPECT_LT(max_abs(rg.approximant.denominator() - df.transpose()), scale * max_abs(df));
    EXPECT_NEAR(rf.condition_number, rg.condition_number, 1e-9 * rf.condition_number);
    // The values then mirror too.
    const cd x(0.21, -0.13), y(-0.08, 0.17);
    EXPECT_LT(std::abs(rg.approximant.evaluate(x, y) - rf.approximant.evaluate(y, x)), 1e-12);
  }
}

TEST(Pade, ConjugateMirrorSeriesGivesConjugateMirrorApproximant) {
  // Reduced system: f2(x, y) = conj(f1(conj y, conj x)), i.e. c2_ij = conj(c1_ji).
  std::mt19937 rng(77u);
  BivariateSeries f1 = random_series(rng, 6);
  f1.coefficients(0, 0) = 0.0;
  f1.coefficients(1, 0) = cd(-0.01, 1.3);  // the critical eigenvalue near the Hopf point
  f1.coefficients(0, 1) = 0.0;
  const BivariateSeries f2{f1.coefficients.transpose().conjugate()};
  const PadeResult r1 = whirl::sod_pade(f1);
  const PadeResult r2 = whirl::sod_pade(f2);
  ASSERT_EQ(r1.status, Status::Converged) << r1.report();
  ASSERT_EQ(r2.status, Status::Converged) << r2.report();
  const auto& n1 = r1.approximant.numerator();
  const auto& d1 = r1.approximant.denominator();
  const double scale = kSymmetryTolerance * r1.condition_number;
  EXPECT_LT(max_abs(r2.approximant.numerator() - n1.transpose().conjugate()), scale * max_abs(n1));
  EXPECT_LT(max_abs(r2.approximant.denominator() - d1.transpose().conjugate()), scale * max_abs(d1));
  // On a real solution y = conj(x): f2(x, conj x) = conj(f1(x, conj x)).
  const cd x(0.3, -0.2);
  EXPECT_LT(std::abs(r2.approximant.evaluate(x, std::conj(x)) - std::conj(r1.approximant.evaluate(x, std::conj(x)))),
            1e-12);
}

// ---------------------------------------------------------------------------
// Matched order: [M/N] - f = e / Q with e_ab = 0 for a + b <= M + N.

TEST(Pade, AgreesWithSeriesToMatchedOrder) {
  std::mt19937 rng(4242u);
  for (const Degrees dg : {Degrees{3, 2}, Degrees{2, 2}, Degrees{1, 1}, Degrees{4, 3}}) {
    BivariateSeries f = random_series(rng, whirl::required_series_degree(dg.m, dg.n));
    f.coefficients(0, 0) = 0.0;
    const PadeResult res = whirl::sod_pade(f, degrees(dg.m, dg.n));
    ASSERT_EQ(res.status, Status::Converged) << res.report();
    const int expected_order = dg.m + dg.n + 1;  // >= M + 1 asked of a Pade approximant
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::MatrixXcd dir = random_matrix(rng, 2, 1, 1.0);
      // Large enough that err(h/2) stays far above rounding (|f| eps ~ 1e-17 here;
      // [4/3] gives err ~ 1e-12 at h/2), small enough for the leading term to dominate.
      const double h = 0.08;
      const auto error = [&](double s) {
        const cd x = s * dir(0), y = s * dir(1);
        return std::abs(res.approximant.evaluate(x, y) - f.evaluate(x, y));
      };
      const double order = std::log2(error(h) / error(h / 2));
      std::printf("[%d/%d] observed order %.2f (expected %d)\n", dg.m, dg.n, order, expected_order);
      EXPECT_GT(order, expected_order - kOrderSlack) << "[" << dg.m << "/" << dg.n << "] trial " << trial;
      EXPECT_LT(order, expected_order + kOrderSlack) << "[" << dg.m << "/" << dg.n << "] trial " << trial;
    }
  }
}

// ---------------------------------------------------------------------------
// Evaluation and gradient.

TEST(Pade, EvaluationMatchesPowerSums) {
  std::mt19937 rng(5u);
  const PadeResult res = whirl::sod_pade(random_series(rng, 6));
  ASSERT_EQ(res.status, Status::Converged);
  const PadeApproximant& r = res.approximant;
  for (int k = 0; k < 20; ++k) {
    const Eigen::MatrixXcd pt = random_matrix(rng, 2, 1, 0.4);
    const cd p = power_sum(r.numerator(), pt(0), pt(1));
    const cd q = power_sum(r.denominator(), pt(0), pt(1));
    EXPECT_LT(std::abs(r.numerator_value(pt(0), pt(1)) - p), 1e-13 * (1 + std::abs(p)));
    EXPECT_LT(std::abs(r.denominator_value(pt(0), pt(1)) - q), 1e-13 * (1 + std::abs(q)));
    EXPECT_LT(std::abs(r.evaluate(pt(0), pt(1)) - p / q), 1e-12 * (1 + std::abs(p / q)));
    const whirl::PadeJet j = r.jet(pt(0), pt(1));
    EXPECT_LT(std::abs(j.value - p / q), 1e-12 * (1 + std::abs(p / q)));
    EXPECT_LT(std::abs(j.denominator - q), 1e-13 * (1 + std::abs(q)));
  }
}

TEST(Pade, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(31u);
  for (const Degrees dg : {Degrees{3, 2}, Degrees{4, 3}, Degrees{1, 1}}) {
    const PadeResult res =
        whirl::sod_pade(random_series(rng, whirl::required_series_degree(dg.m, dg.n)), degrees(dg.m, dg.n));
    ASSERT_EQ(res.status, Status::Converged);
    const PadeApproximant& r = res.approximant;
    int tested = 0;
    for (int k = 0; k < 40 && tested < 10; ++k) {
      const Eigen::MatrixXcd pt = random_matrix(rng, 2, 1, 0.4);
      const cd x = pt(0), y = pt(1);
      if (std::abs(r.denominator_value(x, y)) < 0.2) continue;  // stay clear of poles
      ++tested;
      const Eigen::Vector2cd g = r.gradient(x, y);
      const whirl::PadeJet j = r.jet(x, y);
      EXPECT_EQ(g(0), j.d_dx);
      EXPECT_EQ(g(1), j.d_dy);
      // f is holomorphic in each variable: the derivative along a real and an
      // imaginary step must agree with the analytic one.
      for (const cd step : {cd(kFdStep, 0.0), cd(0.0, kFdStep)}) {
        const cd fd_x = (r.evaluate(x + step, y) - r.evaluate(x - step, y)) / (2.0 * step);
        const cd fd_y = (r.evaluate(x, y + step) - r.evaluate(x, y - step)) / (2.0 * step);
        EXPECT_LT(std::abs(g(0) - fd_x), kFdTolerance * (1 + std::abs(g(0))));
        EXPECT_LT(std::abs(g(1) - fd_y), kFdTolerance * (1 + std::abs(g(1))));
      }
    }
    EXPECT_GE(tested, 5);
  }
}

TEST(Pade, GradientOfKnownRational) {
  // f = (1 + 2x - y^2) / (1 - x y): df/dx = (2 (1 - x y) + y (1 + 2x - y^2)) / (1 - x y)^2 etc.
  Eigen::MatrixXcd p = Eigen::MatrixXcd::Zero(3, 3), q = Eigen::MatrixXcd::Zero(2, 2);
  p(0, 0) = 1.0;
  p(1, 0) = 2.0;
  p(0, 2) = -1.0;
  q(0, 0) = 1.0;
  q(1, 1) = -1.0;
  const PadeApproximant r(p, q);
  const cd x(0.3, 0.1), y(-0.2, 0.4);
  const cd num = 1.0 + 2.0 * x - y * y, den = 1.0 - x * y;
  const Eigen::Vector2cd g = r.gradient(x, y);
  EXPECT_LT(std::abs(g(0) - (2.0 * den + y * num) / (den * den)), 1e-14);
  EXPECT_LT(std::abs(g(1) - (-2.0 * y * den + x * num) / (den * den)), 1e-14);
  EXPECT_LT(std::abs(r.evaluate(x, y) - num / den), 1e-15);
}

TEST(Pade, MinAbsDenominator) {
  std::mt19937 rng(8u);
  const PadeResult res = whirl::sod_pade(random_series(rng, 6));
  ASSERT_EQ(res.status, Status::Converged);
  const Eigen::VectorXcd xs = random_matrix(rng, 64, 1, 1.0);
  const Eigen::VectorXcd ys = random_matrix(rng, 64, 1, 1.0);
  double brute = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 64; ++k) brute = std::min(brute, std::abs(power_sum(res.approximant.denominator(), xs(k), ys(k))));
  EXPECT_NEAR(res.approximant.min_abs_denominator(xs, ys), brute, 1e-13 * (1 + brute));
  EXPECT_EQ(res.approximant.min_abs_denominator(Eigen::VectorXcd(0), Eigen::VectorXcd(0)),
            std::numeric_limits<double>::infinity());
  EXPECT_THROW((void)res.approximant.min_abs_denominator(xs, ys.head(3)), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Failure paths.

/// c_ij = 0 whenever i = 0 or j = 0 (errata 15): f = x y g(x, y). The rows of
/// eq. 56 with a = 0 read e_0b = sum_j d_0j c_{0, b-j} = 0 identically (and eq. 57
/// with b = 0 likewise), so the system has zero rows for every N >= 1.
BivariateSeries series_without_pure_terms(std::mt19937& rng, int degree, double pure_size) {
  BivariateSeries f = random_series(rng, degree);
  for (int k = 0; k <= degree; ++k) {
    f.coefficients(0, k) *= pure_size;
    f.coefficients(k, 0) *= pure_size;
  }
  return f;
}

TEST(Pade, NoPureTermsIsSingular) {
  std::mt19937 rng(15u);
  for (const Degrees dg : {Degrees{3, 2}, Degrees{2, 2}, Degrees{1, 1}, Degrees{4, 3}}) {
    const BivariateSeries f = series_without_pure_terms(rng, whirl::required_series_degree(dg.m, dg.n), 0.0);
    const PadeResult res = whirl::sod_pade(f, degrees(dg.m, dg.n));
    EXPECT_EQ(res.status, Status::Singular) << res.report();
    EXPECT_NE(res.message.find("singular"), std::string::npos) << res.message;
    EXPECT_NE(res.report().find("singular"), std::string::npos);
    EXPECT_GT(res.condition_number, 1e12);
  }
}

TEST(Pade, NearlyMissingPureTermsTripsTheTolerance) {
  // Pure terms of size eps make the a = 0 rows of eq. 56 and the b = 0 rows of
  // eq. 57 O(eps), so sigma_min / sigma_max shrinks like a power of eps (about
  // eps^3 for this [3/2] case): 1e-14 must be refused, 1e-3 is accepted but
  // flagged by a large condition number (~1e9 here, ~1e1 with eps = 1).
  std::mt19937 rng(16u);
  const BivariateSeries tiny = series_without_pure_terms(rng, 6, 1e-14);
  EXPECT_EQ(whirl::sod_pade(tiny).status, Status::Singular);
  std::mt19937 rng2(16u);
  const BivariateSeries small = series_without_pure_terms(rng2, 6, 1e-3);
  const PadeResult res = whirl::sod_pade(small);
  EXPECT_EQ(res.status, Status::Converged) << res.report();
  EXPECT_GT(res.condition_number, 1e6);
  PadeOptions strict;
  strict.singular_tolerance = 1.0 / (0.5 * res.condition_number);
  EXPECT_EQ(whirl::sod_pade(small, strict).status, Status::Singular);
}

TEST(Pade, BadOptionsThrowNamingTheField) {
  std::mt19937 rng(3u);
  const BivariateSeries f = random_series(rng, 6);
  const auto expect_throw_naming = [&](const PadeOptions& o, const std::string& field) {
    try {
      (void)whirl::sod_pade(f, o);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  PadeOptions o;
  o.numerator_degree = -1;
  expect_throw_naming(o, "numerator_degree");
  o = {};
  o.denominator_degree = -2;
  expect_throw_naming(o, "denominator_degree");
  o = {};
  o.numerator_degree = whirl::kMaxPadeDegree + 1;
  expect_throw_naming(o, "numerator_degree");
  for (const double tol : {0.0, -1e-3, 1.0, std::nan("")}) {
    o = {};
    o.singular_tolerance = tol;
    expect_throw_naming(o, "singular_tolerance");
  }
  // Too-short series for the default [3/2] (needs degree 6).
  try {
    (void)whirl::sod_pade(random_series(rng, 5));
    ADD_FAILURE() << "no exception for a degree-5 series";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("degree = 5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(">= 6"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)whirl::sod_pade(BivariateSeries{Eigen::MatrixXcd::Zero(7, 6)}), std::invalid_argument);
  EXPECT_THROW(PadeApproximant(Eigen::MatrixXcd::Zero(2, 3), Eigen::MatrixXcd::Ones(1, 1)), std::invalid_argument);
  EXPECT_THROW(PadeApproximant(Eigen::MatrixXcd::Zero(2, 2), Eigen::MatrixXcd(0, 0)), std::invalid_argument);
}

TEST(Pade, NonFiniteCoefficientIsInvalidInput) {
  std::mt19937 rng(4u);
  BivariateSeries f = random_series(rng, 6);
  f.coefficients(2, 3) = cd(std::numeric_limits<double>::quiet_NaN(), 0.0);
  const PadeResult res = whirl::sod_pade(f);
  EXPECT_EQ(res.status, Status::InvalidInput);
  EXPECT_NE(res.message.find("c_2,3"), std::string::npos) << res.message;
}

TEST(Pade, ReportNamesDegreesAndStatus) {
  std::mt19937 rng(6u);
  const PadeResult res = whirl::sod_pade(random_series(rng, 6));
  const std::string r = res.report();
  EXPECT_NE(r.find("[3/2]"), std::string::npos) << r;
  EXPECT_NE(r.find("converged"), std::string::npos) << r;
  EXPECT_NE(r.find("8 equations"), std::string::npos) << r;
  const PadeResult bad = whirl::sod_pade(random_series(rng, 6), degrees(1, 2));
  EXPECT_NE(bad.report().find("[1/2]"), std::string::npos) << bad.report();
  EXPECT_NE(bad.report().find("invalid-input"), std::string::npos) << bad.report();
}

}  // namespace
