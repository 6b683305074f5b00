#pragma once
/// \file lyapunov.hpp
/// The first Lyapunov coefficient of a Hopf point: from the centre manifold's reduced
/// series (CentreManifold::lyapunov, dense) or from the full sparse system by Kuznetsov's
/// invariant formula (sparse_lyapunov, docs/fe-models.md "Criticality on the sparse path").

#include <Eigen/Core>
#include <complex>
#include <string>

namespace whirl {

struct SparseSystem;

/// The first Lyapunov coefficient of the Hopf point (docs/method.md section 12),
/// computed from the reduced series at p0 written as
/// vc1' = i omega0 vc1 + sum f_ij vc1^i vc2^j:
///
///     c1 = f21 + (i / omega0) (f20 f11 - |f11|^2 - (2/3) |f02|^2)
///
/// (Kuznetsov's c1(0) = i/(2 omega0) (g20 g11 - 2|g11|^2 - |g02|^2/3) + g21/2 with
/// g_ij = i! j! f_ij). The normal form is w' = (lambda(p) + c1 |w|^2) w with w = vc1
/// to leading order; vc1 is measured against the unit-2-norm critical eigenvector
/// (c1 scales with |scale|^2 under another normalisation, Re c1's sign does not).
struct LyapunovCoefficient {
  std::complex<double> c1;   ///< the cubic normal-form coefficient (1/(s * |vc1|^2))
  double l1 = 0.0;           ///< Re(c1) / omega0, the first Lyapunov coefficient (Kuznetsov's normalisation)
  double omega0 = 0.0;       ///< Im(lambda1) at p0 (rad/s)
  // The reduced series' coefficients (NaN from sparse_lyapunov, which has no series).
  std::complex<double> f20;  ///< coefficient of vc1^2 in f1
  std::complex<double> f11;  ///< coefficient of vc1 vc2 in f1
  std::complex<double> f02;  ///< coefficient of vc2^2 in f1
  std::complex<double> f21;  ///< coefficient of vc1^2 vc2 in f1
  bool supercritical = false;  ///< Re(c1) < 0: a stable cycle is born where the equilibrium loses stability

  /// Small-amplitude law |vc1| = sqrt(-dsigma_dp * p_hat / Re c1), with dsigma_dp =
  /// d Re(lambda1)/dp at p0 (transversality, 1/s per parameter unit). NaN when the
  /// argument is negative (no small cycle on that side of p0). The physical
  /// amplitude of state component r is 2 |phi_r| |vc1| to leading order.
  [[nodiscard]] double amplitude(double p_hat, double dsigma_dp) const;
  /// Normal-form frequency omega0 + (domega_dp - dsigma_dp Im c1 / Re c1) p_hat (rad/s).
  [[nodiscard]] double frequency(double p_hat, double dsigma_dp, double domega_dp) const;
  /// One line: c1, l1, super/subcritical.
  [[nodiscard]] std::string report() const;
};

/// The first Lyapunov coefficient of `system`'s Hopf point from its own matrices (no
/// reduction, no centre manifold series): q0 the equilibrium at p0, (lambda, u) the
/// critical pair, Q(lambda) u = 0 with Q(s) = s^2 M + s C + K_t(q0). Kuznetsov's formula
/// (Elements of Applied Bifurcation Theory, 3rd ed., eq. 3.20) on the first-order form with
/// the unit-2-norm state vector (u, lambda u), as the centre manifold's:
///
///     c1 = 1/2 [ w^H C(u, u, conj u) + 2 w^H B(u, K_t^-1 B(u, conj u))
///                + w^H B(conj u, Q(2 i omega)^-1 B(u, u)) ],
///
/// B and C the second and third derivatives of f_nl at q0, w the left eigenvector `left`
/// (Q(lambda)^H w = 0, at any scale: refine_quadratic_eigenpair's) scaled here so that
/// w^H Q'(lambda) u = 1: two sparse LUs (K_t, Q(2 i omega)). The solves are in the whole
/// space, so the complex c1 is the centre manifold's, not only its real part. Throws
/// std::runtime_error when f_nl is not smooth at q0 (a unilateral contact open or at its
/// kink there) or `left` is empty.
[[nodiscard]] LyapunovCoefficient sparse_lyapunov(const SparseSystem& system, const Eigen::VectorXd& q0,
                                                  std::complex<double> lambda, const Eigen::VectorXcd& u,
                                                  const Eigen::VectorXcd& left);

}  // namespace whirl
