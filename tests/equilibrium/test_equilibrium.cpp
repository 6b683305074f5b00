// Static equilibrium (docs/method.md section 2): the brake's equilibrium against the
// independent reference residual of brake_reference.hpp and docs/model.md's interpenetration,
// a hardening spring against its Cardano root (direct Newton, a bad start, load
// stepping), and the failure paths (a softening law whose load path folds, bad options).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "model/brake_reference.hpp"
#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/hopf.hpp"
#include "whirl/model.hpp"

namespace {

using namespace whirl_test;

whirl::Model brake() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
}

// The residual of the reference (its own matrices and a fine quadrature) at the library's
// equilibrium, relative to the load: the quadrature agrees with the exact integrals to
// ~1e-15 of the forces, the library converges to 1e-12 of them; 1e-10 leaves margin.
constexpr double kReferenceResidual = 1e-10;

TEST(Equilibrium, BrakeAt10BarSatisfiesTheReferenceResidual) {
  const whirl::Model model = brake();
  const whirl::MechanicalSystem s = model.assemble();
  const whirl::EquilibriumResult r = whirl::solve_equilibrium(s);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.status, whirl::Status::Converged);
  EXPECT_GT(r.iterations, 0);
  EXPECT_TRUE(r.q.allFinite());
  BrakeParameters p;  // mu = 0.3, the model's default
  ASSERT_DOUBLE_EQ(model.parameter("mu"), p.mu);
  const double F = brake_hydraulic_force(p);
  EXPECT_LE(brake_reference_residual(p, r.q).norm(), kReferenceResidual * F);
  EXPECT_NEAR(r.residual_norm, s.static_residual(r.q).norm(), 1e-300 + 1e-12 * F);
  EXPECT_LE(r.residual_norm, 1e-10 * F);
  // docs/model.md: the interpenetration xs - xr is 1.128e-4 m at 10 bar (4 digits: +- 5e-8 m)
  EXPECT_NEAR(r.q[xs] - r.q[xr], 1.128e-4, 5e-8);
  // the stator is pressed onto the rotor, which rests on K_rr: K_rr xr = F_X to within the
  // shaft coupling of the tilts (xr is pushed by the contact only)
  const double F_X = -s.nonlinear_force(r.q)[xs];
  EXPECT_NEAR(p.K_rr * r.q[xr], F_X, 1e-9 * F);
  EXPECT_NEAR(F_X, F, 0.01 * F);  // the rod carries ~ K_rod sin^2(alpha) xs, a fraction of a percent
  // friction twists the stator: phis > 0 for mu > 0, held by the rod
  EXPECT_GT(r.q[phis], 0.0);
  EXPECT_FALSE(r.report(s).empty());
}

TEST(Equilibrium, BrakeAtHigherPressureAndOtherFriction) {
  whirl::Model model = brake();
  for (double P : {15e5, 20e5})
    for (double mu : {0.0, 0.4146, 0.8}) {
      model.set("P", P);
      model.set("mu", mu);
      BrakeParameters p;
      p.P = P;
      p.mu = mu;
      const whirl::EquilibriumResult r = whirl::solve_equilibrium(model.assemble());
      ASSERT_TRUE(r.ok()) << "P " << P << " mu " << mu << ": " << r.message;
      EXPECT_LE(brake_reference_residual(p, r.q).norm(), kReferenceResidual * brake_hydraulic_force(p))
          << "P " << P << " mu " << mu;
      // The phis row holds only the rod and the friction torque: K_rod g_phis delta = M_X,
      // so the rod elongation delta = g . q carries exactly the torque of eq. 11
      // (and vanishes without friction).
      const Eigen::VectorXd g = brake_rod_gradient(p);
      const double M_X = brake_contact_closed_form(p, r.q).M_X;
      const double delta = g.dot(r.q);
      EXPECT_NEAR(p.K_rod * g[phis] * delta, M_X, 1e-9 * p.R_o * brake_hydraulic_force(p))
          << "P " << P << " mu " << mu;
      if (mu == 0.0) {
        EXPECT_NEAR(delta, 0.0, 1e-12 * g.cwiseAbs().dot(r.q.cwiseAbs()));
      }
    }
}

TEST(Equilibrium, BrakeFromABadStartReachesTheSameEquilibrium) {
  const whirl::MechanicalSystem s = brake().assemble();
  const whirl::EquilibriumResult reference = whirl::solve_equilibrium(s);
  ASSERT_TRUE(reference.ok()) << reference.message;
  whirl::EquilibriumOptions o;
  Eigen::VectorXd start = Eigen::VectorXd::Constant(kBrakeDofs, 1e-3);  // ten times the gap, every DOF
  start[xr] = -2e-3;  // the discs pressed 3 mm into each other: contact stress ~ 1e4 x the static one
  start[ths] = 2e-3;  // and tilted against each other
  o.initial_guess = start;
  const whirl::EquilibriumResult r = whirl::solve_equilibrium(s, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LE((r.q - reference.q).norm(), 1e-9 * reference.q.norm());
  EXPECT_LE(brake_reference_residual(BrakeParameters{}, r.q).norm(), kReferenceResidual * 3181.0);
}

// A single hardening spring k x + k3 x^3 = F: the root by Cardano's formula
// (one real root since the discriminant is positive for k, k3 > 0), in the form
// x = t - p / (3 t), t = cbrt(-q/2 + d), which avoids the cancellation of
// cbrt(-q/2 + d) + cbrt(-q/2 - d) when F is large.
double cardano(double k, double k3, double F) {
  const double p = k / k3, q = -F / k3;  // x^3 + p x + q = 0
  const double d = std::sqrt(q * q / 4.0 + p * p * p / 27.0);
  const double t = std::cbrt(-q / 2.0 + d);
  const double x = t - p / (3.0 * t);
  return x - (k * x + k3 * x * x * x - F) / (k + 3.0 * k3 * x * x);  // one Newton polish against rounding
}

whirl::Model hardening_spring() {
  return whirl::Model::from_string(R"toml(dofs = [ { name = "x", inertia = 1.0 } ]
[parameters]
k = 1.0
k3 = 1.0
F = 1.0e6
[[spring]]
dofs = ["x"]
stiffness = "k"
[[polynomial_spring]]
dofs = ["x"]
law = [0.0, 0.0, "k3"]
[[load]]
dof = "x"
value = "F"
)toml",
                                   "hardening.toml");
}

TEST(Equilibrium, HardeningSpringMatchesCardano) {
  whirl::Model model = hardening_spring();
  for (double F : {1e-3, 1.0, 1e3, 1e6}) {
    model.set("F", F);
    const whirl::EquilibriumResult r = whirl::solve_equilibrium(model.assemble());
    ASSERT_TRUE(r.ok()) << "F " << F << ": " << r.message;
    const double x = cardano(1.0, 1.0, F);
    EXPECT_NEAR(r.q[0], x, 1e-12 * x) << "F " << F;
    EXPECT_LE(r.residual_norm, 1e-12 * F * 3);
  }
}

/// Solve with an iteration budget one below what the direct Newton needs from q = 0:
/// the direct attempt must fail and load stepping must take over.
whirl::EquilibriumResult solve_with_too_small_a_budget(const whirl::MechanicalSystem& s) {
  const whirl::EquilibriumResult direct = whirl::solve_equilibrium(s);
  EXPECT_TRUE(direct.ok()) << direct.message;
  EXPECT_EQ(direct.load_steps, 0);
  EXPECT_GE(direct.iterations, 2) << "the direct Newton must need more than one step for this test to mean anything";
  whirl::EquilibriumOptions o;
  o.max_iterations = direct.iterations - 1;
  return whirl::solve_equilibrium(s, o);
}

TEST(Equilibrium, LoadSteppingWhenTheDirectNewtonCannotConverge) {
  // x^3 + x = 1e6 (x = 99.99...) from x = 0.
  const whirl::EquilibriumResult r = solve_with_too_small_a_budget(hardening_spring().assemble());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.load_steps, 0);
  const double x = cardano(1.0, 1.0, 1e6);
  EXPECT_NEAR(r.q[0], x, 1e-12 * x);
  // and the brake
  const whirl::EquilibriumResult rb = solve_with_too_small_a_budget(brake().assemble());
  ASSERT_TRUE(rb.ok()) << rb.message;
  EXPECT_GT(rb.load_steps, 0);
  EXPECT_LE(brake_reference_residual(BrakeParameters{}, rb.q).norm(), kReferenceResidual * 3181.0);
}

TEST(Equilibrium, SofteningContactWithoutEquilibriumFails) {
  // A softening contact N = K1 x - K2s x^2 carries at most F_max = A2 K1^2 / (4 K2s) in
  // compression (and tilts only lower F_X: the rho^2 term of eq. 9 is -(A4/4) rho^2 K2s):
  // with K2s = 4.8e12 that is 180 N < the 3181 N load, so no equilibrium exists at all.
  // The solver must say so - a status that is not Converged, a message, finite numbers -
  // not NaN and not a fake solution. (A cubic N = K1 x - K3 x^3 is no such case: x^3
  // terms always have a real root, on the far side of the fold at x < 0.)
  const std::string text = R"toml(dofs = [
  { name = "xs", inertia = 5.0 }, { name = "ths", inertia = 0.28 }, { name = "pss", inertia = 0.28 },
  { name = "xr", inertia = 5.0 }, { name = "thr", inertia = 0.35 }, { name = "psr", inertia = 0.35 },
]
[parameters]
K1 = 4.6e8
K2s = 4.8e12
F = 3181.0
[[spring]]
dofs = ["xr"]
stiffness = 1.2e7
[[spring]]
dofs = ["ths"]
stiffness = 2.25e6
[[spring]]
dofs = ["pss"]
stiffness = 2.25e6
[[spring]]
dofs = ["thr"]
stiffness = 2.25e6
[[spring]]
dofs = ["psr"]
stiffness = 2.25e6
[[load]]
dof = "xs"
value = "F"
[[contact]]
inner_radius = 0.024
outer_radius = 0.076
law = ["K1", "-K2s"]
stator = { x = "xs", theta = "ths", psi = "pss" }
rotor = { x = "xr", theta = "thr", psi = "psr" }
)toml";
  whirl::Model model = whirl::Model::from_string(text, "softening.toml");
  const double A2 = kPi * (0.076 * 0.076 - 0.024 * 0.024);
  const double K1 = 4.6e8, K2s = 4.8e12;
  const double F_max = A2 * K1 * K1 / (4.0 * K2s);
  ASSERT_LT(F_max, 3181.0);
  const whirl::EquilibriumResult r = whirl::solve_equilibrium(model.assemble());
  EXPECT_NE(r.status, whirl::Status::Converged);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("not found"), std::string::npos) << r.message;
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(std::isfinite(r.residual_norm));
  EXPECT_GE(r.residual_norm, 0.99 * (3181.0 - F_max));  // |R_xs| >= F - F_max wherever it stopped
  EXPECT_FALSE(r.report(model.assemble()).empty());
  // Below the limit load the same model has an equilibrium: u solves A2 (K1 u - K2s u^2) = F
  // on the stable branch u < K1 / (2 K2s) (the smaller root of the quadratic).
  model.set("F", 0.5 * F_max);
  const whirl::EquilibriumResult ok = whirl::solve_equilibrium(model.assemble());
  ASSERT_TRUE(ok.ok()) << ok.message;
  const double u = ok.q[0] - ok.q[3];
  const double u_ref = 2.0 * (0.5 * F_max / A2) / (K1 + std::sqrt(K1 * K1 - 4.0 * K2s * 0.5 * F_max / A2));
  EXPECT_NEAR(u, u_ref, 1e-10 * u_ref);
  EXPECT_NEAR(ok.q[3], 0.5 * F_max / 1.2e7, 1e-10 * ok.q[3]);  // the rotor rests on its spring
}

TEST(Equilibrium, SofteningSpringWithoutRootFailsWithoutNaN) {
  // x - x^2 = F has no real root for F > 1/4.
  const whirl::Model model = whirl::Model::from_string(R"toml(dofs = [ { name = "x", inertia = 1.0 } ]
[parameters]
F = 1.0
[[polynomial_spring]]
dofs = ["x"]
law = [1.0, -1.0]
[[load]]
dof = "x"
value = "F"
)toml",
                                                       "softening-spring.toml");
  const whirl::EquilibriumResult r = whirl::solve_equilibrium(model.assemble());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.status, whirl::Status::Converged);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(r.q.allFinite());
  EXPECT_TRUE(std::isfinite(r.residual_norm));
  EXPECT_GE(r.residual_norm, 0.75 - 1e-12);  // min over x of |x - x^2 - 1| = 3/4
}

TEST(Equilibrium, ContactInTensionIsInvalidInputEverywhere) {
  // A negative pressure pulls the discs apart: the permanent-contact model does not
  // apply. This ran silently (eigen, hopf) with the discs in tension before.
  whirl::Model model = brake();
  model.set("P", -1e6);
  const whirl::EquilibriumResult eq = whirl::solve_equilibrium(model.assemble());
  EXPECT_EQ(eq.status, whirl::Status::InvalidInput);
  EXPECT_NE(eq.message.find("tension"), std::string::npos) << eq.message;
  EXPECT_THROW((void)whirl::linearise(model), std::invalid_argument);
  // every scan that meets it reports invalid input, not "not found"
  EXPECT_THROW((void)whirl::find_hopf(model, {}), std::invalid_argument);
  whirl::SweepOptions so;
  so.from = 0.3, so.to = 0.5, so.steps = 3;
  EXPECT_THROW((void)whirl::sweep(model, so), std::invalid_argument);
  model.set("P", 0.0);  // no load: the discs just touch, a valid (if trivial) equilibrium
  EXPECT_TRUE(whirl::solve_equilibrium(model.assemble()).ok());
}

TEST(Equilibrium, InvalidOptionsThrow) {
  const whirl::MechanicalSystem s = hardening_spring().assemble();
  whirl::EquilibriumOptions tolerance;
  tolerance.residual_tolerance = 0.0;
  EXPECT_THROW((void)whirl::solve_equilibrium(s, tolerance), std::invalid_argument);
  whirl::EquilibriumOptions iterations;
  iterations.max_iterations = 0;
  EXPECT_THROW((void)whirl::solve_equilibrium(s, iterations), std::invalid_argument);
  whirl::EquilibriumOptions steps;
  steps.max_load_steps = 0;
  EXPECT_THROW((void)whirl::solve_equilibrium(s, steps), std::invalid_argument);
  whirl::EquilibriumOptions o;
  o.initial_guess = Eigen::VectorXd::Zero(3);
  try {
    (void)whirl::solve_equilibrium(s, o);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("3 entries"), std::string::npos) << e.what();
  }
}

TEST(Equilibrium, UnloadedLinearModelStaysAtZero) {
  const whirl::Model model = whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
  const whirl::EquilibriumResult r = whirl::solve_equilibrium(model.assemble());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.q.norm(), 0.0);
  EXPECT_EQ(r.load_steps, 0);
}

}  // namespace
