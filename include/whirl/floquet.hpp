#pragma once
/// \file floquet.hpp
/// Stability of a limit cycle by its Floquet multipliers (docs/method.md section 12:
/// "stability of the cycles (Floquet multipliers)").
///
/// For a T-periodic orbit y*(t) of y' = f(y), a perturbation obeys the
/// variational equation dy' = J(y*(t)) dy, J = df/dy. Its fundamental matrix over
/// one period, the monodromy matrix Phi(T) (Phi' = J(y*) Phi, Phi(0) = I), has the
/// Floquet multipliers as eigenvalues. One of them is exactly 1 (the flow
/// direction f(y*(0)) is mapped onto itself: the "trivial" multiplier); the cycle
/// is asymptotically (orbitally) stable when every other multiplier lies strictly
/// inside the unit circle. A real multiplier leaving through +1 signals a fold
/// (or a branch point), through -1 a period doubling, a complex pair a
/// Neimark-Sacker (torus) bifurcation.
///
/// Three ways are provided:
///  - floquet_multipliers(): the monodromy matrix by integrating the n + n^2
///    variational system over one period with whirl::integrate (Adaptive);
///  - floquet_on_orbit(): the monodromy matrix of a harmonic-balance cycle by
///    Gauss-Legendre collocation of Phi' = J(y*(t)) Phi alone, y*(t) evaluated from
///    the Fourier series (no orbit to integrate, unstable cycles included; the
///    fast one the continuation uses);
///  - hill_floquet(): Hill's method on a harmonic-balance solution, the
///    eigenvalues of the frequency-domain Jacobian (Floquet exponents), mapped to
///    multipliers exp(lambda T).

#include <Eigen/Core>
#include <complex>
#include <string>

#include "whirl/harmonic_balance.hpp"
#include "whirl/status.hpp"
#include "whirl/system.hpp"

namespace whirl {

/// Largest FloquetOptions::collocation_steps (a budget: 4096 steps of a 2n-square solve).
inline constexpr int kMaxCollocationSteps = 4096;

/// Options of floquet_multipliers(), floquet_on_orbit() and hill_floquet().
struct FloquetOptions {
  /// Monodromy: relative tolerance of the adaptive integration of the variational
  /// system (ARKODE, Verner 6(5)), in the internally scaled coordinates (see
  /// floquet_multipliers()). 1e-9 gives the trivial multiplier of an exact cycle
  /// to ~1e-8; on the brake's HB cycles the HB truncation dominates long before.
  double rtol = 1e-9;
  /// Monodromy: absolute tolerance in the scaled coordinates (where the orbit's
  /// oscillation and the columns of Phi are O(1)).
  double atol = 1e-12;
  /// Monodromy: step budget of the integration over one period.
  long max_steps = 2'000'000;
  /// Stability margin: the cycle is stable when every non-trivial multiplier has
  /// modulus < 1 - stability_tolerance (a multiplier within the margin of the
  /// unit circle is counted as not stable: the cycle is at a bifurcation).
  double stability_tolerance = 1e-6;
  /// Monodromy: per-component scale floor, relative to the largest oscillation
  /// range of the orbit (components that hardly move are scaled by this floor).
  double scale_floor = 1e-6;
  /// Collocation: steps per period (0: automatic, max(48, T rho / 3) with rho the
  /// spectral radius of df/dy at y*(0)). On the brake's 10 bar cycle at 1.1 mu0
  /// (67 steps) the multipliers of modulus > 0.5 are then within 3e-5 of a
  /// 2048-step solution; the error falls as h^6 (2e-3 with 32 steps, 2e-7 with 150),
  /// where the 2-stage rule needs 150 steps for 3e-4.
  int collocation_steps = 0;
  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// How the multipliers were obtained.
enum class FloquetMethod {
  Monodromy,    ///< integration of the variational equations over one period
  Hill,         ///< eigenvalues of the harmonic-balance (Hill) matrix
  Collocation,  ///< Gauss-Legendre collocation of the variational equation along a harmonic-balance cycle
};

/// "monodromy", "hill" or "collocation".
[[nodiscard]] std::string_view to_string(FloquetMethod method) noexcept;

/// The Floquet multipliers of one cycle and the stability verdict.
struct FloquetResult {
  Status status = Status::InvalidInput;  ///< Converged, or the integrator's failure status
  std::string message;                   ///< one line
  FloquetMethod method = FloquetMethod::Monodromy;
  double period_s = 0.0;                 ///< T
  /// The n multipliers, sorted by decreasing modulus (conjugate pairs adjacent).
  Eigen::VectorXcd multipliers;
  Eigen::VectorXd moduli;                ///< |multipliers|, same order
  /// Floquet exponents lambda = log(multiplier) / T (1/s, principal logarithm:
  /// |Im lambda| <= pi / T), same order.
  Eigen::VectorXcd exponents;
  /// Index (into multipliers) of the trivial multiplier: among the multipliers
  /// within trivial_search_radius of 1, the one whose eigenvector is most nearly
  /// parallel to the flow f(y(0)); if none is that close, simply the closest to 1.
  Eigen::Index trivial_index = -1;
  std::complex<double> trivial_multiplier{0.0, 0.0};
  /// |trivial multiplier - 1|: an accuracy check of the whole computation (0 exactly).
  double trivial_error = 0.0;
  /// Largest modulus among the non-trivial multipliers.
  double max_nontrivial_modulus = 0.0;
  /// Every non-trivial modulus < 1 - stability_tolerance.
  bool stable = false;
  /// Non-trivial multipliers with modulus >= 1 - stability_tolerance.
  int unstable_count = 0;
  /// Monodromy: ||y(T) - y(0)||_inf / (largest oscillation range of the orbit): how
  /// closely the supplied point and period close the orbit (0 for an exact cycle).
  double closure_error = 0.0;
  long steps = 0;                        ///< monodromy: accepted integration steps
  long rhs_evaluations = 0;              ///< monodromy: calls of the variational rhs
  double wall_s = 0.0;                   ///< wall-clock time (s)
  /// A few lines: status, multipliers, trivial error, verdict.
  [[nodiscard]] std::string report() const;
};

/// Radius about 1 inside which the trivial multiplier is chosen by eigenvector
/// alignment with the flow (outside it: by distance to 1).
inline constexpr double kTrivialSearchRadius = 0.05;

/// Floquet multipliers of the cycle through y0_on_cycle with period period_s,
/// from the monodromy matrix.
///
/// The orbit is first integrated alone over one period (n states) to measure the
/// range of every component; the variational system is then integrated in the
/// scaled, centred coordinates u = S^-1 (y - c) (S = diag(range_i) floored at
/// scale_floor times the largest range, c the orbit's mean), where displacements,
/// velocities and rotations are all O(1) and the tolerances mean the same for
/// every component: u' = S^-1 f(c + S u), Phi_u' = S^-1 J S Phi_u. The monodromy
/// S Phi_u(T) S^-1 is similar to Phi_u(T): the multipliers are those of Phi_u(T).
/// Throws std::invalid_argument if y0 has the wrong size or period_s <= 0.
[[nodiscard]] FloquetResult floquet_multipliers(const FirstOrderSystem& system, const Eigen::VectorXd& y0_on_cycle,
                                                double period_s, const FloquetOptions& options = {});

/// Floquet multipliers of the cycle y*(t) = sum of the Fourier series `coefficients`
/// (n x (2H+1), harmonic_balance.hpp's layout) at angular frequency omega_rad_s:
/// the monodromy matrix Phi(T) of Phi' = J(y*(t)) Phi, Phi(0) = I, by the 3-stage
/// Gauss-Legendre collocation (6th order, A-stable: the sign of every mode's damping
/// is kept) on options.collocation_steps equal steps, J at the Gauss points of each
/// step. The cycle is not integrated, so an unstable cycle is as easy as a stable
/// one; the trivial multiplier's error measures the HB truncation and the steps.
/// Throws std::invalid_argument on a size mismatch or omega_rad_s <= 0.
[[nodiscard]] FloquetResult floquet_on_orbit(const FirstOrderSystem& system, const Eigen::MatrixXd& coefficients,
                                             double omega_rad_s, const FloquetOptions& options = {});

/// Floquet multipliers by Hill's method from a converged harmonic-balance
/// solution z = [vec(V); w] of `problem` (at the parameter values the problem's
/// system holds).
///
/// A perturbation e^{lambda t} p(t), p T-periodic with harmonics up to H, solves
/// the variational equation when (dF_NL/dV(V) - D(w)) P = lambda P (the
/// frequency-domain Jacobian of the residual with w fixed, sign reversed). The
/// n(2H+1) eigenvalues approximate the n Floquet families lambda_j + i k w.
/// Sorting criterion: the n eigenvalues with the smallest |Im lambda| are kept
/// (one representative per family, in the fundamental strip |Im lambda| <= w/2;
/// Moore 2005, Lazarus & Thomas 2010), then multipliers = exp(lambda T).
/// Accurate when H resolves the cycle; a period-doubling exponent sits on the
/// strip edge, where the criterion can pick both members of one family.
/// Throws std::invalid_argument if z has the wrong size.
[[nodiscard]] FloquetResult hill_floquet(HarmonicBalanceProblem& problem, const Eigen::VectorXd& z,
                                         const FloquetOptions& options = {});

namespace detail {
/// Fill the trivial / stability fields of `r` from multipliers (any order) and,
/// optionally, right eigenvectors (columns, same order) and the flow direction.
/// Sorts by decreasing modulus. Used by both methods.
void classify_multipliers(FloquetResult& r, const Eigen::VectorXcd& multipliers, const Eigen::MatrixXcd& vectors,
                          const Eigen::VectorXd& flow, double stability_tolerance);
}  // namespace detail

}  // namespace whirl
