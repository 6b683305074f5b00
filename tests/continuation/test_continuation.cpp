// Pseudo-arclength continuation of cycle branches: a known fold (planar normal
// form with quintic saturation), the supercritical two-DOF model against time
// integration, and the failure paths.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "normal_forms.hpp"
#include "whirl/continuation.hpp"
#include "whirl/hopf.hpp"
#include "whirl/integrate.hpp"
#include "whirl/model.hpp"

namespace whirl {
namespace {

using test::PlanarNormalForm;

constexpr double kFoldTol = 1e-3;       // the brief's requirement on the fold's p (bisection goes to 1e-5)
constexpr double kExactCycleTol = 1e-8; // the circle is exact in HB: only Newton's tolerance remains
constexpr double kMultiplierTol = 1e-6; // collocation on 1024 steps (the monodromy at rtol 1e-10 elsewhere)
constexpr double kAmplitudeTol = 0.01;  // branch versus an independent time integration (brief: 1 %)

TEST(Continuation, PassesTheFoldOfTheSubcriticalNormalForm) {
  // r' = r (p + r^2 - r^4), theta' = 1 + 0.4 r^2: starting on the inner (unstable)
  // cycle at p = -0.1 towards decreasing p, the branch turns at p = -1/4, r^2 = 1/2
  // and comes back along the outer (stable) cycle.
  PlanarNormalForm f(-0.1, 1.0, -1.0, 1.0, 0.4);
  const double s0 = 0.5 * (1.0 - std::sqrt(1.0 - 0.4));
  BranchStart start;
  start.value = -0.1;
  start.coefficients = f.cycle(s0, 7);
  start.coefficients(0, 1) *= 1.02;  // slightly off, to exercise the initial solve
  start.omega_rad_s = f.omega(s0);
  start.direction = -1.0;
  ContinuationOptions o;
  o.parameter_scale = 0.25;
  o.check_values.clear();
  o.floquet_options.collocation_steps = 256;  // collocation error ~1e-10 (the automatic 48 steps: 1e-7)
  const BranchResult r = continue_branch(f, start, -0.5, 0.2, o);
  ASSERT_EQ(r.status, Status::Converged) << r.message << '\n' << r.report();
  ASSERT_GE(r.points.size(), 5u);
  EXPECT_NEAR(r.points.back().value, 0.2, 1e-12);  // ends on the bound
  // Every point on the exact branch p = s^2 - s with the exact frequency and multiplier.
  for (const BranchPoint& p : r.points) {
    const double s = p.half_peak_to_peak[0] * p.half_peak_to_peak[0];
    EXPECT_NEAR(p.value, s * s - s, kExactCycleTol) << "at p = " << p.value;
    EXPECT_NEAR(p.omega_rad_s, f.omega(s), kExactCycleTol);
    ASSERT_TRUE(p.floquet_computed);
    EXPECT_LT(p.trivial_error, kMultiplierTol);
    const Eigen::Index other = 1 - p.trivial_index;
    EXPECT_NEAR(p.floquet_moduli[other], f.multiplier(s), kMultiplierTol * std::max(1.0, f.multiplier(s)));
    if (std::abs(s - 0.5) > 0.01) {
      EXPECT_EQ(p.stable, s > 0.5) << "s = " << s;
    }
  }
  ASSERT_EQ(r.bifurcations.size(), 1u) << r.report();
  const Bifurcation& b = r.bifurcations[0];
  EXPECT_EQ(b.type, "fold");
  EXPECT_TRUE(b.located);
  EXPECT_NEAR(b.value, -0.25, kFoldTol * 0.25);
  EXPECT_NEAR(b.half_peak_to_peak[0], std::sqrt(0.5), 1e-3);
}

TEST(Continuation, TwoDofBranchMatchesTimeIntegration) {
  const Model model = Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  ContinuationOptions o;
  o.to_factor = 1.12;
  o.check_factors = {1.05, 1.1};
  o.compare_reduced = false;
  const BranchResult r = continue_limit_cycle(model, o);
  ASSERT_EQ(r.status, Status::Converged) << r.message << '\n' << r.report();
  // Exact Hopf point (docs/model.md): mu0 = (((k1 - k2)/2)^2 + c^2 (k1 + k2)/2) / kc^2.
  const double mu0 = (0.25 * 0.25 + 0.05 * 0.05 * 1.25) / (0.3 * 0.3);
  EXPECT_NEAR(r.critical_value, mu0, 1e-10);
  EXPECT_NEAR(r.points.back().value, 1.12 * mu0, 1e-12);
  EXPECT_TRUE(r.bifurcations.empty()) << r.report();
  // The model's linear split reaches the Newton matrices through ModelFamily: every
  // factorisation is condensed onto the two cubic springs' inputs.
  EXPECT_GT(r.factorisations, 0);
  EXPECT_EQ(r.dense_factorisations, 0);
  for (const BranchPoint& p : r.points) {
    ASSERT_TRUE(p.floquet_computed);
    EXPECT_TRUE(p.stable) << "at mu = " << p.value;
    EXPECT_LT(p.trivial_error, kMultiplierTol) << "at mu = " << p.value;
  }
  ASSERT_EQ(r.checks.size(), 2u);
  // An independent integration, from a small kick off the equilibrium (q = 0).
  for (const BranchCheck& c : r.checks) {
    Model m = model;
    m.set("mu", c.value);
    const StateSpaceSystem sys(m.assemble());
    IntegrationOptions io;
    io.t_end_s = 2e4;
    io.sample_dt_s = 0.05;
    io.rtol = 1e-10;
    io.atol = 1e-12;
    io.settle_tolerance = 1e-6;
    io.monitor = {0, 1};
    io.max_output_points = 0;
    const IntegrationResult ir = integrate(sys, Eigen::Vector4d(0.05, 0.0, 0.0, 0.0), io);
    ASSERT_EQ(ir.status, Status::Converged) << ir.message;
    for (int k = 0; k < 2; ++k)
      EXPECT_NEAR(c.branch_half_peak_to_peak[k], ir.components[static_cast<std::size_t>(k)].half_peak_to_peak,
                  kAmplitudeTol * ir.components[static_cast<std::size_t>(k)].half_peak_to_peak)
          << "DOF " << k << " at mu = " << c.value;
    EXPECT_NEAR(c.branch_frequency_hz, ir.frequency_hz, 1e-4 * ir.frequency_hz);
    // The library's own check (started on the cycle) agrees too.
    EXPECT_EQ(c.status, Status::Converged) << c.message;
    EXPECT_LT(c.max_relative_difference, kAmplitudeTol);
  }
  // docs/model.md: x1 half peak-to-peak about 0.33 at 1.05 mu0 and 0.51 at 1.1 mu0 ("about": 5 %).
  EXPECT_NEAR(r.checks[0].branch_half_peak_to_peak[0], 0.33, 0.05 * 0.33);
  EXPECT_NEAR(r.checks[1].branch_half_peak_to_peak[0], 0.51, 0.05 * 0.51);
}

/// Integrate the two-DOF model from y0 until t_end_s: the last samples' largest |x1|.
double final_amplitude(const StateSpaceSystem& sys, const Eigen::VectorXd& y0, IntegrationResult* out = nullptr) {
  IntegrationOptions io;
  io.t_end_s = 4000.0;
  io.sample_dt_s = 0.05;
  io.rtol = 1e-10;
  io.atol = 1e-12;
  io.settle_tolerance = 1e-7;
  io.monitor = {0, 1};
  io.stop_when_settled = out != nullptr;
  const IntegrationResult ir = integrate(sys, y0, io);
  if (out) *out = ir;
  const Eigen::Index k = ir.sample_states.rows();
  return ir.sample_states.col(0).tail(std::min<Eigen::Index>(k, 500)).cwiseAbs().maxCoeff();
}

// k3 < 0 < k5: a subcritical Hopf point. Just below mu0 the stable equilibrium, a
// small unstable cycle and a large stable one coexist; the unstable cycle separates
// the motions that decay from those that grow onto the large cycle.
/// The two-DOF model with k3 < 0 < k5 (a subcritical Hopf point, a fold below it) and the
/// options of a branch past the fold that solves the cycles at 0.98 mu0.
std::pair<Model, ContinuationOptions> subcritical_two_dof() {
  Model model = Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  model.set("k3", -0.5);
  model.set("k5", 1.0);
  ContinuationOptions o;
  o.to_factor = 1.001;
  o.check_factors.clear();
  o.compare_reduced = false;
  o.cycle_factors = {0.98};
  return {model, o};
}

TEST(Continuation, SubcriticalTwoDofUnstableCycleSeparatesDecayFromSquealInTheIntegration) {
  auto [model, o] = subcritical_two_dof();
  const BranchResult r = continue_limit_cycle(model, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.criticality, "subcritical");
  ASSERT_EQ(r.bifurcations.size(), 1u);
  EXPECT_EQ(r.bifurcations[0].type, "fold");
  EXPECT_LT(r.bifurcations[0].value, 0.98 * r.critical_value);
  ASSERT_EQ(r.cycles.size(), 2u);
  const BranchPoint& small = r.cycles[0].cycle;
  const BranchPoint& large = r.cycles[1].cycle;
  EXPECT_FALSE(small.stable);
  EXPECT_EQ(small.instability, "fold");
  EXPECT_TRUE(large.stable);
  EXPECT_LT(small.half_peak_to_peak[0], large.half_peak_to_peak[0]);
  model.set("mu", 0.98 * r.critical_value);
  const StateSpaceSystem sys(model.assemble());
  const Eigen::VectorXd y = small.initial_state();  // the equilibrium is q = 0
  EXPECT_LT(final_amplitude(sys, 0.9 * y), 1e-3 * small.half_peak_to_peak[0]);
  IntegrationResult grown;
  final_amplitude(sys, 1.1 * y, &grown);
  ASSERT_TRUE(grown.settled) << grown.message;
  for (int k = 0; k < 2; ++k)
    EXPECT_NEAR(grown.components[static_cast<std::size_t>(k)].half_peak_to_peak, large.half_peak_to_peak[k],
                1e-3 * large.half_peak_to_peak[k])
        << "DOF " << k;
  EXPECT_NEAR(grown.frequency_hz, large.frequency_hz, 1e-5 * large.frequency_hz);
}

// limit-cycle computes the multipliers only at its cycles (floquet_along = false): the
// cycles, their stability and the fold (found on the tangent) are those of the full run.
TEST(Continuation, FloquetOnlyAtTheCyclesGivesTheSameCyclesAndFold) {
  auto [model, o] = subcritical_two_dof();
  const BranchResult all = continue_limit_cycle(model, o);
  o.floquet_along = false;
  const BranchResult cycles_only = continue_limit_cycle(model, o);
  ASSERT_TRUE(all.ok() && cycles_only.ok()) << cycles_only.message;
  for (const auto& p : cycles_only.points) EXPECT_FALSE(p.floquet_computed);
  ASSERT_EQ(cycles_only.bifurcations.size(), 1u);
  EXPECT_EQ(cycles_only.bifurcations[0].type, "fold");
  EXPECT_NEAR(cycles_only.bifurcations[0].value, all.bifurcations[0].value, 1e-4 * all.critical_value);
  ASSERT_EQ(cycles_only.cycles.size(), all.cycles.size());
  for (std::size_t k = 0; k < all.cycles.size(); ++k) {
    const BranchPoint& a = all.cycles[k].cycle;
    const BranchPoint& b = cycles_only.cycles[k].cycle;
    ASSERT_TRUE(b.floquet_computed);
    EXPECT_EQ(a.stable, b.stable);
    EXPECT_EQ(a.instability, b.instability);
    for (Eigen::Index i = 0; i < a.half_peak_to_peak.size(); ++i)
      EXPECT_NEAR(b.half_peak_to_peak[i], a.half_peak_to_peak[i], kExactCycleTol * a.half_peak_to_peak[i]);
  }
  EXPECT_LT(cycles_only.floquet_evaluations, all.floquet_evaluations);
}

TEST(Continuation, HillAndMonodromyGiveTheSameStabilityOnTheBranch) {
  const Model model = Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  ContinuationOptions o;
  o.to_factor = 1.06;
  o.check_factors.clear();
  o.floquet_method = FloquetMethod::Hill;
  const BranchResult hill = continue_limit_cycle(model, o);
  ASSERT_EQ(hill.status, Status::Converged) << hill.message;
  ModelFamily fam(model, "mu");
  for (const BranchPoint& p : hill.points) {
    fam.set_parameter(p.value);
    const FloquetResult m = floquet_multipliers(fam, p.initial_state(), p.period_s);
    ASSERT_EQ(m.status, Status::Converged);
    EXPECT_EQ(m.stable, p.stable);
    double hill_max = 0.0;
    for (Eigen::Index k = 0; k < p.floquet_moduli.size(); ++k)
      if (k != p.trivial_index) hill_max = std::max(hill_max, p.floquet_moduli[k]);
    EXPECT_NEAR(m.max_nontrivial_modulus, hill_max, 1e-6);
    EXPECT_LT(p.trivial_error, 1e-6);
  }
}

TEST(ModelFamily, ReturningToAParameterValueGivesTheSystemAssembledThere) {
  // The family keeps the two systems assembled before (a central difference in p comes
  // back to p): each value must give the system of a fresh assembly, and a change of the
  // second parameter must not bring back one assembled at the former value.
  const Model model = Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  ModelFamily family(model, "mu", "kc");
  auto stiffness_at = [&](double mu, double kc) {
    Model m = model;
    m.set("mu", mu);
    m.set("kc", kc);
    return m.assemble().stiffness;
  };
  ASSERT_NE(stiffness_at(0.7, 0.3), stiffness_at(0.9, 0.3));
  ASSERT_NE(stiffness_at(0.7, 0.3), stiffness_at(0.7, 0.6));
  for (const double mu : {0.7, 0.9, 0.5, 0.7, 0.9, 0.7, 0.5}) {
    family.set_parameter(mu);
    EXPECT_EQ(family.system().mechanics().stiffness, stiffness_at(mu, 0.3)) << mu;
  }
  family.set_second_parameter(0.6);
  for (const double mu : {0.9, 0.7, 0.5}) {
    family.set_parameter(mu);
    EXPECT_EQ(family.system().mechanics().stiffness, stiffness_at(mu, 0.6)) << mu;
  }
}

TEST(Continuation, InvalidOptionsAndInputs) {
  ContinuationOptions o;
  o.to_factor = 1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = ContinuationOptions{};
  o.check_factors = {2.0};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = ContinuationOptions{};
  o.initial_step = 1.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = ContinuationOptions{};
  o.check_values.clear();
  PlanarNormalForm f(-0.1, 1.0, -1.0, 1.0, 0.0);
  BranchStart s;
  s.value = 0.5;
  s.coefficients = f.cycle(0.1, 3);
  s.omega_rad_s = 1.0;
  EXPECT_THROW((void)continue_branch(f, s, -0.5, 0.2, o), std::invalid_argument);  // start outside the range
  s.value = -0.1;
  EXPECT_THROW((void)continue_branch(f, s, 0.2, -0.5, o), std::invalid_argument);  // empty range
  s.coefficients = Eigen::MatrixXd::Zero(3, 7);
  EXPECT_THROW((void)continue_branch(f, s, -0.5, 0.2, o), std::invalid_argument);  // wrong dimension
  const Model model = Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  o.parameter = "nonexistent";
  EXPECT_EQ(continue_limit_cycle(model, o).status, Status::InvalidInput);
}

TEST(Continuation, StartOnTheEquilibriumIsAStatus) {
  // A "cycle" of zero amplitude: the starting solve reports NotFound, no throw.
  PlanarNormalForm f(0.3, -1.0, 0.0, 2.0, 0.0);
  BranchStart s;
  s.value = 0.3;
  s.coefficients = Eigen::MatrixXd::Zero(2, 7);
  s.coefficients(0, 1) = 1e-14;
  s.omega_rad_s = 2.0;
  s.phase_coordinate = 0;
  ContinuationOptions o;
  o.check_values.clear();
  const BranchResult r = continue_branch(f, s, 0.0, 1.0, o);
  EXPECT_NE(r.status, Status::Converged);
  EXPECT_TRUE(r.points.empty());
}

}  // namespace
}  // namespace whirl
