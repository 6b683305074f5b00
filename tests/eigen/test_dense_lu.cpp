// DenseLU (LAPACK's dgetrf, dgetrs, dgecon) against independent references: residuals
// of A x = b and A^T x = b, Eigen's PartialPivLU on the same matrix, and the exact 1-norm
// condition number of a diagonal matrix.

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>
#include <stdexcept>

#include "whirl/dense_lu.hpp"

namespace {

Eigen::MatrixXd random_matrix(Eigen::Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) a(i, j) = unit(rng);
  return a;
}

TEST(DenseLU, SolvesAndTransposedSolvesHaveRoundOffResiduals) {
  const Eigen::Index n = 300;
  const Eigen::MatrixXd a = random_matrix(n, 1), b = random_matrix(n, 2).leftCols(3);
  const whirl::DenseLU lu(a);
  ASSERT_EQ(lu.rows(), n);
  const Eigen::MatrixXd x = lu.solve(b), y = lu.solve_transposed(b);
  EXPECT_LE((a * x - b).norm(), 1e-11 * a.norm() * x.norm());
  EXPECT_LE((a.transpose() * y - b).norm(), 1e-11 * a.norm() * y.norm());
  // the same pivoting as Eigen's partial-pivoting LU: the same solution to round-off
  const Eigen::MatrixXd reference = Eigen::PartialPivLU<Eigen::MatrixXd>(a).solve(b);
  EXPECT_LE((x - reference).norm(), 1e-9 * reference.norm());
  const Eigen::VectorXd v = lu.solve(b.col(0));
  EXPECT_LE((v - x.col(0)).norm(), 1e-14 * x.norm());
}

TEST(DenseLU, ConditionEstimateOfADiagonalMatrixIsExact) {
  // diag(1, ..., 1e-8): kappa_1 = 1e8; LAPACK's estimate is exact on a diagonal matrix.
  Eigen::VectorXd d = Eigen::VectorXd::LinSpaced(9, 0.0, -8.0);
  for (Eigen::Index i = 0; i < d.size(); ++i) d[i] = std::pow(10.0, d[i]);
  const whirl::DenseLU lu(Eigen::MatrixXd(d.asDiagonal()));
  EXPECT_NEAR(lu.rcond(), 1e-8, 1e-20);
  // as Eigen's estimate on a random matrix, within the estimators' factor
  const Eigen::MatrixXd a = random_matrix(50, 3);
  const double eigen = Eigen::PartialPivLU<Eigen::MatrixXd>(a).rcond();
  EXPECT_GT(whirl::DenseLU(a).rcond(), eigen / 10.0);
  EXPECT_LT(whirl::DenseLU(a).rcond(), eigen * 10.0);
}

TEST(DenseLU, SingularAndEmptyAndBadShapes) {
  Eigen::MatrixXd a = random_matrix(4, 4);
  a.col(2).setZero();
  const whirl::DenseLU singular(a);
  EXPECT_EQ(singular.rcond(), 0.0);
  EXPECT_FALSE(singular.solve(Eigen::VectorXd::Ones(4)).allFinite());
  EXPECT_EQ(whirl::DenseLU().rcond(), 0.0);
  EXPECT_EQ(whirl::DenseLU(Eigen::MatrixXd(0, 0)).solve(Eigen::MatrixXd(0, 2)).cols(), 2);
  EXPECT_THROW(whirl::DenseLU(Eigen::MatrixXd::Ones(3, 4)), std::invalid_argument);
  EXPECT_THROW((void)whirl::DenseLU(random_matrix(3, 5)).solve(Eigen::VectorXd::Ones(4)), std::invalid_argument);
}

}  // namespace
