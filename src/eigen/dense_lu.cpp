#include "whirl/dense_lu.hpp"

#include <stdexcept>
#include <string>

#include "lapack.hpp"

namespace whirl {
namespace {

int lapack_size(Eigen::Index n) { return detail::lapack_size(n, "whirl::DenseLU"); }

}  // namespace

DenseLU& DenseLU::compute(Eigen::MatrixXd a) {
  if (a.rows() != a.cols())
    throw std::invalid_argument("whirl::DenseLU: the matrix is " + std::to_string(a.rows()) + " x " +
                                std::to_string(a.cols()) + ", expected square");
  const int n = lapack_size(a.rows());
  norm1_ = n == 0 ? 0.0 : a.cwiseAbs().colwise().sum().maxCoeff();
  lu_ = std::move(a);
  pivots_.assign(static_cast<std::size_t>(n), 0);
  int info = 0;
  if (n > 0) dgetrf_(&n, &n, lu_.data(), &n, pivots_.data(), &info);
  if (info < 0) throw std::logic_error("whirl::DenseLU: dgetrf rejected argument " + std::to_string(-info));
  singular_ = info > 0;
  return *this;
}

double DenseLU::rcond() const {
  const int n = lapack_size(lu_.rows());
  if (n == 0 || singular_ || !(norm1_ > 0.0)) return 0.0;
  if (!lu_.allFinite()) return 0.0;
  double rcond = 0.0;
  int info = 0;
  Eigen::VectorXd work(4 * n);
  std::vector<int> iwork(static_cast<std::size_t>(n));
  dgecon_("1", &n, lu_.data(), &n, &norm1_, &rcond, work.data(), iwork.data(), &info, 1);
  return info == 0 ? rcond : 0.0;
}

Eigen::MatrixXd DenseLU::solved(Eigen::MatrixXd b, bool transposed) const {
  if (b.rows() != lu_.rows())
    throw std::invalid_argument("whirl::DenseLU::solve: the right-hand side has " + std::to_string(b.rows()) +
                                " rows, expected " + std::to_string(lu_.rows()));
  const int n = lapack_size(lu_.rows()), nrhs = lapack_size(b.cols());
  if (n == 0 || nrhs == 0) return b;
  int info = 0;
  dgetrs_(transposed ? "T" : "N", &n, &nrhs, lu_.data(), &n, pivots_.data(), b.data(), &n, &info, 1);
  if (info != 0) throw std::logic_error("whirl::DenseLU: dgetrs rejected argument " + std::to_string(-info));
  return b;
}

}  // namespace whirl
