#pragma once
// Shared by the cycle-branch and the fold-of-cycles continuations (internal): the
// arclength weights of the Fourier unknowns and the time shift onto the phase condition.

#include <Eigen/Core>
#include <vector>

#include "whirl/harmonic_balance.hpp"

namespace whirl::detail {

/// Weights W of z = [vec(V); w] (size n(2H+1) + 1; continuation.hpp's file comment):
/// 1 / (s_j sqrt(n)) on every coefficient of state j, s_j its oscillation amplitude
/// floored at scale_floor times the largest of its scale group, and 1 / w on w.
Eigen::VectorXd fourier_weights(const HarmonicBalanceProblem& hb, const Eigen::Ref<const Eigen::VectorXd>& z,
                                const std::vector<int>& groups, double scale_floor);

/// The state with the largest first-harmonic amplitude (the phase coordinate).
Eigen::Index largest_first_harmonic(const Eigen::MatrixXd& coefficients);

/// The coefficients shifted in time so that b_1[phase] = 0 (harmonic k rotated by k * shift).
Eigen::MatrixXd phase_shifted(const Eigen::MatrixXd& coefficients, Eigen::Index phase, int harmonics);

}  // namespace whirl::detail
