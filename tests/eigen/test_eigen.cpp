// Linearised stability (docs/method.md section 3) against independent references: the
// damped oscillator's closed-form eigenvalues, the two-DOF model's characteristic
// equation lambda^2 + c lambda + s = 0 (s the eigenvalues of K_eff), similarity
// transforms with known spectra for the balanced eigen-solver, and eigen-residuals
// ||A phi - lambda phi|| of the brake's modes.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "model/brake_reference.hpp"
#include "whirl/eigen.hpp"
#include "whirl/model.hpp"

namespace {

using cd = std::complex<double>;
using whirl_test::kPi;

// Eigenvalues of small well-conditioned problems: round-off of the QR iteration.
constexpr double kEigenTolerance = 1e-12;

whirl::Model brake() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
}
whirl::Model two_dof() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
}

whirl::Model oscillator(double m, double k, double c, double F = 0.0) {
  const std::string text = "dofs = [ { name = \"x\", inertia = \"m\" } ]\n[parameters]\nm = " + std::to_string(m) +
                           "\nk = " + std::to_string(k) + "\nc = " + std::to_string(c) + "\nF = " + std::to_string(F) +
                           "\n[[spring]]\ndofs = [\"x\"]\nstiffness = \"k\"\ndamping = \"c\"\n[[load]]\ndof = \"x\"\n"
                           "value = \"F\"\n";
  whirl::Model model = whirl::Model::from_string(text, "oscillator.toml");
  // std::to_string keeps 6 decimals: set the exact values
  model.set("m", m);
  model.set("k", k);
  model.set("c", c);
  model.set("F", F);
  return model;
}

/// Match two lists of eigenvalues as sets (greedy nearest), return the largest relative mismatch.
double set_distance(std::vector<cd> a, std::vector<cd> b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (const cd& x : a) {
    auto it = std::min_element(b.begin(), b.end(), [&](const cd& p, const cd& q) { return std::abs(p - x) < std::abs(q - x); });
    if (it == b.end()) return INFINITY;
    worst = std::max(worst, std::abs(*it - x) / std::max(1.0, std::abs(x)));
    b.erase(it);
  }
  return worst;
}

std::vector<cd> as_vector(const Eigen::VectorXcd& v) { return {v.data(), v.data() + v.size()}; }

TEST(Eigen, DampedOscillatorMatchesTheClosedForm) {
  for (const auto& [m, k, c] : {std::tuple{2.0, 50.0, 0.6}, std::tuple{0.35, 2.8e7, 15.0}, std::tuple{1.0, 1.0, 0.0}}) {
    const whirl::StabilityResult r = whirl::analyse_stability(oscillator(m, k, c, 3.0));
    ASSERT_EQ(r.status, whirl::Status::Converged) << r.message;
    ASSERT_EQ(r.modes.size(), 1u);  // one member of the conjugate pair
    const double sigma = -c / (2 * m), omega = std::sqrt(k / m - c * c / (4 * m * m));
    const whirl::Mode& mode = r.modes[0];
    EXPECT_NEAR(mode.eigenvalue.real(), sigma, kEigenTolerance * omega) << "m " << m << " k " << k << " c " << c;
    EXPECT_NEAR(mode.eigenvalue.imag(), omega, kEigenTolerance * omega);
    EXPECT_NEAR(mode.frequency_hz, omega / (2 * kPi), kEigenTolerance * omega);
    EXPECT_NEAR(mode.damping_ratio, c / (2 * std::sqrt(k * m)), kEigenTolerance);
    EXPECT_NEAR(r.equilibrium.q[0], 3.0 / k, 1e-14 * 3.0 / k);  // the static load only shifts the equilibrium
    if (c > 0) {  // (c = 0 puts sigma on the axis, where the sign is round-off)
      EXPECT_TRUE(r.stable);
      EXPECT_EQ(r.unstable_modes, 0);
    }
    EXPECT_EQ(r.least_stable, 0u);
    EXPECT_DOUBLE_EQ(r.max_real_part, mode.real_part);
    // the state vector is (phi, lambda phi), unit norm, largest component real positive
    ASSERT_EQ(mode.state_vector.size(), 2);
    EXPECT_NEAR(mode.state_vector.norm(), 1.0, 1e-15);
    const cd ratio = mode.state_vector[1] / mode.state_vector[0];
    EXPECT_NEAR(std::abs(ratio - mode.eigenvalue), 0.0, kEigenTolerance * std::abs(mode.eigenvalue));
    EXPECT_EQ(mode.dominant_dofs.size(), 1u);
    EXPECT_DOUBLE_EQ(mode.dominant_dofs[0].second, 1.0);
  }
}

TEST(Eigen, OverdampedOscillatorHasTwoRealEigenvalues) {
  const double m = 1.0, k = 4.0, c = 10.0;  // c^2 > 4 k m
  const whirl::StabilityResult r = whirl::analyse_stability(oscillator(m, k, c));
  ASSERT_EQ(r.modes.size(), 2u);
  const double d = std::sqrt(c * c - 4 * k * m);
  std::vector<cd> expected{(-c - d) / (2 * m), (-c + d) / (2 * m)};
  std::vector<cd> got{r.modes[0].eigenvalue, r.modes[1].eigenvalue};
  EXPECT_LE(set_distance(got, expected), kEigenTolerance);
  for (const auto& mode : r.modes) EXPECT_EQ(mode.frequency_hz, 0.0);
  EXPECT_TRUE(r.stable);
  EXPECT_NEAR(r.max_real_part, (-c + d) / (2 * m), kEigenTolerance);
}

/// Roots of lambda^2 + c lambda + s = 0 for s in eig([[k1, -mu kc], [kc, k2]]) (docs/model.md).
std::vector<cd> two_dof_closed_form(double mu, double k1 = 1.0, double k2 = 1.5, double kc = 0.3, double c = 0.05) {
  const cd disc = std::sqrt(cd(0.25 * (k1 - k2) * (k1 - k2) - mu * kc * kc));
  std::vector<cd> out;
  for (cd s : {0.5 * (k1 + k2) + disc, 0.5 * (k1 + k2) - disc}) {
    const cd root = std::sqrt(cd(c * c) - 4.0 * s);
    out.push_back(0.5 * (-c + root));
    out.push_back(0.5 * (-c - root));
  }
  return out;
}

TEST(Eigen, TwoDofEigenvaluesEqualTheCharacteristicEquation) {
  whirl::Model model = two_dof();
  const double mu0 = (0.0625 + 0.0025 * 1.25) / 0.09;  // docs/model.md's Hopf point
  for (double mu : {0.0, 0.3, 0.6, 0.69, 0.7, mu0, 0.9, 1.2, 2.0}) {
    model.set("mu", mu);
    const whirl::OperatingPoint op = whirl::linearise(model);
    const whirl::EigenDecomposition es = whirl::eigen_decompose(op.state_matrix, false);
    EXPECT_LE(set_distance(as_vector(es.values), two_dof_closed_form(mu)), kEigenTolerance) << "mu " << mu;
    const whirl::StabilityResult r = whirl::analyse_stability(op);
    double sigma = -INFINITY;
    for (const cd& l : two_dof_closed_form(mu)) sigma = std::max(sigma, l.real());
    EXPECT_NEAR(r.max_real_part, sigma, kEigenTolerance) << "mu " << mu;
    if (std::abs(mu - mu0) > 1e-3) {
      EXPECT_EQ(r.stable, mu < mu0) << "mu " << mu;
      EXPECT_EQ(r.unstable_modes, mu < mu0 ? 0 : 1) << "mu " << mu;
    }
  }
  // other parameter values, set through the model
  model.set("c", 0.1);
  model.set("kc", 0.5);
  model.set("k2", 2.0);
  for (double mu : {0.1, 0.5, 1.3}) {  // (mu = 1 would be the defective coalescence s1 = s2)
    model.set("mu", mu);
    const whirl::EigenDecomposition es = whirl::eigen_decompose(whirl::linearise(model).state_matrix, false);
    EXPECT_LE(set_distance(as_vector(es.values), two_dof_closed_form(mu, 1.0, 2.0, 0.5, 0.1)), kEigenTolerance);
  }
}

TEST(Eigen, EigenvaluesOnlyAreTheModesEigenvalues) {
  // analyse_stability without vectors (the sparse Hopf search's scan on a reduction): the
  // same modes in the same order, with no vectors.
  whirl::Model model = brake();
  model.set("mu", 0.3);
  const whirl::OperatingPoint op = whirl::linearise(model);
  const whirl::StabilityResult full = whirl::analyse_stability(op), values = whirl::analyse_stability(op, false);
  ASSERT_EQ(values.modes.size(), full.modes.size());
  ASSERT_GT(full.modes.size(), 0U);
  for (std::size_t i = 0; i < full.modes.size(); ++i) {
    EXPECT_LE(std::abs(values.modes[i].eigenvalue - full.modes[i].eigenvalue), 1e-9 * std::abs(full.modes[i].eigenvalue)) << i;
    EXPECT_EQ(values.modes[i].frequency_hz > 0.0, full.modes[i].frequency_hz > 0.0) << i;
    EXPECT_EQ(values.modes[i].state_vector.size(), 0);
    EXPECT_GT(full.modes[i].state_vector.size(), 0);
  }
  EXPECT_EQ(values.least_stable, full.least_stable);
  EXPECT_EQ(values.unstable_modes, full.unstable_modes);
}

TEST(Eigen, StateMatrixIsTheBlockFormOfEq43) {
  whirl::Model model = brake();
  const whirl::OperatingPoint op = whirl::linearise(model);
  const auto& s = op.system;
  const Eigen::Index n = s.size();
  const Eigen::MatrixXd Kt = s.tangent_stiffness(op.equilibrium.q);
  const Eigen::VectorXd inv_m = s.mass.cwiseInverse();
  const Eigen::MatrixXd& A = op.state_matrix;
  ASSERT_EQ(A.rows(), 2 * n);
  EXPECT_EQ(A.topLeftCorner(n, n).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(A.topRightCorner(n, n).isIdentity(0.0));
  EXPECT_LE((A.bottomLeftCorner(n, n) + inv_m.asDiagonal() * Kt).cwiseAbs().maxCoeff(), 1e-15 * A.cwiseAbs().maxCoeff());
  // Round-off only: with fused multiply-add (-march=native) the check's own sum is contracted.
  EXPECT_LE((A.bottomRightCorner(n, n) + inv_m.asDiagonal() * s.damping).cwiseAbs().maxCoeff(),
            1e-15 * A.bottomRightCorner(n, n).cwiseAbs().maxCoeff());
}

class BadlyScaled : public ::testing::TestWithParam<int> {};

// 12 states take Eigen's EigenSolver after whirl's balancing, 300 LAPACK's dgeev (from 256).
INSTANTIATE_TEST_SUITE_P(BothSolvers, BadlyScaled, ::testing::Values(12, 300));

TEST_P(BadlyScaled, BalancedSolverRecoversKnownSpectra) {
  // A = D V Lambda V^-1 D^-1 with D spanning 1e-6 .. 1e6 (like metres vs N/m in the brake):
  // the spectrum is Lambda whatever D is.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = GetParam();
  Eigen::MatrixXd V(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) V(i, j) = unit(rng) + (i == j ? 3.0 : 0.0);
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  std::vector<cd> expected;
  for (int k = 0; k < n / 2; ++k) {  // real 2x2 blocks [[s, w], [-w, s]]: s +- i w
    const double s = -0.1 * (k + 1), w = 10.0 * (k + 1);
    L(2 * k, 2 * k) = L(2 * k + 1, 2 * k + 1) = s;
    L(2 * k, 2 * k + 1) = w;
    L(2 * k + 1, 2 * k) = -w;
    expected.emplace_back(s, w);
    expected.emplace_back(s, -w);
  }
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = std::pow(10.0, -6.0 + 12.0 * i / (n - 1));
  const Eigen::MatrixXd A = d.asDiagonal() * V * L * V.inverse() * d.cwiseInverse().asDiagonal();
  const whirl::EigenDecomposition es = whirl::eigen_decompose(A, true);
  // the conditioning of the eigenvalues is that of V (~10), not of D; without balancing
  // the error would scale with |D| |D^-1| = 1e12. 1e-10 relative leaves a wide margin.
  EXPECT_LE(set_distance(as_vector(es.values), expected), 1e-10);
  ASSERT_EQ(es.vectors.cols(), n);
  for (int k = 0; k < n; ++k) {
    // residual in the scaling of the problem (the D-weighted norm), relative to |lambda|;
    // a backward-stable QR's grows with n (at 300 states, two are twice the 12-state bound)
    const Eigen::VectorXcd v = d.cwiseInverse().asDiagonal() * es.vectors.col(k);
    const Eigen::VectorXcd r = d.cwiseInverse().asDiagonal() * (A * es.vectors.col(k) - es.values[k] * es.vectors.col(k));
    EXPECT_LE(r.norm(), 1e-12 * std::abs(es.values[k]) * v.norm() * 10 * std::max(1.0, n / 12.0)) << "vector " << k;
  }
  EXPECT_EQ(whirl::eigen_decompose(A, false).vectors.size(), 0);
}

TEST(Eigen, BalancingEndsOnExtremeButFiniteEntries) {
  // The balancing loop ran for ever once a row or column norm overflowed to inf
  // (`--set K_pss=1e308`: inf >= 2 inf stays true); it now has a sweep cap and skips
  // such norms. The spectrum of the diagonal part is still found exactly.
  Eigen::MatrixXd A(3, 3);
  A << -1.0, 1e308, 1e308, 1e-300, -2.0, 0.0, 0.0, 1e-320, -3.0;
  const whirl::EigenDecomposition es = whirl::eigen_decompose(A, true);
  EXPECT_EQ(es.values.size(), 3);
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(2, 2);
  B(0, 1) = std::numeric_limits<double>::max();
  B(1, 0) = std::numeric_limits<double>::denorm_min();
  EXPECT_EQ(whirl::eigen_decompose(B, false).values.size(), 2);
  A(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW((void)whirl::eigen_decompose(A, false), std::invalid_argument);
  A(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)whirl::eigen_decompose(A, false), std::invalid_argument);
}

TEST(Eigen, BrakeModesSatisfyTheEigenEquation) {
  whirl::Model model = brake();
  model.set("mu", 0.3);
  const whirl::OperatingPoint op = whirl::linearise(model);
  const whirl::StabilityResult r = whirl::analyse_stability(op);
  ASSERT_EQ(r.status, whirl::Status::Converged);
  ASSERT_FALSE(r.modes.empty());
  const Eigen::MatrixXd& A = op.state_matrix;
  // Each mode: ||A phi - lambda phi|| against the size of the terms |A| |phi| that cancel.
  for (std::size_t k = 0; k < r.modes.size(); ++k) {
    const whirl::Mode& m = r.modes[k];
    const Eigen::VectorXcd& phi = m.state_vector;
    const Eigen::VectorXd size = A.cwiseAbs() * phi.cwiseAbs();
    const Eigen::VectorXcd res = A * phi - m.eigenvalue * phi;
    EXPECT_LE(res.norm(), 1e-12 * size.norm()) << "mode " << k << " at " << m.frequency_hz << " Hz";
    EXPECT_NEAR(phi.norm(), 1.0, 1e-14);
    Eigen::Index big = 0;
    phi.cwiseAbs().maxCoeff(&big);
    EXPECT_LE(std::abs(phi[big].imag()), 1e-15 * phi[big].real());  // real up to the rounding of v conj(v) / |v|
    EXPECT_GT(phi[big].real(), 0.0);
    double share = 0.0;
    for (std::size_t i = 0; i + 1 < m.dominant_dofs.size(); ++i) {
      EXPECT_GE(m.dominant_dofs[i].second, m.dominant_dofs[i + 1].second);
      share += m.dominant_dofs[i].second;
    }
    EXPECT_NEAR(share + m.dominant_dofs.back().second, 1.0, 1e-12);
    EXPECT_GE(m.eigenvalue.imag(), 0.0);
    if (k > 0) {
      EXPECT_GE(m.frequency_hz, r.modes[k - 1].frequency_hz);  // sorted by frequency
    }
  }
  // every eigenvalue of A appears, counting conjugates once
  const whirl::EigenDecomposition es = whirl::eigen_decompose(A, false);
  std::size_t non_negative = 0;
  for (Eigen::Index i = 0; i < es.values.size(); ++i) non_negative += es.values[i].imag() >= 0 ? 1 : 0;
  EXPECT_EQ(r.modes.size(), non_negative);
  EXPECT_FALSE(r.report(5).empty());
}

TEST(Eigen, BrakeIsStableBelowAndUnstableAboveTheHopfPoint) {
  // docs/model.md: mu0 = 0.4146 at 10 bar, stable below, unstable above.
  whirl::Model model = brake();
  model.set("mu", 0.35);
  const whirl::StabilityResult below = whirl::analyse_stability(model);
  EXPECT_TRUE(below.stable) << below.report(6);
  EXPECT_LT(below.max_real_part, 0.0);
  model.set("mu", 0.5);
  const whirl::StabilityResult above = whirl::analyse_stability(model);
  EXPECT_FALSE(above.stable);
  EXPECT_EQ(above.unstable_modes, 1);
  // the unstable mode is the ~170 Hz torsion/axial coalescence (docs/model.md)
  EXPECT_NEAR(above.modes[above.least_stable].frequency_hz, 171.0, 10.0);
}

TEST(Eigen, NormaliseEigenvectorFixesNormAndPhase) {
  Eigen::VectorXcd v(3);
  v << cd(1.0, 2.0), cd(-3.0, 0.5), cd(0.1, -0.2);
  const Eigen::VectorXcd a = whirl::normalise_eigenvector(v);
  EXPECT_NEAR(a.norm(), 1.0, 1e-15);
  EXPECT_LE(std::abs(a[1].imag()), 1e-15);
  EXPECT_GT(a[1].real(), 0.0);
  // invariant under v -> z v for any complex z != 0
  const Eigen::VectorXcd b = whirl::normalise_eigenvector(cd(-0.3, 7.0) * v);
  EXPECT_LE((a - b).norm(), 1e-15);
  // proportional to v
  const cd z = a[0] / v[0];
  EXPECT_LE((a - z * v).norm(), 1e-15);
}

TEST(Sweep, TwoDofBranchesFollowTheClosedFormContinuously) {
  whirl::SweepOptions o;
  o.parameter = "mu";
  o.from = 0.0;
  o.to = 1.2;
  o.steps = 61;
  int calls = 0;
  o.progress = [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 61);
    EXPECT_EQ(done, calls);
  };
  const whirl::SweepResult r = whirl::sweep(two_dof(), o);
  ASSERT_EQ(r.status, whirl::Status::Converged) << r.message;
  EXPECT_EQ(calls, 61);
  ASSERT_EQ(r.values.size(), 61u);
  ASSERT_EQ(r.branches(), 2u);
  EXPECT_EQ(r.branch_dofs.size(), 2u);
  for (std::size_t k = 0; k < r.values.size(); ++k) {
    EXPECT_NEAR(r.values[k], 1.2 * static_cast<double>(k) / 60.0, 1e-15);
    // the two branches are the two roots with Im >= 0 of the characteristic equation
    std::vector<cd> upper;
    for (const cd& l : two_dof_closed_form(r.values[k]))
      if (l.imag() >= 0) upper.push_back(l);
    EXPECT_LE(set_distance(r.eigenvalues[k], upper), kEigenTolerance) << "mu " << r.values[k];
    if (k == 0) continue;
    for (std::size_t b = 0; b < 2; ++b) {  // the largest step, across the coalescence at mu = 0.694, is ~0.02
      EXPECT_LE(std::abs(r.eigenvalues[k][b] - r.eigenvalues[k - 1][b]), 0.05)
          << "branch " << b << " jumps at mu " << r.values[k];
    }
  }
}

// The brake's coalescing pair (stator torsion and axial mode) across the Hopf point:
// every branch's real part moves smoothly, by at most 3 times its median step (a
// swap of two branches shows as a jump by the gap between their real parts, tens of
// 1/s; the two-DOF test above is the one where a frequency-only tracking swaps).
TEST(Sweep, BrakeBranchesAreContinuousInTheRealPart) {
  whirl::SweepOptions o;
  o.parameter = "mu";
  o.from = 0.0;
  o.to = 0.8;
  o.steps = 161;
  const whirl::SweepResult r = whirl::sweep(whirl::load_model(WHIRL_TEST_MODELS_DIR "/brake-sinou2004.toml"), o);
  ASSERT_EQ(r.status, whirl::Status::Converged) << r.message;
  for (std::size_t b = 0; b < r.branches(); ++b) {
    std::vector<double> steps;
    for (std::size_t k = 1; k < r.values.size(); ++k)
      steps.push_back(std::abs(r.eigenvalues[k][b].real() - r.eigenvalues[k - 1][b].real()));
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double median = std::max(sorted[sorted.size() / 2], 1e-3);
    for (std::size_t k = 0; k < steps.size(); ++k)
      EXPECT_LE(steps[k], 3.0 * median) << "branch " << b << " jumps in Re at mu = " << r.values[k + 1];
  }
  // The critical pair does cross: one real part changes sign.
  const auto& last = r.eigenvalues.back();
  EXPECT_TRUE(std::any_of(last.begin(), last.end(), [](const auto& l) { return l.real() > 0.0; }));
}

TEST(Sweep, InvalidOptionsThrow) {
  whirl::SweepOptions o;
  o.steps = 1;
  EXPECT_THROW((void)whirl::sweep(two_dof(), o), std::invalid_argument);
  o = {};
  o.from = o.to = 0.5;
  EXPECT_THROW((void)whirl::sweep(two_dof(), o), std::invalid_argument);
  o = {};
  o.parameter = "friction";
  EXPECT_THROW((void)whirl::sweep(two_dof(), o), std::invalid_argument);
}

// ---------------------------------------------------------------- refine_eigenpair

TEST(RefineEigenpair, ConvergesToTheFullSpectrumEigenpairOfTheBrake) {
  // Reference: the balanced full decomposition. From a guess a tenth of the way to
  // the nearest other eigenvalue, without and with a start vector, Newton lands on
  // the same eigenvalue to round-off.
  whirl::Model m = brake();
  m.set("mu", 0.4);
  const Eigen::MatrixXd A = whirl::linearise(m).state_matrix;
  const whirl::EigenDecomposition full = whirl::eigen_decompose(A, true);
  const double size = A.norm();
  for (Eigen::Index k = 0; k < full.values.size(); ++k) {
    const std::complex<double> lambda = full.values[k];
    if (lambda.imag() <= 0.0 || std::abs(lambda) > 2e4) continue;  // the low-frequency pairs
    double gap = INFINITY;
    for (Eigen::Index j = 0; j < full.values.size(); ++j)
      if (j != k) gap = std::min(gap, std::abs(full.values[j] - lambda));
    const whirl::Eigenpair e = whirl::refine_eigenpair(A, lambda + std::complex<double>(0.07, 0.07) * gap, nullptr, true);
    ASSERT_TRUE(e.converged) << lambda;
    EXPECT_NEAR(std::abs(e.value - lambda), 0.0, 1e-9 * std::abs(lambda)) << lambda;
    EXPECT_LE((A * e.vector - e.value * e.vector).norm(), 1e-12 * size);
    EXPECT_NEAR(e.vector.norm(), 1.0, 1e-14);
    // The left vector: w^T A = lambda w^T with w^T v = 1.
    EXPECT_LE((e.left.transpose() * A - e.value * e.left.transpose()).norm(), 1e-9 * size * e.left.norm());
    EXPECT_NEAR(std::abs((e.left.transpose() * e.vector).value() - 1.0), 0.0, 1e-12);
    // The same direction as the full solver's eigenvector (|v^H x| = 1 for unit vectors).
    const Eigen::VectorXcd x = full.vectors.col(k).normalized();
    EXPECT_NEAR(std::abs(e.vector.dot(x)), 1.0, 1e-9);
    const Eigen::VectorXcd start = e.vector.head(A.rows() / 2);
    const whirl::Eigenpair warm = whirl::refine_eigenpair(A, e.value, &start);
    EXPECT_TRUE(warm.converged);
    EXPECT_LE(warm.iterations, 2);
    EXPECT_NEAR(std::abs(warm.value - lambda), 0.0, 1e-9 * std::abs(lambda));
  }
}

TEST(RefineEigenpair, OscillatorEigenvalueIsTheClosedForm) {
  // x'' + c x' + k x = 0 (m = 2): lambda = -c/(2m) + i sqrt(k/m - (c/(2m))^2).
  const double mass = 2.0, k = 8.0, c = 0.4;
  const Eigen::MatrixXd A = whirl::linearise(oscillator(mass, k, c)).state_matrix;
  const std::complex<double> exact(-c / (2 * mass), std::sqrt(k / mass - c * c / (4 * mass * mass)));
  const whirl::Eigenpair e = whirl::refine_eigenpair(A, {0.0, 1.5});
  ASSERT_TRUE(e.converged);
  EXPECT_NEAR(e.value.real(), exact.real(), 1e-14);
  EXPECT_NEAR(e.value.imag(), exact.imag(), 1e-14);
}

TEST(RefineEigenpair, RejectsAMatrixWithoutTheStateForm) {
  EXPECT_THROW((void)whirl::refine_eigenpair(Eigen::MatrixXd::Identity(4, 4), {0.0, 1.0}), std::invalid_argument);
  EXPECT_THROW((void)whirl::refine_eigenpair(Eigen::MatrixXd::Zero(3, 3), {0.0, 1.0}), std::invalid_argument);
}

}  // namespace
