#pragma once
// Shared by the dense and sparse eigen-analyses (eigen.cpp, sparse_eigen.cpp).

#include "whirl/eigen.hpp"

namespace whirl {

/// A Mode from an eigenpair: normalised state vector, the `keep` most dominant DOFs.
[[nodiscard]] Mode make_mode(std::complex<double> lambda, const Eigen::VectorXcd& vector, const std::vector<Dof>& dofs,
                             std::size_t keep);
/// Sort the modes by frequency and fill in stability, max real part, least stable, message.
void summarise(StabilityResult& r);

}  // namespace whirl
