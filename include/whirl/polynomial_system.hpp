#pragma once
/// \file polynomial_system.hpp
/// The polynomial form of the equations about the equilibrium branch (paper
/// eqs. 41-45, docs/method.md section 5), with the parameter offset p_hat = p - p0 as
/// an unfolding variable (eq. 46):
///
///     y' = (A + sum_l p_hat^l A_l) y + sum_k c_k p_hat^{l_k} (a_k . y)^{d_k} b_k
///
/// Every non-linear force whirl models is a polynomial of a linear combination of
/// the coordinates (a contact gap at one quadrature point of the annulus, a spring
/// elongation), so its quadratic and cubic tensors p2, p3 are exact sums of
/// symmetric rank-one terms: p_d(u_1, ..., u_d) = sum_k c_k prod_i (a_k . u_i) b_k.
/// That is the sparse storage of eq. 42.

#include <Eigen/Core>
#include <complex>
#include <string>
#include <utility>
#include <vector>

#include "whirl/system.hpp"

namespace whirl {

class Model;

/// A sparse real vector as (index, value) pairs.
using SparseVector = std::vector<std::pair<Eigen::Index, double>>;

/// a . y for a sparse a and a dense (real or complex) y.
template <typename Vector>
[[nodiscard]] auto sparse_dot(const SparseVector& a, const Vector& y) {
  typename Vector::Scalar s{0.0};
  for (const auto& [i, v] : a) s += v * y[i];
  return s;
}

/// One symmetric rank-one term c * p_hat^parameter_power * (a . y)^degree * b.
/// degree >= 1 and degree + parameter_power >= 2 (linear terms live in A, A_l).
struct PolynomialTerm {
  int degree = 2;
  int parameter_power = 0;
  double coefficient = 0.0;
  SparseVector a;  ///< the linear functional (a gap or an elongation)
  SparseVector b;  ///< where the force acts (already multiplied by M^-1 for state space)
};

/// y' = A(p_hat) y + N(y, p_hat) about the equilibrium branch; y = 0 is an
/// equilibrium for every p_hat (f(0; p) = 0, docs/method.md section 6).
class PolynomialSystem final : public FirstOrderSystem {
 public:
  Eigen::MatrixXd linear;                         ///< A = A(p0), eq. 43
  std::vector<Eigen::MatrixXd> linear_parameter;  ///< A_l, l = 1..L: A(p) = A + sum p_hat^l A_l
  std::vector<PolynomialTerm> terms;              ///< the non-linear (and parameter-mixed) terms
  double parameter_offset = 0.0;                  ///< the p_hat at which rhs()/jacobian() evaluate

  [[nodiscard]] Eigen::Index dimension() const override { return linear.rows(); }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override;

  /// The symmetric multilinear form of degree d at p_hat = 0 (eqs. 44-45 for d = 2, 3):
  /// p_d(u_1, ..., u_d) = sum over terms of degree d and parameter power 0 of
  /// c_k prod_i (a_k . u_i) b_k. Arguments may be complex (modal coordinates).
  [[nodiscard]] Eigen::VectorXcd multilinear(int degree, const std::vector<Eigen::VectorXcd>& arguments) const;

  /// Highest degree among the terms (0 if there are none).
  [[nodiscard]] int max_degree() const;
};

/// The polynomial form of `model` about its equilibrium branch x0(p) at p = p0
/// (docs/method.md sections 5-6): the state is y = (q - x0(p), q'), so y = 0 is an
/// equilibrium for every p, and the parameter enters as p_hat = p - p0 through
/// A(p) = A + sum_{l=1}^{L} p_hat^l A_l and through parameter-dependent non-linear
/// coefficients. Terms are kept up to total degree `order` in (y, p_hat) for the
/// parameter-mixed ones (degree + parameter_power <= order), plus every pure
/// non-linear term of the model (exact: the forces are polynomial). The p-Taylor
/// coefficients are obtained by polynomial interpolation of the exact expansion on
/// the stencil p0 + k h, |k| <= order (documented accuracy ~1e-8 relative).
/// order = 0 or 1 gives the expansion at p0 only (no parameter terms).
/// Throws std::invalid_argument if the parameter changes the gap functionals (a
/// geometric parameter such as a radius): unfold in a load or material parameter.
[[nodiscard]] PolynomialSystem expand_about_branch(const Model& model, const std::string& parameter, double p0,
                                                   int order);

}  // namespace whirl
