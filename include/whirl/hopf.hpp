#pragma once
/// \file hopf.hpp
/// Hopf bifurcation of the equilibrium (docs/method.md section 4, paper eq. 29): the
/// parameter value p0 where one pair lambda = +- i omega0 crosses the imaginary
/// axis transversally while every other eigenvalue stays off it.

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "whirl/lyapunov.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// HopfResult::coalescence above which the report warns: the transversality and the normal
/// form then have fewer than about 5 correct digits.
inline constexpr double kCoalescenceWarning = 1e-5;
/// HopfResult::coalescence above which the Hopf point is Singular: the transversality is then
/// uncertain by more than about 0.1 %. Closer than about sqrt(eps) |lambda| the computed pair
/// no longer shows its true closeness, and the computed ratio stalls at a floor (0.045 on the
/// two-DOF model with c = 1e-9, whose transversality came out 80,000 times too small; lower
/// where the eigensolver's backward error is larger): the threshold lies well below it.
inline constexpr double kCoalescenceSingular = 1e-3;

/// Options of find_hopf (inline defaults; validate() throws std::invalid_argument).
struct HopfResult;

struct HopfOptions {
  std::string parameter = "mu";  ///< any base parameter of the model
  /// Search range. Unset: [0.05, 1.5] for "mu", otherwise [value / 2, 2 value] about the current value.
  std::optional<double> from, to;
  int scan_steps = 24;                 ///< bracketing scan points over the range (>= 2)
  double parameter_tolerance = 1e-14;  ///< relative tolerance of the refined p0
  int max_iterations = 200;            ///< Brent iterations
  /// Sparse path, FE models: "newton" (Newton's method on Re lambda(p) from the reduction's
  /// prediction; a bracket and Brent where it fails) or "brent" (the bracket and Brent).
  std::string refinement = "newton";
  /// Only the eigenvalues with |Im| / (2 pi) <= max_hz count (unset: all): the band of the
  /// sparse path, for the reduction of an FE model whose other modes are out of scope.
  std::optional<double> max_hz;
  void validate() const;
  /// The search range [from, to] with the defaults above resolved for `model`.
  [[nodiscard]] std::pair<double, double> range(const Model& model) const;
  /// validate(), then the result every search starts from: the parameter and the range.
  [[nodiscard]] HopfResult start(const Model& model) const;
};

/// The Hopf point and what characterises it.
struct HopfResult {
  Status status = Status::InvalidInput;
  std::string message;
  std::string parameter;
  double critical_value = 0.0;    ///< p0
  double omega_rad_s = 0.0;       ///< omega0 (rad/s)
  double frequency_hz = 0.0;      ///< omega0 / (2 pi)
  /// d sigma / dp at p0 = Re(psi^H (dA/dp) phi / psi^H phi), dA/dp the total
  /// derivative along the equilibrium branch (units 1/s per unit of p).
  double transversality = 0.0;
  /// "stable-to-unstable" when sigma grows with p (unstable above p0), else "unstable-to-stable".
  std::string direction;
  double margin = 0.0;            ///< min |Re lambda| over the other eigenvalues (1/s)
  /// The critical eigenvalue's relative condition number on Q(lambda) = lambda^2 M + lambda C
  /// + K_t(q0) (eigenvalue_condition; NaN until found; docs/method.md section 4).
  double eigenvalue_condition = std::numeric_limits<double>::quiet_NaN();
  /// p0's first-order error, in units of p: (|Re lambda| + EigenvalueCondition::error) /
  /// |transversality|, from the real part left where the search stopped and the eigenvalue's
  /// own error. The equilibrium's error is left out.
  double critical_value_error = std::numeric_limits<double>::quiet_NaN();
  /// The critical eigenvalue's error over its distance to the nearest other eigenvalue: about
  /// the relative error of the eigenvectors' product psi^H phi, and so of the transversality
  /// and the normal form. It nears 1 as two modes coalesce (a defective pair, where mode
  /// coupling sets in without damping). Warned above kCoalescenceWarning, Singular above
  /// kCoalescenceSingular.
  double coalescence = std::numeric_limits<double>::quiet_NaN();
  std::complex<double> nearest_other_eigenvalue;  ///< the eigenvalue that sets the margin
  Eigen::VectorXcd right_eigenvector;  ///< phi: A phi = i omega0 phi (state space), normalised (docs/method.md pitfall 1)
  Eigen::VectorXcd left_eigenvector;   ///< psi: psi^H A = i omega0 psi^H, scaled so psi^H phi = 1
  Eigen::VectorXd equilibrium;         ///< q0 at p0
  std::vector<std::string> dof_names;
  std::vector<std::pair<std::string, double>> dominant_dofs;  ///< of the critical mode
  double range_from = 0.0, range_to = 0.0;
  int evaluations = 0;          ///< linearisations with an eigenvalue problem (full or tracked)
  int full_eigen_problems = 0;  ///< of which full eigen-decompositions (the scan, the final check)
  int iterations = 0;           ///< of the refinement of p0
  /// "Brent" (on a bracket), or "Newton" (the sparse path's, from a reduction's prediction)
  std::string refinement = "Brent";
  /// The sparse path's: the full model's first Lyapunov coefficient (sparse_lyapunov); unset
  /// on the dense path, or where it cannot be computed (the message says why).
  std::optional<LyapunovCoefficient> lyapunov;
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  /// Set eigenvalue_condition, critical_value_error and coalescence from `c`, the critical
  /// eigenvalue lambda, the transversality, and `spectrum`: the eigenvalues computed at p0, a
  /// copy of lambda among them. Where coalescence exceeds kCoalescenceSingular the status becomes
  /// Singular and the message says why.
  void assess_condition(const EigenvalueCondition& c, std::complex<double> lambda,
                        const std::vector<std::complex<double>>& spectrum);
  [[nodiscard]] std::string report() const;
};

/// Bracket the first crossing of the imaginary axis on a scan of the range (full
/// spectra), refine it to full precision by Brent's method on the real part of the
/// crossing eigenvalue, tracked by refine_eigenpair (checked against the full
/// spectrum at p0; Brent on the largest real part itself when the check fails),
/// then characterise it. A crossing by a real eigenvalue (static divergence) is
/// reported as NotFound with a message, not as a Hopf point.
[[nodiscard]] HopfResult find_hopf(Model model, const HopfOptions& options = {});

/// The same search on the sparse form (docs/fe-models.md "Sparse path"): the scan takes the
/// modes of `band` (on a reduction of an FE model, else analyse_stability on the
/// SparseSystem); the critical pair is followed on the quadratic eigenproblem with sparse
/// LUs, to its crossing by Newton's method from a reduction's prediction (the slope from its
/// left eigenvector) or by Brent's on a bracket. The transversality is that slope's real
/// part; the margin is over the band's modes.
[[nodiscard]] HopfResult find_hopf(Model model, const HopfOptions& options, const BandOptions& band);

/// Largest real part of the state matrix eigenvalues at the model's current
/// parameters (the equilibrium warm-started from `guess`, updated on return).
[[nodiscard]] double max_real_part(const Model& model, std::optional<Eigen::VectorXd>& guess);

}  // namespace whirl
