// The condition number of a quadratic eigenvalue (eigenvalue_condition, docs/method.md
// section 4) against what it claims: the eigenvalues of perturbed pencils, computed here by
// a dense eigensolver of the companion form, its vectors from SVDs of Q(lambda) (independent
// of the library's refinement). The worst-case perturbation of relative size eps moves the
// eigenvalue by kappa eps |lambda|, random ones of that size by no more; a Jordan pair is
// infinitely ill-conditioned.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <complex>
#include <stdexcept>

#include "whirl/sparse_eigen.hpp"

namespace {

using cd = std::complex<double>;

/// sqrt(|A|_1 |A|_inf), the weight the library uses for each matrix.
double weight(const Eigen::MatrixXd& A) {
  return std::sqrt(A.cwiseAbs().colwise().sum().maxCoeff() * A.cwiseAbs().rowwise().sum().maxCoeff());
}

/// The eigenvalues of lambda^2 M + lambda C + K (complex matrices), by the companion form.
Eigen::VectorXcd quadratic_eigenvalues(const Eigen::MatrixXcd& M, const Eigen::MatrixXcd& C, const Eigen::MatrixXcd& K) {
  const Eigen::Index n = M.rows();
  Eigen::MatrixXcd L = Eigen::MatrixXcd::Zero(2 * n, 2 * n);
  L.topRightCorner(n, n).setIdentity();
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
  L.bottomLeftCorner(n, n) = -lu.solve(K);
  L.bottomRightCorner(n, n) = -lu.solve(C);
  return Eigen::ComplexEigenSolver<Eigen::MatrixXcd>(L, false).eigenvalues();
}

cd nearest(const Eigen::VectorXcd& values, cd lambda) {
  Eigen::Index i = 0;
  (values.array() - lambda).abs().minCoeff(&i);
  return values[i];
}

/// The null vector of a numerically singular matrix: its last right singular vector.
Eigen::VectorXcd null_vector(const Eigen::MatrixXcd& A) {
  const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().col(A.cols() - 1);
}

struct Pencil {
  Eigen::MatrixXd M, C, K;
  cd lambda;
  Eigen::VectorXcd u, w;  // Q(lambda) u = 0, w^H Q(lambda) = 0
};

/// A random non-symmetric pencil (M symmetric positive definite) and one of its eigenpairs.
Pencil random_pencil(int n) {
  std::srand(7);
  Pencil p;
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, n);
  p.M = B * B.transpose() + n * Eigen::MatrixXd::Identity(n, n);
  p.C = 0.1 * Eigen::MatrixXd::Random(n, n);
  p.K = 10.0 * Eigen::MatrixXd::Identity(n, n) + Eigen::MatrixXd::Random(n, n);
  const Eigen::VectorXcd values = quadratic_eigenvalues(p.M.cast<cd>(), p.C.cast<cd>(), p.K.cast<cd>());
  p.lambda = values[0];
  const Eigen::MatrixXcd Q = p.lambda * p.lambda * p.M + p.lambda * p.C + p.K.cast<cd>();
  p.u = null_vector(Q);
  p.w = null_vector(Q.adjoint());
  return p;
}

whirl::EigenvalueCondition condition(const Pencil& p) {
  return whirl::eigenvalue_condition(p.M.sparseView(), p.C.sparseView(), p.K.sparseView(), p.lambda, p.u, p.w);
}

TEST(EigenvalueCondition, TheWorstPerturbationMovesTheEigenvalueByKappaEpsLambda) {
  const Pencil p = random_pencil(5);
  const whirl::EigenvalueCondition c = condition(p);
  ASSERT_TRUE(std::isfinite(c.condition));
  EXPECT_GE(c.condition, 1.0);
  // Delta A_k = eps alpha_k theta^k w u^H / (|w| |u|), theta = conj(lambda) / |lambda|: every
  // term of w^H Delta Q(lambda) u then has the same phase, and its 2-norm is eps alpha_k.
  constexpr double eps = 1e-9;
  const cd theta = std::conj(p.lambda) / std::abs(p.lambda);
  const Eigen::MatrixXcd E = p.w * p.u.adjoint() / (p.w.norm() * p.u.norm());
  const Eigen::MatrixXcd M = p.M.cast<cd>() + eps * weight(p.M) * theta * theta * E;
  const Eigen::MatrixXcd C = p.C.cast<cd>() + eps * weight(p.C) * theta * E;
  const Eigen::MatrixXcd K = p.K.cast<cd>() + eps * weight(p.K) * E;
  const cd moved = nearest(quadratic_eigenvalues(M, C, K), p.lambda);
  EXPECT_NEAR(std::abs(moved - p.lambda) / (eps * std::abs(p.lambda)), c.condition, 1e-4 * c.condition);
  // Random real perturbations of the same 2-norms move it by less.
  for (int trial = 0; trial < 20; ++trial) {
    auto perturbation = [&](const Eigen::MatrixXd& A) {
      const Eigen::MatrixXd R = Eigen::MatrixXd::Random(A.rows(), A.cols());
      return Eigen::MatrixXcd((A + eps * weight(A) * R / R.operatorNorm()).cast<cd>());
    };
    const cd random = nearest(quadratic_eigenvalues(perturbation(p.M), perturbation(p.C), perturbation(p.K)), p.lambda);
    EXPECT_LE(std::abs(random - p.lambda) / (eps * std::abs(p.lambda)), c.condition * (1.0 + 1e-4));
  }
}

TEST(EigenvalueCondition, TheErrorEstimateBoundsAPerturbedEigenvaluesError) {
  const Pencil p = random_pencil(5);
  const double floor = condition(p).error;
  EXPECT_LE(floor, 1e-12 * std::abs(p.lambda));  // an eigenpair to round-off
  Pencil off = p;
  off.lambda *= 1.0 + 1e-7;  // an eigenvalue 1e-7 off, with the exact vectors
  const double error = condition(off).error;
  EXPECT_GE(error, 1e-7 * std::abs(p.lambda));
  EXPECT_LE(error, 10.0 * condition(p).condition * 1e-7 * std::abs(p.lambda));
}

TEST(EigenvalueCondition, AJordanPairIsInfinitelyIllConditioned) {
  // M = I, C = 0, K = [[k, b], [0, k]]: lambda = i sqrt(k) is double with one eigenvector
  // u = e1, and the left one is w = e2, so w^H Q'(lambda) u = 2 lambda w^H u = 0.
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(2, 2), C = Eigen::MatrixXd::Zero(2, 2);
  Eigen::MatrixXd K(2, 2);
  K << 1e6, 1e5, 0.0, 1e6;
  const Eigen::VectorXcd u = Eigen::VectorXcd::Unit(2, 0), w = Eigen::VectorXcd::Unit(2, 1);
  const auto c = whirl::eigenvalue_condition(M.sparseView(), C.sparseView(), K.sparseView(), cd(0.0, 1e3), u, w);
  EXPECT_TRUE(std::isinf(c.condition));
  EXPECT_TRUE(std::isinf(c.error));
}

TEST(EigenvalueCondition, VectorsOfTheWrongSizeThrow) {
  const Pencil p = random_pencil(3);
  EXPECT_THROW((void)whirl::eigenvalue_condition(p.M.sparseView(), p.C.sparseView(), p.K.sparseView(), p.lambda,
                                                 p.u.head(2), p.w),
               std::invalid_argument);
}

}  // namespace
