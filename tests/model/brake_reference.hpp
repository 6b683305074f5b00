#pragma once
// An independent reference of the bundled brake (docs/model.md), written from the spec's
// text and numbers only: it shares nothing with the TOML file or the library (its own
// parameter list, its own structural matrices from docs/model.md's element list, its own
// Gauss-Legendre rule by Newton on the Legendre recurrence, its own fine quadrature of
// the contact integrals eqs. 1-8 and the closed forms in A_k = pi (R_o^k - R_i^k)
// derived by hand below). Used by the model, equilibrium and eigen tests.

#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

namespace whirl_test {

inline constexpr double kPi = std::numbers::pi;

/// DOF order of docs/model.md (A.1-A.15).
enum BrakeDof : Eigen::Index { xs, ths, pss, phis, xr, thr, psr, yb, thb, zb, psb, ya, tha, za, psa, kBrakeDofs };

/// Every number of docs/model.md's "Parameters (SI)" section.
struct BrakeParameters {
  double mu = 0.3, P = 1.0e6;
  double R_o = 0.076, R_i = 0.024, n_piston = 6, R_po = 0.015, R_pi = 0.0075, d_e = 0.01, R_e = 0.064,
         alpha = 0.005;
  double K1 = 4.6e8, K2 = 4.8e11, K3 = 9.5e16;
  double ms = 5, mr = 5, I_thr = 0.35, I_psr = 0.35, I_ths = 0.28, I_pss = 0.28, I_phis = 0.35, ma = 67.5,
         mb = 185, Ia = 1.2, Ib = 0.7;
  double K_ths = 2.25e6, K_pss = 2.25e6, K_as = 3.3e8, K_br = 3.3e8, K_rr = 1.2e7, K_psab = 4.5e6,
         K_thab = 4.5e6, K_yab = 3.25e8, K_zab = 3.25e8, K_a11 = 1.8e9, K_a12 = 2.1e8, K_a22 = 4.3e7,
         K_b11 = 8.9e7, K_b12 = 2.5e7, K_b22 = 9.6e6, K_rod = 1.0e8;
  double C_phis = 15, C_xs = 60, C_xr = 120, C_as = 1200, C_br = 1500, C_psab = 1, C_thab = 1, C_yab = 1500,
         C_zab = 1500, C_a11 = 6900, C_b11 = 6900, C_a22 = 2, C_b22 = 2;
};

/// M: the diagonal of inertias of docs/model.md's DOF table.
inline Eigen::VectorXd brake_mass(const BrakeParameters& p) {
  Eigen::VectorXd m(kBrakeDofs);
  m << p.ms, p.I_ths, p.I_pss, p.I_phis, p.mr, p.I_thr, p.I_psr, p.mb, p.Ib, p.mb, p.Ib, p.ma, p.Ia, p.ma, p.Ia;
  return m;
}

namespace detail {
inline void ground(Eigen::MatrixXd& K, Eigen::Index i, double k) { K(i, i) += k; }
inline void between(Eigen::MatrixXd& K, Eigen::Index i, Eigen::Index j, double k) {
  K(i, i) += k;
  K(j, j) += k;
  K(i, j) -= k;
  K(j, i) -= k;
}
inline void coupling(Eigen::MatrixXd& K, Eigen::Index i, Eigen::Index j, double k) {
  K(i, j) += k;
  K(j, i) += k;
}
}  // namespace detail

/// K_s: docs/model.md "Structure K_s, C", stiffness terms (no rod, no K_phis).
inline Eigen::MatrixXd brake_structural_stiffness(const BrakeParameters& p) {
  using namespace detail;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(kBrakeDofs, kBrakeDofs);
  ground(K, ths, p.K_ths);
  ground(K, pss, p.K_pss);
  ground(K, xr, p.K_rr);
  ground(K, yb, p.K_b11);
  ground(K, zb, p.K_b11);
  ground(K, thb, p.K_b22);
  ground(K, psb, p.K_b22);
  ground(K, ya, p.K_a11);
  ground(K, za, p.K_a11);
  ground(K, tha, p.K_a22);
  ground(K, psa, p.K_a22);
  coupling(K, yb, thb, p.K_b12);
  coupling(K, zb, psb, p.K_b12);
  coupling(K, ya, tha, p.K_a12);
  coupling(K, za, psa, p.K_a12);
  between(K, ths, tha, p.K_as);
  between(K, pss, psa, p.K_as);
  between(K, thr, thb, p.K_br);
  between(K, psr, psb, p.K_br);
  between(K, ya, yb, p.K_yab);
  between(K, za, zb, p.K_zab);
  between(K, tha, thb, p.K_thab);
  between(K, psa, psb, p.K_psab);
  return K;
}

/// C: docs/model.md "Structure K_s, C", damping terms.
inline Eigen::MatrixXd brake_damping(const BrakeParameters& p) {
  using namespace detail;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(kBrakeDofs, kBrakeDofs);
  ground(C, xs, p.C_xs);
  ground(C, phis, p.C_phis);
  ground(C, xr, p.C_xr);
  ground(C, yb, p.C_b11);
  ground(C, zb, p.C_b11);
  ground(C, thb, p.C_b22);
  ground(C, psb, p.C_b22);
  ground(C, ya, p.C_a11);
  ground(C, za, p.C_a11);
  ground(C, tha, p.C_a22);
  ground(C, psa, p.C_a22);
  between(C, ths, tha, p.C_as);
  between(C, pss, psa, p.C_as);
  between(C, thr, thb, p.C_br);
  between(C, psr, psb, p.C_br);
  between(C, ya, yb, p.C_yab);
  between(C, za, zb, p.C_zab);
  between(C, tha, thb, p.C_thab);
  between(C, psa, psb, p.C_psab);
  return C;
}

/// g = d delta / dq for delta = R_e cos(alpha) phis - d_e cos(alpha) pss + sin(alpha) (xs - R_e ths).
inline Eigen::VectorXd brake_rod_gradient(const BrakeParameters& p) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(kBrakeDofs);
  g[phis] = p.R_e * std::cos(p.alpha);
  g[pss] = -p.d_e * std::cos(p.alpha);
  g[xs] = std::sin(p.alpha);
  g[ths] = -p.R_e * std::sin(p.alpha);
  return g;
}

/// K_s + K_rod g g^T.
inline Eigen::MatrixXd brake_stiffness(const BrakeParameters& p) {
  const Eigen::VectorXd g = brake_rod_gradient(p);
  return brake_structural_stiffness(p) + p.K_rod * g * g.transpose();
}

/// F_hyd = P n_piston pi (R_po^2 - R_pi^2) on xs (errata 7).
inline double brake_hydraulic_force(const BrakeParameters& p) {
  return p.P * p.n_piston * kPi * (p.R_po * p.R_po - p.R_pi * p.R_pi);
}

inline Eigen::VectorXd brake_load(const BrakeParameters& p) {
  Eigen::VectorXd F = Eigen::VectorXd::Zero(kBrakeDofs);
  F[xs] = brake_hydraulic_force(p);
  return F;
}

/// Gauss-Legendre nodes and weights on [-1, 1] by Newton's method on P_n (Numerical Recipes' gauleg),
/// deliberately not the Golub-Welsch eigenvalue method the library uses.
inline void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(static_cast<std::size_t>(n), 0.0);
  w.assign(static_cast<std::size_t>(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[static_cast<std::size_t>(i)] = z;
    w[static_cast<std::size_t>(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

/// The generalised contact forces of docs/model.md by a fine quadrature of eqs. 1-8:
/// composite Gauss-Legendre in r (panels x order nodes) and the trapezoidal rule in
/// theta (angles points). `scale` holds the integrals of |N| |dx/dq_i| (|N| r for phis),
/// the natural size of each component against which round-off is measured.
struct ContactQuadrature {
  Eigen::VectorXd force;
  Eigen::VectorXd scale;
};

inline ContactQuadrature brake_contact_quadrature(const BrakeParameters& p, const Eigen::VectorXd& q,
                                                  int panels = 16, int order = 8, int angles = 256) {
  std::vector<double> xg, wg;
  gauss_legendre(order, xg, wg);
  const double u = q[xs] - q[xr], a = q[ths] - q[thr], b = q[pss] - q[psr];
  double Fx = 0, Mth = 0, Mps = 0, Mx = 0, aF = 0, aMth = 0, aMps = 0, aMx = 0;
  const double h = (p.R_o - p.R_i) / panels;
  for (int e = 0; e < panels; ++e) {
    const double left = p.R_i + e * h;
    for (int g = 0; g < order; ++g) {
      const double r = left + 0.5 * h * (xg[static_cast<std::size_t>(g)] + 1.0);
      const double wr = 0.5 * h * wg[static_cast<std::size_t>(g)];
      for (int k = 0; k < angles; ++k) {
        const double th = 2.0 * kPi * k / angles;
        const double s = std::sin(th), c = std::cos(th);
        const double x = u - r * s * a - r * c * b;  // eq. 4
        const double N = p.K1 * x + p.K2 * x * x + p.K3 * x * x * x;  // eq. 1
        const double dA = wr * (2.0 * kPi / angles) * r;  // r dr dtheta
        Fx += N * dA;
        Mth += N * r * s * dA;
        Mps += N * r * c * dA;
        Mx += N * r * dA;
        aF += std::abs(N) * dA;
        aMth += std::abs(N * r * s) * dA;
        aMps += std::abs(N * r * c) * dA;
        aMx += std::abs(N) * r * dA;
      }
    }
  }
  ContactQuadrature out{Eigen::VectorXd::Zero(kBrakeDofs), Eigen::VectorXd::Zero(kBrakeDofs)};
  out.force[xs] = -Fx;
  out.force[xr] = Fx;
  out.force[ths] = Mth;
  out.force[thr] = -Mth;
  out.force[pss] = Mps;
  out.force[psr] = -Mps;
  out.force[phis] = p.mu * Mx;
  out.scale[xs] = out.scale[xr] = aF;
  out.scale[ths] = out.scale[thr] = aMth;
  out.scale[pss] = out.scale[psr] = aMps;
  out.scale[phis] = std::abs(p.mu) * aMx;
  return out;
}

/// A_k = pi (R_o^k - R_i^k) (eq. 9).
inline double annulus_moment(const BrakeParameters& p, int k) {
  return kPi * (std::pow(p.R_o, k) - std::pow(p.R_i, k));
}

/// The exact integrals of eqs. 5-8 for N = K1 x + K2 x^2 + K3 x^3, derived by hand:
/// with u = xs - xr, a = ths - thr, b = pss - psr, rho^2 = a^2 + b^2, x = u - r w,
/// w = a sin + b cos, int w dtheta = int w^3 dtheta = 0, int w^2 = pi rho^2,
/// int w sin = pi a, int w^2 sin = 0, int w^3 sin = (3 pi / 4) a rho^2:
///   F_X  = A2 P(u) + (A4 / 4) rho^2 (K2 + 3 K3 u)                   (eq. 9 with its A_4 term)
///   M_X  = mu [(2/3) A3 P(u) + (A5 / 5) rho^2 (K2 + 3 K3 u)]        (eq. 11)
///   M_th = int N r^2 sin = -(A4 / 4) a P'(u) - (A6 / 8) K3 a rho^2  (errata 5: A_4 on the K1 term)
///   M_ps = int N r^2 cos = -(A4 / 4) b P'(u) - (A6 / 8) K3 b rho^2
/// with P(u) = K1 u + K2 u^2 + K3 u^3 and P'(u) = K1 + 2 K2 u + 3 K3 u^2.
struct ContactClosedForm {
  double F_X, M_X, M_theta, M_psi;
};

inline ContactClosedForm brake_contact_closed_form(const BrakeParameters& p, const Eigen::VectorXd& q) {
  const double u = q[xs] - q[xr], a = q[ths] - q[thr], b = q[pss] - q[psr];
  const double rho2 = a * a + b * b;
  const double A2 = annulus_moment(p, 2), A3 = annulus_moment(p, 3), A4 = annulus_moment(p, 4),
               A5 = annulus_moment(p, 5), A6 = annulus_moment(p, 6);
  const double P = p.K1 * u + p.K2 * u * u + p.K3 * u * u * u;
  const double dP = p.K1 + 2.0 * p.K2 * u + 3.0 * p.K3 * u * u;
  ContactClosedForm out{};
  out.F_X = A2 * P + 0.25 * A4 * rho2 * (p.K2 + 3.0 * p.K3 * u);
  out.M_X = p.mu * (2.0 / 3.0 * A3 * P + 0.2 * A5 * rho2 * (p.K2 + 3.0 * p.K3 * u));
  out.M_theta = -0.25 * A4 * a * dP - A6 / 8.0 * p.K3 * a * rho2;
  out.M_psi = -0.25 * A4 * b * dP - A6 / 8.0 * p.K3 * b * rho2;
  return out;
}

/// The generalised forces from the closed form (same sign conventions as the quadrature).
inline Eigen::VectorXd brake_contact_closed_form_forces(const BrakeParameters& p, const Eigen::VectorXd& q) {
  const ContactClosedForm c = brake_contact_closed_form(p, q);
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(kBrakeDofs);
  Q[xs] = -c.F_X;
  Q[xr] = c.F_X;
  Q[ths] = c.M_theta;
  Q[thr] = -c.M_theta;
  Q[pss] = c.M_psi;
  Q[psr] = -c.M_psi;
  Q[phis] = c.M_X;
  return Q;
}

/// The brake's static residual K q - F - Q(q), entirely from this reference.
inline Eigen::VectorXd brake_reference_residual(const BrakeParameters& p, const Eigen::VectorXd& q) {
  return brake_stiffness(p) * q - brake_load(p) - brake_contact_quadrature(p, q).force;
}

}  // namespace whirl_test
