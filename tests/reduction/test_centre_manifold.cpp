// Tests of the centre-manifold reduction (docs/method.md sections 6, 7, 12; paper
// section 5 and Appendix C). Every expected value is derived independently:
// Appendix C's order-2 closed forms rebuilt from PolynomialSystem::multilinear,
// a system whose manifold and normal form are known in closed form (to any
// order), the Guckenheimer-Holmes formula for planar Hopf points, direct
// evaluation of the system's right-hand side, and scaling laws in the amplitude.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <random>
#include <stdexcept>
#include <vector>

#include "whirl/centre_manifold.hpp"
#include "whirl/polynomial_system.hpp"

namespace {

using whirl::CentreManifold;
using whirl::CentreManifoldOptions;
using whirl::PolynomialSystem;
using whirl::PolynomialTerm;
using whirl::SparseVector;
using whirl::Status;
using cd = std::complex<double>;
const cd I{0.0, 1.0};

// Round-off of O(1) quantities after an eigen-decomposition and a few products of
// well-conditioned matrices (cond(V) ~ 10 on the random systems below).
constexpr double kRoundOff = 1e-11;

SparseVector sparse(const Eigen::VectorXd& x) {
  SparseVector s;
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (x[i] != 0.0) s.emplace_back(i, x[i]);
  return s;
}

PolynomialTerm term(int degree, int parameter_power, double c, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  PolynomialTerm t;
  t.degree = degree;
  t.parameter_power = parameter_power;
  t.coefficient = c;
  t.a = sparse(a);
  t.b = sparse(b);
  return t;
}

Eigen::VectorXd unit(Eigen::Index n, Eigen::Index i) { return Eigen::VectorXd::Unit(n, i); }

/// A real block-diagonal matrix with the given eigenvalues (pairs as 2x2 rotation blocks).
Eigen::MatrixXd block_diagonal(const std::vector<cd>& representatives) {
  Eigen::Index n = 0;
  for (const auto& l : representatives) n += l.imag() != 0.0 ? 2 : 1;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::Index k = 0;
  for (const auto& l : representatives) {
    if (l.imag() != 0.0) {
      A.block(k, k, 2, 2) << l.real(), -l.imag(), l.imag(), l.real();
      k += 2;
    } else {
      A(k, k) = l.real();
      ++k;
    }
  }
  return A;
}

/// y = T u: the same system in mixed coordinates u (A -> T^-1 A T, a -> T^T a, b -> T^-1 b).
PolynomialSystem transform(const PolynomialSystem& s, const Eigen::MatrixXd& T) {
  const Eigen::MatrixXd Ti = T.inverse();
  const Eigen::Index n = s.dimension();
  PolynomialSystem out;
  out.linear = Ti * s.linear * T;
  for (const auto& A : s.linear_parameter) out.linear_parameter.push_back(Ti * A * T);
  for (const auto& t : s.terms) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::Zero(n);
    for (const auto& [i, v] : t.a) a[i] += v;
    for (const auto& [i, v] : t.b) b[i] += v;
    out.terms.push_back(term(t.degree, t.parameter_power, t.coefficient, T.transpose() * a, Ti * b));
  }
  return out;
}

Eigen::MatrixXd random_matrix(std::mt19937& gen, Eigen::Index rows, Eigen::Index cols, double scale = 1.0) {
  std::normal_distribution<double> nd(0.0, scale);
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) M(i, j) = nd(gen);
  return M;
}

/// A well-conditioned random mixing matrix (identity plus a perturbation).
Eigen::MatrixXd random_mixing(std::mt19937& gen, Eigen::Index n) {
  return Eigen::MatrixXd::Identity(n, n) + random_matrix(gen, n, n, 0.3);
}

/// A random 6-state system: Hopf pair at omega0 = 1.3, a stable pair, two real
/// stable modes, mixed by a random T; quadratic and cubic rank-one terms, a
/// parameter-linear A_1 and parameter-mixed terms (degree 1 and 2 at power 1).
PolynomialSystem random_system(unsigned seed) {
  std::mt19937 gen(seed);
  const Eigen::Index n = 6;
  PolynomialSystem s;
  const Eigen::MatrixXd T = random_mixing(gen, n);
  s.linear = T * block_diagonal({cd(0.0, 1.3), cd(-0.4, 2.9), cd(-0.8, 0.0), cd(-1.7, 0.0)}) * T.inverse();
  s.linear_parameter.push_back(random_matrix(gen, n, n, 0.5));
  for (int k = 0; k < 3; ++k) s.terms.push_back(term(2, 0, 0.7, random_matrix(gen, n, 1), random_matrix(gen, n, 1)));
  for (int k = 0; k < 2; ++k) s.terms.push_back(term(3, 0, -0.4, random_matrix(gen, n, 1), random_matrix(gen, n, 1)));
  s.terms.push_back(term(1, 1, 0.6, random_matrix(gen, n, 1), random_matrix(gen, n, 1)));
  s.terms.push_back(term(2, 1, 0.3, random_matrix(gen, n, 1), random_matrix(gen, n, 1)));
  return s;
}

/// The system with a closed-form manifold, in real coordinates (x, y, z):
///   x' = p x - w y - x z,  y' = w x + p y - y z,  z' = -kappa z + x^2 + y^2.
/// In polar form r' = (p - z) r, theta' = w, and z = H(rho = r^2) solves
/// -2 rho H H' = -kappa H + rho, i.e. H = sum b_n rho^n with b_1 = 1/kappa,
/// b_n = (2/kappa) sum_{p+q=n} q b_p b_q. With rho = 2 |vc1|^2 (unit eigenvector),
/// a_{nn0} = 2^n b_n and every other coefficient is zero; the reduced equation is
/// vc1' = i w vc1 - vc1 H(2 vc1 vc2), so c1 = -2/kappa exactly.
PolynomialSystem exact_system(double w, double kappa) {
  const Eigen::Index n = 3;
  PolynomialSystem s;
  s.linear = Eigen::MatrixXd::Zero(n, n);
  s.linear << 0.0, -w, 0.0, w, 0.0, 0.0, 0.0, 0.0, -kappa;
  s.linear_parameter.push_back(Eigen::Vector3d(1.0, 1.0, 0.0).asDiagonal());
  const Eigen::Vector3d ex = unit(3, 0), ey = unit(3, 1), ez = unit(3, 2);
  // -x z = -(x+z)^2/4 + (x-z)^2/4, and likewise for y.
  s.terms.push_back(term(2, 0, -0.25, ex + ez, ex));
  s.terms.push_back(term(2, 0, 0.25, ex - ez, ex));
  s.terms.push_back(term(2, 0, -0.25, ey + ez, ey));
  s.terms.push_back(term(2, 0, 0.25, ey - ez, ey));
  s.terms.push_back(term(2, 0, 1.0, ex, ez));
  s.terms.push_back(term(2, 0, 1.0, ey, ez));
  return s;
}

/// b_n of the exact manifold z = sum b_n rho^n (see exact_system).
std::vector<double> exact_manifold_series(double kappa, int nmax) {
  std::vector<double> b(static_cast<std::size_t>(nmax) + 1, 0.0);
  b[1] = 1.0 / kappa;
  for (int k = 2; k <= nmax; ++k) {
    double s = 0.0;
    for (int p = 1; p < k; ++p) s += (k - p) * b[static_cast<std::size_t>(p)] * b[static_cast<std::size_t>(k - p)];
    b[static_cast<std::size_t>(k)] = 2.0 / kappa * s;
  }
  return b;
}

double max_abs(const Eigen::VectorXcd& x) { return x.size() ? x.cwiseAbs().maxCoeff() : 0.0; }

// ---------------------------------------------------------------------------------------------

TEST(CentreManifold, ModalBasisIsNormalisedAndConjugate) {
  const auto sys = random_system(11);
  const auto cm = whirl::compute_centre_manifold(sys, {});
  ASSERT_EQ(cm.status, Status::Converged) << cm.report();
  const auto& V = cm.modal_basis;
  const Eigen::MatrixXcd Ac = sys.linear.cast<cd>();
  EXPECT_LT((Ac * V - V * cm.eigenvalues.asDiagonal()).norm(), kRoundOff);
  EXPECT_NEAR(cm.omega0, 1.3, kRoundOff);
  EXPECT_LT(std::abs(cm.critical_eigenvalue.real()), kRoundOff);
  EXPECT_EQ(cm.eigenvalues[1], std::conj(cm.eigenvalues[0]));
  for (Eigen::Index k = 0; k < V.cols(); ++k) EXPECT_NEAR(V.col(k).norm(), 1.0, 1e-14);
  EXPECT_EQ((V.col(1) - V.col(0).conjugate()).norm(), 0.0);  // exact conjugate by construction
  Eigen::Index imax = 0;
  V.col(0).cwiseAbs().maxCoeff(&imax);
  EXPECT_EQ(V(imax, 0).imag(), 0.0);
  EXPECT_GT(V(imax, 0).real(), 0.0);
  // stable pairs exactly conjugate, real modes real
  for (Eigen::Index k = 2; k < V.cols(); ++k) {
    if (cm.eigenvalues[k].imag() > 0.0) {
      EXPECT_EQ(cm.eigenvalues[k + 1], std::conj(cm.eigenvalues[k]));
      EXPECT_EQ((V.col(k + 1) - V.col(k).conjugate()).norm(), 0.0);
    } else if (cm.eigenvalues[k].imag() == 0.0) {
      EXPECT_EQ(V.col(k).imag().norm(), 0.0);
    }
  }
  EXPECT_LT((cm.modal_basis_inverse * V - Eigen::MatrixXcd::Identity(6, 6)).norm(), kRoundOff);
  EXPECT_NEAR(cm.stability_margin, 0.4, kRoundOff);
}

TEST(CentreManifold, OrderTwoMatchesAppendixCClosedForms) {
  const auto sys = random_system(7);
  CentreManifoldOptions opt;
  opt.order = 2;
  opt.unfold = true;
  const auto cm = whirl::compute_centre_manifold(sys, opt);
  ASSERT_EQ(cm.status, Status::Converged) << cm.report();
  const Eigen::Index n = 6, ns = 4;
  const Eigen::MatrixXcd& V = cm.modal_basis;
  const Eigen::MatrixXcd Vinv = V.fullPivLu().inverse();  // independent of the code's LU
  const Eigen::VectorXcd phi = V.col(0), phib = V.col(1);
  // Quadratic part of V^-1 N(V v) on the centre directions, eq. C.1's H2 columns:
  // vc1^2: p2(phi, phi); vc1 vc2: H(k,2) + H(k,n+2) = 2 p2(phi, phib); vc2^2: p2(phib, phib);
  // vc1 p_hat: V^-1 (A_1 phi + sum over degree-1 power-1 terms c (a . phi) b); p_hat^2: none.
  auto p2 = [&](const Eigen::VectorXcd& u1, const Eigen::VectorXcd& u2) {
    return Eigen::VectorXcd(Vinv * sys.multilinear(2, {u1, u2}));
  };
  auto linear_in_p = [&](const Eigen::VectorXcd& u) {
    Eigen::VectorXcd f = sys.linear_parameter[0].cast<cd>() * u;
    for (const auto& t : sys.terms) {
      if (t.degree != 1 || t.parameter_power != 1) continue;
      cd au = 0.0;
      for (const auto& [i, v] : t.a) au += v * u[i];
      for (const auto& [i, v] : t.b) f[i] += t.coefficient * au * v;
    }
    return Eigen::VectorXcd(Vinv * f);
  };
  const Eigen::VectorXcd H200 = p2(phi, phi), H110 = 2.0 * p2(phi, phib), H020 = p2(phib, phib);
  const Eigen::VectorXcd H101 = linear_in_p(phi), H011 = linear_in_p(phib);
  const cd l1 = cm.eigenvalues[0], l2 = cm.eigenvalues[1];
  Eigen::VectorXcd e200(ns), e110(ns), e020(ns), e101(ns), e011(ns);
  for (Eigen::Index k = 0; k < ns; ++k) {
    const cd ls = cm.eigenvalues[k + 2];
    e200[k] = H200[k + 2] / (2.0 * l1 - ls);
    e110[k] = H110[k + 2] / (l1 + l2 - ls);
    e020[k] = H020[k + 2] / (2.0 * l2 - ls);
    e101[k] = H101[k + 2] / (l1 - ls);
    e011[k] = H011[k + 2] / (l2 - ls);
  }
  const double scale = std::max({max_abs(e200), max_abs(e110), max_abs(e101)});
  EXPECT_LT(max_abs(cm.coefficient(2, 0, 0) - e200), kRoundOff * scale);
  EXPECT_LT(max_abs(cm.coefficient(1, 1, 0) - e110), kRoundOff * scale);
  EXPECT_LT(max_abs(cm.coefficient(0, 2, 0) - e020), kRoundOff * scale);
  EXPECT_LT(max_abs(cm.coefficient(1, 0, 1) - e101), kRoundOff * scale);
  EXPECT_LT(max_abs(cm.coefficient(0, 1, 1) - e011), kRoundOff * scale);
  EXPECT_EQ(max_abs(cm.coefficient(0, 0, 2)), 0.0);  // a_002 = -H(k,(n+1)^2)/J_sk = 0 on an equilibrium branch
  EXPECT_GT(scale, 0.05);  // the check is not vacuous
  // outside the computed range
  EXPECT_EQ(max_abs(cm.coefficient(2, 1, 0)), 0.0);
  EXPECT_EQ(max_abs(cm.coefficient(1, 0, 0)), 0.0);
  (void)n;

  // The p_hat-free coefficients do not depend on the unfolding (the p_hat^0
  // homological equations involve only p_hat^0 terms); the simplified form has no l > 0.
  opt.unfold = false;
  const auto simple = whirl::compute_centre_manifold(sys, opt);
  ASSERT_EQ(simple.status, Status::Converged);
  EXPECT_LT(max_abs(simple.coefficient(2, 0, 0) - e200), kRoundOff * scale);
  EXPECT_LT(max_abs(simple.coefficient(1, 1, 0) - e110), kRoundOff * scale);
  EXPECT_EQ(max_abs(simple.coefficient(1, 0, 1)), 0.0);
}

TEST(CentreManifold, ExactManifoldAndCubicCoefficient) {
  const double w = 1.7, kappa = 0.9;
  const auto sys = exact_system(w, kappa);
  const auto b = exact_manifold_series(kappa, 4);
  for (int m : {2, 3, 4, 8}) {
    CentreManifoldOptions opt;
    opt.order = m;
    const auto cm = whirl::compute_centre_manifold(sys, opt);
    ASSERT_EQ(cm.status, Status::Converged) << cm.report();
    EXPECT_NEAR(cm.omega0, w, kRoundOff);
    // a_110 = 2 / kappa (z = r^2 / kappa with r^2 = 2 |vc1|^2), a_220 = 8 / kappa^3, ...
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        if (i + j < 2) continue;
        const double expected =
            (i == j && i <= 4) ? std::pow(2.0, i) * b[static_cast<std::size_t>(i)] : 0.0;
        if (i == j && i > 4) continue;  // beyond the reference series computed here
        EXPECT_NEAR(std::abs(cm.coefficient(i, j)[0] - expected), 0.0, kRoundOff * std::max(1.0, expected))
            << "m = " << m << ", (i, j) = (" << i << ", " << j << ")";
      }
    const auto ly = cm.lyapunov();
    EXPECT_NEAR(ly.c1.real(), -2.0 / kappa, kRoundOff);
    EXPECT_NEAR(ly.c1.imag(), 0.0, kRoundOff);
    EXPECT_NEAR(ly.l1, -2.0 / kappa / w, kRoundOff);
    EXPECT_TRUE(ly.supercritical);
  }
}

TEST(CentreManifold, ArbitraryOrderAgainstExactSeries) {
  const double w = 1.0, kappa = 1.3;
  const int m = 10;
  const auto b = exact_manifold_series(kappa, m / 2);
  CentreManifoldOptions opt;
  opt.order = m;
  const auto cm = whirl::compute_centre_manifold(whirl::PolynomialSystem(exact_system(w, kappa)), opt);
  ASSERT_EQ(cm.status, Status::Converged);
  for (int k = 1; k <= m / 2; ++k) {
    const double expected = std::pow(2.0, k) * b[static_cast<std::size_t>(k)];
    EXPECT_NEAR(cm.coefficient(k, k)[0].real(), expected, 1e-10 * expected) << "k = " << k;
    EXPECT_NEAR(cm.coefficient(k, k)[0].imag(), 0.0, 1e-10 * expected);
  }
}

TEST(CentreManifold, LyapunovCoefficientInvariantUnderMixedCoordinates) {
  const double w = 1.7, kappa = 0.9;
  const auto sys_x = exact_system(w, kappa);
  std::mt19937 gen(2024);
  const Eigen::MatrixXd T = random_mixing(gen, 3);
  const auto sys_u = transform(sys_x, T);
  for (bool unfold : {false, true}) {
    CentreManifoldOptions opt;
    opt.order = 3;
    opt.unfold = unfold;
    const auto cm = whirl::compute_centre_manifold(sys_u, opt);
    ASSERT_EQ(cm.status, Status::Converged) << cm.report();
    // In u coordinates the unit eigenvector is T^-1 phi_x / s, s = ||T^-1 phi_x||, so
    // vc1_x = e^{i gamma} vc1_u / s and c1 scales with |1/s|^2 (Re c1's sign is invariant).
    const Eigen::Vector3cd phi_x(1.0 / std::sqrt(2.0), -I / std::sqrt(2.0), 0.0);
    const double s = (T.inverse().cast<cd>() * phi_x).norm();
    const auto ly = cm.lyapunov();
    EXPECT_NEAR(ly.c1.real(), -2.0 / kappa / (s * s), kRoundOff);
    EXPECT_NEAR(ly.c1.imag(), 0.0, kRoundOff);
    EXPECT_TRUE(ly.supercritical);
    // The predicted physical cycle is the same: 2 ||T phi_u|| |vc1_u| = 2 |vc1_x| in y = T u.
    // sigma(p) = p exactly (A_1 = diag(1, 1, 0) on the rotation block), so dsigma/dp = 1.
    const double p_hat = 1e-3;
    const double amp_u = ly.amplitude(p_hat, 1.0);
    const double amp_x = std::sqrt(kappa * p_hat / 2.0);
    EXPECT_NEAR(2.0 * (T.cast<cd>() * cm.modal_basis.col(0)).norm() * amp_u, 2.0 * amp_x, 1e-10);
    EXPECT_TRUE(std::isnan(ly.amplitude(-p_hat, 1.0)));  // no small cycle below p0
    EXPECT_NEAR(ly.frequency(p_hat, 1.0, 0.0), w, kRoundOff);
  }
}

TEST(CentreManifold, CriticalPairOnTheAxisBesideAStiffMode) {
  // A mechanical A = [[0, I], [-K, -C]] whose stiffness spans 1 to 1e13 (a reduction's
  // modal coordinates span 1e11), with modal damping that leaves the softest mode
  // undamped: its pair is +-i exactly. Unbalanced QR puts it off the axis by more than the
  // tolerance (1e-6 |lambda|); balanced, it is on the axis, and c1 is the one computed in
  // the modal coordinates (K diagonal there; -3/4 for x'' = -x'^3), scaled as above, to the
  // round-off that the stiffness ratio leaves (6e-5).
  const Eigen::Index n = 3;
  std::mt19937 gen(5);
  const Eigen::MatrixXd Phi = Eigen::HouseholderQR<Eigen::MatrixXd>(random_matrix(gen, n, n)).householderQ();
  const Eigen::Vector3d w2(1.0, 9.0, 1e13), c(0.0, 0.3, 1e4);
  PolynomialSystem modal;
  modal.linear = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  modal.linear.topRightCorner(n, n).setIdentity();
  modal.linear.bottomLeftCorner(n, n) = -Eigen::MatrixXd(w2.asDiagonal());
  modal.linear.bottomRightCorner(n, n) = -Eigen::MatrixXd(c.asDiagonal());
  modal.terms.push_back(term(3, 0, -1.0, unit(2 * n, n), unit(2 * n, n)));
  modal.terms.push_back(term(2, 0, 0.5, unit(2 * n, 0) + unit(2 * n, 1), unit(2 * n, n + 1)));
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(2 * n, 2 * n);  // modal = T physical
  T.topLeftCorner(n, n) = Phi.transpose();
  T.bottomRightCorner(n, n) = Phi.transpose();
  const auto reference = whirl::compute_centre_manifold(modal, {});
  ASSERT_EQ(reference.status, Status::Converged) << reference.report();
  const auto cm = whirl::compute_centre_manifold(transform(modal, T), {});
  ASSERT_EQ(cm.status, Status::Converged) << cm.report();
  const double s = (T.inverse().cast<cd>() * reference.modal_basis.col(0)).norm();
  EXPECT_NEAR(cm.lyapunov().c1.real() * s * s, reference.lyapunov().c1.real(),
              1e-3 * std::abs(reference.lyapunov().c1.real()));
}

TEST(CentreManifold, AmplitudeLawMatchesExactCycle) {
  // Exact cycle of exact_system: r' = (p - H(r^2)) r = 0, so H(rho) = p; |vc1| = r / sqrt(2).
  const double w = 1.7, kappa = 2.0, p = 1e-3;
  const auto b = exact_manifold_series(kappa, 12);
  double rho = kappa * p;
  for (int it = 0; it < 50; ++it) {
    double H = 0.0, dH = 0.0;
    for (int k = 12; k >= 1; --k) {
      H = H * rho + b[static_cast<std::size_t>(k)];
      if (k >= 2) dH = dH * rho + k * b[static_cast<std::size_t>(k)];
    }
    H *= rho;
    rho -= (H - p) / dH;
  }
  const auto cm = whirl::compute_centre_manifold(exact_system(w, kappa), {});
  ASSERT_EQ(cm.status, Status::Converged);
  const double predicted = cm.lyapunov().amplitude(p, 1.0);
  // The normal-form law is exact to leading order. The exact cycle has
  // rho = kappa p (1 - 2 p / kappa + O(p^2)), so the law overestimates |vc1| by a
  // relative p / kappa + O(p^2).
  const double relative_error = predicted / std::sqrt(rho / 2.0) - 1.0;
  EXPECT_NEAR(relative_error, p / kappa, 0.05 * p / kappa);
}

/// Planar Hopf point x' = -w y + f(x, y), y' = w x + g(x, y) with general quadratic
/// and cubic f, g. Guckenheimer & Holmes (1983), eq. 3.4.11:
/// a = (f_xxx + f_xyy + g_xxy + g_yyy)/16 + (f_xy (f_xx + f_yy) - g_xy (g_xx + g_yy)
///     - f_xx g_xx + f_yy g_yy) / (16 w),  r' = a r^3 in the normal form,
/// so Re c1 = a in z = x + i y and Re c1 = 2 a in vc1 = z e^{-i theta} / sqrt(2).
TEST(CentreManifold, PlanarHopfNormalFormMatchesGuckenheimerHolmes) {
  std::mt19937 gen(99);
  std::uniform_real_distribution<double> ud(-1.0, 1.0);
  const double w = 2.3;
  // f = F[0] x^2 + F[1] x y + F[2] y^2 + F[3] x^3 + F[4] x^2 y + F[5] x y^2 + F[6] y^3, g likewise.
  double F[7], Gc[7];
  for (auto& c : F) c = ud(gen);
  for (auto& c : Gc) c = ud(gen);
  PolynomialSystem s;
  s.linear.resize(2, 2);
  s.linear << 0.0, -w, w, 0.0;
  const Eigen::Vector2d ex(1, 0), ey(0, 1);
  auto add = [&](const double* C, const Eigen::Vector2d& b) {
    s.terms.push_back(term(2, 0, C[0], ex, b));
    s.terms.push_back(term(2, 0, C[1] / 4.0, ex + ey, b));  // xy = ((x+y)^2 - (x-y)^2)/4
    s.terms.push_back(term(2, 0, -C[1] / 4.0, ex - ey, b));
    s.terms.push_back(term(2, 0, C[2], ey, b));
    s.terms.push_back(term(3, 0, C[3], ex, b));
    // x^2 y = ((x+y)^3 - (x-y)^3 - 2 y^3)/6,  x y^2 = ((x+y)^3 + (x-y)^3 - 2 x^3)/6
    s.terms.push_back(term(3, 0, C[4] / 6.0 + C[5] / 6.0, ex + ey, b));
    s.terms.push_back(term(3, 0, -C[4] / 6.0 + C[5] / 6.0, ex - ey, b));
    s.terms.push_back(term(3, 0, -C[4] / 3.0, ey, b));
    s.terms.push_back(term(3, 0, -C[5] / 3.0, ex, b));
    s.terms.push_back(term(3, 0, C[6], ey, b));
  };
  add(F, ex);
  add(Gc, ey);
  const double fxx = 2 * F[0], fxy = F[1], fyy = 2 * F[2], fxxx = 6 * F[3], fxyy = 2 * F[5];
  const double gxx = 2 * Gc[0], gxy = Gc[1], gyy = 2 * Gc[2], gxxy = 2 * Gc[4], gyyy = 6 * Gc[6];
  const double a = (fxxx + fxyy + gxxy + gyyy) / 16.0 +
                   (fxy * (fxx + fyy) - gxy * (gxx + gyy) - fxx * gxx + fyy * gyy) / (16.0 * w);
  for (int m : {2, 3}) {
    CentreManifoldOptions opt;
    opt.order = m;
    const auto cm = whirl::compute_centre_manifold(s, opt);
    ASSERT_EQ(cm.status, Status::Converged) << cm.report();
    const auto ly = cm.lyapunov();
    EXPECT_NEAR(ly.c1.real(), 2.0 * a, kRoundOff);
    EXPECT_EQ(ly.supercritical, a < 0.0);
    EXPECT_GT(std::abs(a), 0.01);
  }

  // Real AND imaginary parts with the quadratic and cubic terms together, against
  // Kuznetsov's formula (Elements of Applied Bifurcation Theory, eq. 3.20) written here in
  // z = x + i y: z' = i w z + sum g_kl z^k zbar^l / (k! l!), g_kl the Wirtinger derivatives
  // of h = f + i g, c1_z = i/(2w) (g20 g11 - 2|g11|^2 - |g02|^2/3) + g21/2. With whirl's
  // unit eigenvector (1, -i)/sqrt(2), z = sqrt(2) vc1, so c1 = 2 c1_z. A sign slip in the
  // imaginary part of the quadratic contribution changes Im c1 by O(1) here.
  auto h = [&](int k) { return cd(F[k], Gc[k]); };
  const cd hxx = 2.0 * h(0), hxy = h(1), hyy = 2.0 * h(2);
  const cd hxxx = 6.0 * h(3), hxxy = 2.0 * h(4), hxyy = 2.0 * h(5), hyyy = 6.0 * h(6);
  const cd g20 = (hxx - 2.0 * I * hxy - hyy) / 4.0, g11 = (hxx + hyy) / 4.0, g02 = (hxx + 2.0 * I * hxy - hyy) / 4.0;
  const cd g21 = (hxxx + hxyy - I * (hxxy + hyyy)) / 8.0;
  const cd c1_z = I / (2.0 * w) * (g20 * g11 - 2.0 * std::norm(g11) - std::norm(g02) / 3.0) + g21 / 2.0;
  EXPECT_NEAR(c1_z.real(), a, kRoundOff);  // the two independent references agree
  for (int m : {2, 3}) {
    CentreManifoldOptions opt;
    opt.order = m;
    const auto ly = whirl::compute_centre_manifold(s, opt).lyapunov();
    EXPECT_NEAR(ly.c1.real(), 2.0 * c1_z.real(), kRoundOff) << "m = " << m;
    EXPECT_NEAR(ly.c1.imag(), 2.0 * c1_z.imag(), kRoundOff) << "m = " << m;
    EXPECT_GT(std::abs(c1_z.imag() - g21.imag() / 2.0), 0.05) << "the quadratic terms reach Im c1";
  }

  // The pure cubic normal form z' = i w z + (alpha + i beta) |z|^2 z: c1 = 2 (alpha + i beta)
  // exactly (f = alpha x r^2 - beta y r^2, g = beta x r^2 + alpha y r^2).
  const double alpha = -0.35, beta = 0.8;
  double Fa[7] = {0, 0, 0, alpha, -beta, alpha, -beta};
  double Ga[7] = {0, 0, 0, beta, alpha, beta, alpha};
  s.terms.clear();
  add(Fa, ex);
  add(Ga, ey);
  const auto cm = whirl::compute_centre_manifold(s, {});
  ASSERT_EQ(cm.status, Status::Converged);
  const auto ly = cm.lyapunov();
  EXPECT_NEAR(ly.c1.real(), 2.0 * alpha, kRoundOff);
  EXPECT_NEAR(ly.c1.imag(), 2.0 * beta, kRoundOff);
  EXPECT_TRUE(ly.supercritical);
  // frequency law: omega0 + (domega/dp - dsigma/dp Im c1 / Re c1) p_hat
  EXPECT_NEAR(ly.frequency(0.01, 1.0, 0.0), w - 0.01 * beta / alpha, kRoundOff);
}

/// Order of the invariance residual along vc1 = eps e^{i theta} (and p_hat = eps/2
/// in the unfolded form): every homological equation of total degree <= m being
/// satisfied means r = O(eps^{m+1}).
TEST(CentreManifold, InvarianceResidualScalesLikeAmplitudeToTheOrderPlusOne) {
  const auto sys = random_system(5);
  const cd dir = std::exp(0.7 * I);
  for (bool unfold : {false, true}) {
    double previous = std::numeric_limits<double>::infinity();
    for (int m : {2, 3, 4}) {
      CentreManifoldOptions opt;
      opt.order = m;
      opt.unfold = unfold;
      const auto cm = whirl::compute_centre_manifold(sys, opt);
      ASSERT_EQ(cm.status, Status::Converged);
      auto r = [&](double eps) {
        const cd z = eps * dir;
        return cm.invariance_residual(z, std::conj(z), unfold ? 0.5 * eps : 0.0).absolute;
      };
      const double e = 4e-3;
      const double r0 = r(e), r1 = r(e / 2), r2 = r(e / 4);
      const double order01 = std::log2(r0 / r1), order12 = std::log2(r1 / r2);
      EXPECT_NEAR(order01, m + 1, 0.3) << "unfold " << unfold << ", m = " << m;
      EXPECT_NEAR(order12, m + 1, 0.3) << "unfold " << unfold << ", m = " << m;
      // at a small fixed amplitude the residual decreases with m
      const double at = r(1e-2);
      EXPECT_LT(at, previous) << "m = " << m;
      previous = at;
      const auto rel = cm.invariance_residual(1e-2 * dir, std::conj(1e-2 * dir));
      EXPECT_GT(rel.scale, 0.0);
      EXPECT_NEAR(rel.relative, rel.absolute / rel.scale, 1e-15);
    }
  }
}

TEST(CentreManifold, ResidualVanishesOnTheExactManifoldDirection) {
  // exact_system at order m = 4: h = b1 rho + b2 rho^2 exactly, and the first
  // neglected term b3 rho^3 leaves a residual kappa b3 rho^3 = O(|vc1|^6) (only even
  // powers appear, so 6 rather than the generic m + 1 = 5); the maximum over a
  // sampled cycle is the worst sample.
  const auto sys = exact_system(1.7, 0.9);
  CentreManifoldOptions opt;
  opt.order = 4;
  const auto cm = whirl::compute_centre_manifold(sys, opt);
  ASSERT_EQ(cm.status, Status::Converged);
  std::vector<std::array<cd, 2>> cycle;
  for (int k = 0; k < 16; ++k) {
    const cd z = 0.01 * std::exp(2.0 * M_PI * k / 16.0 * I);
    cycle.push_back({z, std::conj(z)});
  }
  cycle.push_back({0.02, 0.02});
  const auto worst = cm.max_invariance_residual(cycle);
  EXPECT_EQ(worst.worst_index, 16u);  // the largest amplitude
  const auto a = cm.invariance_residual(0.02, 0.02), b = cm.invariance_residual(0.01, 0.01);
  EXPECT_NEAR(std::log2(a.absolute / b.absolute), 6.0, 0.1);
  const double rho = 2.0 * 0.01 * 0.01, b3 = exact_manifold_series(0.9, 3)[3];
  EXPECT_NEAR(b.absolute, 0.9 * b3 * rho * rho * rho, 0.05 * 0.9 * b3 * rho * rho * rho);
  EXPECT_DOUBLE_EQ(worst.max_relative, a.relative);
  EXPECT_DOUBLE_EQ(worst.max_absolute, a.absolute);
}

/// The reduced series is the exact composition: f1 evaluated at (vc1, conj vc1)
/// equals row 0 of V^-1 times the system's own right-hand side at y = V [vc; h].
TEST(CentreManifold, ReducedSeriesEqualsDirectEvaluation) {
  auto sys = random_system(3);
  for (bool unfold : {false, true}) {
    CentreManifoldOptions opt;
    opt.order = 3;
    opt.unfold = unfold;
    const auto cm = whirl::compute_centre_manifold(sys, opt);
    ASSERT_EQ(cm.status, Status::Converged);
    EXPECT_EQ(cm.series_degree, 9);
    const double p_hat = unfold ? 0.03 : 0.0;
    const cd lambda_p = cd(0.02, 1.31);  // a caller-supplied critical eigenvalue at p
    const auto f = cm.reduced_series(p_hat, lambda_p);
    ASSERT_EQ(f[0].degree(), 9);
    // the conjugate mirror c2_ij = conj(c1_ji) of a real system
    double mirror = 0.0, largest = 0.0;
    for (int i = 0; i <= 9; ++i)
      for (int j = 0; i + j <= 9; ++j) {
        mirror = std::max(mirror, std::abs(f[1].at(i, j) - std::conj(f[0].at(j, i))));
        largest = std::max(largest, std::abs(f[0].at(i, j)));
      }
    EXPECT_LT(mirror, kRoundOff * largest) << "largest coefficient " << largest;
    EXPECT_GT(std::abs(f[0].at(3, 6)), 0.0);  // degree 3m terms are kept (eq. 59)

    for (double amp : {0.05, 0.2}) {
      const cd z = amp * std::exp(0.4 * I);
      const auto lifted = cm.lift(z, std::conj(z), p_hat);
      EXPECT_LT(lifted.imaginary_norm, 1e-14);
      // V^-1 F(y) rows 0, 1 = lambda1 vc1 + G1, lambda2 vc2 + G2 (unfolded: F at p_hat);
      // simplified: non-linear terms at p0 (F at p_hat = 0) and the linear part lambda(p).
      sys.parameter_offset = p_hat;
      Eigen::VectorXd dydt(6);
      sys.rhs(lifted.state, dydt);
      Eigen::VectorXcd vdot = cm.modal_basis_inverse * dydt.cast<cd>();
      if (!unfold) {
        vdot[0] += (lambda_p - cm.eigenvalues[0]) * z;
        vdot[1] += (std::conj(lambda_p) - cm.eigenvalues[1]) * std::conj(z);
      }
      EXPECT_LT(std::abs(f[0].evaluate(z, std::conj(z)) - vdot[0]), kRoundOff * std::abs(vdot[0]));
      EXPECT_LT(std::abs(f[1].evaluate(z, std::conj(z)) - vdot[1]), kRoundOff * std::abs(vdot[1]));
    }
  }
}

/// The unfolded manifold at fixed p_hat contains the critical eigenspace of the full
/// A(p_hat) (A + p_hat A_1 + the degree-1 parameter terms), so the eigenvalues of the
/// reduced linear part approach lambda(p_hat) as O(p_hat^{m+1}) (h's linear-in-vc part
/// is exact up to p_hat^{m-1}, and enters through the O(p_hat) coupling).
TEST(CentreManifold, UnfoldedLinearPartTracksTheCriticalEigenvalue) {
  const auto sys = random_system(21);
  Eigen::MatrixXd C1 = Eigen::MatrixXd::Zero(6, 6);
  for (const auto& t : sys.terms) {
    if (t.degree != 1 || t.parameter_power != 1) continue;
    for (const auto& [i, bi] : t.b)
      for (const auto& [j, aj] : t.a) C1(i, j) += t.coefficient * bi * aj;
  }
  for (int m : {2, 3}) {
    CentreManifoldOptions opt;
    opt.order = m;
    opt.unfold = true;
    const auto cm = whirl::compute_centre_manifold(sys, opt);
    ASSERT_EQ(cm.status, Status::Converged);
    auto error = [&](double p_hat) {
      const Eigen::MatrixXd Ap = sys.linear + p_hat * (sys.linear_parameter[0] + C1);
      const Eigen::VectorXcd ev = Eigen::EigenSolver<Eigen::MatrixXd>(Ap).eigenvalues();
      Eigen::Index k = 0;
      (ev.array() - cm.eigenvalues[0]).abs().minCoeff(&k);
      const auto f = cm.reduced_series_unfolded(p_hat);
      Eigen::Matrix2cd J;
      J << f[0].at(1, 0), f[0].at(0, 1), f[1].at(1, 0), f[1].at(0, 1);
      const Eigen::Vector2cd mu = Eigen::ComplexEigenSolver<Eigen::Matrix2cd>(J).eigenvalues();
      return std::min(std::abs(mu[0] - ev[k]), std::abs(mu[1] - ev[k]));
    };
    const double p = 0.02;
    const double e0 = error(p), e1 = error(p / 2);
    EXPECT_NEAR(std::log2(e0 / e1), m + 1, 0.3) << "m = " << m << ": errors " << e0 << ", " << e1;
    EXPECT_LT(e0, 1e-4);
  }
}

TEST(CentreManifold, LiftOfExactSystem) {
  const double kappa = 0.9;
  CentreManifoldOptions opt;
  opt.order = 4;
  const auto cm = whirl::compute_centre_manifold(exact_system(1.7, kappa), opt);
  ASSERT_EQ(cm.status, Status::Converged);
  const cd z = 0.05 * std::exp(0.3 * I);
  const auto y = cm.lift(z, std::conj(z));
  const double rho = 2.0 * std::norm(z);  // r^2 = x^2 + y^2
  EXPECT_LT(y.imaginary_norm, 1e-15);
  EXPECT_NEAR(y.state[0] * y.state[0] + y.state[1] * y.state[1], rho, 1e-15);
  EXPECT_NEAR(y.state[2], rho / kappa + 2.0 * rho * rho / std::pow(kappa, 3), 1e-15);
  EXPECT_NEAR(std::abs(cm.manifold(z, std::conj(z))[0]), y.state[2], 1e-15);
}

TEST(CentreManifold, BatchLiftIsVTimesTheModalState) {
  // The batch lift goes through per-monomial state vectors; the reference is the
  // definition y = V [vc1; vc2; h(vc1, vc2, p_hat)] from the public basis and manifold.
  const auto sys = random_system(7);
  CentreManifoldOptions opt;
  opt.order = 3;
  opt.unfold = true;
  const auto cm = whirl::compute_centre_manifold(sys, opt);
  ASSERT_EQ(cm.status, Status::Converged);
  std::vector<std::array<cd, 2>> points;
  for (int k = 0; k < 5; ++k) points.push_back({0.1 * std::exp(cd(0.0, 1.3 * k)), 0.08 * std::exp(cd(0.0, -1.1 * k))});
  const double p_hat = 0.04;
  const auto batch = cm.lift(points, p_hat);
  ASSERT_EQ(batch.states.cols(), 5);
  double imaginary = 0.0;
  for (std::size_t k = 0; k < points.size(); ++k) {
    Eigen::VectorXcd v(cm.dimension);
    v << points[k][0], points[k][1], cm.manifold(points[k][0], points[k][1], p_hat);
    const Eigen::VectorXcd y = cm.modal_basis * v;
    EXPECT_LT((batch.states.col(static_cast<Eigen::Index>(k)) - y.real()).norm(), kRoundOff * y.norm());
    imaginary = std::max(imaginary, y.imag().norm());
  }
  EXPECT_NEAR(batch.imaginary_norm, imaginary, kRoundOff * imaginary);  // vc2 != conj(vc1): a real imaginary part
  EXPECT_GT(imaginary, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Near-resonance

PolynomialSystem resonance_system(cd stable, unsigned seed = 1) {
  std::mt19937 gen(seed);
  PolynomialSystem s;
  const Eigen::MatrixXd T = random_mixing(gen, 5);
  s.linear = T * block_diagonal({cd(0.0, 1.0), stable, cd(-0.6, 0.0)}) * T.inverse();
  s.linear_parameter.push_back(random_matrix(gen, 5, 5, 0.3));
  s.terms.push_back(term(2, 0, 1.0, random_matrix(gen, 5, 1), random_matrix(gen, 5, 1)));
  s.terms.push_back(term(3, 0, 1.0, random_matrix(gen, 5, 1), random_matrix(gen, 5, 1)));
  return s;
}

std::vector<std::array<int, 3>> warned(const CentreManifold& cm) {
  std::vector<std::array<int, 3>> out;
  for (const auto& w : cm.warnings) out.push_back({w.i, w.j, w.l});
  return out;
}

TEST(CentreManifold, NearResonanceWithTwiceTheCriticalFrequency) {
  // lambda_s 3 % of omega0 away from 2 i omega0: a_200 (and a_020 for the partner) are near-resonant.
  const auto cm = whirl::compute_centre_manifold(resonance_system(cd(-0.005, 2.03)), {});
  ASSERT_EQ(cm.status, Status::Converged);
  ASSERT_EQ(cm.warnings.size(), 2u) << cm.report();
  EXPECT_EQ(warned(cm), (std::vector<std::array<int, 3>>{{2, 0, 0}, {0, 2, 0}}));
  EXPECT_NEAR(cm.warnings[0].relative_distance, std::hypot(0.005, 0.03), kRoundOff);
  EXPECT_NE(cm.report().find("near-resonance warnings: 2"), std::string::npos);
}

TEST(CentreManifold, NearResonanceWithTheCriticalFrequency) {
  // The brake's case: the stable partner of the coalescing pair 3 % from i omega0.
  const auto sys = resonance_system(cd(-0.01, 1.03));
  {
    const auto cm = whirl::compute_centre_manifold(sys, {});  // order 2 simplified: i - j = +-2, 0 only
    ASSERT_EQ(cm.status, Status::Converged);
    EXPECT_TRUE(cm.warnings.empty()) << cm.report();
  }
  {
    CentreManifoldOptions opt;
    opt.order = 3;  // (2, 1): 2 lambda1 + lambda2 = i omega0
    const auto cm = whirl::compute_centre_manifold(sys, opt);
    ASSERT_EQ(cm.status, Status::Converged);
    EXPECT_EQ(warned(cm), (std::vector<std::array<int, 3>>{{2, 1, 0}, {1, 2, 0}})) << cm.report();
    opt.resonance_threshold = 0.02;  // 0.0316 omega0 away: not below 2 %
    EXPECT_TRUE(whirl::compute_centre_manifold(sys, opt).warnings.empty());
  }
  {
    CentreManifoldOptions opt;
    opt.unfold = true;  // (1, 0, 1): lambda1 itself, already at order 2
    const auto cm = whirl::compute_centre_manifold(sys, opt);
    ASSERT_EQ(cm.status, Status::Converged);
    EXPECT_EQ(warned(cm), (std::vector<std::array<int, 3>>{{1, 0, 1}, {0, 1, 1}})) << cm.report();
  }
}

TEST(CentreManifold, NoWarningAwayFromResonance) {
  CentreManifoldOptions opt;
  opt.order = 4;
  opt.unfold = true;
  const auto cm = whirl::compute_centre_manifold(resonance_system(cd(-0.1, 1.5)), opt);
  ASSERT_EQ(cm.status, Status::Converged);
  EXPECT_TRUE(cm.warnings.empty()) << cm.report();
}

// ---------------------------------------------------------------------------------------------
// Failure paths

TEST(CentreManifold, RejectsSpectraWithoutASingleCriticalPair) {
  auto expect_invalid = [](const Eigen::MatrixXd& A, const char* what) {
    PolynomialSystem s;
    s.linear = A;
    const auto cm = whirl::compute_centre_manifold(s, {});
    EXPECT_EQ(cm.status, Status::InvalidInput) << what;
    EXPECT_FALSE(cm.message.empty());
    EXPECT_THROW((void)cm.lyapunov(), std::logic_error) << what;
    EXPECT_THROW((void)cm.coefficient(2, 0), std::logic_error) << what;
  };
  expect_invalid(block_diagonal({cd(-0.1, 1.0), cd(-0.5, 0.0)}), "all stable");
  expect_invalid(block_diagonal({cd(0.0, 1.0), cd(0.0, 2.5)}), "two critical pairs");
  expect_invalid(block_diagonal({cd(0.0, 1.0), cd(0.2, 0.0)}), "an unstable mode");
  expect_invalid(block_diagonal({cd(0.0, 1.0), cd(0.0, 0.0)}), "a zero eigenvalue");
  expect_invalid(block_diagonal({cd(0.0, 1.0), cd(-0.3, 2.0), cd(0.1, 3.0)}), "an unstable pair");
  Eigen::MatrixXd nan = block_diagonal({cd(0.0, 1.0), cd(-0.5, 0.0)});
  nan(2, 2) = std::nan("");
  expect_invalid(nan, "non-finite");
  // within the tolerance: a slightly off-axis pair is still critical (a refined Hopf point)
  PolynomialSystem s;
  s.linear = block_diagonal({cd(1e-9, 1.0), cd(-0.5, 0.0)});
  EXPECT_EQ(whirl::compute_centre_manifold(s, {}).status, Status::Converged);
  CentreManifoldOptions tight;
  tight.centre_tolerance = 1e-10;
  EXPECT_EQ(whirl::compute_centre_manifold(s, tight).status, Status::InvalidInput);
}

TEST(CentreManifold, ExactResonanceAndDefectiveMatrixAreSingular) {
  // A stable pair at 2 i omega0 with a real part of 1e-13 (allowed by a tiny
  // centre tolerance): 2 lambda1 - lambda_s ~ 1e-13 omega0 with a non-zero
  // numerator, so a_200 does not exist.
  PolynomialSystem s;
  s.linear = block_diagonal({cd(0.0, 1.0), cd(-1e-13, 2.0)});
  s.terms.push_back(term(2, 0, 1.0, Eigen::Vector4d(1, 0, 0, 0), Eigen::Vector4d(0, 0, 1, 0)));
  CentreManifoldOptions opt;
  opt.centre_tolerance = 1e-15;
  const auto cm = whirl::compute_centre_manifold(s, opt);
  EXPECT_EQ(cm.status, Status::Singular) << cm.report();
  EXPECT_NE(cm.message.find("resonance"), std::string::npos);

  // A Jordan block in the stable part: V is singular.
  PolynomialSystem j;
  j.linear = block_diagonal({cd(0.0, 1.0), cd(-0.5, 0.0), cd(-0.5, 0.0)});
  j.linear(2, 3) = 1.0;
  const auto defective = whirl::compute_centre_manifold(j, {});
  EXPECT_EQ(defective.status, Status::Singular) << defective.report();
}

TEST(CentreManifold, BadOptionsAndMalformedSystemsThrow) {
  auto bad = [](auto mutate) {
    CentreManifoldOptions o;
    mutate(o);
    return o;
  };
  EXPECT_THROW(bad([](auto& o) { o.order = 1; }).validate(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.resonance_threshold = -0.1; }).validate(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.resonance_threshold = std::nan(""); }).validate(), std::invalid_argument);
  EXPECT_THROW(bad([](auto& o) { o.centre_tolerance = 0.0; }).validate(), std::invalid_argument);
  EXPECT_NO_THROW(CentreManifoldOptions{}.validate());

  const auto sys = exact_system(1.0, 1.0);
  EXPECT_THROW((void)whirl::compute_centre_manifold(sys, bad([](auto& o) { o.order = 0; })), std::invalid_argument);
  auto broken = sys;
  broken.terms[0].a.emplace_back(7, 1.0);
  EXPECT_THROW((void)whirl::compute_centre_manifold(broken, {}), std::invalid_argument);
  broken = sys;
  broken.terms[0].degree = 1;  // degree 1 without a parameter power is a linear term
  EXPECT_THROW((void)whirl::compute_centre_manifold(broken, {}), std::invalid_argument);
  broken = sys;
  broken.linear_parameter[0] = Eigen::MatrixXd::Zero(2, 2);
  EXPECT_THROW((void)whirl::compute_centre_manifold(broken, {}), std::invalid_argument);

  const auto simple = whirl::compute_centre_manifold(sys, {});
  ASSERT_EQ(simple.status, Status::Converged);
  EXPECT_THROW((void)simple.reduced_series_unfolded(0.1), std::logic_error);
  EXPECT_NO_THROW((void)simple.reduced_series(0.1, cd(0.1, 1.0)));
}

}  // namespace
