#pragma once
/// \file sparse_eigen.hpp
/// Linear stability of a sparse model (issue 10, docs/fe-models.md "Sparse path"): the
/// eigenvalues of the quadratic problem (lambda^2 M + lambda C + K_t(q0)) u = 0 near the
/// imaginary axis in a frequency band, by shift-invert Arnoldi (Spectra) on the
/// first-order form, never formed: (A - sigma I)^-1 is one sparse complex LU (UMFPACK) of
/// Q(sigma) = sigma^2 M + sigma C + K_t per shift. The eigenvalues are Spectra's Ritz values
/// (relative tolerance 1e-10); the Hopf search refines its critical pair by Newton's method
/// on the quadratic problem (to round-off).

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <optional>

#include "whirl/eigen.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {

/// The band searched: eigenvalues with 0 <= Im(lambda) / (2 pi) <= max_hz, by `shifts`
/// shift-invert Arnoldi runs, each covering a share max_hz / shifts of the band: the lowest
/// at a real shift (real arithmetic), the others at complex shifts i 2 pi (k + 1/2) max_hz /
/// shifts. Each is asked for the modes_per_shift eigenvalues nearest (doubled, up to 8 times
/// as many, until its share is covered; a shift starts from the count that covered the one
/// below it). One real shift is the cheapest while the band holds a few tens of modes.
struct BandOptions {
  double max_hz = 10000.0;
  int shifts = 1;
  int modes_per_shift = 48;
  /// Optional: told each stage of a long sparse run in one line ("band: shift 1/1 for 0-10000
  /// Hz", "Hopf: refining at mu = 0.49"); the CLI prints it on stderr unless --quiet.
  std::function<void(const std::string&)> stage;
  void validate() const;
};

/// One eigenpair of the quadratic problem.
struct QuadraticEigenpair {
  bool converged = false;
  int iterations = 0;
  int factorisations = 0;  ///< sparse LUs it took (refine_quadratic_eigenpair)
  std::complex<double> value;
  Eigen::VectorXcd u;      ///< displacement eigenvector, c^H u = 1 for the start c
  /// |Q(lambda) u| / ((|K_t| + |lambda| |C| + |lambda|^2 |M|) |u|), |.| the 1-norms of the entries
  double residual = 0.0;
  /// The left eigenvector, Q(lambda)^H left = 0, scaled to left^H Q'(lambda) u = 1 with
  /// Q'(lambda) = 2 lambda M + C (refine_quadratic_eigenpair with `left`; empty otherwise,
  /// or when it did not converge).
  Eigen::VectorXcd left;
};

/// How well a simple eigenvalue of Q(lambda) = lambda^2 M + lambda C + K is determined by
/// the matrices (docs/method.md section 4, "The critical eigenvalue's condition").
struct EigenvalueCondition {
  /// The relative condition number (Tisseur 2000, Theorem 5), for relative changes of M, C
  /// and K measured in the 2-norm:
  /// kappa = (|lambda|^2 |M| + |lambda| |C| + |K|) ||w|| ||u|| / (|lambda| |w^H Q'(lambda) u|)
  /// with Q(lambda) u = 0, w^H Q(lambda) = 0, 2-norms of the vectors, and |A| = sqrt(||A||_1
  /// ||A||_inf), which bounds A's 2-norm from above (so kappa too). A relative change eps
  /// of the matrices moves lambda by up to about kappa eps |lambda|. It grows without bound as
  /// the pair nears a double, defective eigenvalue: the coalescence of two modes.
  double condition = 0.0;
  /// First-order estimate of lambda's error (1/s): ||w|| ||Q(lambda) u|| / |w^H Q'(lambda) u|,
  /// and at least kappa eps |lambda| with eps the machine epsilon (the matrices' rounding).
  double error = 0.0;
};

/// The condition of the eigenvalue `lambda` with right and left vectors u and w (any scale).
/// Infinite where w^H Q'(lambda) u = 0 (a defective pair); throws std::invalid_argument on
/// vectors of the wrong size.
[[nodiscard]] EigenvalueCondition eigenvalue_condition(const SparseMatrix& M, const SparseMatrix& C,
                                                       const SparseMatrix& K, std::complex<double> lambda,
                                                       const Eigen::VectorXcd& u, const Eigen::VectorXcd& w);

/// A sparse complex LU of a pencil Q(sigma), kept from one refine_quadratic_eigenpair to the
/// next (opaque; make_pencil_lu() makes an empty one).
struct PencilLU;
[[nodiscard]] std::shared_ptr<PencilLU> make_pencil_lu();

/// The eigenpair of Q(lambda) u = 0 (c^H u = 1, c = start) nearest the guess: residual inverse
/// iteration on one sparse complex LU of Q(guess) (two solves a step: lambda += d, d =
/// -c^H y / c^H z with y = Q(guess)^-1 Q(lambda) u and z = Q(guess)^-1 Q'(lambda) u, then
/// u -= y + d z), enough for a guess from a nearby
/// parameter; where it stalls, Newton (u <- Q(lambda)^-1 Q'(lambda) u scaled, lambda <- lambda
/// - 1 / (c^H Q^-1 Q' u), one LU per step). Converged when the step in lambda is below
/// 1e-13 |lambda|. With `left`, also the left eigenvector, by inverse iteration with the
/// adjoint of the last LU (a few solves: the LU is at lambda or near it from a nearby
/// guess; else one more LU, near lambda), to a residual as `residual`'s of 1e-11 at least.
/// With `kept`, the LU of an earlier call (its pencil at a nearby parameter) when it holds
/// one: the iteration runs on it first (its fixed point Q(lambda) u = 0 is the same on any
/// LU, only its speed is not), and from the start on a new LU of Q(guess) where it stalls;
/// `kept` then holds the last LU.
[[nodiscard]] QuadraticEigenpair refine_quadratic_eigenpair(const SparseSystem& system, const SparseMatrix& tangent,
                                                            std::complex<double> guess, const Eigen::VectorXcd& start,
                                                            bool left = false, std::shared_ptr<PencilLU> kept = nullptr);

/// The modes_per_shift that covers every shift's share of `band` at once if `spectrum` (Im
/// >= 0; an approximation such as a reduction's, reaching past the band's top) were the
/// model's: the largest count of eigenvalues, conjugates included, that a shift must return
/// before its coverage test passes, plus two spare.
[[nodiscard]] int modes_to_cover(const BandOptions& band, const std::vector<std::complex<double>>& spectrum);

/// The modes in the band at the equilibrium `equilibrium` (converged) of `system`; the
/// message says how many shifts ran and whether every shift covered its share of the band.
[[nodiscard]] StabilityResult analyse_stability(const SparseSystem& system, const EquilibriumResult& equilibrium,
                                                const BandOptions& band);
/// The model's sparse form at its current parameters: equilibrium (from `guess`, updated on
/// return), then the modes in the band.
[[nodiscard]] StabilityResult analyse_stability_sparse(const Model& model, const BandOptions& band,
                                                       std::optional<Eigen::VectorXd>* guess = nullptr);

/// The sweep of `options` on the sparse path: the band's modes at each value (warm-started
/// equilibria), tracked by MAC as the dense sweep does. A mode that leaves the band, or whose
/// best match at the next value has MAC < 0.5, leaves its branch empty (NaN) there.
[[nodiscard]] SweepResult sweep(Model model, const SweepOptions& options, const BandOptions& band);

}  // namespace whirl
