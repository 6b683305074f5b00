#pragma once
/// \file equilibrium.hpp
/// Static equilibrium (docs/method.md section 2, paper eq. 14): solve
/// R(q0) = K q0 - F - f_nl(q0) = 0 by Newton with the analytic tangent
/// K - d f_nl/dq, a backtracking line search, and load stepping when a direct
/// Newton from the start fails.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "whirl/model.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// The sparse tangent's LU of one solve_equilibrium, kept for the next (EquilibriumOptions::
/// tangent): that one starts with chord steps on it from its initial guess, and the
/// symbolic analysis is reused while the tangent's pattern is the same. Opaque.
struct SparseTangentLU;
[[nodiscard]] std::shared_ptr<SparseTangentLU> make_sparse_tangent_lu();

/// Options of solve_equilibrium (inline defaults; validate() throws std::invalid_argument).
struct EquilibriumOptions {
  /// Converged when ||R|| <= residual_tolerance * (||F|| + ||f_nl(q)|| + ||K q||): relative to the forces at play.
  double residual_tolerance = 1e-12;
  int max_iterations = 50;    ///< Newton iterations per load step
  int max_load_steps = 256;   ///< bound on the number of load increments when stepping
  std::optional<Eigen::VectorXd> initial_guess;  ///< default: the unloaded state q = 0
  /// Sparse path: the LU kept from the last solve with the same object (make_sparse_tangent_lu).
  /// From the guess, chord steps q <- q - K_t(q_last)^-1 R(q) on it come first, while each
  /// at least halves ||R|| (at most 8): a series of nearby equilibria (a parameter stepped by
  /// little) then takes a few solves each instead of Newton's LUs. Newton then finishes (its
  /// LUs kept in turn), with the same convergence test.
  std::shared_ptr<SparseTangentLU> tangent;
  void validate() const;
};

/// The result of solve_equilibrium.
struct EquilibriumResult {
  Status status = Status::InvalidInput;
  std::string message;
  Eigen::VectorXd q;          ///< the equilibrium displacements (SI, per DOF)
  double residual_norm = 0.0; ///< ||R(q)|| (N, N m mixed: the 2-norm of the residual vector)
  int iterations = 0;         ///< Newton iterations in total (each a factorisation of K_t)
  /// Sparse path: chord steps, on a kept factorisation before Newton (options.tangent) and
  /// on the last one after each full Newton step (docs/method.md section 2); 0 on the dense path.
  int chord_steps = 0;
  int load_steps = 0;         ///< 0: direct Newton; otherwise the number of increments used
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  /// One line per DOF plus the solver summary.
  [[nodiscard]] std::string report(const MechanicalSystem& system) const;
};

/// Solve the static equilibrium of `system`.
[[nodiscard]] EquilibriumResult solve_equilibrium(const MechanicalSystem& system,
                                                  const EquilibriumOptions& options = {});
/// The same Newton on the sparse form, each step a sparse LU (UMFPACK) of K_t(q), followed by
/// chord steps on it while they contract fast; the chord steps first with options.tangent.
[[nodiscard]] EquilibriumResult solve_equilibrium(const SparseSystem& system, const EquilibriumOptions& options = {});

}  // namespace whirl
