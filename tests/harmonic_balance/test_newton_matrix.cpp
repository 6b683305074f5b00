/// The condensed factorisation of the harmonic balance's bordered Newton matrix
/// (BorderedNewtonMatrix) against an independent dense LU of the same matrix,
/// assembled from HarmonicBalanceProblem::jacobian() (the exact derivative of the
/// discrete residual, itself checked against finite differences in
/// test_harmonic_balance.cpp): on the bundled brake at a large cycle, on a system
/// without a linear split (dense path), and on an undamped oscillator whose linear
/// part resonates with the first harmonic (the condensation must give way to the
/// dense factorisation); and on a chain of point forces, condensed onto the inputs and
/// onto the forces' arguments.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <string>

#include "whirl/harmonic_balance.hpp"
#include "whirl/hopf.hpp"
#include "whirl/model.hpp"

namespace {

// Both solves are backward stable; the equilibrated brake matrices have condition
// ~1e6, so they agree to ~1e-10 (measured 6e-13); 1e-8 leaves room for other H.
constexpr double kSolveAgreement = 1e-8;

/// Random bordered system around the harmonic-balance Jacobian at z:
/// K = [[J_hb, C], [B^T, E]] with J_hb the top n(2H+1) block of problem.jacobian().
struct Bordered {
  Eigen::MatrixXd c, b, e, k;
};

Bordered random_borders(whirl::HarmonicBalanceProblem& problem, const Eigen::VectorXd& z, int borders,
                        std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Index nc = problem.coefficient_count(), nz = problem.unknown_count();
  Eigen::MatrixXd jac(nz, nz);
  problem.jacobian(z, jac);
  Bordered out;
  // The first border column is the true frequency column, the first row the phase row.
  out.c = Eigen::MatrixXd::NullaryExpr(nc, borders, [&] { return g(rng); });
  out.b = Eigen::MatrixXd::NullaryExpr(nc, borders, [&] { return g(rng); });
  out.e = Eigen::MatrixXd::NullaryExpr(borders, borders, [&] { return g(rng); });
  out.c.col(0) = jac.col(nc).head(nc);
  out.b.col(0) = jac.row(nc).head(nc).transpose();
  out.e(0, 0) = 0.0;
  out.k.resize(nc + borders, nc + borders);
  out.k.topLeftCorner(nc, nc) = jac.topLeftCorner(nc, nc);
  out.k.topRightCorner(nc, borders) = out.c;
  out.k.bottomLeftCorner(borders, nc) = out.b.transpose();
  out.k.bottomRightCorner(borders, borders) = out.e;
  return out;
}

/// The reference solution: full-pivot LU of K equilibrated by columns, then rows (the
/// brake's K spans 1e-4 to 1e10 before scaling: unscaled, even full pivoting leaves a
/// residual of a few percent).
Eigen::VectorXd reference_solve(const Eigen::MatrixXd& k, const Eigen::VectorXd& f) {
  const Eigen::VectorXd cols = k.cwiseAbs().colwise().maxCoeff().cwiseInverse().transpose();
  Eigen::MatrixXd scaled = k * cols.asDiagonal();
  const Eigen::VectorXd rows = scaled.cwiseAbs().rowwise().maxCoeff().cwiseInverse();
  scaled = rows.asDiagonal() * scaled;
  return cols.cwiseProduct(scaled.fullPivLu().solve(rows.cwiseProduct(f)));
}

/// Relative difference from the reference solution of K x = f.
double relative_difference(const Eigen::VectorXd& x, const Eigen::MatrixXd& k, const Eigen::VectorXd& f) {
  const Eigen::VectorXd ref = reference_solve(k, f);
  return (x - ref).norm() / ref.norm();
}

/// m's solve and transposed solve of a random right-hand side against the reference.
void expect_solves_agree(const whirl::BorderedNewtonMatrix& m, const Bordered& k, std::mt19937_64& rng,
                         const std::string& what) {
  const Eigen::VectorXd f = Eigen::VectorXd::NullaryExpr(k.k.rows(), [&] { return std::normal_distribution<>()(rng); });
  EXPECT_LE(relative_difference(m.solve(f), k.k, f), kSolveAgreement) << what;
  const Eigen::MatrixXd kt = k.k.transpose();
  EXPECT_LE(relative_difference(m.solve_transposed(f), kt, f), kSolveAgreement) << what << ", K^T";
}

/// The brake at 10 bar, mu = 1.1 mu0, with a cycle of realistic size along the
/// critical mode (amplitude of xs ~ 5e-4 m) and harmonics 2-3 filled in.
struct BrakeCycle {
  whirl::StateSpaceSystem system;
  Eigen::VectorXd z;
};

BrakeCycle brake_cycle(int harmonics) {
  whirl::Model model = whirl::load_model(WHIRL_TEST_MODELS_DIR "/brake-sinou2004.toml");
  const whirl::HopfResult hopf = whirl::find_hopf(model, {});
  model.set("mu", 1.1 * hopf.critical_value);
  whirl::StateSpaceSystem system(model.assemble());
  Eigen::VectorXd eq(system.dimension());
  eq << hopf.equilibrium, Eigen::VectorXd::Zero(hopf.equilibrium.size());
  const Eigen::VectorXcd phi = hopf.right_eigenvector;
  const double scale = 5e-4 / std::abs(phi[0]);
  Eigen::MatrixXd c = whirl::linear_mode_guess(eq, phi, scale, harmonics, 0);
  c.col(3) = 0.1 * c.col(1);
  c.col(6) = 0.03 * c.col(2);
  whirl::HarmonicBalanceProblem problem(system, harmonics);
  return {std::move(system), problem.pack(c, hopf.omega_rad_s)};
}

TEST(BorderedNewtonMatrix, CondensedSolveEqualsTheDenseLuOnTheBrake) {
  for (int borders : {1, 2}) {
    BrakeCycle bc = brake_cycle(9);
    whirl::HarmonicBalanceProblem problem(bc.system, 9);
    std::mt19937_64 rng(7 + borders);
    const Bordered k = random_borders(problem, bc.z, borders, rng);
    whirl::BorderedNewtonMatrix m;
    ASSERT_EQ(m.factorise(problem, bc.z, k.c, k.b, k.e), whirl::Status::Converged);
    EXPECT_TRUE(m.condensed());
    // The contact reads 6 of the 30 states: a 6 (2H+1) + 2k capacitance matrix.
    EXPECT_EQ(m.dense_size(), 6 * 19 + 2 * borders);
    expect_solves_agree(m, k, rng, std::to_string(borders) + " borders");
  }
}

/// The brake without the split: the dense path of the same class.
class WithoutSplit final : public whirl::FirstOrderSystem {
 public:
  explicit WithoutSplit(const whirl::FirstOrderSystem& s) : s_(s) {}
  [[nodiscard]] Eigen::Index dimension() const override { return s_.dimension(); }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override { s_.rhs(y, f); }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    s_.jacobian(y, j);
  }

 private:
  const whirl::FirstOrderSystem& s_;
};

TEST(BorderedNewtonMatrix, WithoutASplitTheDensePathSolvesTheSameSystem) {
  BrakeCycle bc = brake_cycle(5);
  const WithoutSplit plain(bc.system);
  whirl::HarmonicBalanceProblem problem(plain, 5);
  std::mt19937_64 rng(3);
  const Bordered k = random_borders(problem, bc.z, 2, rng);
  whirl::BorderedNewtonMatrix m;
  ASSERT_EQ(m.factorise(problem, bc.z, k.c, k.b, k.e), whirl::Status::Converged);
  EXPECT_FALSE(m.condensed());
  EXPECT_EQ(m.dense_size(), problem.coefficient_count() + 2);
  const Eigen::VectorXd f = Eigen::VectorXd::Ones(k.k.rows());
  EXPECT_LE(relative_difference(m.solve(f), k.k, f), kSolveAgreement);
  const Eigen::MatrixXd kt = k.k.transpose();
  EXPECT_LE(relative_difference(m.solve_transposed(f), kt, f), kSolveAgreement);
}

/// Three oscillators driven by the first, x1'' + x1 = -x1^3 + 0.1 (1 - x1^2) x1'
/// (a Van der Pol-Duffing oscillator), x2'' + 0.2 x2' + 4 x2 = 0.5 x1 + x1^2,
/// x3'' + 0.3 x3' + 9 x3 = 0.3 x1 + x1 x1', with the split A = the linear
/// oscillators and couplings, g reading (x1, x1'). The first oscillator is undamped
/// in A: at w = 1 the first harmonic of L0 = D(w) - I (x) A is exactly singular,
/// while the bordered Jacobian at a finite cycle is regular.
class ResonantChain final : public whirl::FirstOrderSystem {
 public:
  [[nodiscard]] Eigen::Index dimension() const override { return 6; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override {
    f = linear() * y;
    f[1] += -y[0] * y[0] * y[0] + 0.1 * (1.0 - y[0] * y[0]) * y[1];
    f[3] += y[0] * y[0];
    f[5] += y[0] * y[1];
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    j = linear();
    j(1, 0) += -3.0 * y[0] * y[0] - 0.2 * y[0] * y[1];
    j(1, 1) += 0.1 * (1.0 - y[0] * y[0]);
    j(3, 0) += 2.0 * y[0];
    j(5, 0) += y[1];
    j(5, 1) += y[0];
  }
  [[nodiscard]] std::optional<whirl::LinearSplit> linear_split() const override {
    return whirl::LinearSplit{linear(), {0, 1}};
  }

 private:
  static Eigen::MatrixXd linear() {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
    a(0, 1) = a(2, 3) = a(4, 5) = 1.0;
    a(1, 0) = -1.0;
    a(3, 2) = -4.0, a(3, 3) = -0.2, a(3, 0) = 0.5;
    a(5, 4) = -9.0, a(5, 5) = -0.3, a(5, 0) = 0.3;
    return a;
  }
};

TEST(BorderedNewtonMatrix, ResonantLinearPartFallsBackToTheDenseFactorisation) {
  const ResonantChain chain;
  whirl::HarmonicBalanceProblem problem(chain, 7);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(6, 15);
  c(0, 1) = 0.5;   // x1 = 0.5 cos t
  c(1, 2) = -0.5;  // x1' = -0.5 sin t
  c(2, 1) = 0.1;
  c(4, 3) = 0.05;
  const Eigen::VectorXd z = problem.pack(c, 1.0);
  std::mt19937_64 rng(5);
  const Bordered k = random_borders(problem, z, 1, rng);
  whirl::BorderedNewtonMatrix m;
  ASSERT_EQ(m.factorise(problem, z, k.c, k.b, k.e), whirl::Status::Converged);
  EXPECT_FALSE(m.condensed());
  const Eigen::VectorXd f = Eigen::VectorXd::Ones(k.k.rows());
  EXPECT_LE(relative_difference(m.solve(f), k.k, f), kSolveAgreement);
  // Off resonance (w = 1.3) the same system condenses.
  const Eigen::VectorXd z2 = problem.pack(c, 1.3);
  const Bordered k2 = random_borders(problem, z2, 1, rng);
  ASSERT_EQ(m.factorise(problem, z2, k2.c, k2.b, k2.e), whirl::Status::Converged);
  EXPECT_TRUE(m.condensed());
  EXPECT_LE(relative_difference(m.solve(f), k2.k, f), kSolveAgreement);
}

/// Three damped oscillators coupled by two point forces on the differences of their
/// positions, phi_1(s) = -s^3 on s_1 = x1 - x2 and phi_2(s) = -0.5 s^2 - s^3 on
/// s_2 = x2 - x3, each acting equally and oppositely on its two masses: g reads three
/// states (x1, x2, x3) but has rank 2. With `point_forces` the split says so.
class PairChain final : public whirl::FirstOrderSystem {
 public:
  explicit PairChain(bool point_forces) : point_forces_(point_forces) {}
  [[nodiscard]] Eigen::Index dimension() const override { return 6; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> f) const override {
    const Eigen::Vector2d s = inputs() * y;
    f = linear() * y + outputs() * Eigen::Vector2d(-std::pow(s[0], 3), -0.5 * s[1] * s[1] - std::pow(s[1], 3));
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> j) const override {
    Eigen::Vector2d d;
    slopes(inputs() * y, d);
    j = linear() + outputs() * d.asDiagonal() * inputs();
  }
  [[nodiscard]] std::optional<whirl::LinearSplit> linear_split() const override {
    whirl::LinearSplit split{linear(), {0, 2, 4}};
    if (point_forces_) split.point_forces = whirl::PointForces{inputs(), outputs(), slopes};
    return split;
  }

 private:
  static void slopes(const Eigen::Ref<const Eigen::VectorXd>& s, Eigen::Ref<Eigen::VectorXd> d) {
    d[0] = -3.0 * s[0] * s[0];
    d[1] = -s[1] - 3.0 * s[1] * s[1];
  }
  static Eigen::MatrixXd inputs() {
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(2, 6);
    g(0, 0) = 1.0, g(0, 2) = -1.0, g(1, 2) = 1.0, g(1, 4) = -1.0;
    return g;
  }
  static Eigen::MatrixXd outputs() {
    Eigen::MatrixXd p = Eigen::MatrixXd::Zero(6, 2);
    p(1, 0) = 1.0, p(3, 0) = -1.0, p(3, 1) = 1.0, p(5, 1) = -1.0;
    return p;
  }
  static Eigen::MatrixXd linear() {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(6, 6);
    a(0, 1) = a(2, 3) = a(4, 5) = 1.0;
    a(1, 0) = -1.0, a(1, 1) = -0.05;
    a(3, 2) = -4.0, a(3, 3) = -0.2, a(3, 0) = 0.5;
    a(5, 4) = -9.0, a(5, 5) = -0.3;
    return a;
  }
  bool point_forces_;
};

TEST(BorderedNewtonMatrix, PointForcesCondenseOntoTheirArguments) {
  // x1 = 0.6 cos t, the other two masses out of phase, a mean offset of x3.
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(6, 15);
  c.block(0, 1, 4, 2) << 0.6, 0.0, 0.0, -0.6, 0.2, 0.1, 0.1, -0.2;
  c(4, 3) = 0.05, c(4, 0) = 0.01;
  for (const bool point_forces : {false, true}) {
    const PairChain chain(point_forces);
    whirl::HarmonicBalanceProblem problem(chain, 7);
    std::mt19937_64 rng(11);
    const Bordered k = random_borders(problem, problem.pack(c, 1.3), 2, rng);
    whirl::BorderedNewtonMatrix m;
    ASSERT_EQ(m.factorise(problem, problem.pack(c, 1.3), k.c, k.b, k.e), whirl::Status::Converged);
    EXPECT_TRUE(m.condensed());
    // Two arguments against three input states, over 2H+1 = 15 coefficients, and 2 borders.
    EXPECT_EQ(m.dense_size(), (point_forces ? 2 : 3) * 15 + 4);
    expect_solves_agree(m, k, rng, point_forces ? "point forces" : "input states");
  }
}

TEST(StateSpaceSystem, PointForcesOfTheBrakeAreItsNonlinearJacobian) {
  // df/dy - A = P diag(phi'(G y)) G at a state with the contact strongly non-linear.
  whirl::Model model = whirl::load_model(WHIRL_TEST_MODELS_DIR "/brake-sinou2004.toml");
  const whirl::HopfResult hopf = whirl::find_hopf(model, {});
  const whirl::StateSpaceSystem system(model.assemble());
  const auto split = system.linear_split();
  ASSERT_TRUE(split && split->point_forces);
  const whirl::PointForces& pf = *split->point_forces;
  std::mt19937_64 rng(13);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(system.dimension());
  y.head(hopf.equilibrium.size()) = hopf.equilibrium;
  y.head(hopf.equilibrium.size()) += Eigen::VectorXd::NullaryExpr(hopf.equilibrium.size(), [&] { return g(rng); })
                                         .cwiseProduct(hopf.equilibrium.cwiseAbs()) * 0.5;
  Eigen::MatrixXd jac(system.dimension(), system.dimension());
  system.jacobian(y, jac);
  Eigen::VectorXd d(pf.inputs.rows());
  pf.slopes(pf.inputs * y, d);
  const Eigen::MatrixXd nonlinear = jac - split->linear;
  ASSERT_GT(nonlinear.norm(), 0.0);
  EXPECT_LE((pf.outputs * d.asDiagonal() * pf.inputs - nonlinear).norm(), 1e-12 * nonlinear.norm());
}

}  // namespace
