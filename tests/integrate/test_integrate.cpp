// Tests of whirl::integrate (docs/method.md section 11) against independent references:
// closed-form solutions (y' = y^2, the harmonic oscillator, a stiff linear system via
// its eigen-decomposition, the Hopf normal form's radius equation) and the published
// Van der Pol limit cycle. Convergence order in the style of Boost.Odeint.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "whirl/integrate.hpp"

namespace {

using whirl::IntegrationMethod;
using whirl::IntegrationOptions;
using whirl::IntegrationResult;
using whirl::Status;

constexpr double kPi = 3.14159265358979323846;

/// A FirstOrderSystem from two lambdas.
class FunctionSystem final : public whirl::FirstOrderSystem {
 public:
  using Rhs = std::function<void(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd>)>;
  using Jac = std::function<void(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::MatrixXd>)>;
  FunctionSystem(Eigen::Index n, Rhs rhs, Jac jac) : n_(n), rhs_(std::move(rhs)), jac_(std::move(jac)) {}
  [[nodiscard]] Eigen::Index dimension() const override { return n_; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const override {
    rhs_(y, dydt);
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override {
    jac_(y, jac);
  }

 private:
  Eigen::Index n_;
  Rhs rhs_;
  Jac jac_;
};

// y' = y^2: y(t) = y0 / (1 - y0 t), blows up at t = 1 / y0.
FunctionSystem riccati() {
  return FunctionSystem(
      1, [](const auto& y, auto f) { f[0] = y[0] * y[0]; }, [](const auto& y, auto j) { j(0, 0) = 2.0 * y[0]; });
}

// x'' = -x: (cos t, -sin t) from (1, 0).
FunctionSystem oscillator() {
  return FunctionSystem(
      2,
      [](const auto& y, auto f) {
        f[0] = y[1];
        f[1] = -y[0];
      },
      [](const auto&, auto j) { j << 0.0, 1.0, -1.0, 0.0; });
}

// Van der Pol x'' - eps (1 - x^2) x' + x = 0.
FunctionSystem van_der_pol(double eps) {
  return FunctionSystem(
      2,
      [eps](const auto& y, auto f) {
        f[0] = y[1];
        f[1] = eps * (1.0 - y[0] * y[0]) * y[1] - y[0];
      },
      [eps](const auto& y, auto j) { j << 0.0, 1.0, -2.0 * eps * y[0] * y[1] - 1.0, eps * (1.0 - y[0] * y[0]); });
}

// Hopf normal form: r' = p r - r^3, theta' = w; the cycle has radius sqrt(p).
FunctionSystem hopf_normal_form(double p, double w) {
  return FunctionSystem(
      2,
      [p, w](const auto& y, auto f) {
        const double r2 = y[0] * y[0] + y[1] * y[1];
        f[0] = p * y[0] - w * y[1] - y[0] * r2;
        f[1] = w * y[0] + p * y[1] - y[1] * r2;
      },
      [p, w](const auto& y, auto j) {
        const double x = y[0], v = y[1], r2 = x * x + v * v;
        j << p - r2 - 2 * x * x, -w - 2 * x * v, w - 2 * x * v, p - r2 - 2 * v * v;
      });
}

// Stiff linear y' = A y, A = V diag(-1, -1e5) V^-1.
constexpr double kStiffLambda = -1e5;
Eigen::Matrix2d stiff_v() { return (Eigen::Matrix2d() << 1.0, 1.0, 1.0, 2.0).finished(); }
Eigen::Matrix2d stiff_matrix() {
  const Eigen::Matrix2d v = stiff_v();
  return v * Eigen::Vector2d(-1.0, kStiffLambda).asDiagonal() * v.inverse();
}
FunctionSystem stiff_linear() {
  const Eigen::Matrix2d a = stiff_matrix();
  return FunctionSystem(
      2, [a](const auto& y, auto f) { f = a * y; }, [a](const auto&, auto j) { j = a; });
}
Eigen::Vector2d stiff_exact(const Eigen::Vector2d& y0, double t) {
  const Eigen::Matrix2d v = stiff_v();
  return v * Eigen::Vector2d(std::exp(-t), std::exp(kStiffLambda * t)).asDiagonal() * v.inverse() * y0;
}

IntegrationOptions quiet(IntegrationMethod method, double t_end, double sample_dt) {
  IntegrationOptions o;
  o.method = method;
  o.t_end_s = t_end;
  o.sample_dt_s = sample_dt;
  o.stop_when_settled = false;
  return o;
}

// ---------------------------------------------------------------------------
// The test systems' analytic Jacobians (CVODE's Newton matrix) against central
// differences, so that a wrong Jacobian cannot hide behind the implicit tests.
// ---------------------------------------------------------------------------
TEST(IntegrateSystems, JacobiansMatchFiniteDifferences) {
  constexpr double kStep = 1e-6;    // central differences: truncation ~1e-12, rounding ~1e-10
  constexpr double kTolerance = 1e-7;
  const FunctionSystem systems[] = {riccati(), oscillator(), van_der_pol(1.0), hopf_normal_form(0.3, 2.0),
                                    stiff_linear()};
  for (const auto& s : systems) {
    const Eigen::Index n = s.dimension();
    Eigen::VectorXd y = Eigen::VectorXd::LinSpaced(n, 0.3, 0.9);
    Eigen::MatrixXd jac(n, n), fd(n, n);
    s.jacobian(y, jac);
    Eigen::VectorXd fp(n), fm(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::VectorXd yp = y, ym = y;
      yp[k] += kStep;
      ym[k] -= kStep;
      s.rhs(yp, fp);
      s.rhs(ym, fm);
      fd.col(k) = (fp - fm) / (2 * kStep);
    }
    EXPECT_LE((jac - fd).norm(), kTolerance * std::max(1.0, jac.norm()));
  }
}

// ---------------------------------------------------------------------------
// Names and options
// ---------------------------------------------------------------------------
TEST(IntegrateOptions, MethodNamesRoundTrip) {
  for (auto m : {IntegrationMethod::Rk4, IntegrationMethod::Adaptive, IntegrationMethod::Implicit})
    EXPECT_EQ(whirl::parse_integration_method(whirl::to_string(m)), m);
  EXPECT_EQ(whirl::to_string(IntegrationMethod::Rk4), "rk4");
  EXPECT_EQ(whirl::to_string(IntegrationMethod::Adaptive), "adaptive");
  EXPECT_EQ(whirl::to_string(IntegrationMethod::Implicit), "implicit");
  EXPECT_THROW((void)whirl::parse_integration_method("euler"), std::invalid_argument);
  for (auto t : {whirl::AdaptiveTable::Verner65, whirl::AdaptiveTable::DormandPrince54, whirl::AdaptiveTable::Fehlberg78})
    EXPECT_EQ(whirl::parse_adaptive_table(whirl::to_string(t)), t);
  EXPECT_THROW((void)whirl::parse_adaptive_table("rk45"), std::invalid_argument);
}

// Each bad option throws std::invalid_argument whose message names the field.
TEST(IntegrateOptions, BadOptionsThrowNamingTheField) {
  const FunctionSystem sys = oscillator();
  const Eigen::VectorXd y0 = Eigen::Vector2d(1.0, 0.0);
  auto expect_throw_naming = [&](const IntegrationOptions& o, const std::string& field) {
    try {
      (void)whirl::integrate(sys, y0, o);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const IntegrationOptions good = quiet(IntegrationMethod::Rk4, 1.0, 0.01);
  EXPECT_NO_THROW((void)whirl::integrate(sys, y0, good));
  IntegrationOptions o = good;
  o.step_s = -0.1;
  expect_throw_naming(o, "step_s");
  o = good;
  o.t_end_s = 0.0;
  expect_throw_naming(o, "t_end_s");
  o = good;
  o.t_end_s = -1.0;
  expect_throw_naming(o, "t_end_s");
  o = good;
  o.rtol = 0.0;
  expect_throw_naming(o, "rtol");
  o = good;
  o.rtol = -1e-6;
  expect_throw_naming(o, "rtol");
  o = good;
  o.sample_dt_s = -1.0;
  expect_throw_naming(o, "sample_dt_s");
  o = good;
  o.sample_dt_s = 0.0;  // rk4 with neither a step nor a sampling interval
  expect_throw_naming(o, "step_s");
  o = good;
  o.monitor = {2};
  expect_throw_naming(o, "monitor[0]");
  o = good;
  o.monitor = {-1};
  expect_throw_naming(o, "monitor[0]");
  o = good;
  o.monitor = {0, 0};
  expect_throw_naming(o, "monitor[1]");
  o = good;
  o.settle_periods = 1;
  expect_throw_naming(o, "settle_periods");
  o = good;
  o.settle_tolerance = 0.0;
  expect_throw_naming(o, "settle_tolerance");
  o = good;
  o.measure_periods = 0;
  expect_throw_naming(o, "measure_periods");
  o = good;
  o.amplitude_floor = 1.0;
  expect_throw_naming(o, "amplitude_floor");
  o = good;
  o.max_output_points = 1;
  expect_throw_naming(o, "max_output_points");
  EXPECT_THROW((void)whirl::integrate(sys, Eigen::VectorXd::Zero(3), good), std::invalid_argument);
  const auto r = whirl::integrate(sys, Eigen::Vector2d(std::nan(""), 0.0), good);
  EXPECT_EQ(r.status, Status::InvalidInput);
}

// ---------------------------------------------------------------------------
// Convergence order of RK4 (Boost.Odeint style): halving the step divides the
// global error by 2^4.
// ---------------------------------------------------------------------------
constexpr double kOrderLow = 3.7, kOrderHigh = 4.3;  // the brief's band around p = 4

double rk4_final_error_riccati(double h) {
  // y' = y^2, y(0) = 1/2 over [0, 1]: y(1) = 1 (pole at t = 2, well away).
  IntegrationOptions o = quiet(IntegrationMethod::Rk4, 1.0, h);
  o.step_s = h;
  const auto r = whirl::integrate(riccati(), Eigen::VectorXd::Constant(1, 0.5), o);
  EXPECT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_DOUBLE_EQ(r.t_final_s, 1.0);
  return std::abs(r.final_state[0] - 1.0);
}

TEST(IntegrateRk4, ConvergenceOrderFourOnRiccati) {
  double previous = rk4_final_error_riccati(0.1);
  for (double h : {0.05, 0.025, 0.0125}) {
    const double e = rk4_final_error_riccati(h);
    const double order = std::log2(previous / e);
    EXPECT_GT(order, kOrderLow) << "h = " << h;
    EXPECT_LT(order, kOrderHigh) << "h = " << h;
    previous = e;
  }
}

TEST(IntegrateRk4, ConvergenceOrderFourOnOscillatorIncludingDenseSamples) {
  // The samples between steps come from cubic Hermite interpolation, itself
  // O(h^4): the sampled trajectory converges at order 4 as well.
  auto errors = [](double h) {
    IntegrationOptions o = quiet(IntegrationMethod::Rk4, 10.0, h / 3.0);
    o.step_s = h;
    const auto r = whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o);
    EXPECT_EQ(r.status, Status::Converged) << r.message;
    double sampled = 0.0;
    for (Eigen::Index k = 0; k < r.sample_times.size(); ++k)
      sampled = std::max(sampled, std::abs(r.sample_states(k, 0) - std::cos(r.sample_times[k])));
    return std::pair{std::abs(r.final_state[0] - std::cos(10.0)), sampled};
  };
  auto [end0, dense0] = errors(0.1);
  for (double h : {0.05, 0.025}) {
    const auto [end1, dense1] = errors(h);
    EXPECT_GT(std::log2(end0 / end1), kOrderLow);
    EXPECT_LT(std::log2(end0 / end1), kOrderHigh);
    EXPECT_GT(std::log2(dense0 / dense1), kOrderLow);
    EXPECT_LT(std::log2(dense0 / dense1), kOrderHigh);
    end0 = end1;
    dense0 = dense1;
  }
}

// ---------------------------------------------------------------------------
// Adaptive and implicit: tolerance proportionality and stiffness.
// ---------------------------------------------------------------------------
// Global error <= C rtol. The integrators control the error per step, so over
// the run the local errors add up (and y' = y^2 amplifies them by (y(t)/y(s))^2,
// up to 100 here): C is a run-length constant, not a per-step one. ARKODE's
// explicit pairs stay below ~100 rtol on these problems (Dormand-Prince ~3,
// Fehlberg ~5, Verner ~100 on y' = y^2); CVODE's BDF, whose error estimate is
// cruder, below ~2000 rtol. The constants leave a factor ~2 above that.
constexpr double kExplicitProportionality = 200.0;
constexpr double kImplicitProportionality = 5000.0;

TEST(IntegrateSundials, ErrorScalesWithTolerance) {
  for (auto method : {IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    const double c = method == IntegrationMethod::Adaptive ? kExplicitProportionality : kImplicitProportionality;
    for (auto table : {whirl::AdaptiveTable::Verner65, whirl::AdaptiveTable::DormandPrince54,
                       whirl::AdaptiveTable::Fehlberg78}) {
      if (method == IntegrationMethod::Implicit && table != whirl::AdaptiveTable::Verner65) continue;
      SCOPED_TRACE(std::string(whirl::to_string(method)) + " " + std::string(whirl::to_string(table)));
      double first_oscillator = 0.0, last_oscillator = 0.0, first_riccati = 0.0, last_riccati = 0.0;
      for (double rtol : {1e-5, 1e-7, 1e-9}) {
        IntegrationOptions o = quiet(method, 20.0, 0.05);
        o.adaptive_table = table;
        o.rtol = rtol;
        o.atol = rtol;
        const auto r = whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o);
        ASSERT_EQ(r.status, Status::Converged) << r.message;
        double err = std::hypot(r.final_state[0] - std::cos(20.0), r.final_state[1] + std::sin(20.0));
        for (Eigen::Index k = 0; k < r.sample_times.size(); ++k)
          err = std::max(err, std::abs(r.sample_states(k, 0) - std::cos(r.sample_times[k])));
        EXPECT_LE(err, c * rtol) << "oscillator, rtol " << rtol;
        if (rtol == 1e-5) first_oscillator = err;
        last_oscillator = err;

        // Non-linear: y' = y^2 from 1 to t = 0.9 (y = 10), relative error.
        IntegrationOptions q = quiet(method, 0.9, 0.01);
        q.adaptive_table = table;
        q.rtol = rtol;
        q.atol = rtol;
        const auto s = whirl::integrate(riccati(), Eigen::VectorXd::Constant(1, 1.0), q);
        ASSERT_EQ(s.status, Status::Converged) << s.message;
        const double rel = std::abs(s.final_state[0] - 10.0) / 10.0;
        EXPECT_LE(rel, c * rtol) << "riccati, rtol " << rtol;
        if (rtol == 1e-5) first_riccati = rel;
        last_riccati = rel;
      }
      // Four decades of tolerance buy at least two decades of accuracy.
      EXPECT_GT(first_oscillator / last_oscillator, 100.0);
      EXPECT_GT(first_riccati / last_riccati, 100.0);
    }
  }
}

// Regression: SUNDIALS <= 6.6.2 reuses the last stage of any table with c_s = 1 as
// f(y_{n+1}) (llnl/sundials #311); Verner 8(5)6 then converged at order ~3. With a
// (nearly) fixed step the global error must fall by 2^6 when the step halves.
TEST(IntegrateSundials, VernerTableHasOrderSix) {
  auto error = [](double h) {
    IntegrationOptions o = quiet(IntegrationMethod::Adaptive, 10.0, 10.0);
    o.rtol = 1.0;  // the error test never rejects: the step is max_step_s throughout
    o.atol = 1.0;
    o.initial_step_s = h;
    o.max_step_s = h;
    const auto r = whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o);
    EXPECT_EQ(r.status, Status::Converged) << r.message;
    return std::hypot(r.final_state[0] - std::cos(10.0), r.final_state[1] + std::sin(10.0));
  };
  const double order = std::log2(error(0.2) / error(0.1));
  EXPECT_GT(order, 5.5);
  EXPECT_LT(order, 6.6);
}

TEST(IntegrateSundials, ImplicitSolvesStiffLinearSystemCheaply) {
  const Eigen::Vector2d y0(1.0, 0.5);
  IntegrationOptions o = quiet(IntegrationMethod::Implicit, 10.0, 0.01);
  o.rtol = 1e-8;
  o.atol = 1e-12;
  const auto r = whirl::integrate(stiff_linear(), y0, o);
  ASSERT_EQ(r.status, Status::Converged) << r.message;
  constexpr double kStiffAccuracy = 1e-6;  // relative to |y0|; 100 rtol
  EXPECT_LE((r.final_state - stiff_exact(y0, 10.0)).norm(), kStiffAccuracy * y0.norm());
  for (Eigen::Index k = 1; k < r.sample_times.size(); ++k)
    EXPECT_LE((r.sample_states.row(k).transpose() - stiff_exact(y0, r.sample_times[k])).norm(), kStiffAccuracy);
  EXPECT_GT(r.jacobian_evaluations, 0);
  // An explicit method is stability-limited to h |lambda| <~ 3-4, i.e. >= 2.5e5
  // steps over this span; BDF needs a few hundred.
  const double explicit_steps_lower_bound = 10.0 * std::abs(kStiffLambda) / 4.0;
  EXPECT_LT(static_cast<double>(r.steps), explicit_steps_lower_bound / 100.0) << r.steps;

  // The adaptive explicit method on a shorter span confirms the bound.
  IntegrationOptions e = quiet(IntegrationMethod::Adaptive, 1.0, 0.01);
  e.rtol = 1e-8;
  e.atol = 1e-12;
  const auto re = whirl::integrate(stiff_linear(), y0, e);
  ASSERT_EQ(re.status, Status::Converged) << re.message;
  EXPECT_GT(static_cast<double>(re.steps), 1.0 * std::abs(kStiffLambda) / 10.0);
  EXPECT_GT(re.steps, 20 * r.steps);
  // RK4 beyond its stability limit h |lambda| = 2.785 diverges; just inside it is fine.
  IntegrationOptions k = quiet(IntegrationMethod::Rk4, 0.01, 1e-4);
  k.step_s = 2.9 / std::abs(kStiffLambda);
  EXPECT_EQ(whirl::integrate(stiff_linear(), y0, k).status, Status::Diverged);
  k.step_s = 2.7 / std::abs(kStiffLambda);
  EXPECT_EQ(whirl::integrate(stiff_linear(), y0, k).status, Status::Converged);
}

// ---------------------------------------------------------------------------
// Van der Pol, eps = 1: the limit cycle has half peak-to-peak amplitude of x
// 2.0086198 and period 6.6632869 (published values, e.g. Hairer-Norsett-Wanner,
// Solving ODEs I; Strogatz section 7.5).
// ---------------------------------------------------------------------------
constexpr double kVdpAmplitude = 2.00861986;
constexpr double kVdpPeriod = 6.66328686;
constexpr double kVdpTolerance = 1e-4;  // the brief's requirement, relative

TEST(IntegrateCycle, VanDerPolEveryMethodSettlesOnThePublishedCycle) {
  for (auto method : {IntegrationMethod::Rk4, IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    IntegrationOptions o;
    o.method = method;
    o.t_end_s = 400.0;
    o.sample_dt_s = kVdpPeriod / 200.0;
    o.step_s = 0.01;
    o.rtol = 1e-9;
    o.atol = 1e-11;
    o.settle_tolerance = 1e-6;
    const auto r = whirl::integrate(van_der_pol(1.0), Eigen::Vector2d(0.5, 0.0), o);
    SCOPED_TRACE(whirl::to_string(method));
    ASSERT_EQ(r.status, Status::Converged) << r.message;
    EXPECT_TRUE(r.settled);
    EXPECT_LT(r.t_final_s, o.t_end_s);
    ASSERT_TRUE(r.cycle_measured);
    EXPECT_EQ(r.measured_periods, o.measure_periods);
    const auto& x = r.components[0];
    EXPECT_NEAR(x.half_peak_to_peak / kVdpAmplitude, 1.0, kVdpTolerance);
    EXPECT_NEAR(r.period_s / kVdpPeriod, 1.0, kVdpTolerance);
    EXPECT_NEAR(r.frequency_hz * kVdpPeriod, 1.0, kVdpTolerance);
    // Symmetry y -> -y of the equation: zero mean, max = -min.
    EXPECT_NEAR(x.mean, 0.0, kVdpTolerance);
    EXPECT_NEAR(x.maximum, -x.minimum, 2 * kVdpTolerance * kVdpAmplitude);
    EXPECT_TRUE(r.final_state.allFinite());
    EXPECT_GT(r.steps, 0);
    EXPECT_GT(r.rhs_evaluations, r.steps);
    EXPECT_FALSE(r.report().empty());
  }
}

TEST(IntegrateCycle, MonitorSelectsTheReferenceComponent) {
  IntegrationOptions o;
  o.method = IntegrationMethod::Adaptive;
  o.t_end_s = 400.0;
  o.sample_dt_s = kVdpPeriod / 150.0;
  o.monitor = {0};
  const auto r = whirl::integrate(van_der_pol(1.0), Eigen::Vector2d(2.0, 0.0), o);
  ASSERT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_EQ(r.reference_component, 0);
  // Without a monitor list the largest-amplitude component (the velocity, whose
  // half peak-to-peak is about 2.67 on this cycle) sets the period.
  o.monitor.clear();
  const auto all = whirl::integrate(van_der_pol(1.0), Eigen::Vector2d(2.0, 0.0), o);
  ASSERT_EQ(all.status, Status::Converged) << all.message;
  EXPECT_EQ(all.reference_component, 1);
  EXPECT_NEAR(all.period_s / kVdpPeriod, 1.0, kVdpTolerance);
}

// ---------------------------------------------------------------------------
// Hopf normal form: exact radius r(t)^2 = p / (1 + (p / r0^2 - 1) e^{-2 p t}).
// ---------------------------------------------------------------------------
TEST(IntegrateCycle, HopfNormalFormSettlesToSqrtP) {
  constexpr double p = 0.1, w = 2.0 * kPi;  // period 1 s
  constexpr double r0 = 1e-3;
  for (auto method : {IntegrationMethod::Rk4, IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    SCOPED_TRACE(whirl::to_string(method));
    IntegrationOptions o;
    o.method = method;
    o.t_end_s = 400.0;
    o.sample_dt_s = 1.0 / 160.0;
    o.step_s = 1.0 / 160.0;
    o.rtol = 1e-9;
    o.atol = 1e-12;
    o.settle_tolerance = 1e-6;
    const auto r = whirl::integrate(hopf_normal_form(p, w), Eigen::Vector2d(r0, 0.0), o);
    ASSERT_EQ(r.status, Status::Converged) << r.message;
    ASSERT_TRUE(r.cycle_measured);
    constexpr double kRadiusTolerance = 1e-5;  // ~10 x settle_tolerance: settling plus sampling
    EXPECT_NEAR(r.components[0].half_peak_to_peak / std::sqrt(p), 1.0, kRadiusTolerance);
    EXPECT_NEAR(r.components[1].half_peak_to_peak / std::sqrt(p), 1.0, kRadiusTolerance);
    EXPECT_NEAR(r.period_s, 1.0, 1e-6);
    EXPECT_NEAR(r.components[0].mean, 0.0, 1e-6);
    // The run must not stop before the exact radius is within the tolerance:
    // that is the point of extrapolating the residual drift.
    const double t = r.t_final_s;
    const double r_exact = std::sqrt(p / (1.0 + (p / (r0 * r0) - 1.0) * std::exp(-2.0 * p * t)));
    EXPECT_NEAR(r_exact / std::sqrt(p), 1.0, kRadiusTolerance);

    // Envelope against the exact radius at the middle of each period. Over a
    // period the radius changes by up to p T = 10 %; the half peak-to-peak is the
    // radius at the period's middle to second order in that change.
    constexpr double kEnvelopeTolerance = 0.01;
    ASSERT_GT(r.envelope_times_s.size(), 50u);
    for (std::size_t k = 0; k < r.envelope_times_s.size(); ++k) {
      const double tk = r.envelope_times_s[k];
      const double rk = std::sqrt(p / (1.0 + (p / (r0 * r0) - 1.0) * std::exp(-2.0 * p * tk)));
      EXPECT_NEAR(r.envelope_amplitude[k] / rk, 1.0, kEnvelopeTolerance) << "period " << k;
    }
    // Linear growth rate p: over amplitudes below 0.2 sqrt(p) the exact rate
    // d ln r / dt = p - r^2 lies in [0.96 p, p].
    ASSERT_TRUE(r.growth_rate_per_s.has_value());
    EXPECT_NEAR(*r.growth_rate_per_s / p, 1.0, 0.04);
  }
}

TEST(IntegrateCycle, DecayingOscillationIsNotACycle) {
  IntegrationOptions o;
  o.method = IntegrationMethod::Adaptive;
  o.t_end_s = 30.0;
  o.sample_dt_s = 1.0 / 100.0;
  const auto r = whirl::integrate(hopf_normal_form(-0.1, 2.0 * kPi), Eigen::Vector2d(0.01, 0.0), o);
  EXPECT_EQ(r.status, Status::NotFound) << r.message;
  EXPECT_FALSE(r.settled);
  EXPECT_DOUBLE_EQ(r.t_final_s, 30.0);
  // r' = -0.1 r - r^3 with r <= 0.01: decay rate 0.1 to 1e-3.
  ASSERT_TRUE(r.growth_rate_per_s.has_value());
  EXPECT_NEAR(*r.growth_rate_per_s, -0.1, 1e-3);
}

TEST(IntegrateCycle, NoOscillationAtAnEquilibrium) {
  IntegrationOptions o;
  o.method = IntegrationMethod::Rk4;
  o.t_end_s = 5.0;
  o.step_s = 0.01;
  const auto r = whirl::integrate(van_der_pol(1.0), Eigen::Vector2d::Zero(), o);
  EXPECT_EQ(r.status, Status::NotFound) << r.message;
  EXPECT_FALSE(r.cycle_measured);
}

TEST(IntegrateCycle, NotSettledByTEndIsReported) {
  IntegrationOptions o;
  o.method = IntegrationMethod::Adaptive;
  o.t_end_s = 20.0;  // three periods: too short for settle_periods = 8
  o.sample_dt_s = kVdpPeriod / 100.0;
  const auto r = whirl::integrate(van_der_pol(1.0), Eigen::Vector2d(0.1, 0.0), o);
  EXPECT_EQ(r.status, Status::MaxIterations) << r.message;
  EXPECT_FALSE(r.settled);
  EXPECT_DOUBLE_EQ(r.t_final_s, 20.0);
}

TEST(IntegrateOutput, DecimatedSamplesAreUniformAndAccurate) {
  IntegrationOptions o = quiet(IntegrationMethod::Adaptive, 100.0, 0.001);  // 1e5 samples
  o.rtol = 1e-10;
  o.atol = 1e-12;
  o.max_output_points = 1000;
  int progress_calls = 0;
  o.progress = [&](double t, double t_end) {
    ++progress_calls;
    EXPECT_LE(t, t_end);
  };
  const auto r = whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o);
  ASSERT_EQ(r.status, Status::Converged) << r.message;
  EXPECT_GE(progress_calls, 2);  // at the start and at the end at least
  ASSERT_LE(r.sample_times.size(), 1000);
  ASSERT_GE(r.sample_times.size(), 500);
  ASSERT_EQ(r.sample_states.rows(), r.sample_times.size());
  ASSERT_EQ(r.sample_states.cols(), 2);
  const double spacing = r.sample_times[1] - r.sample_times[0];
  EXPECT_DOUBLE_EQ(r.sample_times[0], 0.0);
  for (Eigen::Index k = 1; k < r.sample_times.size(); ++k) {
    EXPECT_NEAR(r.sample_times[k] - r.sample_times[k - 1], spacing, 1e-9);
    EXPECT_NEAR(r.sample_states(k, 0), std::cos(r.sample_times[k]), 1e-7);
    EXPECT_NEAR(r.sample_states(k, 1), -std::sin(r.sample_times[k]), 1e-7);
  }
  // The harmonic oscillator is a (neutral) cycle: amplitude 1, period 2 pi.
  ASSERT_TRUE(r.cycle_measured);
  EXPECT_NEAR(r.components[0].half_peak_to_peak, 1.0, 1e-6);
  EXPECT_NEAR(r.period_s, 2.0 * kPi, 1e-6);
  EXPECT_NEAR(r.components[1].mean, 0.0, 1e-6);
}

// ---------------------------------------------------------------------------
// Failure paths
// ---------------------------------------------------------------------------
TEST(IntegrateFailure, BlowUpIsDivergedAndNeverNaN) {
  for (auto method : {IntegrationMethod::Rk4, IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    SCOPED_TRACE(whirl::to_string(method));
    IntegrationOptions o;
    o.method = method;
    o.t_end_s = 2.0;
    o.step_s = 1e-3;
    o.sample_dt_s = 1e-3;
    const auto r = whirl::integrate(riccati(), Eigen::VectorXd::Constant(1, 1.0), o);
    EXPECT_EQ(r.status, Status::Diverged) << r.message;
    EXPECT_NE(r.message.find("t = "), std::string::npos) << r.message;
    EXPECT_TRUE(r.final_state.allFinite());
    EXPECT_TRUE(r.sample_states.allFinite());
    // y = 1 / (1 - t) reaches the bound 1e6 at t = 1 - 1e-6; RK4 with h = 1e-3
    // lags the pole by a few steps.
    EXPECT_GT(r.t_final_s, 0.99);
    EXPECT_LT(r.t_final_s, method == IntegrationMethod::Rk4 ? 1.01 : 1.0);
    EXPECT_LE(std::abs(r.final_state[0]), 1e6);
  }
}

TEST(IntegrateFailure, IntegratorFailureNamesTheSundialsFlag) {
  // f is finite only at the initial state: every stage of every step is a
  // (recoverable) right-hand-side failure until the integrator gives up; the
  // status carries the SUNDIALS flag name and the state stays the last good one.
  const FunctionSystem poisoned(
      1, [](const auto& y, auto f) { f[0] = y[0] == 0.0 ? 1.0 : std::nan(""); },
      [](const auto&, auto j) { j(0, 0) = 0.0; });
  for (auto method : {IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    SCOPED_TRACE(whirl::to_string(method));
    IntegrationOptions o = quiet(method, 2.0, 0.01);
    const auto r = whirl::integrate(poisoned, Eigen::VectorXd::Zero(1), o);
    EXPECT_EQ(r.status, Status::Diverged) << r.message;
    EXPECT_TRUE(r.message.find("ARK_") != std::string::npos || r.message.find("CV_") != std::string::npos)
        << r.message;
    EXPECT_TRUE(r.final_state.allFinite());
    EXPECT_EQ(r.final_state[0], 0.0);
    EXPECT_EQ(r.t_final_s, 0.0);
  }
  IntegrationOptions o = quiet(IntegrationMethod::Rk4, 2.0, 0.01);
  const auto r = whirl::integrate(poisoned, Eigen::VectorXd::Zero(1), o);
  EXPECT_EQ(r.status, Status::Diverged) << r.message;
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
}

TEST(IntegrateFailure, StepBudgetIsMaxIterations) {
  IntegrationOptions o = quiet(IntegrationMethod::Rk4, 10.0, 0.01);
  o.max_steps = 100;
  const auto r = whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o);
  EXPECT_EQ(r.status, Status::MaxIterations) << r.message;
  EXPECT_EQ(r.steps, 100);
  EXPECT_NEAR(r.t_final_s, 1.0, 1e-12);
  EXPECT_NEAR(r.final_state[0], std::cos(1.0), 1e-8);
}

TEST(IntegrateFailure, CollapsedStepSizeStopsOnceTheBudgetIsProjectedToRunOut) {
  // 1e-4 s steps to t_end = 1000 s need 1e7 steps, ten times the budget: the run stops after
  // the 10,000 steps that fix the pace, not after the whole budget (the hang of
  // `simulate --perturbation 1e6` with the adaptive and implicit methods).
  IntegrationOptions o = quiet(IntegrationMethod::Rk4, 1000.0, 0.01);
  o.step_s = 1e-4;
  o.max_steps = 1'000'000;
  const auto r = whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o);
  EXPECT_EQ(r.status, Status::MaxIterations) << r.message;
  EXPECT_EQ(r.steps, 10'000);
  EXPECT_NE(r.message.find("step budget would run out"), std::string::npos) << r.message;
  o.max_steps = 20'000'000;  // a budget that suffices: the same pace is left alone
  o.t_end_s = 5.0;
  EXPECT_EQ(whirl::integrate(oscillator(), Eigen::Vector2d(1.0, 0.0), o).steps, 50'000);
}

TEST(IntegrateFailure, ExceptionsFromTheSystemPropagate) {
  const FunctionSystem bad(
      1, [](const auto&, auto) { throw std::runtime_error("model failure"); }, [](const auto&, auto) {});
  for (auto method : {IntegrationMethod::Rk4, IntegrationMethod::Adaptive, IntegrationMethod::Implicit}) {
    IntegrationOptions o = quiet(method, 1.0, 0.01);
    EXPECT_THROW((void)whirl::integrate(bad, Eigen::VectorXd::Zero(1), o), std::runtime_error);
  }
}

}  // namespace
