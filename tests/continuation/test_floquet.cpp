// Floquet multipliers against exact values (planar normal forms), Liouville's
// formula, and monodromy versus Hill's method on the two-DOF model.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "normal_forms.hpp"
#include "whirl/floquet.hpp"
#include "whirl/harmonic_balance.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/model.hpp"

namespace whirl {
namespace {

using test::PlanarNormalForm;

// Tolerances, with their reasons.
constexpr double kMonodromyTol = 1e-7;  // variational integration at rtol 1e-10 over one period
constexpr double kHillTol = 1e-8;       // the exact circle has harmonic 1 only: Hill with H = 7 is exact to round-off
constexpr double kCrossTol = 1e-6;      // HB truncation at H = 9 on the cubic two-DOF cycle (~1e-9) + integration
// 3-stage Gauss on 48 steps: global error ~ (w h)^6 / 1e5 with w h = 2 pi / 48, ~1e-10
// on the planar forms. On the brake the fast modes dominate the collocation error (3e-5
// with the automatic 67 steps, against 2048 steps), and the adaptive monodromy at
// rtol 1e-9 is itself off by ~5e-5 (its trivial multiplier).
constexpr double kCollocationTol = 1e-6;
constexpr double kBrakeCollocationTol = 2e-4;

TEST(Floquet, NormalFormJacobianMatchesFiniteDifferences) {
  const PlanarNormalForm f(-0.2, 1.0, -1.0, 1.3, 0.4);
  const Eigen::Vector2d y(0.7, -0.4);
  Eigen::MatrixXd j(2, 2), fd(2, 2);
  f.jacobian(y, j);
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d yp = y, ym = y, dp, dm;
    yp[k] += 1e-6;
    ym[k] -= 1e-6;
    f.rhs(yp, dp);
    f.rhs(ym, dm);
    fd.col(k) = (dp - dm) / 2e-6;
  }
  EXPECT_LT((j - fd).norm(), 1e-8);
}

TEST(Floquet, SupercriticalHopfNormalFormMonodromy) {
  // x' = p x - w y - x r^2, y' = w x + p y - y r^2: cycle r^2 = p, multipliers 1 and exp(-2 p T).
  const double p = 0.3, w = 2.0, T = 2 * std::numbers::pi / w;
  const PlanarNormalForm f(p, -1.0, 0.0, w, 0.0);
  const FloquetResult r = floquet_multipliers(f, Eigen::Vector2d(std::sqrt(p), 0.0), T);
  ASSERT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_LT(r.trivial_error, kMonodromyTol);
  EXPECT_NEAR(r.max_nontrivial_modulus, std::exp(-2 * p * T), kMonodromyTol);
  EXPECT_TRUE(r.stable);
  EXPECT_EQ(r.unstable_count, 0);
  EXPECT_LT(r.closure_error, 1e-8);
  // Exponents: 0 and -2p.
  EXPECT_NEAR(r.exponents[1 - r.trivial_index].real(), -2 * p, 1e-6);
}

TEST(Floquet, SupercriticalHopfNormalFormHill) {
  const double p = 0.3, w = 2.0, T = 2 * std::numbers::pi / w;
  const PlanarNormalForm f(p, -1.0, 0.0, w, 0.0);
  HarmonicBalanceProblem hb(f, 7);
  const Eigen::VectorXd z = hb.pack(f.cycle(p, 7), w);
  Eigen::VectorXd res(hb.unknown_count());
  hb.residual(z, res);
  ASSERT_LT(res.norm(), 1e-12);  // the exact circle solves the HB equations
  const FloquetResult r = hill_floquet(hb, z);
  ASSERT_EQ(r.status, Status::Converged);
  ASSERT_EQ(r.multipliers.size(), 2);
  EXPECT_LT(r.trivial_error, kHillTol);
  EXPECT_NEAR(r.max_nontrivial_modulus, std::exp(-2 * p * T), kHillTol);
  EXPECT_TRUE(r.stable);
}

TEST(Floquet, SubcriticalFoldFormBothBranches) {
  // r' = r (p + r^2 - r^4), theta' = w + b r^2: two cycles for -1/4 < p < 0, the
  // inner one unstable, the outer one stable; multipliers exp(T (2 s - 4 s^2)).
  const double p = -0.2, w = 1.3, b = 0.4;
  const PlanarNormalForm f(p, 1.0, -1.0, w, b);
  for (double sign : {-1.0, 1.0}) {
    const double s = 0.5 * (1.0 + sign * std::sqrt(1.0 + 4 * p));
    const double T = 2 * std::numbers::pi / f.omega(s);
    const FloquetResult r = floquet_multipliers(f, Eigen::Vector2d(std::sqrt(s), 0.0), T);
    ASSERT_EQ(r.status, Status::Converged) << r.message;
    const double exact = f.multiplier(s);
    EXPECT_LT(r.trivial_error, kMonodromyTol);
    EXPECT_NEAR(r.max_nontrivial_modulus, exact, kMonodromyTol * exact);
    EXPECT_EQ(r.stable, sign > 0) << "s = " << s << ", exact multiplier " << exact;
    HarmonicBalanceProblem hb(f, 7);
    const FloquetResult h = hill_floquet(hb, hb.pack(f.cycle(s, 7), f.omega(s)));
    EXPECT_NEAR(h.max_nontrivial_modulus, exact, kHillTol * exact);
    EXPECT_EQ(h.stable, sign > 0);
  }
}

TEST(Floquet, TwoDofMonodromyAgreesWithHillAndLiouville) {
  // The cycle at 1.05 mu0 by full HB (H = 9), then multipliers both ways.
  Model model = Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  LimitCycleOptions lo;
  lo.factor = 1.05;
  lo.harmonics = 9;
  lo.convergence_check = false;
  const LimitCycleResult lc = compute_limit_cycle(model, lo);
  ASSERT_TRUE(lc.ok()) << lc.message;
  model.set("mu", lc.value);
  const StateSpaceSystem sys(model.assemble());
  // State coefficients: displacements by DFT, velocities by the spectral derivative.
  const int H = 9;
  const Eigen::MatrixXd qc = samples_to_fourier(lc.displacements.transpose(), H);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(4, 2 * H + 1);
  c.topRows(2) = qc;
  for (int k = 1; k <= H; ++k) {
    c.col(cosine_column(k)).tail(2) = k * lc.omega_rad_s * qc.col(sine_column(k));
    c.col(sine_column(k)).tail(2) = -k * lc.omega_rad_s * qc.col(cosine_column(k));
  }
  HarmonicBalanceOptions ho;
  ho.harmonics = H;
  const HarmonicBalanceResult hbr = solve_harmonic_balance(sys, c, lc.omega_rad_s, ho);
  ASSERT_EQ(hbr.status, Status::Converged) << hbr.message;
  const double T = hbr.period_s();
  const Eigen::VectorXd y0 = hbr.sample(64).col(0);
  const FloquetResult m = floquet_multipliers(sys, y0, T);
  ASSERT_EQ(m.status, Status::Converged) << m.message;
  HarmonicBalanceProblem problem(sys, H);
  const FloquetResult h = hill_floquet(problem, problem.pack(hbr.coefficients, hbr.omega_rad_s));
  ASSERT_EQ(h.status, Status::Converged);
  EXPECT_LT(m.trivial_error, 1e-7);
  EXPECT_LT(h.trivial_error, kCrossTol);
  ASSERT_EQ(m.multipliers.size(), 4);
  ASSERT_EQ(h.multipliers.size(), 4);
  for (int k = 0; k < 4; ++k) EXPECT_LT(std::abs(m.multipliers[k] - h.multipliers[k]), kCrossTol) << "k = " << k;
  EXPECT_TRUE(m.stable);
  EXPECT_TRUE(h.stable);
  // Liouville: det(monodromy) = exp(int trace J dt) = exp(-2 c T), c = 0.05 (the
  // cubic springs only enter the displacement columns of the velocity rows).
  std::complex<double> det = 1.0;
  for (int k = 0; k < 4; ++k) det *= m.multipliers[k];
  EXPECT_NEAR(det.real(), std::exp(-2 * 0.05 * T), 1e-8);
  EXPECT_NEAR(det.imag(), 0.0, 1e-10);
}

TEST(Floquet, CollocationOnTheExactCyclesOfTheFoldForm) {
  // Both cycles of r' = r (p + r^2 - r^4) (the unstable inner one too, which an
  // integration of the orbit would leave), against the exact multipliers.
  const double p = -0.2, w = 1.3, b = 0.4;
  const PlanarNormalForm f(p, 1.0, -1.0, w, b);
  for (double sign : {-1.0, 1.0}) {
    const double s = 0.5 * (1.0 + sign * std::sqrt(1.0 + 4 * p));
    const FloquetResult r = floquet_on_orbit(f, f.cycle(s, 3), f.omega(s));
    ASSERT_EQ(r.status, Status::Converged) << r.message;
    const double exact = f.multiplier(s);
    EXPECT_LT(r.trivial_error, kCollocationTol);
    EXPECT_NEAR(r.max_nontrivial_modulus, exact, kCollocationTol * std::max(1.0, exact));
    EXPECT_EQ(r.stable, sign > 0) << "s = " << s << ", exact multiplier " << exact;
    EXPECT_EQ(r.unstable_count, sign > 0 ? 0 : 1);
  }
}

/// The brake's cycle at 1.1 mu0 (10 bar) by full HB with H = 15, where the orbit is exact
/// to ~1e-7: its state system and Fourier coefficients (y = (q, q')).
struct BrakeCycle {
  Model model = load_model(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
  LimitCycleResult lc;
  Eigen::MatrixXd coefficients;
  BrakeCycle() {
    LimitCycleOptions lo;
    lo.harmonics = 15;
    lo.convergence_check = false;
    lc = compute_limit_cycle(model, lo);
    model.set("mu", lc.value);
    const Eigen::Index n = lc.displacements.cols();
    Eigen::MatrixXd y(2 * n, lc.displacements.rows());
    y << lc.displacements.transpose(), lc.velocities.transpose();
    coefficients = samples_to_fourier(y, 15);
  }
};

TEST(Floquet, CollocationAgreesWithTheMonodromyIntegrationOnTheBrake) {
  // Multipliers along the HB orbit against ARKODE's integration of the orbit and its
  // variational equations from y*(0).
  const BrakeCycle b;
  ASSERT_TRUE(b.lc.ok()) << b.lc.message;
  const StateSpaceSystem sys(b.model.assemble());
  const Eigen::MatrixXd& c = b.coefficients;
  const FloquetResult g = floquet_on_orbit(sys, c, b.lc.omega_rad_s);
  const FloquetResult m = floquet_multipliers(sys, fourier_to_samples(c, 64).col(0), 2 * std::numbers::pi / b.lc.omega_rad_s);
  ASSERT_EQ(g.status, Status::Converged) << g.message;
  ASSERT_EQ(m.status, Status::Converged) << m.message;
  EXPECT_LT(g.trivial_error, kBrakeCollocationTol);
  // The multipliers near the unit circle (the ones that decide stability) agree, each
  // with the nearest of the other method (two pairs have moduli within 1e-4 of each other).
  for (Eigen::Index k = 0; k < g.multipliers.size(); ++k) {
    if (g.moduli[k] < 0.5) break;
    const double nearest = (m.multipliers.array() - g.multipliers[k]).abs().minCoeff();
    EXPECT_LT(nearest, kBrakeCollocationTol) << "k = " << k << ": " << g.multipliers[k];
  }
  EXPECT_EQ(g.stable, m.stable);
  EXPECT_TRUE(g.stable);  // the 1.1 mu0 cycle is stable (README; the reference shooting agrees)
}

/// `inner` with its state in reverse order (y = R x): the same monodromy up to the
/// permutation, but its Jacobian is no longer [[0, I], [P, Q]].
class ReversedState final : public FirstOrderSystem {
 public:
  explicit ReversedState(const FirstOrderSystem& inner) : inner_(inner) {}
  [[nodiscard]] Eigen::Index dimension() const override { return inner_.dimension(); }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const override {
    Eigen::VectorXd f(y.size());
    inner_.rhs(y.reverse(), f);
    dydt = f.reverse();
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override {
    Eigen::MatrixXd j(y.size(), y.size());
    inner_.jacobian(y.reverse(), j);
    jac = j.reverse();  // R J R, R the reversal
  }

 private:
  const FirstOrderSystem& inner_;
};

TEST(Floquet, CollocationOnTheVelocityStagesEqualsTheFullStageSystem) {
  // A mechanical system's Jacobian [[0, I], [P, Q]] lets the collocation solve for the
  // velocity stages alone (docs/method.md section 12); the same system with its state
  // reversed takes the full 3n stage system. Both are the same collocation: the
  // multipliers agree to round-off.
  const BrakeCycle b;
  ASSERT_TRUE(b.lc.ok()) << b.lc.message;
  const StateSpaceSystem sys(b.model.assemble());
  const ReversedState reversed(sys);
  const FloquetResult g = floquet_on_orbit(sys, b.coefficients, b.lc.omega_rad_s);
  const FloquetResult r = floquet_on_orbit(reversed, b.coefficients.colwise().reverse(), b.lc.omega_rad_s);
  ASSERT_EQ(g.status, Status::Converged) << g.message;
  ASSERT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_NE(g.message.find("on the velocity stages"), std::string::npos) << g.message;
  EXPECT_EQ(r.message.find("on the velocity stages"), std::string::npos) << r.message;
  EXPECT_EQ(g.steps, r.steps);
  ASSERT_EQ(g.multipliers.size(), r.multipliers.size());
  for (Eigen::Index k = 0; k < g.multipliers.size(); ++k) {
    const double nearest = (r.multipliers.array() - g.multipliers[k]).abs().minCoeff();
    EXPECT_LT(nearest, 1e-10 * std::max(1.0, g.moduli[k])) << "k = " << k << ": " << g.multipliers[k];
  }
  EXPECT_EQ(g.stable, r.stable);
}

TEST(Floquet, InvalidInputThrows) {
  const PlanarNormalForm f(0.3, -1.0, 0.0, 2.0, 0.0);
  EXPECT_THROW((void)floquet_multipliers(f, Eigen::Vector3d::Zero(), 1.0), std::invalid_argument);
  EXPECT_THROW((void)floquet_multipliers(f, Eigen::Vector2d(0.5, 0.0), 0.0), std::invalid_argument);
  FloquetOptions bad;
  bad.rtol = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = FloquetOptions{};
  bad.stability_tolerance = -1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  HarmonicBalanceProblem hb(f, 3);
  EXPECT_THROW((void)hill_floquet(hb, Eigen::VectorXd::Zero(4)), std::invalid_argument);
}

TEST(Floquet, EquilibriumIsNotACycle) {
  // y0 at the equilibrium: the orbit does not move, a status, not a throw.
  const PlanarNormalForm f(0.3, -1.0, 0.0, 2.0, 0.0);
  const FloquetResult r = floquet_multipliers(f, Eigen::Vector2d::Zero(), 1.0);
  EXPECT_EQ(r.status, Status::InvalidInput);
}

}  // namespace
}  // namespace whirl
