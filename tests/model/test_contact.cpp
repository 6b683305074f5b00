// The brake's annular friction contact (docs/model.md "Contact", paper eqs. 1-11) and its
// derivatives against independent references:
//  - an independent fine quadrature of eqs. 1-8 (composite Gauss-Legendre in r, a fine
//    trapezoid in theta) at seeded random states near and far from the equilibrium;
//  - the closed forms in A_k = pi (R_o^k - R_i^k) derived in brake_reference.hpp
//    (eq. 9 with its A_4 term, eq. 11, the tilting moments with errata 5-6 applied);
//  - central finite differences of the forces (nonlinear_jacobian, tangent_stiffness,
//    StateSpaceSystem::jacobian) and of the state-space rhs (the p2, p3 tensors of
//    MechanicalSystem::expand, eqs. 41-45).
// A sign flip of the friction torque, a missing A_4 or a wrong moment arm fails them.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "model/brake_reference.hpp"
#include "whirl/model.hpp"

namespace {

using namespace whirl_test;

// Both sides evaluate the same exact integrals (the library's rule is exact for these
// polynomial/trigonometric integrands, the reference's rule is exact as well), so they
// agree to round-off of the sums (~1e-15 of the integral of |N|); 1e-12 leaves margin.
constexpr double kQuadratureTolerance = 1e-12;
// Central differences of a cubic: truncation (h/x)^2 / 6 ~ 1e-11 and round-off
// eps x / h ~ 1e-11 with the steps below; 1e-6 is the brief's bound, far above both.
constexpr double kFiniteDifferenceTolerance = 1e-6;
// Finite-difference steps: a thousandth of a nanometre-scale displacement of a contact
// whose interpenetration is ~1e-4 m, and the matching angle (r * h ~ 1e-9 m).
constexpr double kStepDisplacement = 1e-9;
constexpr double kStepRotation = 1e-8;
// Identities that hold exactly in exact arithmetic (expansion of a cubic, symmetric
// tangents): round-off of sums of O(1e4) N terms, relative to the largest term.
constexpr double kRoundOff = 1e-11;

whirl::Model brake() {
  return whirl::Model::from_file(std::string(WHIRL_TEST_MODELS_DIR) + "/brake-sinou2004.toml");
}

bool is_rotation(Eigen::Index i) { return !(i == xs || i == xr || i == yb || i == zb || i == ya || i == za); }

/// A random state: the contact pair near (near = true) or far from the 10 bar
/// equilibrium (xs - xr ~ 1.13e-4 m, tilts ~1e-6 rad), other DOFs random as well.
Eigen::VectorXd random_state(std::mt19937_64& rng, bool near) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd q(kBrakeDofs);
  for (Eigen::Index i = 0; i < kBrakeDofs; ++i) q[i] = (is_rotation(i) ? 1e-4 : 1e-5) * unit(rng);
  if (near) {
    q[xr] = 2.65e-4 + 2e-5 * unit(rng);
    q[xs] = q[xr] + 1.128e-4 + 2e-5 * unit(rng);
    for (Eigen::Index i : {ths, thr, pss, psr}) q[i] = 1e-4 * unit(rng);
  } else {
    q[xr] = 1e-3 * unit(rng);
    q[xs] = q[xr] + 5e-4 * unit(rng);
    for (Eigen::Index i : {ths, thr, pss, psr}) q[i] = 3e-3 * unit(rng);
  }
  return q;
}

/// Central-difference Jacobian of a vector function, per-coordinate steps.
template <typename F>
Eigen::MatrixXd central_difference(F&& f, const Eigen::VectorXd& x, const Eigen::VectorXd& steps) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += steps[j];
    xm[j] -= steps[j];
    J.col(j) = (f(xp) - f(xm)) / (2.0 * steps[j]);
  }
  return J;
}

Eigen::VectorXd dof_steps() {
  Eigen::VectorXd h(kBrakeDofs);
  for (Eigen::Index i = 0; i < kBrakeDofs; ++i) h[i] = is_rotation(i) ? kStepRotation : kStepDisplacement;
  return h;
}

/// Column-wise comparison: each column to kFiniteDifferenceTolerance of its own norm,
/// plus a floor relative to the largest column so that exact zeros compare to FD noise.
void expect_columns_close(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& fd, const std::string& what) {
  double largest = 0.0;
  for (Eigen::Index j = 0; j < fd.cols(); ++j) largest = std::max(largest, fd.col(j).norm());
  for (Eigen::Index j = 0; j < fd.cols(); ++j) {
    const double err = (analytic.col(j) - fd.col(j)).norm();
    EXPECT_LE(err, kFiniteDifferenceTolerance * fd.col(j).norm() + 1e-9 * largest)
        << what << ": column " << j << " analytic " << analytic.col(j).transpose() << "\n fd " << fd.col(j).transpose();
  }
}

// ---------------------------------------------------------------- forces

TEST(Contact, ReferenceQuadratureIsExactOnTheClosedForm) {
  // Checks the test's own two references against each other first: the fine quadrature
  // and the hand-derived closed forms (if this failed, the other tests would mean nothing).
  std::mt19937_64 rng(20040101);
  BrakeParameters p;
  for (int sample = 0; sample < 10; ++sample) {
    const Eigen::VectorXd q = random_state(rng, sample % 2 == 0);
    const ContactQuadrature Q = brake_contact_quadrature(p, q);
    const Eigen::VectorXd closed = brake_contact_closed_form_forces(p, q);
    for (Eigen::Index i = 0; i < kBrakeDofs; ++i)
      EXPECT_NEAR(closed[i], Q.force[i], kQuadratureTolerance * Q.scale[i]) << "dof " << i << " sample " << sample;
  }
}

TEST(Contact, GeneralisedForcesEqualAnIndependentQuadratureOfEqs1To8) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> friction(0.0, 1.2);
  whirl::Model model = brake();
  BrakeParameters p;
  for (int sample = 0; sample < 40; ++sample) {
    p.mu = friction(rng);
    model.set("mu", p.mu);
    const whirl::MechanicalSystem s = model.assemble();
    const Eigen::VectorXd q = random_state(rng, sample < 20);
    const Eigen::VectorXd f = s.nonlinear_force(q);
    const ContactQuadrature ref = brake_contact_quadrature(p, q);
    ASSERT_EQ(f.size(), kBrakeDofs);
    for (Eigen::Index i = 0; i < kBrakeDofs; ++i)
      EXPECT_NEAR(f[i], ref.force[i], kQuadratureTolerance * ref.scale[i])
          << "dof " << i << ", sample " << sample << " (" << (sample < 20 ? "near" : "far") << "), mu " << p.mu;
  }
}

TEST(Contact, GeneralisedForcesEqualTheClosedFormsOfEqs9To12) {
  std::mt19937_64 rng(7);
  whirl::Model model = brake();
  BrakeParameters p;
  p.mu = 0.37;
  model.set("mu", p.mu);
  const whirl::MechanicalSystem s = model.assemble();
  for (int sample = 0; sample < 20; ++sample) {
    const Eigen::VectorXd q = random_state(rng, sample % 2 == 1);
    const Eigen::VectorXd f = s.nonlinear_force(q);
    const ContactClosedForm c = brake_contact_closed_form(p, q);
    const Eigen::VectorXd scale = brake_contact_quadrature(p, q, 4, 8, 64).scale;
    EXPECT_NEAR(f[xs], -c.F_X, kQuadratureTolerance * scale[xs]) << "F_X, sample " << sample;
    EXPECT_NEAR(f[xr], c.F_X, kQuadratureTolerance * scale[xr]) << "F_X on the rotor, sample " << sample;
    EXPECT_NEAR(f[phis], c.M_X, kQuadratureTolerance * scale[phis]) << "friction torque M_X, sample " << sample;
    EXPECT_NEAR(f[ths], c.M_theta, kQuadratureTolerance * scale[ths]) << "M_theta, sample " << sample;
    EXPECT_NEAR(f[thr], -c.M_theta, kQuadratureTolerance * scale[thr]) << "M_theta on the rotor, sample " << sample;
    EXPECT_NEAR(f[pss], c.M_psi, kQuadratureTolerance * scale[pss]) << "M_psi, sample " << sample;
    EXPECT_NEAR(f[psr], -c.M_psi, kQuadratureTolerance * scale[psr]) << "M_psi on the rotor, sample " << sample;
  }
}

TEST(Contact, AxisymmetricGapGivesA2AndTwoThirdsA3Exactly) {
  // Only xs - xr, zero tilts: N = P(u) is uniform, F_X = A2 P(u), M_X = mu (2/3) A3 P(u),
  // no tilting moments (eqs. 9, 11 at theta = psi = 0).
  whirl::Model model = brake();
  BrakeParameters p;
  p.mu = 0.41;
  model.set("mu", p.mu);
  const whirl::MechanicalSystem s = model.assemble();
  const double A2 = annulus_moment(p, 2), A3 = annulus_moment(p, 3);
  for (double u : {1e-6, 5e-5, 1.128e-4, 2e-4, -3e-5}) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(kBrakeDofs);
    q[xr] = 1.7e-4;
    q[xs] = q[xr] + u;
    u = q[xs] - q[xr];  // the gap exactly as the code sees it
    const double P = p.K1 * u + p.K2 * u * u + p.K3 * u * u * u;
    const Eigen::VectorXd f = s.nonlinear_force(q);
    // ~10 rounding steps of a 15-point sum: 1e-14 relative.
    constexpr double kExact = 1e-14;
    EXPECT_NEAR(f[xs], -A2 * P, kExact * std::abs(A2 * P)) << "u = " << u;
    EXPECT_NEAR(f[xr], A2 * P, kExact * std::abs(A2 * P)) << "u = " << u;
    EXPECT_NEAR(f[phis], p.mu * 2.0 / 3.0 * A3 * P, kExact * std::abs(A3 * P)) << "u = " << u;
    for (Eigen::Index i : {ths, pss, thr, psr}) EXPECT_NEAR(f[i], 0.0, kExact * std::abs(A3 * P)) << "dof " << i;
    for (Eigen::Index i = yb; i < kBrakeDofs; ++i) EXPECT_EQ(f[i], 0.0) << "dof " << i;
  }
}

TEST(Contact, SignsArePhysical) {
  // Compression pushes the discs apart, friction drives the stator in +phi for mu > 0,
  // and a tilt of the stator is resisted (restoring moment) - spelled out for readability.
  whirl::Model model = brake();
  model.set("mu", 0.4);
  const whirl::MechanicalSystem s = model.assemble();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kBrakeDofs);
  q[xs] = 1e-4;
  q[ths] = 1e-4;
  q[pss] = -2e-4;
  const Eigen::VectorXd f = s.nonlinear_force(q);
  EXPECT_LT(f[xs], 0.0);
  EXPECT_GT(f[xr], 0.0);
  EXPECT_GT(f[phis], 0.0);
  EXPECT_LT(f[ths], 0.0);
  EXPECT_GT(f[pss], 0.0);
  model.set("mu", -0.4);  // reversed sliding direction reverses the torque only
  const Eigen::VectorXd g = model.assemble().nonlinear_force(q);
  EXPECT_DOUBLE_EQ(g[phis], -f[phis]);
  EXPECT_DOUBLE_EQ(g[xs], f[xs]);
}

TEST(Contact, MinimumContactStressIsTheOuterRimValue) {
  // Tilt theta only: x = u - r sin(theta) a, smallest at r = R_o, theta = pi/2 (a grid
  // point of the library's sampling); N is monotonic (4 K2^2 < 12 K1 K3).
  const whirl::MechanicalSystem s = brake().assemble();
  BrakeParameters p;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kBrakeDofs);
  q[xs] = 1.1e-4;
  q[ths] = 5e-4;
  auto N = [&](double x) { return p.K1 * x + p.K2 * x * x + p.K3 * x * x * x; };
  const double expected = N(1.1e-4 - p.R_o * 5e-4);
  EXPECT_NEAR(s.min_contact_stress(q), expected, 1e-12 * N(1.1e-4));
  q[ths] = 2e-3;  // R_o a > u: the discs separate at the outer rim
  EXPECT_LT(s.min_contact_stress(q), 0.0);
  EXPECT_NEAR(s.min_contact_stress(q), N(1.1e-4 - p.R_o * 2e-3), 1e-12 * std::abs(N(1.1e-4 - p.R_o * 2e-3)));
  EXPECT_TRUE(s.has_contact());
}

/// Brute force over a fine (r, theta) grid of the annulus: min and r-weighted mean of N.
/// u = xs - xr, a = ths - thr, b = pss - psr.
std::pair<double, double> sampled_contact_stress(const std::function<double(double)>& N, double u, double a, double b,
                                                 double R_i, double R_o) {
  double lowest = std::numeric_limits<double>::infinity(), sum = 0.0, area = 0.0;
  constexpr int kRadii = 401, kAngles = 2000;
  for (int i = 0; i < kRadii; ++i) {
    const double r = R_i + (R_o - R_i) * i / (kRadii - 1);
    const double w = (i == 0 || i == kRadii - 1) ? 0.5 : 1.0;  // trapezoid in r
    for (int k = 0; k < kAngles; ++k) {
      const double th = 2.0 * std::numbers::pi * k / kAngles;
      const double n = N(u - r * std::sin(th) * a - r * std::cos(th) * b);
      lowest = std::min(lowest, n);
      sum += w * r * n;
      area += w * r;
    }
  }
  return {lowest, sum / area};
}

TEST(Contact, ContactStressExtremesAndMeanMatchAFineGrid) {
  // Tilts in both planes, at an angle off any regular grid: the exact minimum is
  // N(u - R_o |(a, b)|); the fine grid approaches it from above.
  whirl::Model model = brake();
  BrakeParameters p;
  auto N = [&](double x) { return p.K1 * x + p.K2 * x * x + p.K3 * x * x * x; };
  Eigen::VectorXd q = Eigen::VectorXd::Zero(kBrakeDofs);
  q[xs] = 1.2e-4, q[xr] = 1e-5, q[ths] = 4e-4, q[thr] = -1e-4, q[pss] = 3.3e-4, q[psr] = 1.1e-4;
  const whirl::MechanicalSystem s = model.assemble();
  const double exact = N(q[xs] - q[xr] - p.R_o * std::hypot(5e-4, 2.2e-4));
  EXPECT_NEAR(s.min_contact_stress(q), exact, 1e-12 * std::abs(exact));
  const auto [grid_min, grid_mean] = sampled_contact_stress(N, q[xs] - q[xr], q[ths] - q[thr], q[pss] - q[psr], p.R_i, p.R_o);
  EXPECT_GE(grid_min, s.min_contact_stress(q));
  EXPECT_NEAR(grid_min, s.min_contact_stress(q), 1e-4 * std::abs(exact));
  // The mean: the trapezoid rule in r errs by ~ (dr)^2, 1e-5 relative here.
  EXPECT_NEAR(s.mean_contact_stress(q), grid_mean, 1e-4 * std::abs(grid_mean));
}

TEST(Contact, MinimumOfANonMonotonicLawIsItsInteriorMinimum) {
  // N(g) = g - 3 g^2 + 2 g^3 (g in mm-free units): N' = 1 - 6 g + 6 g^2 has roots
  // g = (3 -+ sqrt 3) / 6; the local minimum at g+ = 0.7887 lies inside the gap range.
  const std::string text = R"toml(dofs = [
  { name = "xs", inertia = 1.0 }, { name = "ths", inertia = 1.0 }, { name = "pss", inertia = 1.0 },
  { name = "xr", inertia = 1.0 }, { name = "thr", inertia = 1.0 }, { name = "psr", inertia = 1.0 },
]
[parameters]
R = 1.0
[[contact]]
inner_radius = 0.5
outer_radius = "R"
law = [1.0, -3.0, 2.0]
stator = { x = "xs", theta = "ths", psi = "pss" }
rotor = { x = "xr", theta = "thr", psi = "psr" }
)toml";
  const whirl::MechanicalSystem s = whirl::Model::from_string(text, "wavy.toml").assemble();
  auto N = [](double g) { return g - 3 * g * g + 2 * g * g * g; };
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[0] = 0.8;   // u: the gap spans [0.8 - 0.25, 0.8 + 0.25], containing g+
  q[1] = 0.15;  // theta tilt
  q[2] = 0.2;   // psi tilt: |(a, b)| = 0.25
  const double g_plus = (3.0 + std::sqrt(3.0)) / 6.0;
  EXPECT_NEAR(s.min_contact_stress(q), N(g_plus), 1e-14);
  const auto [grid_min, grid_mean] = sampled_contact_stress(N, 0.8, 0.15, 0.2, 0.5, 1.0);
  EXPECT_NEAR(grid_min, N(g_plus), 1e-6);
  EXPECT_NEAR(s.mean_contact_stress(q), grid_mean, 1e-5 * std::abs(grid_mean));
  q[0] = 2.0;  // the gap stays above g+: the minimum is at the lower end of the range
  EXPECT_NEAR(s.min_contact_stress(q), N(2.0 - 0.25), 1e-12);
}

// ---------------------------------------------------------------- tangents

TEST(ContactJacobian, AnalyticJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(11);
  whirl::Model model = brake();
  for (int sample = 0; sample < 8; ++sample) {
    model.set("mu", 0.2 + 0.1 * sample);
    const whirl::MechanicalSystem s = model.assemble();
    const Eigen::VectorXd q = random_state(rng, sample % 2 == 0);
    const Eigen::MatrixXd fd =
        central_difference([&](const Eigen::VectorXd& x) { return s.nonlinear_force(x); }, q, dof_steps());
    expect_columns_close(s.nonlinear_jacobian(q), fd, "nonlinear_jacobian, sample " + std::to_string(sample));
    const Eigen::MatrixXd fd_residual =
        central_difference([&](const Eigen::VectorXd& x) { return s.static_residual(x); }, q, dof_steps());
    expect_columns_close(s.tangent_stiffness(q), fd_residual, "tangent_stiffness, sample " + std::to_string(sample));
  }
}

TEST(ContactJacobian, StateSpaceJacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  whirl::Model model = brake();
  model.set("mu", 0.45);
  const whirl::StateSpaceSystem ss(model.assemble());
  for (int sample = 0; sample < 4; ++sample) {
    Eigen::VectorXd y(2 * kBrakeDofs);
    y.head(kBrakeDofs) = random_state(rng, sample % 2 == 0);
    for (Eigen::Index i = 0; i < kBrakeDofs; ++i) y[kBrakeDofs + i] = 1e-2 * unit(rng);
    Eigen::VectorXd steps(2 * kBrakeDofs);
    steps << dof_steps(), Eigen::VectorXd::Constant(kBrakeDofs, 1e-6);
    const Eigen::MatrixXd fd = central_difference(
        [&](const Eigen::VectorXd& x) {
          Eigen::VectorXd f(x.size());
          ss.rhs(x, f);
          return f;
        },
        y, steps);
    Eigen::MatrixXd J(2 * kBrakeDofs, 2 * kBrakeDofs);
    ss.jacobian(y, J);
    expect_columns_close(J, fd, "StateSpaceSystem::jacobian, sample " + std::to_string(sample));
    // and the same matrix as the state matrix of eq. 43 at q (jacobian does not depend on q')
    EXPECT_LE((J - ss.mechanics().state_matrix(y.head(kBrakeDofs))).norm(), kRoundOff * J.norm());
  }
}

/// The brake with `extra` decoupled unit oscillators appended: the same force points, on a
/// larger system (their lists then fill too little of n to be stored dense).
whirl::MechanicalSystem padded_brake(const whirl::MechanicalSystem& s, Eigen::Index extra) {
  const Eigen::Index n = s.size(), m = n + extra;
  whirl::MechanicalSystem p = s;
  p.mass = Eigen::VectorXd::Ones(m);
  p.mass.head(n) = s.mass;
  p.stiffness = Eigen::MatrixXd::Identity(m, m);
  p.stiffness.topLeftCorner(n, n) = s.stiffness;
  p.damping = Eigen::MatrixXd::Zero(m, m);
  p.damping.topLeftCorner(n, n) = s.damping;
  p.load = Eigen::VectorXd::Zero(m);
  p.load.head(n) = s.load;
  return p;
}

TEST(ContactJacobian, StateSpaceRhsIsTheMechanicalForcesDenseOrSparse) {
  // StateSpaceSystem evaluates the force points from dense columns where their lists fill
  // them (the brake's 6 gap terms of 15 DOFs, a reduction's every coordinate), else from
  // the lists; both must be M^-1 (F - K q - C q' + f_nl(q)) with f_nl from the lists.
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  whirl::Model model = brake();
  model.set("mu", 0.45);
  const whirl::MechanicalSystem brake_system = model.assemble();
  for (const Eigen::Index extra : {Eigen::Index{0}, Eigen::Index{45}}) {
    const whirl::MechanicalSystem s = padded_brake(brake_system, extra);
    const Eigen::Index n = s.size();
    EXPECT_EQ(whirl::DensePoints(s.elements, n).dense, extra == 0);
    const whirl::StateSpaceSystem ss(s);
    for (int sample = 0; sample < 4; ++sample) {
      Eigen::VectorXd y = Eigen::VectorXd::Zero(2 * n);
      y.head(kBrakeDofs) = random_state(rng, sample % 2 == 0);
      for (Eigen::Index i = 0; i < n; ++i) y[n + i] = 1e-2 * unit(rng);
      Eigen::VectorXd f(2 * n);
      ss.rhs(y, f);
      const Eigen::VectorXd q = y.head(n), v = y.tail(n);
      const Eigen::VectorXd acc =
          s.mass.cwiseInverse().cwiseProduct(s.load - s.stiffness * q - s.damping * v + s.nonlinear_force(q));
      EXPECT_LE((f.tail(n) - acc).norm(), kRoundOff * acc.norm()) << "extra DOFs " << extra << ", sample " << sample;
      const Eigen::MatrixXd fd =
          central_difference([&](const Eigen::VectorXd& x) { return s.nonlinear_force(x); }, q,
                             (Eigen::VectorXd(n) << dof_steps(), Eigen::VectorXd::Constant(extra, 1e-9)).finished());
      expect_columns_close(s.nonlinear_jacobian(q), fd, "nonlinear_jacobian with " + std::to_string(extra) + " extra DOFs");
      Eigen::MatrixXd J(2 * n, 2 * n);
      ss.jacobian(y, J);
      EXPECT_LE((J - s.state_matrix(q)).norm(), kRoundOff * J.norm()) << "extra DOFs " << extra;
    }
  }
}

TEST(ContactJacobian, LinearSplitSeparatesTheContactFromTheStructure) {
  // f(y) = A y + g(q_inputs): moving any state outside the inputs changes f by exactly
  // A times the move, and the Jacobian minus A vanishes outside the input columns.
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  whirl::Model model = brake();
  model.set("mu", 0.45);
  const whirl::StateSpaceSystem ss(model.assemble());
  const auto split = ss.linear_split();
  ASSERT_TRUE(split.has_value());
  // The contact gap reads xs, ths, pss, xr, thr, psr (docs/model.md "Contact"), nothing else.
  const std::vector<Eigen::Index> contact{0, 1, 2, 4, 5, 6};
  EXPECT_EQ(split->nonlinear_inputs, contact);
  const Eigen::Index n = 2 * kBrakeDofs;
  Eigen::VectorXd y(n), f0(n), f1(n);
  y.head(kBrakeDofs) = random_state(rng, true);
  for (Eigen::Index i = 0; i < kBrakeDofs; ++i) y[kBrakeDofs + i] = 1e-2 * unit(rng);
  Eigen::VectorXd move = Eigen::VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j)
    if (std::find(contact.begin(), contact.end(), j) == contact.end()) move[j] = 1e-4 * unit(rng);
  ss.rhs(y, f0);
  ss.rhs(y + move, f1);
  EXPECT_LE((f1 - f0 - split->linear * move).norm(), kRoundOff * f0.norm());
  Eigen::MatrixXd J(n, n);
  ss.jacobian(y, J);
  const Eigen::MatrixXd nonlinear = J - split->linear;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::find(contact.begin(), contact.end(), j) == contact.end()) {
      EXPECT_EQ(nonlinear.col(j).norm(), 0.0) << "column " << j;
    }
  }
}

TEST(ContactJacobian, ConservativeWithoutFrictionAndFrictionOnlyInThePhiRow) {
  std::mt19937_64 rng(13);
  whirl::Model model = brake();
  BrakeParameters p;
  for (int sample = 0; sample < 6; ++sample) {
    const Eigen::VectorXd q = random_state(rng, sample % 2 == 0);
    model.set("mu", 0.0);
    const Eigen::MatrixXd J0 = model.assemble().nonlinear_jacobian(q);
    const double size = J0.cwiseAbs().maxCoeff();
    // mu = 0: the contact derives from a potential, its Jacobian is symmetric.
    EXPECT_LE((J0 - J0.transpose()).cwiseAbs().maxCoeff(), kRoundOff * size) << "sample " << sample;
    EXPECT_EQ(J0.row(phis).cwiseAbs().maxCoeff(), 0.0);
    // mu != 0: only the friction torque row changes; nothing depends on phis.
    p.mu = 0.5;
    model.set("mu", p.mu);
    const Eigen::MatrixXd J = model.assemble().nonlinear_jacobian(q);
    Eigen::MatrixXd diff = J - J0;
    diff.row(phis).setZero();
    EXPECT_LE(diff.cwiseAbs().maxCoeff(), kRoundOff * size) << "friction leaked out of the phis row";
    EXPECT_EQ(J.col(phis).cwiseAbs().maxCoeff(), 0.0);
    // The phis row is the derivative of M_X (eq. 11): closed form
    //   dM_X/du = mu [(2/3) A3 P'(u) + 3 K3 (A5/5) rho^2],  dM_X/da = 2 mu (A5/5) a (K2 + 3 K3 u).
    const double u = q[xs] - q[xr], a = q[ths] - q[thr], b = q[pss] - q[psr];
    const double A3 = annulus_moment(p, 3), A5 = annulus_moment(p, 5);
    const double dP = p.K1 + 2 * p.K2 * u + 3 * p.K3 * u * u;
    const double dMdu = p.mu * (2.0 / 3.0 * A3 * dP + 3.0 * p.K3 * 0.2 * A5 * (a * a + b * b));
    const double dMda = p.mu * 0.2 * A5 * 2.0 * a * (p.K2 + 3.0 * p.K3 * u);
    const double dMdb = p.mu * 0.2 * A5 * 2.0 * b * (p.K2 + 3.0 * p.K3 * u);
    // round-off of the library's sums: relative to dM_X/du, times the moment arm R_o for angles
    const double tol = 1e-11 * std::abs(dMdu);
    EXPECT_NEAR(J(phis, xs), dMdu, tol);
    EXPECT_NEAR(J(phis, xr), -dMdu, tol);
    EXPECT_NEAR(J(phis, ths), dMda, tol * p.R_o);
    EXPECT_NEAR(J(phis, thr), -dMda, tol * p.R_o);
    EXPECT_NEAR(J(phis, pss), dMdb, tol * p.R_o);
    EXPECT_NEAR(J(phis, psr), -dMdb, tol * p.R_o);
  }
}

// ---------------------------------------------------------------- polynomial expansion

Eigen::VectorXd rhs_of(const whirl::StateSpaceSystem& ss, const Eigen::VectorXd& y) {
  Eigen::VectorXd f(y.size());
  ss.rhs(y, f);
  return f;
}

Eigen::VectorXd random_state_space_direction(std::mt19937_64& rng, double size) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd y(2 * kBrakeDofs);
  for (Eigen::Index i = 0; i < kBrakeDofs; ++i) {
    y[i] = size * unit(rng) * (is_rotation(i) ? 0.3 : 1.0);
    y[kBrakeDofs + i] = 1e3 * size * unit(rng);
  }
  return y;
}

TEST(Expansion, PolynomialFormReproducesTheFullRhsExactly) {
  // The contact law is cubic: f(y0 + y) - f(y0) = A y + p2(y, y) + p3(y, y, y) with no remainder.
  std::mt19937_64 rng(99);
  whirl::Model model = brake();
  model.set("mu", 0.42);
  const whirl::StateSpaceSystem ss(model.assemble());
  for (int base = 0; base < 3; ++base) {
    const Eigen::VectorXd q0 = random_state(rng, base != 2);
    const whirl::PolynomialSystem ps = ss.mechanics().expand(q0);
    ASSERT_EQ(ps.dimension(), 2 * kBrakeDofs);
    EXPECT_EQ(ps.max_degree(), 3);
    for (const auto& t : ps.terms) {
      EXPECT_TRUE(t.degree == 2 || t.degree == 3);
      EXPECT_EQ(t.parameter_power, 0);
    }
    EXPECT_TRUE(ps.linear_parameter.empty());
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(2 * kBrakeDofs);
    y0.head(kBrakeDofs) = q0;
    EXPECT_LE((ps.linear - ss.mechanics().state_matrix(q0)).norm(), kRoundOff * ps.linear.norm());
    const Eigen::VectorXd f0 = rhs_of(ss, y0);
    for (double size : {1e-6, 1e-5, 1e-4}) {
      const Eigen::VectorXd y = random_state_space_direction(rng, size);
      const Eigen::VectorXd full = rhs_of(ss, y0 + y) - f0;
      Eigen::VectorXd poly(2 * kBrakeDofs);
      ps.rhs(y, poly);
      // Round-off of rhs evaluations whose terms are of size |K| |q0| / m and |K| |y| / m.
      const double scale = (ss.mechanics().stiffness.cwiseAbs() * (q0.cwiseAbs() + y.head(kBrakeDofs).cwiseAbs()))
                               .cwiseQuotient(ss.mechanics().mass)
                               .norm() +
                           full.norm();
      EXPECT_LE((full - poly).norm(), kRoundOff * scale) << "base " << base << ", |y| ~ " << size;
      // the multilinear forms give the same split
      const Eigen::VectorXcd yc = y.cast<std::complex<double>>();
      const Eigen::VectorXd split = ps.linear * y + ps.multilinear(2, {yc, yc}).real() +
                                    ps.multilinear(3, {yc, yc, yc}).real();
      EXPECT_LE((full - split).norm(), kRoundOff * scale) << "base " << base << ", |y| ~ " << size;
    }
  }
}

TEST(Expansion, QuadraticAndCubicTensorsMatchFiniteDifferencesOfTheRhs) {
  // For a cubic rhs the mixed difference [f(++) - f(+-) - f(-+) + f(--)] / (4 h^2) is
  // exactly d2f[u, v] = 2 p2(u, v), and [f(2h) - 2 f(h) + 2 f(-h) - f(-2h)] / (2 h^3) is
  // exactly d3f[u, u, u] = 6 p3(u, u, u): only round-off remains (measured against the
  // size of the rhs values that cancel in the differences).
  std::mt19937_64 rng(5);
  whirl::Model model = brake();
  model.set("mu", 0.3);
  const whirl::StateSpaceSystem ss(model.assemble());
  const Eigen::VectorXd q0 = random_state(rng, true);
  const whirl::PolynomialSystem ps = ss.mechanics().expand(q0);
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(2 * kBrakeDofs);
  y0.head(kBrakeDofs) = q0;
  for (int sample = 0; sample < 4; ++sample) {
    const Eigen::VectorXd u = random_state_space_direction(rng, 3e-5);
    const Eigen::VectorXd v = random_state_space_direction(rng, 3e-5);
    const double h = 1.0;
    auto f = [&](const Eigen::VectorXd& d) { return rhs_of(ss, y0 + d); };
    const Eigen::VectorXd fpp = f(h * u + h * v), fpm = f(h * u - h * v), fmp = f(-h * u + h * v),
                          fmm = f(-h * u - h * v);
    const Eigen::VectorXd d2 = (fpp - fpm - fmp + fmm) / (4.0 * h * h);
    const Eigen::VectorXcd uc = u.cast<std::complex<double>>(), vc = v.cast<std::complex<double>>();
    const Eigen::VectorXcd p2 = ps.multilinear(2, {uc, vc});
    const double size2 = fpp.norm() + fpm.norm() + fmp.norm() + fmm.norm();
    EXPECT_LE((d2 - 2.0 * p2.real()).norm(), 1e-13 * size2 + 1e-9 * d2.norm()) << "p2, sample " << sample;
    EXPECT_LE(p2.imag().norm(), 0.0);
    EXPECT_LT(1e-13 * size2, 1e-5 * d2.norm()) << "the round-off allowance must be small against the tensor";
    const Eigen::VectorXd f2p = f(2 * h * u), f1p = f(h * u), f1m = f(-h * u), f2m = f(-2 * h * u);
    const Eigen::VectorXd d3 = (f2p - 2.0 * f1p + 2.0 * f1m - f2m) / (2.0 * h * h * h);
    const Eigen::VectorXcd p3 = ps.multilinear(3, {uc, uc, uc});
    const double size3 = f2p.norm() + 2 * f1p.norm() + 2 * f1m.norm() + f2m.norm();
    EXPECT_LE((d3 - 6.0 * p3.real()).norm(), 1e-13 * size3 + 1e-9 * d3.norm()) << "p3, sample " << sample;
    EXPECT_LT(1e-13 * size3, 1e-5 * d3.norm()) << "the round-off allowance must be small against the tensor";
    // p2 is symmetric in its arguments
    EXPECT_LE((ps.multilinear(2, {vc, uc}) - p2).norm(), 1e-14 * p2.norm());
  }
  EXPECT_THROW((void)ps.multilinear(3, {Eigen::VectorXcd::Zero(2 * kBrakeDofs)}), std::invalid_argument);
}

TEST(Expansion, PolynomialJacobianMatchesTheFullJacobian) {
  // d/dy of A y + p2 + p3 at y equals the full state-space Jacobian at y0 + y.
  std::mt19937_64 rng(6);
  whirl::Model model = brake();
  const whirl::StateSpaceSystem ss(model.assemble());
  const Eigen::VectorXd q0 = random_state(rng, true);
  const whirl::PolynomialSystem ps = ss.mechanics().expand(q0);
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(2 * kBrakeDofs);
  y0.head(kBrakeDofs) = q0;
  const Eigen::VectorXd y = random_state_space_direction(rng, 3e-5);
  Eigen::MatrixXd Jp(2 * kBrakeDofs, 2 * kBrakeDofs), Jf(2 * kBrakeDofs, 2 * kBrakeDofs);
  ps.jacobian(y, Jp);
  ss.jacobian(y0 + y, Jf);
  EXPECT_LE((Jp - Jf).norm(), kRoundOff * Jf.norm());
}

}  // namespace
