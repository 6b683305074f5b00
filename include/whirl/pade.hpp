#pragma once
/// \file pade.hpp
/// Symmetric off-diagonal (SOD) Pade approximants [M/N] of a two-variable
/// complex power series (paper section 6, eqs. 51-58; docs/method.md section 8;
/// errata 14 and 15), and their analytic gradient (Appendix D).
///
///     [M/N]_f(x, y) = P(x, y) / Q(x, y),
///     P = sum_{0 <= i, j <= M} n_ij x^i y^j,   Q = sum_{0 <= i, j <= N} d_ij x^i y^j,   d_00 = 1.
///
/// With e_ab the coefficients of Q f - P (eq. 53, c_ij = 0 for negative
/// indices, n_ab = 0 outside S_M), the (N+1)^2 - 1 unknowns d_ij are fixed by
///
///     eq. 56: e_ab = 0                      for 0 <= a < M, M < b <= M + N - a,
///     eq. 57: e_ab = 0                      for M < a <= M + N - b, 0 <= b < M,
///     eq. 58: e(s, K - s) + e(K - s, s) = 0 for 1 <= s <= N, K = M + N + 1
///
/// (eq. 58 in its corrected symmetric form, errata 15), then n_ab by eq. 55:
/// e_ab = 0 on S_M.
///
/// Equation count. For M >= N, eqs. 56 and 57 each give sum_{a=0}^{N-1} (N - a)
/// = N(N+1)/2 rows and eq. 58 gives N, in all N^2 + 2N = (N+1)^2 - 1: the system
/// is square. For M < N eq. 56 only has the rows a = 0..M-1, the total is
/// (N+1)^2 - 1 - (N-M)(N-M+1) < (N+1)^2 - 1 and the denominator is not
/// determined; sod_pade() then returns Status::InvalidInput (it never falls back
/// to least squares or a minimum-norm solution).
///
/// Consequence of the matching (used by the tests): every e_ab with
/// a + b <= M + N vanishes, so [M/N]_f - f = O(|(x, y)|^{M+N+1}).

#include <Eigen/Core>
#include <complex>
#include <string>

#include "whirl/series.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Value, gradient and denominator of an approximant at one point (what
/// harmonic balance needs at every time sample, computed in one pass).
struct PadeJet {
  std::complex<double> value;        ///< P / Q
  std::complex<double> d_dx;         ///< d(P/Q)/dx = (P_x Q - P Q_x) / Q^2 (Appendix D)
  std::complex<double> d_dy;         ///< d(P/Q)/dy = (P_y Q - P Q_y) / Q^2 (Appendix D)
  std::complex<double> denominator;  ///< Q(x, y); the other fields are inf/nan where it is 0
};

/// A rational function P(x, y) / Q(x, y) with box index sets (eq. 52):
/// numerator coefficients n_ij, 0 <= i, j <= M, and denominator coefficients
/// d_ij, 0 <= i, j <= N. `numerator()(i, j)` is the coefficient of x^i y^j.
///
/// evaluate(), gradient(), jet() and the *_value() functions do not allocate
/// and are safe to call concurrently on one object.
class PadeApproximant {
 public:
  /// The constant 0 = 0 / 1 ([0/0] with n_00 = 0, d_00 = 1).
  PadeApproximant();

  /// From coefficient matrices; both must be square and non-empty
  /// (throws std::invalid_argument otherwise). d_00 = 1 is what sod_pade()
  /// produces but is not required here (any non-zero Q(0, 0) is usable).
  PadeApproximant(Eigen::MatrixXcd numerator, Eigen::MatrixXcd denominator);

  /// M: the numerator has (M+1) x (M+1) coefficients.
  [[nodiscard]] int numerator_degree() const { return static_cast<int>(numerator_.rows()) - 1; }
  /// N: the denominator has (N+1) x (N+1) coefficients.
  [[nodiscard]] int denominator_degree() const { return static_cast<int>(denominator_.rows()) - 1; }

  /// n_ij, (M+1) x (M+1); entry (i, j) multiplies x^i y^j.
  [[nodiscard]] const Eigen::MatrixXcd& numerator() const { return numerator_; }
  /// d_ij, (N+1) x (N+1); entry (i, j) multiplies x^i y^j.
  [[nodiscard]] const Eigen::MatrixXcd& denominator() const { return denominator_; }

  /// [M/N](x, y) = P(x, y) / Q(x, y) (eq. 52). Not finite where Q = 0.
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> x, std::complex<double> y) const;

  /// (d/dx, d/dy) of P/Q, analytic by the quotient rule (Appendix D).
  [[nodiscard]] Eigen::Vector2cd gradient(std::complex<double> x, std::complex<double> y) const;

  /// Value, both derivatives and Q at once (one Horner pass over each polynomial).
  [[nodiscard]] PadeJet jet(std::complex<double> x, std::complex<double> y) const;

  /// P(x, y).
  [[nodiscard]] std::complex<double> numerator_value(std::complex<double> x, std::complex<double> y) const;
  /// Q(x, y): check it stays away from 0 on a computed cycle.
  [[nodiscard]] std::complex<double> denominator_value(std::complex<double> x, std::complex<double> y) const;

  /// min_k |Q(x_k, y_k)| over the points (x_k, y_k); +infinity for no points.
  /// Throws std::invalid_argument if x and y differ in size.
  [[nodiscard]] double min_abs_denominator(const Eigen::Ref<const Eigen::VectorXcd>& x,
                                           const Eigen::Ref<const Eigen::VectorXcd>& y) const;

 private:
  Eigen::MatrixXcd numerator_;
  Eigen::MatrixXcd denominator_;
};

/// Largest numerator / denominator degree PadeOptions accepts (the (N+1)^2 - 1
/// square system is dense; far below this it is already hopelessly ill-conditioned).
inline constexpr int kMaxPadeDegree = 64;

/// Settings of sod_pade().
struct PadeOptions {
  /// M, numerator degree in each variable (eq. 52); the paper uses 3 (eq. 60).
  int numerator_degree = 3;
  /// N, denominator degree in each variable (eq. 52); the paper uses 2. Must be
  /// <= M for the SOD equations to determine the denominator (see the file comment).
  int denominator_degree = 2;
  /// The denominator system is declared singular when its smallest singular
  /// value is <= singular_tolerance times its largest (condition number >=
  /// 1 / singular_tolerance). 1e-12 leaves about four significant digits in d_ij
  /// at worst in double precision.
  double singular_tolerance = 1e-12;

  /// Throws std::invalid_argument naming the field if a degree is outside
  /// [0, kMaxPadeDegree] or singular_tolerance is not in (0, 1).
  void validate() const;
};

/// Outcome of sod_pade().
struct PadeResult {
  /// Converged: the approximant exists and was computed. Singular: the linear
  /// system of eqs. 56-58 is numerically singular, no [M/N] for this series.
  /// InvalidInput: M < N (under-determined, see the file comment) or a
  /// coefficient is not finite. For any status but Converged, `approximant` is
  /// the constant 0 (with the requested M, N sizes) and must not be used.
  Status status = Status::InvalidInput;
  std::string message;                ///< one line: what happened, with M, N and the numbers
  PadeApproximant approximant;        ///< n_ij, d_ij (d_00 = 1)
  double condition_number = 0.0;      ///< sigma_max / sigma_min of the eqs. 56-58 matrix (1 if N = 0, inf if singular)
  double linear_residual = 0.0;       ///< ||A d - b||_2 / (||A||_2 ||d||_2 + ||b||_2) of that system
  int equations = 0;                  ///< rows of that system (= (N+1)^2 - 1 when it is square)
  int unknowns = 0;                   ///< (N+1)^2 - 1 denominator coefficients d_ij, (i, j) != (0, 0)

  /// "sod-pade [3/2]: converged, 8 equations, condition number 1.2e+03, ...".
  [[nodiscard]] std::string report() const;
};

/// Lowest series degree sod_pade() accepts for [M/N]: eq. 55 reads c_ab for
/// a, b <= M (up to total degree 2M) and, for N >= 1, eq. 58 reads coefficients
/// of total degree M + N + 1. So max(2M, M + N + 1) for N >= 1, 2M for N = 0
/// ([3/2]: 6, [2/2]: 5, [1/1]: 3, [4/3]: 8, [4/2]: 8). Coefficients above the
/// series' degree are unknown, not zero: a caller whose f is exactly a polynomial
/// of lower degree must zero-pad it explicitly.
[[nodiscard]] int required_series_degree(int numerator_degree, int denominator_degree);

/// The SOD Pade approximant [M/N] of f (eqs. 54-58 with the symmetric eq. 58 of
/// errata 15): d_ij from the square system of eqs. 56-58 solved by column-pivoted
/// Householder QR (its SVD condition number reported, Status::Singular if it
/// exceeds 1 / singular_tolerance), then n_ab = sum_{(i,j) in S_N} d_ij c_{a-i, b-j}
/// on S_M (eq. 55).
///
/// Throws std::invalid_argument if the options are invalid (PadeOptions::validate),
/// if f's coefficient matrix is not square, or if f.degree() <
/// required_series_degree(M, N). Returns Status::InvalidInput for M < N (checked
/// first) or non-finite coefficients.
///
/// Symmetry: the equations are invariant under (a, b) <-> (i, j) mirroring, so the
/// approximant of g(x, y) = f(y, x) is the transpose, and for c2_ij = conj(c1_ji)
/// (the second equation of the reduced system) n2 = conj(n1^T), d2 = conj(d1^T).
[[nodiscard]] PadeResult sod_pade(const BivariateSeries& f, const PadeOptions& options = {});

}  // namespace whirl
