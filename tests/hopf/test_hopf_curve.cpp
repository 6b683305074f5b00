// The Hopf curve and its generalised Hopf points against exact answers on the
// two-DOF model with cubic and quintic springs: its linear part does not depend
// on k3, so mu0 and omega0 are the closed forms of docs/model.md all along the curve;
// with no quadratic terms c1 is linear in the cubic coefficient k3, so the first
// Lyapunov coefficient changes sign exactly at k3 = 0 (a Bautin point, where the
// quintic term takes over).

#include <gtest/gtest.h>

#include <cmath>

#include "whirl/hopf_curve.hpp"

namespace {

// Brent on Re c1(k3), which is linear: the secant step lands on the root at once.
constexpr double kBautinTolerance = 1e-9;
// mu0 from the Hopf search (parameter_tolerance 1e-14) against the closed form.
constexpr double kHopfTolerance = 1e-10;

whirl::Model two_dof() {
  whirl::Model m = whirl::load_model(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  m.set("k5", 0.4);
  return m;
}

TEST(HopfCurve, GeneralisedHopfPointOfTheTwoDofModelIsAtZeroCubicStiffness) {
  whirl::HopfCurveOptions o;
  o.along = "k3";
  o.from = -0.5;
  o.to = 0.45;  // the grid does not contain 0
  o.steps = 12;
  const whirl::HopfCurveResult r = whirl::hopf_curve(two_dof(), o);
  ASSERT_TRUE(r.ok()) << r.message;
  const double mu0 = (0.25 * 0.25 + 0.05 * 0.05 * 1.25) / (0.3 * 0.3);
  const double f0 = std::sqrt(1.25) / (2 * M_PI);
  ASSERT_EQ(r.points.size(), 12u);
  for (const auto& p : r.points) {
    ASSERT_TRUE(p.lyapunov) << p.message;
    EXPECT_NEAR(p.critical_value, mu0, kHopfTolerance);
    EXPECT_NEAR(p.frequency_hz, f0, 1e-10 * f0);
    // Hardening springs (k3 > 0) limit the cycle: supercritical; softening: subcritical.
    EXPECT_EQ(p.criticality, p.along > 0 ? "supercritical" : "subcritical") << "k3 = " << p.along;
    // c1 is linear in k3 (no quadratic terms): l1 / k3 is one number along the curve.
    EXPECT_NEAR(p.lyapunov->l1 / p.along, r.points.front().lyapunov->l1 / r.points.front().along,
                1e-9 * std::abs(r.points.front().lyapunov->l1 / r.points.front().along));
  }
  ASSERT_EQ(r.generalized_hopf.size(), 1u);
  const whirl::GeneralizedHopf& g = r.generalized_hopf[0];
  EXPECT_TRUE(g.located);
  EXPECT_NEAR(g.along, 0.0, kBautinTolerance);
  EXPECT_NEAR(g.critical_value, mu0, kHopfTolerance);
  EXPECT_EQ(g.subcritical_side, -1);  // subcritical below k3 = 0
}

TEST(HopfCurve, InvalidOptionsAndUnknownParametersThrow) {
  whirl::HopfCurveOptions o;
  o.along = "mu";
  EXPECT_THROW((void)whirl::hopf_curve(two_dof(), o), std::invalid_argument);  // along = parameter
  o.along = "nonexistent";
  EXPECT_THROW((void)whirl::hopf_curve(two_dof(), o), std::invalid_argument);
  o.along = "k3";
  o.steps = 1;
  EXPECT_THROW((void)whirl::hopf_curve(two_dof(), o), std::invalid_argument);
}

TEST(HopfCurve, NoCrossingInTheRangeIsAFailedPointNotAZero) {
  whirl::HopfCurveOptions o;
  o.along = "kc";
  o.from = 0.3;
  o.to = 0.01;  // a weak coupling needs mu0 ~ 1/kc^2: far outside the search range at the end
  o.steps = 4;
  o.hopf.from = 0.05;
  o.hopf.to = 1.5;
  const whirl::HopfCurveResult r = whirl::hopf_curve(two_dof(), o);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.points.size(), 4u);
  EXPECT_TRUE(r.points.front().lyapunov.has_value());
  EXPECT_FALSE(r.points.back().lyapunov.has_value());
  EXPECT_NE(r.points.back().status, whirl::Status::Converged);
}

TEST(HopfCurve, ItsPointsCarryTheCriticalEigenvaluesConditionAndTheNearlyDefectiveOnesAreSingular) {
  // Along the damping c the two modes near their coalescence (Hopf.NearlyCoalescingModesAreFlagged):
  // at c = 1.5e-6 the point is found with a coalescence ratio past the warning (at 1e-6 the
  // other pair is within the centre manifold's 1e-6 |lambda| of the axis), at 1e-9 it is Singular.
  whirl::HopfCurveOptions o;
  o.along = "c";
  o.from = 1.5e-6;
  o.to = 1e-9;
  o.steps = 2;
  const whirl::HopfCurveResult r = whirl::hopf_curve(two_dof(), o);
  ASSERT_EQ(r.points.size(), 2u);
  const whirl::HopfCurvePoint &warned = r.points[0], &singular = r.points[1];
  ASSERT_TRUE(warned.lyapunov.has_value()) << warned.message;
  EXPECT_GT(warned.coalescence, whirl::kCoalescenceWarning);
  EXPECT_LT(warned.coalescence, whirl::kCoalescenceSingular);
  EXPECT_GT(warned.eigenvalue_condition, 1.0);
  EXPECT_NE(r.report().find("warning: two modes nearly coalesce"), std::string::npos) << r.report();
  EXPECT_EQ(singular.status, whirl::Status::Singular);
  EXPECT_FALSE(singular.lyapunov.has_value());
  EXPECT_GT(singular.coalescence, whirl::kCoalescenceSingular);
  EXPECT_NE(singular.message.find("nearly defective"), std::string::npos) << singular.message;
  EXPECT_FALSE(r.ok());
  // the well-separated modes of the default damping: a ratio far below the warning
  const whirl::HopfCurveResult fine = [] {
    whirl::HopfCurveOptions d;
    d.along = "k3";
    d.from = 0.1;
    d.to = 0.2;
    d.steps = 2;
    return whirl::hopf_curve(two_dof(), d);
  }();
  ASSERT_TRUE(fine.ok()) << fine.message;
  EXPECT_LT(fine.points[0].coalescence, 1e-8);
  EXPECT_EQ(fine.report().find("nearly coalesce"), std::string::npos);
}

}  // namespace
