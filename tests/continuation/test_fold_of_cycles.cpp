// The fold of cycles in two parameters: exact on the Bautin normal form, and on the
// bundled brake against the folds that the cycle branch locates by itself.

#include <gtest/gtest.h>

#include <cmath>

#include "normal_forms.hpp"
#include "whirl/fold_of_cycles.hpp"
#include "whirl/model.hpp"

namespace {

using whirl::test::PlanarNormalForm;

// r' = r (p + a r^2 - r^4), theta' = 1 + 0.3 r^2: the Bautin normal form with
// Re c1 = a, Re c2 = -1. For a > 0 the fold of cycles is p = -a^2 / 4, r^2 = a / 2;
// it ends at the generalised Hopf point a = 0.
TEST(FoldOfCycles, FollowsTheExactFoldOfTheBautinNormalFormToTheGeneralisedHopfPoint) {
  PlanarNormalForm nf(-0.24, 1.0, -1.0, 1.0, 0.3);
  whirl::FoldOfCyclesOptions o;
  o.harmonics = 3;
  o.min_relative_amplitude = 0.02;  // ends where sqrt(a) < 0.02, a < 4e-4
  // The start is off the fold (p = -0.24, r^2 = 0.45 instead of -0.25, 0.5).
  const whirl::BranchStart start{-0.24, nf.cycle(0.45, 3), nf.omega(0.45), 0.0, -1};
  const whirl::FoldOfCyclesResult r = whirl::continue_fold_of_cycles(nf, start, 0.0, 2.0, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.lower_end, "generalized-hopf");
  EXPECT_EQ(r.upper_end, "bound");
  ASSERT_GE(r.points.size(), 10u);
  EXPECT_DOUBLE_EQ(r.points.back().along, 2.0);
  EXPECT_LT(r.points.front().along, 1e-3);
  for (const auto& pt : r.points) {
    const double a = pt.along, s = a / 2.0;
    EXPECT_NEAR(pt.value, -a * a / 4.0, 1e-9) << "a = " << a;
    EXPECT_NEAR(pt.half_peak_to_peak[0], std::sqrt(s), 1e-8) << "a = " << a;
    EXPECT_NEAR(pt.omega_rad_s, nf.omega(s), 1e-9) << "a = " << a;
    // Quadratic convergence (the gradient of g is right) away from the degenerate end.
    if (a > 0.1) {
      EXPECT_LE(pt.newton_iterations, 5) << "a = " << a;
    }
  }
}

// The bundled brake: the curve from the generalised Hopf point in P (located by
// Brent on Re c1 of the centre manifold) against the fold that the cycle branch
// locates by its own root solve at the end of the range.
TEST(FoldOfCycles, BrakeCurveMeetsTheGeneralisedHopfPointAndTheBranchFold) {
  const whirl::Model brake = whirl::load_model(WHIRL_TEST_MODELS_DIR "/brake-sinou2004.toml");
  whirl::FoldOfCyclesOptions o;
  o.from = 1.7e6;
  o.to = 2.2e6;
  o.hopf_steps = 6;
  const whirl::FoldOfCyclesResult r = whirl::fold_of_cycles(brake, o);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(r.hopf_curve.has_value());
  ASSERT_EQ(r.hopf_curve->generalized_hopf.size(), 1u);
  const whirl::GeneralizedHopf& gh = r.hopf_curve->generalized_hopf.front();
  EXPECT_EQ(r.lower_end, "generalized-hopf");
  EXPECT_EQ(r.upper_end, "bound");
  // The amplitude at the fold grows as sqrt(P - P_GH): at 0.15 of the start's, P - P_GH
  // is about 2 % of (P_start - P_GH) = 1.7e5 Pa.
  EXPECT_GT(r.points.front().along, gh.along);
  EXPECT_LT(r.points.front().along - gh.along, 1e4);
  EXPECT_NEAR(r.points.front().value, gh.critical_value, 3e-6 * gh.critical_value);
  // Below the Hopf point all along (subcritical: the fold is on the stable side).
  for (const auto& pt : r.points) EXPECT_LT(pt.value, gh.critical_value + 0.01);
  EXPECT_DOUBLE_EQ(r.points.back().along, 2.2e6);
  whirl::Model at_end = brake;
  at_end.set("P", 2.2e6);
  whirl::ContinuationOptions co;
  co.to_factor = 1.01;
  co.check_factors.clear();
  co.compare_reduced = false;
  co.floquet = false;
  co.bifurcation_tolerance = 1e-7;
  const whirl::BranchResult branch = whirl::continue_limit_cycle(at_end, co);
  ASSERT_FALSE(branch.bifurcations.empty()) << branch.message;
  EXPECT_EQ(branch.bifurcations.front().type, "fold");
  EXPECT_TRUE(branch.bifurcations.front().located);
  EXPECT_NEAR(r.points.back().value, branch.bifurcations.front().value, 1e-8 * r.points.back().value);
  EXPECT_LT(r.points.back().value, branch.critical_value);
}

TEST(FoldOfCycles, RejectsAStartOutsideTheRange) {
  PlanarNormalForm nf(-0.25, 1.0, -1.0, 1.0, 0.0);
  const whirl::BranchStart start{-0.25, nf.cycle(0.5, 3), 1.0, 0.0, -1};
  whirl::FoldOfCyclesOptions o;
  o.harmonics = 3;
  EXPECT_THROW((void)whirl::continue_fold_of_cycles(nf, start, 2.0, 3.0, o), std::invalid_argument);
  o.initial_step = 0.0;
  EXPECT_THROW((void)whirl::continue_fold_of_cycles(nf, start, 0.0, 3.0, o), std::invalid_argument);
}

}  // namespace
