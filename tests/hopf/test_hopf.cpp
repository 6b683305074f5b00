// Hopf bifurcation of the equilibrium (docs/method.md section 4, paper eq. 29) against
// independent references: the two-DOF model's closed form (docs/model.md)
//   mu0 = (((k1 - k2)/2)^2 + c^2 (k1 + k2)/2) / kc^2,  omega0 = sqrt((k1 + k2)/2),
// solved for mu or for c; the transversality against a finite difference of the largest
// real part of lambda^2 + c lambda + s = 0 computed here; the brake's Hopf points
// against docs/model.md's table (a sanity check: the exact cross-check against the Python
// reference is a separate CTest); and the failure paths.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <optional>
#include <stdexcept>
#include <string>

#include "whirl/eigen.hpp"
#include "whirl/equilibrium.hpp"
#include "whirl/hopf.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_eigen.hpp"

namespace {

using cd = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// Brent on sigma(p) to parameter_tolerance = 1e-14 relative; sigma itself is computed
// to ~1e-15 |lambda|, so p0 is good to ~1e-13: the brief's 1e-10 is safe.
constexpr double kHopfTolerance = 1e-10;
// The library's transversality uses a central difference of A with h = 1e-6 p0 (exact
// for A linear in p up to round-off ~1e-10); the test's reference is a central
// difference of the closed-form sigma with h = 1e-5 (truncation ~1e-10).
constexpr double kTransversalityTolerance = 1e-6;

whirl::Model two_dof() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/two-dof-mode-coupling.toml");
}
whirl::Model brake() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
}

struct TwoDof {
  double k1 = 1.0, k2 = 1.5, kc = 0.3, c = 0.05, mu = 0.5;
  [[nodiscard]] double mu0() const {
    return (0.25 * (k1 - k2) * (k1 - k2) + c * c * 0.5 * (k1 + k2)) / (kc * kc);
  }
  [[nodiscard]] double c0() const {  // the closed form solved for c at fixed mu
    return std::sqrt((mu * kc * kc - 0.25 * (k1 - k2) * (k1 - k2)) / (0.5 * (k1 + k2)));
  }
  [[nodiscard]] double omega0() const { return std::sqrt(0.5 * (k1 + k2)); }
  /// Largest real part of the roots of lambda^2 + c lambda + s, s = eig(K_eff).
  [[nodiscard]] double sigma() const {
    const cd disc = std::sqrt(cd(0.25 * (k1 - k2) * (k1 - k2) - mu * kc * kc));
    double out = -INFINITY;
    for (cd s : {0.5 * (k1 + k2) + disc, 0.5 * (k1 + k2) - disc})
      for (double sign : {1.0, -1.0}) out = std::max(out, (0.5 * (-c + sign * std::sqrt(cd(c * c) - 4.0 * s))).real());
    return out;
  }
};

/// d sigma / dp by a central difference of the closed form, p = mu or c.
double closed_form_slope(TwoDof t, double TwoDof::*p, double h = 1e-5) {
  const double p0 = t.*p;
  t.*p = p0 + h;
  const double up = t.sigma();
  t.*p = p0 - h;
  const double down = t.sigma();
  return (up - down) / (2.0 * h);
}

void expect_eigenvectors(const whirl::HopfResult& r, const whirl::Model& model_at_p0) {
  const Eigen::MatrixXd A = whirl::linearise(model_at_p0).state_matrix;
  const cd lambda(0.0, r.omega_rad_s);
  const Eigen::VectorXcd& phi = r.right_eigenvector;
  const Eigen::VectorXcd& psi = r.left_eigenvector;
  ASSERT_EQ(phi.size(), A.rows());
  ASSERT_EQ(psi.size(), A.rows());
  const double size = A.cwiseAbs().maxCoeff();
  EXPECT_LE((A * phi - lambda * phi).norm(), 1e-9 * size * phi.norm());
  EXPECT_LE((psi.adjoint() * A - lambda * psi.adjoint()).norm(), 1e-9 * size * psi.norm());
  EXPECT_NEAR(std::abs((psi.adjoint() * phi).value() - 1.0), 0.0, 1e-12);
  EXPECT_NEAR(phi.norm(), 1.0, 1e-14);
}

TEST(Hopf, TwoDofMatchesTheClosedForm) {
  const TwoDof t;
  const whirl::HopfResult r = whirl::find_hopf(two_dof());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.status, whirl::Status::Converged);
  EXPECT_EQ(r.parameter, "mu");
  EXPECT_NEAR(t.mu0(), 0.7291666666666666, 1e-15);  // docs/model.md: 0.729166...
  EXPECT_NEAR(r.critical_value, t.mu0(), kHopfTolerance * t.mu0());
  EXPECT_NEAR(r.omega_rad_s, t.omega0(), kHopfTolerance * t.omega0());
  EXPECT_NEAR(r.frequency_hz, t.omega0() / (2 * kPi), kHopfTolerance * t.omega0());
  // transversality against a finite difference of the largest real part (closed form)
  TwoDof at = t;
  at.mu = t.mu0();
  const double slope = closed_form_slope(at, &TwoDof::mu);
  EXPECT_GT(slope, 0.0);
  EXPECT_NEAR(r.transversality, slope, kTransversalityTolerance * std::abs(slope));
  EXPECT_EQ(r.direction, "stable-to-unstable");
  // trace(A) = -2c: the other pair sits at Re = -c exactly when the critical one is at 0
  EXPECT_NEAR(r.margin, t.c, 1e-10);
  EXPECT_NEAR(r.nearest_other_eigenvalue.real(), -t.c, 1e-10);
  EXPECT_DOUBLE_EQ(r.range_from, 0.05);  // the documented default range for mu
  EXPECT_DOUBLE_EQ(r.range_to, 1.5);
  EXPECT_GT(r.evaluations, 0);
  EXPECT_GT(r.iterations, 0);
  // The modes coalesce (an exceptional point) inside the bracket below mu0, where the
  // Newton tracking of one eigenvalue breaks down: the safe path answers.
  EXPECT_GT(r.full_eigen_problems, 13);
  EXPECT_EQ(r.equilibrium.size(), 2);
  EXPECT_EQ(r.equilibrium.norm(), 0.0);
  EXPECT_EQ(r.dof_names, (std::vector<std::string>{"x1", "x2"}));
  EXPECT_EQ(r.dominant_dofs.size(), 2u);
  whirl::Model at_p0 = two_dof();
  at_p0.set("mu", r.critical_value);
  expect_eigenvectors(r, at_p0);
  EXPECT_FALSE(r.report().empty());
}

/// The critical eigenvalue's condition number in closed form (eigenvalue_condition's
/// definition): Q(lambda) = (lambda^2 + c lambda) I + K_eff, whose vectors are K_eff's. At the
/// Hopf point K_eff's eigenvalue is omega0^2 + s with s = +-i c omega0 (d = (k1 - k2) / 2):
/// u = (mu kc, d - s), left y = (kc, -(d - s)), y^T u = 2 s (d - s), Q' = (2 lambda + c) I.
double closed_form_condition(const TwoDof& t) {
  const double d = 0.5 * (t.k1 - t.k2), w0 = t.omega0(), mu = t.mu0(), cw = t.c * w0, e2 = d * d + cw * cw;
  const double norm_1 = std::max(t.k1 + t.kc, mu * t.kc + t.k2), norm_inf = std::max(t.k1 + mu * t.kc, t.kc + t.k2);
  const double weights = w0 * w0 + w0 * t.c + std::sqrt(norm_1 * norm_inf);
  const double u = std::sqrt(mu * mu * t.kc * t.kc + e2), y = std::sqrt(t.kc * t.kc + e2);
  return weights * u * y / (w0 * std::abs(cd(t.c, 2.0 * w0)) * 2.0 * cw * std::sqrt(e2));
}

TEST(Hopf, TwoDofEigenvalueConditionMatchesTheClosedForm) {
  const TwoDof t;
  const whirl::HopfResult dense = whirl::find_hopf(two_dof());
  const whirl::HopfResult sparse = whirl::find_hopf(two_dof(), whirl::HopfOptions{}, whirl::BandOptions{});
  ASSERT_TRUE(dense.ok() && sparse.ok()) << dense.message << sparse.message;
  for (const whirl::HopfResult* r : {&dense, &sparse}) {
    EXPECT_NEAR(r->eigenvalue_condition, closed_form_condition(t), 1e-8 * closed_form_condition(t));
    EXPECT_NEAR(r->critical_value, t.mu0(), std::max(r->critical_value_error, 1e-15));
    EXPECT_LT(r->coalescence, 1e-12);  // the other pair is c = 0.05 away
    EXPECT_EQ(r->report().find("warning"), std::string::npos);
  }
}

TEST(Hopf, NearlyCoalescingModesAreFlagged) {
  // As c -> 0 the Hopf point nears the coalescence of the two modes (mu0 -> d^2 / kc^2): the
  // other pair is c away and the transversality, kc^2 / (c (4 omega0^2 + c^2)), grows as 1 / c.
  for (const double c : {1e-6, 1e-9}) {
    TwoDof t;
    t.c = c;
    whirl::Model model = two_dof();
    model.set("c", c);
    const whirl::HopfResult r = whirl::find_hopf(model);
    const double slope = t.kc * t.kc / (c * (4.0 * t.omega0() * t.omega0() + c * c));
    if (c == 1e-6) {  // the transversality to about 1e-4, as the ratio says: a warning
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_GT(r.coalescence, whirl::kCoalescenceWarning);
      EXPECT_LT(r.coalescence, whirl::kCoalescenceSingular);
      EXPECT_LE(std::abs(r.transversality - slope), 3.0 * r.coalescence * slope);
      EXPECT_NE(r.report().find("warning: two modes nearly coalesce"), std::string::npos);
      EXPECT_NEAR(r.critical_value, t.mu0(), 1e-12);
    } else {  // its eigenvectors unresolved: the transversality came out 80,000 times too small
      EXPECT_EQ(r.status, whirl::Status::Singular);
      EXPECT_NE(r.message.find("nearly defective"), std::string::npos) << r.message;
    }
  }
}

TEST(Hopf, TwoDofWithOtherParametersSetThroughTheModel) {
  for (const auto& [c, kc, k1, k2] : {std::tuple{0.1, 0.5, 1.0, 1.5}, std::tuple{0.1, 0.5, 2.0, 3.0},
                                      std::tuple{0.02, 0.3, 1.0, 1.2}}) {
    TwoDof t;
    t.c = c, t.kc = kc, t.k1 = k1, t.k2 = k2;
    whirl::Model model = two_dof();
    model.set("c", c);
    model.set("kc", kc);
    model.set("k1", k1);
    model.set("k2", k2);
    ASSERT_GT(t.mu0(), 0.05);
    ASSERT_LT(t.mu0(), 1.5);
    const whirl::HopfResult r = whirl::find_hopf(model);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_NEAR(r.critical_value, t.mu0(), kHopfTolerance * t.mu0()) << "c " << c << " kc " << kc;
    EXPECT_NEAR(r.omega_rad_s, t.omega0(), kHopfTolerance * t.omega0()) << "c " << c << " kc " << kc;
    t.mu = t.mu0();
    const double slope = closed_form_slope(t, &TwoDof::mu);
    EXPECT_NEAR(r.transversality, slope, kTransversalityTolerance * std::abs(slope));
    EXPECT_NEAR(r.margin, c, 1e-10);
  }
  // c = 0.1, kc = 0.5 is docs/model.md's mu0 = (0.0625 + 0.0125) / 0.25 = 0.3
  TwoDof t;
  t.c = 0.1, t.kc = 0.5;
  EXPECT_NEAR(t.mu0(), 0.3, 1e-15);
}

TEST(Hopf, CrossingInTheDampingAtFixedFriction) {
  // At mu = 0.9 the undamped system flutters; damping restabilises it at
  // c0 = sqrt((mu kc^2 - ((k1 - k2)/2)^2) / ((k1 + k2)/2)) = 0.1216...
  TwoDof t;
  t.mu = 0.9;
  whirl::Model model = two_dof();
  model.set("mu", t.mu);
  whirl::HopfOptions o;
  o.parameter = "c";
  o.from = 0.01;
  o.to = 0.5;
  const whirl::HopfResult r = whirl::find_hopf(model, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.parameter, "c");
  EXPECT_NEAR(r.critical_value, t.c0(), kHopfTolerance * t.c0());
  EXPECT_NEAR(r.omega_rad_s, t.omega0(), kHopfTolerance * t.omega0());
  t.c = t.c0();
  const double slope = closed_form_slope(t, &TwoDof::c);
  EXPECT_LT(slope, 0.0);
  EXPECT_NEAR(r.transversality, slope, kTransversalityTolerance * std::abs(slope));
  EXPECT_EQ(r.direction, "unstable-to-stable");
  // The refinement followed the mode that is unstable at the bracket's left end:
  // the scan's spectra up to the bracket plus one final check, no safe-path fallback.
  const int scan_points = static_cast<int>(std::ceil((t.c0() - 0.01) / ((0.5 - 0.01) / 23))) + 1;
  EXPECT_EQ(r.full_eigen_problems, scan_points + 1);
  // find_hopf works on a copy: the caller's model keeps its parameters
  EXPECT_DOUBLE_EQ(model.parameter("c"), 0.05);
  EXPECT_DOUBLE_EQ(model.parameter("mu"), 0.9);
}

TEST(Hopf, DefaultRangeForOtherParametersIsHalfToTwiceTheCurrentValue) {
  whirl::Model model = two_dof();
  model.set("mu", 0.9);
  model.set("c", 0.1);  // c0 = 0.1217 lies in [0.05, 0.2]
  whirl::HopfOptions o;
  o.parameter = "c";
  const whirl::HopfResult r = whirl::find_hopf(model, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_DOUBLE_EQ(r.range_from, 0.05);
  EXPECT_DOUBLE_EQ(r.range_to, 0.2);
  TwoDof t;
  t.mu = 0.9;
  EXPECT_NEAR(r.critical_value, t.c0(), kHopfTolerance * t.c0());
}

TEST(Hopf, BrakeHopfPointsAreInModelMdRange) {
  // docs/model.md: mu0 = 0.4146, 0.394, 0.392 at 10, 15, 20 bar; 171.0 Hz at 10 bar.
  // Sanity check only (2e-3): the exact comparison with the independent Python
  // reference (scripts/reference/) is a separate CTest.
  constexpr double kTableTolerance = 2e-3;
  const struct {
    double pressure, mu0;
  } table[] = {{1.0e6, 0.4146}, {1.5e6, 0.394}, {2.0e6, 0.392}};
  for (const auto& row : table) {
    whirl::Model model = brake();
    model.set("P", row.pressure);
    const whirl::HopfResult r = whirl::find_hopf(model);
    ASSERT_TRUE(r.ok()) << "P = " << row.pressure << ": " << r.message;
    EXPECT_NEAR(r.critical_value, row.mu0, kTableTolerance) << "P = " << row.pressure;
    EXPECT_EQ(r.direction, "stable-to-unstable") << "P = " << row.pressure;
    EXPECT_GT(r.margin, 0.0);
    if (row.pressure == 1.0e6) {
      EXPECT_NEAR(r.frequency_hz, 171.0, 1.0);
      // The refinement tracked the critical mode: the scan's spectra plus one check.
      const int scan_points = static_cast<int>(std::ceil((r.critical_value - 0.05) / ((1.5 - 0.05) / 23))) + 1;
      EXPECT_EQ(r.full_eigen_problems, scan_points + 1);
      // transversality against a central difference of the largest real part
      const double h = 1e-4;
      std::optional<Eigen::VectorXd> guess;
      model.set("mu", r.critical_value + h);
      const double up = whirl::max_real_part(model, guess);
      model.set("mu", r.critical_value - h);
      const double down = whirl::max_real_part(model, guess);
      const double slope = (up - down) / (2 * h);
      EXPECT_GT(slope, 0.0);
      EXPECT_NEAR(r.transversality, slope, 1e-4 * slope);
      // the largest real part vanishes at mu0 (to the accuracy of eigenvalues ~1e-12 |lambda|)
      model.set("mu", r.critical_value);
      EXPECT_NEAR(whirl::max_real_part(model, guess), 0.0, 1e-9 * r.omega_rad_s);
      // the reported equilibrium is the equilibrium at mu0
      const whirl::EquilibriumResult eq = whirl::solve_equilibrium(model.assemble());
      ASSERT_TRUE(eq.ok());
      EXPECT_LE((eq.q - r.equilibrium).norm(), 1e-9 * eq.q.norm());
      expect_eigenvectors(r, model);
    }
  }
}

TEST(Hopf, RangeWithoutCrossingIsNotFound) {
  whirl::HopfOptions o;
  o.from = 0.05;
  o.to = 0.5;  // mu0 = 0.729 lies outside
  const whirl::HopfResult r = whirl::find_hopf(two_dof(), o);
  EXPECT_EQ(r.status, whirl::Status::NotFound);
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("no crossing"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("negative"), std::string::npos) << r.message;  // stable throughout
  EXPECT_FALSE(r.report().empty());
  o.from = 0.8;
  o.to = 1.5;  // unstable throughout
  const whirl::HopfResult above = whirl::find_hopf(two_dof(), o);
  EXPECT_EQ(above.status, whirl::Status::NotFound);
  EXPECT_NE(above.message.find("positive"), std::string::npos) << above.message;
}

TEST(Hopf, RealEigenvalueCrossingIsNotAHopfPoint) {
  // x'' + c x' + k x = 0: for k < 0 a real eigenvalue is positive (static divergence);
  // the crossing at k = 0 is by lambda = 0, not by a pair +- i omega.
  whirl::Model model = whirl::Model::from_string(R"toml(dofs = [ { name = "x", inertia = 1.0 } ]
[parameters]
k = 1.0
c = 0.2
[[spring]]
dofs = ["x"]
stiffness = "k"
damping = "c"
)toml",
                                                 "divergence.toml");
  whirl::HopfOptions o;
  o.parameter = "k";
  o.from = -1.0;
  o.to = 1.0;
  const whirl::HopfResult r = whirl::find_hopf(model, o);
  EXPECT_EQ(r.status, whirl::Status::NotFound);
  EXPECT_NE(r.message.find("real eigenvalue"), std::string::npos) << r.message;
  EXPECT_NEAR(r.critical_value, 0.0, 1e-12);
}

TEST(Hopf, AnEarlierCrossingInsideTheBracketIsNotMissed) {
  // Two uncoupled two-DOF pairs: A crosses at mu0 = 0.7292, B at mu0 = 0.85 but grows
  // faster, so B sets the largest real part at the bracket's unstable end. Following B
  // finds 0.85; the check against the full spectrum there sees A unstable and the
  // search falls back to Brent on the largest real part: the first crossing, A's.
  const std::string text = R"toml(dofs = [
  { name = "a1", inertia = 1.0 }, { name = "a2", inertia = 1.0 },
  { name = "b1", inertia = 1.0 }, { name = "b2", inertia = 1.0 },
]
[parameters]
mu = 0.5
kcb = 0.5463832
[[block]]
dofs = ["a1", "a2"]
stiffness = [[1.0, "-mu * 0.3"], [0.3, 1.5]]
damping = [[0.05, 0.0], [0.0, 0.05]]
[[block]]
dofs = ["b1", "b2"]
stiffness = [[1.0, "-mu * kcb"], ["kcb", 2.0]]
damping = [[0.05, 0.0], [0.0, 0.05]]
)toml";
  const whirl::Model model = whirl::Model::from_string(text, "two-pairs.toml");
  TwoDof a;
  TwoDof b{1.0, 2.0, 0.5463832, 0.05, 1.0};
  ASSERT_GT(b.mu0(), 0.84);
  ASSERT_LT(b.mu0(), 1.0);
  b.mu = 1.0;
  a.mu = 1.0;
  ASSERT_GT(b.sigma(), a.sigma());  // B leads at the bracket's end
  whirl::HopfOptions o;
  o.from = 0.6;
  o.to = 1.0;
  o.scan_steps = 2;  // one bracket holding both crossings
  const whirl::HopfResult r = whirl::find_hopf(model, o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.critical_value, a.mu0(), kHopfTolerance * a.mu0());
  EXPECT_NEAR(r.omega_rad_s, a.omega0(), kHopfTolerance * a.omega0());
  EXPECT_GE(r.full_eigen_problems, 4);  // 2 scan points, the failed check, the safe path
  whirl::Model at_p0 = model;
  at_p0.set("mu", r.critical_value);
  expect_eigenvectors(r, at_p0);
}

TEST(Hopf, BadArgumentsThrow) {
  whirl::HopfOptions o;
  o.parameter = "friction";
  EXPECT_THROW((void)whirl::find_hopf(two_dof(), o), std::invalid_argument);
  o = {};
  o.parameter = "";
  EXPECT_THROW((void)whirl::find_hopf(two_dof(), o), std::invalid_argument);
  o = {};
  o.scan_steps = 1;
  EXPECT_THROW((void)whirl::find_hopf(two_dof(), o), std::invalid_argument);
  o = {};
  o.from = 1.0;
  o.to = 0.5;
  EXPECT_THROW((void)whirl::find_hopf(two_dof(), o), std::invalid_argument);
  o = {};
  o.parameter_tolerance = 0.0;
  EXPECT_THROW((void)whirl::find_hopf(two_dof(), o), std::invalid_argument);
  o = {};
  o.max_iterations = 0;
  EXPECT_THROW((void)whirl::find_hopf(two_dof(), o), std::invalid_argument);
}

}  // namespace
