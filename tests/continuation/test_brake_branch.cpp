// The bundled brake's cycles: the period doublings of the 10-bar branch confirmed
// by an independent monodromy integration on each side, and the contact diagnostics
// of the cycle against a direct sampling of the contact stress over the annulus.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "whirl/continuation.hpp"
#include "whirl/harmonic_balance.hpp"
#include "whirl/hopf.hpp"
#include "whirl/integrate.hpp"
#include "whirl/limit_cycle.hpp"
#include "whirl/model.hpp"

namespace {

whirl::Model brake() { return whirl::load_model(WHIRL_TEST_MODELS_DIR "/brake-sinou2004.toml"); }

/// Multipliers outside the unit circle of the cycle at p, by the monodromy
/// integration (not the collocation the branch uses).
int unstable_by_monodromy(const whirl::Model& model, const whirl::BranchPoint& near, double p) {
  whirl::ModelFamily family(model, "mu");
  whirl::ContinuationOptions o;
  o.floquet_method = whirl::FloquetMethod::Monodromy;
  const whirl::BranchStart start{p, near.coefficients, near.omega_rad_s, 0.0, -1};
  const auto cycle = whirl::solve_cycle(family, start, o);
  EXPECT_TRUE(cycle && cycle->floquet_computed) << "at mu = " << p;
  return cycle ? cycle->unstable_count : -1;
}

TEST(BrakeBranch, PeriodDoublingsAtTenBarAreConfirmedByTheMonodromyIntegration) {
  const whirl::Model model = brake();
  whirl::ContinuationOptions o;
  o.to_factor = 1.4;
  o.check_factors.clear();
  o.compare_reduced = false;
  const whirl::BranchResult r = whirl::continue_limit_cycle(model, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.criticality, "supercritical");
  int doublings = 0;
  for (const whirl::Bifurcation& b : r.bifurcations) {
    if (b.type != "period-doubling") continue;
    ++doublings;
    EXPECT_TRUE(b.located);
    EXPECT_NEAR(b.multiplier.real(), -1.0, 1e-2) << "at mu = " << b.value;
    EXPECT_NEAR(b.multiplier.imag(), 0.0, 1e-6) << "at mu = " << b.value;
    whirl::BranchPoint at;
    at.coefficients = b.coefficients;
    at.omega_rad_s = b.omega_rad_s;
    const int below = unstable_by_monodromy(model, at, b.value * (1.0 - 2e-3));
    const int above = unstable_by_monodromy(model, at, b.value * (1.0 + 2e-3));
    EXPECT_EQ(std::abs(above - below), 1) << "at mu = " << b.value;
  }
  EXPECT_GE(doublings, 1) << r.report();
}

// 20 bar, subcritical: the branch leaves the Hopf point backwards and meanders. Every
// fold, torus and period-doubling point up to 1.045 mu0 against AUTO-07p on the same
// equations (scripts/reference/auto07p/results.json: labelled LP/TR points, and the
// torus and period doubling that AUTO's test function skips, bisected there on the
// count of multipliers outside the circle), in the order met along the branch.
TEST(BrakeBranch, TwentyBarBifurcationsAreAutoSequence) {
  whirl::Model model = brake();
  model.set("P", 2e6);
  whirl::ContinuationOptions o;
  o.to_factor = 1.045;
  o.check_factors.clear();
  o.compare_reduced = false;
  const whirl::BranchResult r = whirl::continue_limit_cycle(model, o);
  EXPECT_EQ(r.criticality, "subcritical");
  const std::vector<std::pair<std::string, double>> autos{
      {"fold", 0.392052145},           {"neimark-sacker", 0.393803854}, {"neimark-sacker", 0.403861467},
      {"fold", 0.403906150},           {"fold", 0.395132032},           {"period-doubling", 0.400540635},
      {"period-doubling", 0.409641310}};
  ASSERT_EQ(r.bifurcations.size(), autos.size()) << r.report();
  for (std::size_t k = 0; k < autos.size(); ++k) {
    EXPECT_EQ(r.bifurcations[k].type, autos[k].first) << k;
    // AUTO's bisection of the first torus point is the coarsest of these (its bracket: 1e-4).
    const double tol = k == 1 ? 1.5e-4 : 2e-5;
    EXPECT_NEAR(r.bifurcations[k].value, autos[k].second, tol * autos[k].second) << k << ' ' << autos[k].first;
  }
}

/// The least contact stress over the cycle and the annulus, sampled directly: the
/// polynomial law on a 24 x 720 (r, theta) grid at 512 instants.
double sampled_min_stress(const whirl::Model& model, const whirl::LimitCycleResult& c) {
  const whirl::BranchPoint& cyc = c.cycles.front().cycle;
  const Eigen::MatrixXd y = whirl::fourier_to_samples(cyc.coefficients, 512);
  auto dof = [&](const char* n) {
    for (std::size_t i = 0; i < c.dof_names.size(); ++i)
      if (c.dof_names[i] == n) return static_cast<Eigen::Index>(i);
    return Eigen::Index{-1};
  };
  const double k1 = model.parameter("K1"), k2 = model.parameter("K2"), k3 = model.parameter("K3");
  const double ri = model.parameter("R_i"), ro = model.parameter("R_o");
  double least = INFINITY;
  for (Eigen::Index t = 0; t < y.cols(); ++t) {
    const double u = y(dof("xs"), t) - y(dof("xr"), t);
    const double th = y(dof("ths"), t) - y(dof("thr"), t), ps = y(dof("pss"), t) - y(dof("psr"), t);
    for (int a = 0; a < 24; ++a)
      for (int b = 0; b < 720; ++b) {
        const double r = ri + (ro - ri) * a / 23.0, phi = 2 * std::numbers::pi * b / 720.0;
        const double g = u - r * std::sin(phi) * th - r * std::cos(phi) * ps;
        least = std::min(least, g * (k1 + g * (k2 + g * k3)));
      }
  }
  return least;
}

TEST(BrakeCycle, ContactDiagnosticsAgreeWithTheSampledStress) {
  for (const double pressure : {1e6, 2e6}) {
    whirl::Model model = brake();
    model.set("P", pressure);
    whirl::LimitCycleOptions o;
    o.factor = 1.1;
    const whirl::LimitCycleResult c = whirl::compute_limit_cycle(model, o);
    ASSERT_TRUE(c.ok()) << c.message;
    const auto& d = c.diagnostics;
    const double sampled = sampled_min_stress(model, c);
    // The grids (in time here and in the library) miss the extremum by O(h^2): 1e-3 of the static stress.
    EXPECT_NEAR(d.min_contact_stress_pa, sampled, 1e-3 * d.static_contact_stress_pa) << "P = " << pressure;
    EXPECT_EQ(d.contact_lost, sampled < 0.0) << "P = " << pressure;
    EXPECT_DOUBLE_EQ(d.contact_margin, d.min_contact_stress_pa / d.static_contact_stress_pa);
  }
}

// 15 bar, 1.1 mu0: the polynomial cycle separates slightly (margin -0.004). With the
// unilateral law the cycle changes (no pull in tension), and it is an orbit of the
// time integration: started on it, the integration stays on it.
TEST(BrakeCycle, UnilateralCycleIsAnOrbitOfTheTimeIntegration) {
  whirl::Model model = brake();
  model.set("P", 1.5e6);
  whirl::LimitCycleOptions o;
  o.factor = 1.1;
  const whirl::LimitCycleResult polynomial = whirl::compute_limit_cycle(model, o);
  model.set("unilateral", 1.0);
  const whirl::LimitCycleResult unilateral = whirl::compute_limit_cycle(model, o);
  ASSERT_TRUE(polynomial.ok() && unilateral.ok()) << polynomial.message << unilateral.message;
  EXPECT_TRUE(polynomial.diagnostics.contact_lost);
  EXPECT_LT(unilateral.half_peak_to_peak[0], (1.0 - 5e-4) * polynomial.half_peak_to_peak[0]);
  model.set("mu", unilateral.value);
  const whirl::StateSpaceSystem system(model.assemble());
  whirl::IntegrationOptions io;
  io.t_end_s = 0.5;  // 85 periods
  io.sample_dt_s = 1.0 / (128 * unilateral.frequency_hz);
  io.rtol = 1e-10;
  io.atol = 1e-14;
  io.stop_when_settled = false;
  const whirl::IntegrationResult ir = whirl::integrate(system, unilateral.cycles.front().cycle.initial_state(), io);
  ASSERT_TRUE(ir.cycle_measured) << ir.message;
  EXPECT_NEAR(ir.components[0].half_peak_to_peak, unilateral.half_peak_to_peak[0], 2e-4 * unilateral.half_peak_to_peak[0]);
  EXPECT_NEAR(ir.frequency_hz, unilateral.frequency_hz, 1e-5 * unilateral.frequency_hz);
}

TEST(BrakeCycle, TheReducedChainRefusesAUnilateralContact) {
  whirl::Model model = brake();
  model.set("unilateral", 1.0);
  whirl::LimitCycleOptions o;
  o.method = whirl::LimitCycleMethod::Reduced;
  EXPECT_THROW((void)whirl::compute_limit_cycle(model, o), std::invalid_argument);
}

TEST(BrakeCycle, ACentreManifoldThatMissesTheHopfPairIsANumericalFailure) {
  // The start from a Hopf point whose pair the centre manifold does not find on the axis
  // (here the brake's own point, moved by 1 %): the library's numbers disagree, which is a
  // numerical failure (Singular, exit 4), not the caller's invalid input (exit 2).
  const whirl::Model model = brake();
  whirl::HopfResult hopf = whirl::find_hopf(model);
  ASSERT_TRUE(hopf.ok()) << hopf.message;
  hopf.critical_value *= 1.01;
  const whirl::HopfBranchStart start = whirl::hopf_branch_start(model, hopf, 5, 0.01);
  EXPECT_EQ(start.status, whirl::Status::Singular) << start.message;
  EXPECT_NE(start.message.find("centre manifold at the Hopf point"), std::string::npos) << start.message;
}

}  // namespace
