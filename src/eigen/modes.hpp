#pragma once
// Shared by the dense and sparse eigen-analyses (eigen.cpp, sparse_eigen.cpp).

#include <functional>
#include <optional>

#include "whirl/eigen.hpp"

namespace whirl {

/// A Mode from an eigenpair: normalised state vector, the `keep` most dominant DOFs.
[[nodiscard]] Mode make_mode(std::complex<double> lambda, const Eigen::VectorXcd& vector, const std::vector<Dof>& dofs,
                             std::size_t keep);
/// Sort the modes by frequency and fill in stability, max real part, least stable, message.
void summarise(StabilityResult& r);

/// A sweep's modes at the model's current parameters, with Im lambda >= 0 and unit state
/// vectors; the equilibrium starts from `guess`, updated. Throws when they cannot be had.
using SweepModes = std::function<std::vector<Mode>(const Model&, std::optional<Eigen::VectorXd>&)>;
/// The sweep of `options` with the modes of `modes_at`, tracked from value to value by MAC
/// (the dense and the sparse sweep); a branch whose best match has MAC < min_mac is empty
/// (NaN) at that value.
[[nodiscard]] SweepResult track_modes(Model model, const SweepOptions& options, const SweepModes& modes_at,
                                      double min_mac);

}  // namespace whirl
