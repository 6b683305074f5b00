#pragma once
/// \file eigen.hpp
/// Linearised stability (docs/method.md section 3, paper eqs. 15-28): the state matrix
/// at the equilibrium, its complex eigenvalues lambda = sigma +- i omega and mode
/// shapes, and parameter sweeps with mode tracking (paper Figs 3-5).

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "whirl/equilibrium.hpp"
#include "whirl/model.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// The model linearised at its static equilibrium for the current parameters.
struct OperatingPoint {
  MechanicalSystem system;
  EquilibriumResult equilibrium;
  Eigen::MatrixXd state_matrix;  ///< A of eq. 43 at q0 (1/s and 1/s^2 blocks)
};

/// Assemble the model, solve its equilibrium (from `initial_guess` if given) and
/// linearise. Throws std::runtime_error with the equilibrium's message if it fails.
[[nodiscard]] OperatingPoint linearise(const Model& model, const std::optional<Eigen::VectorXd>& initial_guess = {});

/// One mode (one eigenvalue of a conjugate pair, Im >= 0, or a real eigenvalue).
struct Mode {
  std::complex<double> eigenvalue;   ///< lambda = sigma + i omega (1/s)
  double real_part = 0.0;            ///< sigma (1/s): > 0 unstable
  double frequency_hz = 0.0;         ///< omega / (2 pi)
  double damping_ratio = 0.0;        ///< -sigma / |lambda|
  Eigen::VectorXcd state_vector;     ///< right eigenvector in state space, unit 2-norm, largest component real > 0
  /// DOFs by share of the displacement part of the eigenvector (|phi_i|^2 / ||phi||^2), largest first.
  std::vector<std::pair<std::string, double>> dominant_dofs;
};

/// Eigen-analysis of one operating point.
struct StabilityResult {
  Status status = Status::InvalidInput;
  std::string message;
  EquilibriumResult equilibrium;
  std::vector<Mode> modes;        ///< sorted by frequency, then real part
  bool stable = false;            ///< every sigma < 0
  int unstable_modes = 0;         ///< number of modes with sigma > 0
  double max_real_part = 0.0;     ///< max sigma (1/s)
  std::size_t least_stable = 0;   ///< index into modes of the largest sigma
  [[nodiscard]] std::string report(std::size_t max_modes = 0) const;
};

/// Eigenvalues and modes of the model at its current parameters.
[[nodiscard]] StabilityResult analyse_stability(const Model& model);
/// Same, from an already linearised operating point; with `vectors` false the modes carry
/// their eigenvalues only (no state vectors or dominant DOFs), in about half the time.
[[nodiscard]] StabilityResult analyse_stability(const OperatingPoint& point, bool vectors = true);

/// Eigenvalues (and optionally right eigenvectors) of a real matrix after a diagonal
/// similarity balancing in powers of two: the state matrix mixes metres, radians and
/// stiffness/inertia ratios up to 1e9, and balancing brings the eigenvalue error from ~1e-7
/// down to round-off of the modes themselves. Below 256 rows, Eigen's EigenSolver after
/// whirl's Parlett-Reinsch balancing; from 256 (an FE model's reductions), LAPACK's dgeev,
/// whose blocked Hessenberg reduction and multishift QR are 3.7 times as fast at 946
/// (bench/bench_dense). Throws invalid_argument on an inf or NaN entry.
struct EigenDecomposition {
  Eigen::VectorXcd values;
  Eigen::MatrixXcd vectors;  ///< columns: right eigenvectors of the original matrix (empty if not requested)
};
[[nodiscard]] EigenDecomposition eigen_decompose(const Eigen::MatrixXd& A, bool vectors);

/// Normalise an eigenvector: unit 2-norm, largest-modulus component real and positive
/// (docs/method.md section 13, pitfall 1).
[[nodiscard]] Eigen::VectorXcd normalise_eigenvector(const Eigen::VectorXcd& v);

/// One eigenpair of a second-order state matrix A = [[0, I], [X, Y]] (every
/// MechanicalSystem::state_matrix), refined from a guess by Newton's method on the
/// quadratic eigenproblem T(lambda) u = (lambda^2 I - lambda Y - X) u = 0 with
/// c^H u = 1 (c the starting u): one (n + 1)-square complex solve per iteration on
/// half the state dimension, quadratic convergence, no full eigen-decomposition.
struct Eigenpair {
  bool converged = false;
  int iterations = 0;
  std::complex<double> value;     ///< lambda (1/s)
  Eigen::VectorXcd vector;        ///< right state eigenvector (u, lambda u), normalised by normalise_eigenvector
  Eigen::VectorXcd left;          ///< w with w^T A = lambda w^T, w^T vector = 1 (when requested)
  double residual = 0.0;          ///< ||A v - lambda v|| / ||A||_F for the unit vector v
};

/// Refine the eigenpair of `A` nearest to `guess` (a start for u: `start`, the
/// displacement half of a state eigenvector; unset: one inverse-iteration step at
/// the guess), with the left eigenvector when `left`. Converged: the last Newton
/// step below 1e-9 relative (the error after it is round-off). Throws std::invalid_argument when A lacks the
/// [[0, I], [X, Y]] form.
[[nodiscard]] Eigenpair refine_eigenpair(const Eigen::MatrixXd& A, std::complex<double> guess,
                                         const Eigen::VectorXcd* start = nullptr, bool left = false);

/// Options of a one-parameter sweep.
struct SweepOptions {
  std::string parameter = "mu";
  double from = 0.0;
  double to = 1.0;
  int steps = 101;  ///< number of parameter values (>= 2)
  std::function<void(int done, int total)> progress;  ///< optional progress callback
  void validate() const;
};

/// Tracked eigenvalue branches versus a parameter (Figs 3-5 data).
struct SweepResult {
  Status status = Status::InvalidInput;
  std::string message;
  std::string parameter;
  std::vector<double> values;                              ///< parameter values
  /// eigenvalues[k][b]: branch b at values[k]; a branch is one continuous mode (tracked by MAC).
  std::vector<std::vector<std::complex<double>>> eigenvalues;
  std::vector<std::vector<std::string>> branch_dofs;        ///< dominant DOFs of each branch at the first value
  [[nodiscard]] std::size_t branches() const { return eigenvalues.empty() ? 0 : eigenvalues.front().size(); }
};

/// Sweep `options.parameter` and track every mode with Im(lambda) >= 0 from
/// step to step by the modal assurance criterion (docs/method.md section 3).
[[nodiscard]] SweepResult sweep(Model model, const SweepOptions& options);

}  // namespace whirl
