// The unilateral law (a polynomial in compression, no force in tension) on a
// one-DOF impact oscillator: a van der Pol oscillator x'' - eps (1 - x^2) x' + x = -N_u(x)
// with a one-sided spring N_u(x) = k_s x for x > 0 (the model file's unilateral
// polynomial spring). The harmonic balance of the full system (AFT evaluates the clamped
// law in time) against the time integration, and against the bilinear oscillator's
// frequency for small eps: half periods pi and pi / sqrt(1 + k_s), w = 2 / (1 + 1/sqrt(1 + k_s)).

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "whirl/continuation.hpp"
#include "whirl/integrate.hpp"
#include "whirl/model.hpp"

namespace {

std::string impact_model(int unilateral) {
  return R"(dofs = [{ name = "x", inertia = "1.0", unit = "m", description = "mass" }]
[model]
name = "impact-oscillator"
description = "one-sided spring"
[parameters]
ks = { value = 3.0, unit = "N/m", description = "stiffness of the stop" }
[[spring]]
dofs = ["x"]
stiffness = 1.0
[[polynomial_spring]]
name = "stop"
dofs = ["x"]
law = ["ks"]
unilateral = )" + std::to_string(unilateral) + "\n";
}

/// The model's system plus the van der Pol damping eps (1 - x^2) x' (the self-excitation).
class ImpactOscillator final : public whirl::ParametrizedSystem {
 public:
  ImpactOscillator(int unilateral, double eps)
      : base_(whirl::Model::from_string(impact_model(unilateral)).assemble()), eps_(eps) {}
  [[nodiscard]] Eigen::Index dimension() const override { return 2; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> d) const override {
    base_.rhs(y, d);
    d[1] += eps_ * (1.0 - y[0] * y[0]) * y[1];
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    base_.jacobian(y, j);
    j(1, 0) += -2.0 * eps_ * y[0] * y[1];
    j(1, 1) += eps_ * (1.0 - y[0] * y[0]);
  }
  void set_parameter(double eps) override { eps_ = eps; }
  [[nodiscard]] double parameter() const override { return eps_; }

 private:
  whirl::StateSpaceSystem base_;
  double eps_;
};

whirl::BranchPoint harmonic_balance(ImpactOscillator& osc, double omega_guess) {
  whirl::ContinuationOptions o;
  o.harmonics = 40;
  o.floquet = true;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(2, 2 * o.harmonics + 1);
  c(0, 1) = 2.0;
  c(1, 2) = -2.0 * omega_guess;
  const auto cycle = whirl::solve_cycle(osc, whirl::BranchStart{osc.parameter(), c, omega_guess, 0.0, 0}, o);
  EXPECT_TRUE(cycle.has_value());
  return cycle.value_or(whirl::BranchPoint{});
}

whirl::IntegrationResult integration(const ImpactOscillator& osc) {
  whirl::IntegrationOptions o;
  o.t_end_s = 3000.0;
  o.sample_dt_s = 0.01;
  o.rtol = 1e-11;
  o.atol = 1e-13;
  o.settle_tolerance = 1e-7;
  return whirl::integrate(osc, Eigen::Vector2d(2.0, 0.0), o);
}

TEST(UnilateralContact, ImpactOscillatorCycleAgreesWithTheTimeIntegration) {
  ImpactOscillator osc(1, 0.1);
  const double bilinear = 2.0 / (1.0 + 1.0 / std::sqrt(1.0 + 3.0));  // 4/3
  const whirl::BranchPoint hb = harmonic_balance(osc, bilinear);
  const whirl::IntegrationResult ir = integration(osc);
  ASSERT_TRUE(ir.settled) << ir.message;
  ASSERT_TRUE(ir.cycle_measured);
  EXPECT_NEAR(hb.frequency_hz, ir.frequency_hz, 1e-5 * ir.frequency_hz);
  for (int i = 0; i < 2; ++i)
    EXPECT_NEAR(hb.half_peak_to_peak[i], ir.components[static_cast<std::size_t>(i)].half_peak_to_peak,
                1e-3 * ir.components[static_cast<std::size_t>(i)].half_peak_to_peak)
        << "state " << i;
  // The one-sided stop: the cycle reaches further into tension (x < 0) than into
  // compression, so its mean is negative; the bilinear frequency to O(eps^2).
  EXPECT_LT(hb.coefficients(0, 0), -0.1);
  EXPECT_NEAR(hb.omega_rad_s, bilinear, 0.01 * bilinear);
  EXPECT_TRUE(hb.stable);
}

TEST(UnilateralContact, ThePolynomialLawGivesTheTwoSidedOscillator) {
  // Without the clamp the stop acts on both sides: w = sqrt(1 + k_s) = 2 to O(eps^2).
  ImpactOscillator osc(0, 0.1);
  const whirl::BranchPoint hb = harmonic_balance(osc, 2.0);
  EXPECT_NEAR(hb.omega_rad_s, 2.0, 0.01 * 2.0);
  EXPECT_NEAR(hb.coefficients(0, 0), 0.0, 1e-10);
}

TEST(UnilateralContact, TheJacobianIsTheClampedDerivative) {
  const ImpactOscillator osc(1, 0.1);
  for (const double x : {-0.7, 0.4}) {
    const Eigen::Vector2d y(x, 0.3);
    Eigen::MatrixXd j(2, 2);
    osc.jacobian(y, j);
    const double h = 1e-6;
    Eigen::Vector2d fp, fm;
    osc.rhs(y + Eigen::Vector2d(h, 0.0), fp);
    osc.rhs(y - Eigen::Vector2d(h, 0.0), fm);
    EXPECT_NEAR(j(1, 0), (fp[1] - fm[1]) / (2 * h), 1e-7) << "x = " << x;
  }
}

}  // namespace
