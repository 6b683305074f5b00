// compute_limit_cycle end to end on the two-DOF mode-coupling model with cubic
// springs (models/two-dof-mode-coupling.toml), against the time integration of the
// full model to a settled cycle (simulate, adaptive ARKODE): the full-system
// harmonic balance to the accuracy the issue asks of it, and the reduced chain,
// which must become exact as mu -> mu0 (its error is O(mu - mu0) by construction).
// The series of this model is odd (cubic springs only), so its SOD Pade [3/2]
// system is singular (errata 15); the reduced chain runs on the series itself.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "whirl/hopf.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/simulate.hpp"

namespace {

using namespace whirl;

Model two_dof() { return Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml"); }

/// Largest relative difference of the DOF amplitudes.
double amplitude_error(const Eigen::VectorXd& a, const Eigen::VectorXd& reference) {
  return ((a - reference).cwiseAbs().array() / reference.cwiseAbs().array()).maxCoeff();
}

/// The settled cycle by time integration at factor * mu0 (growth rate ~0.02 1/s at
/// 1.02 mu0: 6000 s is > 100 e-foldings; the run stops once settled).
SimulationResult integrate(double factor) {
  SimulationOptions o;
  o.factor = factor;
  o.integration.t_end_s = 6000.0;
  return simulate(two_dof(), o);
}

LimitCycleOptions reduced(int order, bool unfold, double factor) {
  LimitCycleOptions o;
  o.method = LimitCycleMethod::Reduced;
  o.order = order;
  o.unfold = unfold;
  o.pade.reset();
  o.factor = factor;
  return o;
}

TEST(LimitCycle, TwoDofFullHarmonicBalanceMatchesTimeIntegration) {
  const SimulationResult sim = integrate(1.02);
  ASSERT_TRUE(sim.settled) << sim.message;
  LimitCycleOptions o;
  o.factor = 1.02;
  const LimitCycleResult hb = compute_limit_cycle(two_dof(), o);
  ASSERT_TRUE(hb.ok()) << hb.message;
  EXPECT_LT(amplitude_error(hb.half_peak_to_peak, sim.half_peak_to_peak), 5e-3);
  EXPECT_NEAR(hb.frequency_hz, sim.frequency_hz, 1e-3 * sim.frequency_hz);
  ASSERT_TRUE(hb.diagnostics.amplitude_change_h_plus_2.has_value());
  EXPECT_LT(*hb.diagnostics.amplitude_change_h_plus_2, 1e-6);  // weakly non-linear: converged in H
  EXPECT_EQ(hb.criticality, "supercritical");
}

TEST(LimitCycle, HarmonicBalanceTimingsSplitIntoBranchCyclesAndFloquet) {
  // The branch's floquet_s once counted only the multipliers taken along the march, and
  // said 0 s while the cycle's own multipliers (inside bisection_s) took 21 s at 10^5 DOFs.
  LimitCycleOptions o;
  o.factor = 1.02;
  const LimitCycleResult hb = compute_limit_cycle(two_dof(), o);
  ASSERT_TRUE(hb.ok()) << hb.message;
  ASSERT_FALSE(hb.cycles.empty());
  ASSERT_TRUE(hb.cycles.front().cycle.floquet_computed) << "the cycle's multipliers were computed";
  const auto& t = hb.timings_s;
  for (const char* part : {"harmonic_balance_branch_s", "harmonic_balance_cycles_s", "harmonic_balance_floquet_s"})
    ASSERT_TRUE(t.count(part)) << part;
  EXPECT_GT(t.at("harmonic_balance_floquet_s"), 0.0);
  EXPECT_GE(t.at("harmonic_balance_cycles_s"), 0.0);
  EXPECT_LE(t.at("harmonic_balance_branch_s") + t.at("harmonic_balance_cycles_s") + t.at("harmonic_balance_floquet_s"),
            t.at("harmonic_balance_s"));
}

TEST(LimitCycle, TwoDofReducedChainConvergesToTheCycleAtTheHopfPoint) {
  // The unfolded m = 3 chain against the integration at 1.02 mu0, then against the
  // full HB closer in: the error falls with mu - mu0.
  const SimulationResult sim = integrate(1.02);
  ASSERT_TRUE(sim.settled) << sim.message;
  const LimitCycleResult far = compute_limit_cycle(two_dof(), reduced(3, true, 1.02));
  ASSERT_TRUE(far.ok()) << far.message;
  const double e_far = amplitude_error(far.half_peak_to_peak, sim.half_peak_to_peak);
  EXPECT_LT(e_far, 0.02);
  EXPECT_NEAR(far.frequency_hz, sim.frequency_hz, 5e-3 * sim.frequency_hz);

  LimitCycleOptions hb;
  hb.factor = 1.005;
  const LimitCycleResult accurate = compute_limit_cycle(two_dof(), hb);
  ASSERT_TRUE(accurate.ok()) << accurate.message;
  const LimitCycleResult near = compute_limit_cycle(two_dof(), reduced(3, true, 1.005));
  ASSERT_TRUE(near.ok()) << near.message;
  const double e_near = amplitude_error(near.half_peak_to_peak, accurate.half_peak_to_peak);
  EXPECT_LT(e_near, e_far / 3.0);
  // The paper's simplified m = 2 form, right at the Hopf point.
  hb.factor = 1.001;
  const LimitCycleResult at = compute_limit_cycle(two_dof(), hb);
  const LimitCycleResult paper = compute_limit_cycle(two_dof(), reduced(2, false, 1.001));
  ASSERT_TRUE(at.ok() && paper.ok()) << at.message << " / " << paper.message;
  EXPECT_LT(amplitude_error(paper.half_peak_to_peak, at.half_peak_to_peak), 0.01);
  EXPECT_NEAR(paper.frequency_hz, at.frequency_hz, 1e-3 * at.frequency_hz);
}

TEST(LimitCycle, AKnownHopfPointGivesTheSameCycle) {
  const Model model = two_dof();
  LimitCycleOptions o = reduced(3, true, 1.02);
  const LimitCycleResult searched = compute_limit_cycle(model, o);
  o.hopf = find_hopf(model);
  const LimitCycleResult given = compute_limit_cycle(model, o);
  ASSERT_TRUE(searched.ok() && given.ok());
  EXPECT_EQ(given.critical_value, searched.critical_value);
  EXPECT_LT(amplitude_error(given.half_peak_to_peak, searched.half_peak_to_peak), 1e-12);
  EXPECT_LT(given.timings_s.at("hopf_s"), searched.timings_s.at("hopf_s"));
  HopfOptions in_k1;
  in_k1.parameter = "k1";
  o.hopf = find_hopf(model, in_k1);  // a Hopf point in another parameter
  EXPECT_THROW((void)compute_limit_cycle(model, o), std::invalid_argument);
}

TEST(LimitCycle, PadeDegreesTakeOnlyTheCanonicalSpelling) {
  const auto pade = whirl::parse_pade("3/2");
  ASSERT_TRUE(pade.has_value());
  EXPECT_EQ(pade->numerator_degree, 3);
  EXPECT_EQ(pade->denominator_degree, 2);
  EXPECT_FALSE(whirl::parse_pade("none").has_value());
  for (const char* bad : {"3/2x", " 3/2", "3 / 2", "3/", "/2", "-3/2", "3", "99999/2", ""})
    EXPECT_THROW((void)whirl::parse_pade(bad), std::invalid_argument) << "'" << bad << "'";
}

TEST(LimitCycle, BelowTheHopfPointThereIsNoCycle) {
  const LimitCycleResult r = compute_limit_cycle(two_dof(), reduced(2, false, 0.95));
  EXPECT_EQ(r.status, Status::NotFound);
  EXPECT_NE(r.message.find("below the Hopf point"), std::string::npos) << r.message;
}

}  // namespace
