#pragma once
/// \file centre_manifold.hpp
/// Centre-manifold reduction of a polynomial system at a Hopf point, with the
/// parameter offset p_hat = p - p0 as an unfolding variable (paper section 5,
/// eqs. 46-50, Appendix C; docs/method.md sections 6, 7 and 12).
///
/// Modal coordinates v = V^-1 y = (vc1, vc2, vs) with V = [phi, conj(phi), stable
/// eigenvectors]; the stable coordinates are slaved to the critical ones by
///
///     vs = h(vc1, vc2, p_hat) = sum_{2 <= i+j+l <= m} a_ijl vc1^i vc2^j p_hat^l   (eq. 48)
///
/// solved order by order from the homological equations of the invariance
/// equation (eq. 47). The reduced right-hand side vc' = f(vc) is returned as a
/// pair of `BivariateSeries` (eq. 59), and the first Lyapunov coefficient of the
/// Hopf point follows from its quadratic and cubic coefficients.

#include <Eigen/Core>
#include <array>
#include <complex>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "whirl/lyapunov.hpp"
#include "whirl/polynomial_system.hpp"
#include "whirl/series.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Highest manifold order m accepted: the homological equations grow as m^3 (with the
/// unfolding) and the series' coefficients grow geometrically, so that far beyond this the
/// manifold means nothing on any model (order 12 on the brake already gives metres).
inline constexpr int kMaxManifoldOrder = 24;

/// Settings of the centre-manifold reduction.
struct CentreManifoldOptions {
  /// m, the highest total degree of h in (vc1, vc2, p_hat) (eq. 48); 2 <= m <= kMaxManifoldOrder.
  int order = 2;
  /// true: the full unfolding h(vc, p_hat) with the parameter terms of the system
  /// (eqs. 47-49); false: the paper's simplified form h(vc) at p0 (eq. 50,
  /// a_ijl = 0 for l != 0, computed with p_hat = 0 and no parameter terms).
  bool unfold = false;
  /// A homological denominator |i lambda1 + j lambda2 - lambda_sk| below
  /// resonance_threshold * omega0 is reported as a near-resonance warning. A few
  /// percent is needed on the brake: the stable partner of the coalescing pair
  /// sits about 3 % away from the critical frequency (docs/method.md section 13).
  double resonance_threshold = 0.05;
  /// A complex eigenvalue is "on the imaginary axis" when |Re lambda| <=
  /// centre_tolerance * |lambda| (a damping ratio); a real eigenvalue counts as a
  /// zero eigenvalue when |lambda| <= centre_tolerance * spectral radius.
  double centre_tolerance = 1e-6;

  /// Throws std::invalid_argument naming the offending field and its bound.
  void validate() const;
};

/// One homological denominator that is small compared with omega0: the
/// coefficient a_k,ijl it divides is large and the polynomial manifold is
/// unreliable in that direction.
struct ResonanceWarning {
  Eigen::Index stable_index = 0;          ///< k, 0-based among the stable coordinates (v index k + 2)
  int i = 0;                              ///< power of vc1
  int j = 0;                              ///< power of vc2
  int l = 0;                              ///< power of p_hat
  std::complex<double> stable_eigenvalue; ///< lambda_sk (rad/s)
  std::complex<double> denominator;       ///< i lambda1 + j lambda2 - lambda_sk (rad/s)
  double relative_distance = 0.0;         ///< |denominator| / omega0
};

/// The residual of the invariance equation (eq. 47) at one point, evaluated with
/// the full (untruncated) non-linear terms:
/// r = || Dh . (Jc vc + G(vc, h, p_hat)) - Js h - H(vc, h, p_hat) ||_2.
struct InvarianceResidual {
  double absolute = 0.0;  ///< ||r||_2 in modal units per second
  double scale = 0.0;     ///< ||Js h||_2 + ||H(vc, h, p_hat)||_2, the size of the terms that must cancel
  double relative = 0.0;  ///< absolute / scale (0 when both vanish, +inf when only scale does)
};

/// The worst invariance residual over a set of points (e.g. the samples of a cycle).
struct MaxInvarianceResidual {
  double max_absolute = 0.0;     ///< largest InvarianceResidual::absolute
  double max_relative = 0.0;     ///< largest InvarianceResidual::relative
  std::size_t worst_index = 0;   ///< index of the point with the largest relative residual
};

/// A state reconstructed from centre coordinates: y = V [vc; h(vc, p_hat)]
/// (docs/method.md section 10), about the equilibrium branch.
struct LiftedState {
  Eigen::VectorXd state;        ///< Re(y), the real state vector
  double imaginary_norm = 0.0;  ///< ||Im(y)||_2: round-off when vc2 = conj(vc1) (a conjugacy check)
};

/// Many lifted states at once (e.g. the samples of a cycle).
struct LiftedStates {
  Eigen::MatrixXd states;       ///< column k: Re(y) at point k
  double imaginary_norm = 0.0;  ///< max over the points of ||Im(y)||_2
};

namespace detail {
struct CentreManifoldData;
}

/// The result of the reduction: the modal basis, the manifold coefficients a_ijl
/// and the functions built on them. Every member function requires
/// status == Status::Converged (it throws std::logic_error otherwise).
class CentreManifold {
 public:
  Status status = Status::InvalidInput;  ///< Converged, InvalidInput (no single critical pair, unstable modes,
                                         ///< non-finite data) or Singular (V not invertible, exact resonance)
  std::string message;                   ///< what happened, in one sentence
  int order = 0;                         ///< m, the degree of h
  bool unfold = false;                   ///< whether h depends on p_hat
  Eigen::Index dimension = 0;            ///< n, the number of state variables

  /// All eigenvalues of A in the order of v: lambda1 = i omega0 (Im > 0), lambda2 =
  /// conj(lambda1), then the stable ones (pairs adjacent, exact conjugates). rad/s.
  Eigen::VectorXcd eigenvalues;
  Eigen::MatrixXcd modal_basis;          ///< V, columns the eigenvectors in the order of v (unit 2-norm)
  Eigen::MatrixXcd modal_basis_inverse;  ///< V^-1 (LU)
  std::complex<double> critical_eigenvalue;  ///< lambda1 as computed (its real part is the Hopf point's error)
  double omega0 = 0.0;                   ///< Im(lambda1), rad/s
  double eigen_residual = 0.0;           ///< ||A V - V Lambda||_F / (||A||_F ||V||_F)
  double inverse_rcond = 0.0;            ///< LU estimate of 1 / cond_1(V)
  double stability_margin = 0.0;         ///< -max Re(lambda_s) over the stable eigenvalues (1/s)
  int series_degree = 0;                 ///< total degree of the reduced series: max(1, max term degree) * m (eq. 59)
  std::vector<ResonanceWarning> warnings;  ///< every near-resonant (k, i, j, l) that was solved

  /// a_k,ijl for all stable k (a vector of size n - 2, eq. 48); zero for any
  /// (i, j, l) outside the computed range (i + j + l > m, or l != 0 when !unfold).
  [[nodiscard]] Eigen::VectorXcd coefficient(int i, int j, int l = 0) const;

  /// h(vc1, vc2, p_hat), the stable modal coordinates on the manifold (eq. 48).
  [[nodiscard]] Eigen::VectorXcd manifold(std::complex<double> vc1, std::complex<double> vc2, double p_hat = 0.0) const;

  /// The paper's simplified reduced system (eq. 50): f = Jc(p) vc + G(vc, h(vc), p0)
  /// with Jc(p) = diag(lambda_at_p, conj(lambda_at_p)) supplied by the caller (the
  /// critical eigenvalue at the actual p, rad/s) and the non-linear terms at p0.
  /// Uses the p_hat-free part of h. Degree series_degree in (vc1, vc2).
  [[nodiscard]] std::array<BivariateSeries, 2> reduced_series_simplified(std::complex<double> lambda_at_p) const;

  /// The unfolded reduced system (eq. 49) at a numeric p_hat: f = Jc vc + G(vc,
  /// h(vc, p_hat), p_hat) with Jc = diag(lambda1, lambda2) at p0 and the parameter-
  /// dependent linear part p_hat^l V^-1 A_l V inside G; the p_hat powers are
  /// collapsed. Requires unfold == true (throws std::logic_error otherwise).
  [[nodiscard]] std::array<BivariateSeries, 2> reduced_series_unfolded(double p_hat) const;

  /// reduced_series_unfolded(p_hat) when unfold, else
  /// reduced_series_simplified(lambda_at_p) (p_hat unused).
  [[nodiscard]] std::array<BivariateSeries, 2> reduced_series(double p_hat, std::complex<double> lambda_at_p) const;

  /// The first Lyapunov coefficient from the reduced series at p0. Computed with
  /// the requested m; only the order-2 terms of h reach the cubic coefficient, so
  /// the result is exact for any m >= 2.
  [[nodiscard]] LyapunovCoefficient lyapunov() const;

  /// Residual of the invariance equation (eq. 47) at (vc1, vc2, p_hat) with the
  /// full non-linear terms of the system at p_hat (also in the simplified form,
  /// where it measures the error of freezing h at p0). Real states need vc2 = conj(vc1).
  [[nodiscard]] InvarianceResidual invariance_residual(std::complex<double> vc1, std::complex<double> vc2,
                                                       double p_hat = 0.0) const;

  /// The worst invariance residual over points (vc1, vc2), e.g. the samples of a cycle.
  [[nodiscard]] MaxInvarianceResidual max_invariance_residual(
      const std::vector<std::array<std::complex<double>, 2>>& points, double p_hat = 0.0) const;

  /// y = V [vc; h(vc, p_hat)], real part, with the size of the imaginary part.
  [[nodiscard]] LiftedState lift(std::complex<double> vc1, std::complex<double> vc2, double p_hat = 0.0) const;
  /// The same at every point (vc1, vc2), through the state-space coefficients
  /// V [e; a_ij(p_hat)] of each monomial: no n x n product per point.
  [[nodiscard]] LiftedStates lift(const std::vector<std::array<std::complex<double>, 2>>& points,
                                  double p_hat = 0.0) const;

  /// A few lines: status, n, omega0, m, unfolding, conditioning, warnings.
  [[nodiscard]] std::string report() const;

 private:
  std::shared_ptr<const detail::CentreManifoldData> data_;
  void require_converged(const char* where) const;
  friend CentreManifold compute_centre_manifold(const PolynomialSystem& system, const CentreManifoldOptions& options);
};

/// Reduce `system` (expanded about its equilibrium branch, a Hopf point at
/// p_hat = 0) to its centre manifold (eqs. 46-50). Throws std::invalid_argument
/// for bad options or a malformed system (sizes, indices, degrees); returns
/// Status::InvalidInput when A has no single critical pair with every other
/// eigenvalue in the left half-plane.
[[nodiscard]] CentreManifold compute_centre_manifold(const PolynomialSystem& system,
                                                     const CentreManifoldOptions& options = {});

}  // namespace whirl
