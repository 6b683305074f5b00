#pragma once
/// \file dense_lu.hpp
/// LU factorisation with partial pivoting of a dense real matrix by LAPACK (dgetrf,
/// dgetrs, dgecon), in place of Eigen's PartialPivLU where the matrices are large: the
/// harmonic balance's capacitance matrices and the Floquet collocation's stage matrices.
/// OpenBLAS's dgetrf runs on both cores of this machine, and factorises the 4752-square
/// capacitance matrix of the 10^5-DOF brake's reduction in 1.1 s against Eigen's 1.8 s
/// (docs/fe-scaling.md). A singular U is kept (rcond() is then 0 and a solve is not finite),
/// as with Eigen's.

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace whirl {

class DenseLU {
 public:
  DenseLU() = default;
  explicit DenseLU(Eigen::MatrixXd a) { compute(std::move(a)); }
  /// Factorises a square matrix (std::invalid_argument otherwise).
  DenseLU& compute(Eigen::MatrixXd a);
  /// Estimate of the reciprocal condition number in the 1-norm (as PartialPivLU::rcond);
  /// 0 for an exactly singular U, 0 before any compute.
  [[nodiscard]] double rcond() const;
  /// A^-1 b and A^-T b, for one or more right-hand sides.
  [[nodiscard]] Eigen::MatrixXd solve(Eigen::MatrixXd b) const { return solved(std::move(b), false); }
  [[nodiscard]] Eigen::MatrixXd solve_transposed(Eigen::MatrixXd b) const { return solved(std::move(b), true); }
  [[nodiscard]] Eigen::Index rows() const { return lu_.rows(); }

 private:
  Eigen::MatrixXd solved(Eigen::MatrixXd b, bool transposed) const;
  Eigen::MatrixXd lu_;
  std::vector<int> pivots_;
  double norm1_ = 0.0;
  bool singular_ = false;
};

}  // namespace whirl
