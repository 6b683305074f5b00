/// \file pade.cpp
/// SOD Pade approximants [M/N] (paper eqs. 52-58, errata 15) and their
/// evaluation with the Appendix D gradient.

#include "whirl/pade.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace whirl {
namespace detail {
namespace {  // internal linkage: other stages may have their own detail helpers

/// A bivariate polynomial and its two first partial derivatives at one point.
struct PolynomialJet {
  std::complex<double> value{0.0, 0.0};
  std::complex<double> d_dx{0.0, 0.0};
  std::complex<double> d_dy{0.0, 0.0};
};

/// p(x, y) = sum a(i, j) x^i y^j for a square coefficient matrix, by nested Horner.
std::complex<double> horner(const Eigen::MatrixXcd& a, std::complex<double> x, std::complex<double> y) {
  const Eigen::Index k = a.rows() - 1;
  std::complex<double> value{0.0, 0.0};
  for (Eigen::Index i = k; i >= 0; --i) {
    std::complex<double> row{0.0, 0.0};
    for (Eigen::Index j = k; j >= 0; --j) row = row * y + a(i, j);
    value = value * x + row;
  }
  return value;
}

/// p, dp/dx, dp/dy by nested Horner with derivatives: with r_i(y) = sum_j a_ij y^j,
/// p = sum_i r_i x^i, p_x is the Horner derivative of that, p_y = sum_i r_i'(y) x^i.
PolynomialJet horner_jet(const Eigen::MatrixXcd& a, std::complex<double> x, std::complex<double> y) {
  const Eigen::Index k = a.rows() - 1;
  PolynomialJet out;
  for (Eigen::Index i = k; i >= 0; --i) {
    std::complex<double> row{0.0, 0.0};
    std::complex<double> row_dy{0.0, 0.0};
    for (Eigen::Index j = k; j >= 0; --j) {
      row_dy = row_dy * y + row;  // derivative first: it needs the previous row
      row = row * y + a(i, j);
    }
    out.d_dx = out.d_dx * x + out.value;
    out.value = out.value * x + row;
    out.d_dy = out.d_dy * x + row_dy;
  }
  return out;
}

std::string format_double(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3e", v);
  return buffer;
}

std::string bracket(int m, int n) {
  // Appending (rather than "[" + std::string) avoids a GCC 12 -Wrestrict false positive.
  std::string out(1, '[');
  out += std::to_string(m);
  out += '/';
  out += std::to_string(n);
  out += ']';
  return out;
}

/// Number of rows of eqs. 56-58 for [M/N] (see the file comment of pade.hpp).
int sod_equation_count(int m, int n) {
  int count = 0;
  for (int a = 0; a < m; ++a) count += 2 * std::max(0, n - a);  // eq. 56 and its mirror eq. 57
  return count + n;                                             // eq. 58
}

}  // namespace
}  // namespace detail

// ---------------------------------------------------------------------------
// PadeApproximant

PadeApproximant::PadeApproximant()
    : numerator_(Eigen::MatrixXcd::Zero(1, 1)), denominator_(Eigen::MatrixXcd::Ones(1, 1)) {}

PadeApproximant::PadeApproximant(Eigen::MatrixXcd numerator, Eigen::MatrixXcd denominator)
    : numerator_(std::move(numerator)), denominator_(std::move(denominator)) {
  if (numerator_.rows() == 0 || numerator_.rows() != numerator_.cols())
    throw std::invalid_argument("PadeApproximant: numerator must be a non-empty square matrix, got " +
                                std::to_string(numerator_.rows()) + "x" + std::to_string(numerator_.cols()));
  if (denominator_.rows() == 0 || denominator_.rows() != denominator_.cols())
    throw std::invalid_argument("PadeApproximant: denominator must be a non-empty square matrix, got " +
                                std::to_string(denominator_.rows()) + "x" +
                                std::to_string(denominator_.cols()));
}

std::complex<double> PadeApproximant::evaluate(std::complex<double> x, std::complex<double> y) const {
  return detail::horner(numerator_, x, y) / detail::horner(denominator_, x, y);
}

std::complex<double> PadeApproximant::numerator_value(std::complex<double> x, std::complex<double> y) const {
  return detail::horner(numerator_, x, y);
}

std::complex<double> PadeApproximant::denominator_value(std::complex<double> x, std::complex<double> y) const {
  return detail::horner(denominator_, x, y);
}

PadeJet PadeApproximant::jet(std::complex<double> x, std::complex<double> y) const {
  const detail::PolynomialJet p = detail::horner_jet(numerator_, x, y);
  const detail::PolynomialJet q = detail::horner_jet(denominator_, x, y);
  const std::complex<double> inv_q = 1.0 / q.value;
  const std::complex<double> value = p.value * inv_q;
  // (P_x Q - P Q_x) / Q^2 = (P_x - (P/Q) Q_x) / Q: one division fewer, same quantity.
  return {value, (p.d_dx - value * q.d_dx) * inv_q, (p.d_dy - value * q.d_dy) * inv_q, q.value};
}

Eigen::Vector2cd PadeApproximant::gradient(std::complex<double> x, std::complex<double> y) const {
  const PadeJet j = jet(x, y);
  return {j.d_dx, j.d_dy};
}

double PadeApproximant::min_abs_denominator(const Eigen::Ref<const Eigen::VectorXcd>& x,
                                            const Eigen::Ref<const Eigen::VectorXcd>& y) const {
  if (x.size() != y.size())
    throw std::invalid_argument("PadeApproximant::min_abs_denominator: x has " + std::to_string(x.size()) +
                                " points but y has " + std::to_string(y.size()));
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < x.size(); ++k)
    smallest = std::min(smallest, std::abs(detail::horner(denominator_, x(k), y(k))));
  return smallest;
}

// ---------------------------------------------------------------------------
// Options, result

void PadeOptions::validate() const {
  const auto check_degree = [](int value, const char* name) {
    if (value < 0 || value > kMaxPadeDegree)
      throw std::invalid_argument(std::string("PadeOptions::") + name + " = " + std::to_string(value) +
                                  ", expected an integer in [0, " + std::to_string(kMaxPadeDegree) + "]");
  };
  check_degree(numerator_degree, "numerator_degree");
  check_degree(denominator_degree, "denominator_degree");
  if (!(singular_tolerance > 0.0 && singular_tolerance < 1.0))
    throw std::invalid_argument("PadeOptions::singular_tolerance = " + std::to_string(singular_tolerance) +
                                ", expected a value in (0, 1)");
}

std::string PadeResult::report() const {
  std::string out = "sod-pade " +
                    detail::bracket(approximant.numerator_degree(), approximant.denominator_degree()) + ": " +
                    std::string(to_string(status)) + ", " + std::to_string(equations) + " equations for " +
                    std::to_string(unknowns) + " unknowns";
  // The numbers exist only once the system was built (Singular) or solved (Converged).
  if (status == Status::Converged || status == Status::Singular)
    out += ", condition number " + detail::format_double(condition_number);
  if (status == Status::Converged) out += ", relative residual " + detail::format_double(linear_residual);
  if (!message.empty()) out += " (" + message + ")";
  return out;
}

int required_series_degree(int numerator_degree, int denominator_degree) {
  const int m = numerator_degree;
  const int n = denominator_degree;
  return n >= 1 ? std::max(2 * m, m + n + 1) : 2 * m;
}

// ---------------------------------------------------------------------------
// sod_pade

PadeResult sod_pade(const BivariateSeries& f, const PadeOptions& options) {
  options.validate();
  const int m = options.numerator_degree;
  const int n = options.denominator_degree;
  const std::string name = detail::bracket(m, n);

  PadeResult result;
  // Until the end this is the constant 0 with the requested sizes (so report() names [M/N]).
  result.approximant = PadeApproximant(Eigen::MatrixXcd::Zero(m + 1, m + 1), [n] {
    Eigen::MatrixXcd unit = Eigen::MatrixXcd::Zero(n + 1, n + 1);
    unit(0, 0) = 1.0;
    return unit;
  }());
  result.unknowns = (n + 1) * (n + 1) - 1;
  result.equations = detail::sod_equation_count(m, n);
  if (result.equations != result.unknowns) {
    // Only M < N gets here (for M >= N the count is (N+1)^2 - 1, see pade.hpp).
    result.status = Status::InvalidInput;
    result.message = "SOD Pade " + name + " (M = " + std::to_string(m) + ", N = " + std::to_string(n) +
                     "): eqs. 56-58 give " + std::to_string(result.equations) + " equations for " +
                     std::to_string(result.unknowns) +
                     " denominator unknowns, the denominator is not determined; use M >= N";
    return result;
  }

  if (f.coefficients.rows() != f.coefficients.cols())
    throw std::invalid_argument("sod_pade: series coefficient matrix must be square, got " +
                                std::to_string(f.coefficients.rows()) + "x" +
                                std::to_string(f.coefficients.cols()));
  const int required = required_series_degree(m, n);
  if (f.degree() < required)
    throw std::invalid_argument("sod_pade: series degree = " + std::to_string(f.degree()) + " is too low for " +
                                name + ", which needs degree >= " + std::to_string(required) +
                                " (max(2M, M+N+1), eqs. 55 and 58)");
  for (int i = 0; i <= f.degree(); ++i)
    for (int j = 0; i + j <= f.degree(); ++j)
      if (!std::isfinite(f.coefficients(i, j).real()) || !std::isfinite(f.coefficients(i, j).imag())) {
        result.status = Status::InvalidInput;
        result.message = "SOD Pade " + name + ": series coefficient c_" + std::to_string(i) + "," +
                         std::to_string(j) + " is not finite";
        return result;
      }

  // Denominator coefficients d_ij, unknown k = i (N+1) + j - 1 for (i, j) != (0, 0).
  Eigen::MatrixXcd denominator = Eigen::MatrixXcd::Zero(n + 1, n + 1);
  denominator(0, 0) = 1.0;
  if (n == 0) {
    result.condition_number = 1.0;
  } else {
    const int size = result.unknowns;
    Eigen::MatrixXcd a = Eigen::MatrixXcd::Zero(size, size);
    Eigen::VectorXcd b = Eigen::VectorXcd::Zero(size);
    int row = 0;
    // Row for e_{alpha,beta} (+ e_{beta,alpha} if symmetric): the coefficient of d_ij
    // in e_ab is c_{a-i, b-j}; d_00 = 1 moves to the right-hand side.
    const auto add_row = [&](int alpha, int beta, bool symmetric) {
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          std::complex<double> coefficient = f.at(alpha - i, beta - j);
          if (symmetric) coefficient += f.at(beta - i, alpha - j);
          if (i == 0 && j == 0)
            b(row) = -coefficient;
          else
            a(row, i * (n + 1) + j - 1) = coefficient;
        }
      ++row;
    };
    for (int alpha = 0; alpha < m; ++alpha)  // eq. 56
      for (int beta = m + 1; beta <= m + n - alpha; ++beta) add_row(alpha, beta, false);
    for (int beta = 0; beta < m; ++beta)  // eq. 57, the mirror image of eq. 56
      for (int alpha = m + 1; alpha <= m + n - beta; ++alpha) add_row(alpha, beta, false);
    for (int sigma = 1; sigma <= n; ++sigma) add_row(sigma, m + n + 1 - sigma, true);  // eq. 58, errata 15
    if (row != size)  // sod_equation_count() and the loops above must describe the same rows
      throw std::logic_error("sod_pade: internal error, built " + std::to_string(row) + " rows for " + name +
                             ", expected " + std::to_string(size));

    // Singular values for the conditioning; the solve itself by Householder QR.
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(a);
    const Eigen::VectorXd& s = svd.singularValues();
    const double s_max = s(0);
    const double s_min = s(s.size() - 1);
    result.condition_number = s_min > 0.0 ? s_max / s_min : std::numeric_limits<double>::infinity();
    if (!(s_max > 0.0) || s_min <= options.singular_tolerance * s_max) {
      result.status = Status::Singular;
      result.message = "SOD Pade " + name + ": the denominator system of eqs. 56-58 is numerically singular "
                       "(sigma_min / sigma_max = " + detail::format_double(s_max > 0.0 ? s_min / s_max : 0.0) +
                       " <= singular_tolerance = " + detail::format_double(options.singular_tolerance) +
                       "); the approximant does not exist for this series (e.g. no pure x^i or y^j terms, "
                       "errata 15)";
      return result;
    }
    const Eigen::VectorXcd d = a.colPivHouseholderQr().solve(b);
    const double scale = s_max * d.norm() + b.norm();
    result.linear_residual = scale > 0.0 ? (a * d - b).norm() / scale : 0.0;
    for (int k = 0; k < size; ++k) denominator((k + 1) / (n + 1), (k + 1) % (n + 1)) = d(k);
  }

  // Eq. 55: n_ab = sum over S_N of d_ij c_{a-i, b-j}, for 0 <= a, b <= M.
  Eigen::MatrixXcd numerator = Eigen::MatrixXcd::Zero(m + 1, m + 1);
  for (int alpha = 0; alpha <= m; ++alpha)
    for (int beta = 0; beta <= m; ++beta) {
      std::complex<double> sum{0.0, 0.0};
      for (int i = 0; i <= std::min(alpha, n); ++i)
        for (int j = 0; j <= std::min(beta, n); ++j) sum += denominator(i, j) * f.at(alpha - i, beta - j);
      numerator(alpha, beta) = sum;
    }

  result.approximant = PadeApproximant(std::move(numerator), std::move(denominator));
  result.status = Status::Converged;
  result.message = "SOD Pade " + name + " computed";
  return result;
}

}  // namespace whirl
