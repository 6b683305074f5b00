#pragma once
/// \file sparse_system.hpp
/// A model's numbers with sparse matrices (issue 10, docs/fe-models.md): the form of
/// finite-element models, whose mass is not diagonal and whose dense matrices would not
/// fit (10^5 DOFs). The same equations as MechanicalSystem,
///
///     M q'' + C q' + K q = F + f_nl(q),
///
/// with M, C, K sparse. Every model has this form (`Model::assemble_sparse()`); the
/// dense MechanicalSystem stays the form of small lumped models.

#include <Eigen/SparseCore>
#include <complex>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "whirl/model.hpp"

namespace whirl {

using SparseMatrix = Eigen::SparseMatrix<double>;  ///< column-major, the form the factorisations take
using RowMajorSparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;  ///< for sparse_times

/// A X for a dense X of many columns (a reduction basis), X taken 32 columns at a time as a
/// row-major copy: each row of A then combines contiguous rows of the block. (Eigen's
/// column-major A times a column-major X reads A once per column of X: a 99,090-DOF mass
/// or stiffness times 473 columns took 2.2 s, against 0.6 s this way.)
[[nodiscard]] Eigen::MatrixXd sparse_times(const RowMajorSparse& A, const Eigen::Ref<const Eigen::MatrixXd>& X);

struct SparseSystem {
  std::shared_ptr<const std::vector<Dof>> dofs;
  SparseMatrix mass;       ///< M (kg, kg m^2), symmetric positive definite
  SparseMatrix damping;    ///< C (N s/m)
  SparseMatrix stiffness;  ///< K, with the friction stiffness mu Kf when the model has one (N/m)
  Eigen::VectorXd load;    ///< F (N)
  std::vector<PolynomialElement> elements;

  [[nodiscard]] Eigen::Index size() const { return load.size(); }
  [[nodiscard]] std::vector<std::string> dof_names() const;
  [[nodiscard]] Eigen::VectorXd nonlinear_force(const Eigen::VectorXd& q) const;
  /// d f_nl / dq, analytic, sparse.
  [[nodiscard]] SparseMatrix nonlinear_jacobian(const Eigen::VectorXd& q) const;
  /// R(q) = K q - F - f_nl(q).
  [[nodiscard]] Eigen::VectorXd static_residual(const Eigen::VectorXd& q) const;
  /// K_t(q) = K - d f_nl/dq.
  [[nodiscard]] SparseMatrix tangent_stiffness(const Eigen::VectorXd& q) const;
  [[nodiscard]] bool has_contact() const;
  [[nodiscard]] double min_contact_stress(const Eigen::VectorXd& q) const;
  [[nodiscard]] double mean_contact_stress(const Eigen::VectorXd& q) const;

  /// The same system with sparse matrices (exact: the nonzeros of the dense ones).
  [[nodiscard]] static SparseSystem from_dense(const MechanicalSystem& system);
};

/// The quadratic pencil of the linearisation about an equilibrium, Q(s) = s^2 M + s C + K_t
/// (K_t the tangent stiffness there), for a real or a complex s.
template <class Scalar>
[[nodiscard]] Eigen::SparseMatrix<Scalar> quadratic_pencil(const SparseMatrix& M, const SparseMatrix& C,
                                                           const SparseMatrix& K, Scalar s) {
  if constexpr (std::is_same_v<Scalar, double>) return (s * s) * M + s * C + K;
  else return (s * s) * M.cast<Scalar>() + s * C.cast<Scalar>() + K.cast<Scalar>();
}
/// Q(s) u, the real matrices times the complex vector (half the work of complex matrices).
[[nodiscard]] inline Eigen::VectorXcd quadratic_pencil_times(const SparseMatrix& M, const SparseMatrix& C,
                                                             const SparseMatrix& K, std::complex<double> s,
                                                             const Eigen::VectorXcd& u) {
  return (s * s) * (M * u) + s * (C * u) + K * u;
}
/// Q'(s) u = (2 s M + C) u.
[[nodiscard]] inline Eigen::VectorXcd quadratic_pencil_slope_times(const SparseMatrix& M, const SparseMatrix& C,
                                                                   std::complex<double> s, const Eigen::VectorXcd& u) {
  return 2.0 * s * (M * u) + C * u;
}

}  // namespace whirl
