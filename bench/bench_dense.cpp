// The dense linear algebra that grows with an FE model's reduction: whirl's routines
// (eigen_decompose, DenseLU by LAPACK's dgetrf) as ratios against Eigen's EigenSolver and
// PartialPivLU on the same random matrices in the same run. eigen_decompose is Eigen's
// solver after whirl's balancing below 256 rows (the ratio is then the balancing's cost)
// and LAPACK's dgeev from 256. The sizes are the FE brake's: 236 and 946 states (the
// reductions of 9449 and 99,090 DOFs), 847 and 4752 (their capacitance matrices), 2838
// (the Floquet collocation's stage matrix at 99,090 DOFs; docs/fe-scaling.md).
//
//   build/bench/bench_dense [repeats]

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "best_of.hpp"
#include "whirl/dense_lu.hpp"
#include "whirl/eigen.hpp"

using whirl::bench::best_of;

namespace {

Eigen::MatrixXd random_matrix(Eigen::Index n) {
  std::mt19937_64 rng(static_cast<unsigned>(n));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < n; ++i) a(i, j) = unit(rng);
  return a;
}

void row(const char* what, Eigen::Index n, double eigen_s, double lapack_s) {
  std::printf("%-34s %6ld %12.4f %12.4f %8.2f\n", what, static_cast<long>(n), eigen_s, lapack_s, eigen_s / lapack_s);
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  std::printf("%-34s %6s %12s %12s %8s\n", "", "n", "Eigen (s)", "whirl (s)", "ratio");
  for (const Eigen::Index n : {100, 236, 946}) {
    const Eigen::MatrixXd a = random_matrix(n);
    for (const bool vectors : {false, true}) {
      const double eigen = best_of(repeats, [&] { (void)Eigen::EigenSolver<Eigen::MatrixXd>(a, vectors).info(); });
      const double lapack = best_of(repeats, [&] { (void)whirl::eigen_decompose(a, vectors); });
      row(vectors ? "eigenvalues and vectors" : "eigenvalues", n, eigen, lapack);
    }
  }
  for (const Eigen::Index n : {847, 2838, 4752}) {
    const Eigen::MatrixXd a = random_matrix(n);
    const double eigen = best_of(repeats, [&] { (void)Eigen::PartialPivLU<Eigen::MatrixXd>(a).rcond(); });
    const double lapack = best_of(repeats, [&] { (void)whirl::DenseLU(a).rcond(); });
    row("LU with partial pivoting and rcond", n, eigen, lapack);
  }
  return 0;
}
