#pragma once
/// \file series.hpp
/// Two-variable complex power series f(x, y) = sum c_ij x^i y^j (paper eq. 51),
/// the form of the reduced centre-manifold right-hand side (eq. 59) and the
/// input of the SOD Pade approximant (eqs. 52-58).

#include <Eigen/Core>
#include <complex>

namespace whirl {

/// A truncated two-variable power series with complex coefficients.
/// `coefficients(i, j)` is c_ij, the coefficient of x^i y^j; the matrix is
/// (degree+1) x (degree+1) and entries with i + j > degree are zero.
struct BivariateSeries {
  Eigen::MatrixXcd coefficients;

  /// A zero series of total degree `degree`.
  static BivariateSeries zero(int degree) {
    return {Eigen::MatrixXcd::Zero(degree + 1, degree + 1)};
  }

  /// Highest total degree that can be stored.
  [[nodiscard]] int degree() const { return static_cast<int>(coefficients.rows()) - 1; }

  /// c_ij, zero outside the stored range (negative indices included).
  [[nodiscard]] std::complex<double> at(int i, int j) const {
    if (i < 0 || j < 0 || i > degree() || j > degree()) return {0.0, 0.0};
    return coefficients(i, j);
  }

  /// f(x, y) by Horner's rule in both variables.
  [[nodiscard]] std::complex<double> evaluate(std::complex<double> x, std::complex<double> y) const {
    std::complex<double> sum{0.0, 0.0};
    for (int i = degree(); i >= 0; --i) {
      std::complex<double> row{0.0, 0.0};
      for (int j = degree() - i; j >= 0; --j) row = row * y + coefficients(i, j);
      sum = sum * x + row;
    }
    return sum;
  }
};

}  // namespace whirl
