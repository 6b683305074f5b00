#pragma once
/// \file limit_cycle.hpp
/// Limit cycles near the Hopf point (issue 4; docs/method.md sections 5-13):
///
///  - `Reduced`: the paper's chain. Polynomial form about the equilibrium branch
///    (eqs. 41-45) -> centre manifold h of order m (eqs. 46-50, simplified or with
///    the full unfolding) -> reduced series (eq. 59) -> SOD Pade [M/N] (eqs. 52-60)
///    or the series itself -> AFT harmonic balance on the 2-D system (eqs. 61-66)
///    -> back to physical coordinates (section 10). Fast; its accuracy degrades
///    quickly above the Hopf point on the bundled brake (section 13), which the
///    diagnostics (invariance residual on the cycle) measure.
///  - `HarmonicBalance`: AFT harmonic balance of the full state-space system,
///    the branch continued from the Hopf point (continuation.hpp, super- or
///    subcritical, through folds) to p: the accurate path. The primary cycle is the
///    first one met at p along the branch; `cycles` lists every one.

#include <Eigen/Core>
#include <complex>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "whirl/centre_manifold.hpp"
#include "whirl/continuation.hpp"
#include "whirl/harmonic_balance.hpp"
#include "whirl/hopf.hpp"
#include "whirl/model.hpp"
#include "whirl/pade.hpp"
#include "whirl/series.hpp"
#include "whirl/status.hpp"
#include "whirl/system.hpp"

namespace whirl {

/// The reduced centre-manifold dynamics vc1' = f1(vc1, conj vc1) as a real 2-D
/// system in (Re vc1, Im vc1): f1 is either the power series (eq. 59) or its SOD
/// Pade approximant (eq. 60). vc2 = conj(vc1) is imposed; `conjugacy_error`
/// checks the second equation against it.
class ReducedSystem final : public FirstOrderSystem {
 public:
  explicit ReducedSystem(std::array<BivariateSeries, 2> series);
  ReducedSystem(std::array<BivariateSeries, 2> series, std::array<PadeApproximant, 2> pade);
  [[nodiscard]] Eigen::Index dimension() const override { return 2; }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override;
  /// f1(vc1, vc2) and its two partial derivatives.
  [[nodiscard]] std::array<std::complex<double>, 3> f1(std::complex<double> vc1, std::complex<double> vc2) const;
  /// max |f2(vc1, conj vc1) - conj f1(vc1, conj vc1)| / max |f1| over the points.
  [[nodiscard]] double conjugacy_error(const std::vector<std::complex<double>>& vc1) const;
  [[nodiscard]] bool uses_pade() const { return pade_.has_value(); }
  /// min |denominator| of the Pade forms over the points (1 for the polynomial form).
  [[nodiscard]] double min_denominator(const std::vector<std::complex<double>>& vc1) const;

 private:
  std::array<BivariateSeries, 2> series_, dx_, dy_;
  std::optional<std::array<PadeApproximant, 2>> pade_;
};

enum class LimitCycleMethod { HarmonicBalance, Reduced };
[[nodiscard]] std::string_view to_string(LimitCycleMethod m) noexcept;
/// "hb" or "reduced"; throws std::invalid_argument otherwise.
[[nodiscard]] LimitCycleMethod parse_limit_cycle_method(std::string_view name);
/// The reduced chain's Pade degrees as text: "M/N" (e.g. "3/2"), or "none" for the
/// polynomial series itself (nullopt), the spelling of `whirl limit-cycle --pade`.
[[nodiscard]] std::string pade_text(const std::optional<PadeOptions>& pade);
/// Inverse of pade_text: "M/N" sets the degrees of a default PadeOptions, "none" gives
/// nullopt; throws std::invalid_argument ("--pade expects M/N or none, got '...'") otherwise.
[[nodiscard]] std::optional<PadeOptions> parse_pade(const std::string& text);

/// Options of compute_limit_cycle (inline defaults; validate() throws std::invalid_argument).
struct LimitCycleOptions {
  LimitCycleMethod method = LimitCycleMethod::HarmonicBalance;
  std::string parameter = "mu";
  double factor = 1.1;                 ///< p = factor * p0
  // Reduced chain (the paper's settings by default: m = 2, simplified, Pade [3/2], H = 1).
  int order = 2;                       ///< m, degree of the centre manifold h
  bool unfold = false;                 ///< full unfolding in p_hat (else the simplified eq. 50)
  std::optional<PadeOptions> pade = PadeOptions{};  ///< [3/2]; nullopt: the polynomial series itself
  double resonance_threshold = 0.05;   ///< near-resonance warning, relative to omega0
  /// Relative invariance residual on the cycle above which the reduced model is
  /// flagged as out of its depth (stderr warning and diagnostics.out_of_depth).
  double invariance_warning = 0.05;
  /// Harmonics: 0 = the method's default (reduced: 1, as the paper; hb: kDefaultBranchHarmonics).
  int harmonics = 0;
  int time_samples = 0;                ///< AFT samples, 0 = automatic (64 or more)
  bool convergence_check = true;       ///< hb: re-solve with H + 2 and report the amplitude change
  /// hb: the branch from the Hopf point is followed up to to_factor * p0 (0: max(1, factor)
  /// + max(0.25 |factor - 1|, 0.01), just past the value). `cycles` lists the cycles met at
  /// `factor` inside that window and within max_points; a wider window finds those that
  /// the branch reaches after further folds.
  double to_factor = 0.0;
  int max_points = 400;                ///< hb: budget of branch points
  /// hb: called after every point of the branch followed from the Hopf point.
  std::function<void(const BranchPoint&)> progress;
  int output_samples = 256;            ///< samples of one period in the result
  /// The Hopf point of `parameter` for this model, when known (find_hopf with the
  /// same model): skips the search, e.g. for studies over several factors.
  std::optional<HopfResult> hopf;
  void validate() const;
};

/// Diagnostics of a limit-cycle computation.
struct LimitCycleDiagnostics {
  int newton_iterations = 0;           ///< of the final harmonic-balance solve
  double final_residual = 0.0;         ///< delta1 (eq. 66), relative to ||D(w) V||
  double step_norm = 0.0;              ///< delta2 (eq. 66)
  double min_contact_stress_pa = 0.0;  ///< over the annulus and the cycle
  double static_contact_stress_pa = 0.0;  ///< mean contact stress at the equilibrium
  double contact_margin = 0.0;         ///< min stress / static mean stress (< 0: separation)
  bool contact_lost = false;
  // Reduced chain only:
  double invariance_residual = 0.0;    ///< max relative invariance residual on the cycle
  bool out_of_depth = false;           ///< invariance_residual > options.invariance_warning
  std::array<double, 2> pade_condition{0.0, 0.0};  ///< condition numbers of the two Pade systems
  double pade_min_denominator = 1.0;   ///< min |Q| on the cycle
  double conjugacy_error = 0.0;        ///< f2 versus conj f1 on the cycle
  double lift_imaginary = 0.0;         ///< max ||Im y|| of the lifted states (conjugacy in state space)
  std::vector<ResonanceWarning> resonances;
  // Full HB only:
  std::optional<double> amplitude_change_h_plus_2;  ///< max relative change of the DOF amplitudes from H to H + 2
  std::vector<std::string> warnings;
};

/// The limit cycle in physical coordinates.
struct LimitCycleResult {
  Status status = Status::InvalidInput;
  std::string message;
  LimitCycleMethod method = LimitCycleMethod::HarmonicBalance;
  std::string variant;                 ///< e.g. "m=2 simplified pade[3/2] H=1" or "full HB H=7"
  std::string parameter;
  double value = 0.0;                  ///< p
  double critical_value = 0.0;         ///< p0
  double omega_rad_s = 0.0;
  double frequency_hz = 0.0;
  int harmonics = 0;
  std::vector<std::string> dof_names;
  Eigen::VectorXd equilibrium;         ///< x0(p)
  Eigen::VectorXd half_peak_to_peak;   ///< per DOF (docs/method.md 10)
  Eigen::VectorXd mean_offset;         ///< per DOF, time mean minus x0(p) (pitfall 4)
  Eigen::MatrixXd harmonic_amplitudes; ///< DOFs x (H + 1): |a_0 - x0|, sqrt(a_k^2 + b_k^2)
  Eigen::VectorXd times_s;             ///< one period, output_samples points
  Eigen::MatrixXd displacements;       ///< output_samples x DOFs: x(t) (absolute, SI)
  Eigen::MatrixXd velocities;          ///< output_samples x DOFs: x'(t) (SI per second)
  std::optional<LyapunovCoefficient> lyapunov;  ///< from the centre manifold at p0
  std::string criticality;             ///< "supercritical" / "subcritical" / "" (unknown)
  Eigen::MatrixXd reduced_coefficients;  ///< reduced chain: 2 x (2H+1) Fourier coefficients of (Re vc1, Im vc1)
  /// hb: every cycle of the branch from the Hopf point at p, in the order met along
  /// it (the first is the one reported above, the primary cycle), with its multipliers.
  std::vector<BranchCycle> cycles;
  /// Per stage, and "total_s"; hb also splits harmonic_balance_s into the branch's points
  /// (harmonic_balance_branch_s), the cycles at the value and any bifurcation located
  /// (harmonic_balance_cycles_s), and the Floquet multipliers (harmonic_balance_floquet_s).
  std::map<std::string, double> timings_s;
  LimitCycleDiagnostics diagnostics;
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  [[nodiscard]] std::string report() const;
};

/// Compute the limit cycle of `model` at factor * p0.
[[nodiscard]] LimitCycleResult compute_limit_cycle(Model model, const LimitCycleOptions& options = {});

/// Relative invariance residual of a reduced-chain cycle above which the centre manifold
/// does not describe the cycle at all: its error is as large as the dynamics it stands for.
inline constexpr double kManifoldValidityLimit = 1.0;

/// `r` judged against the validity of its centre manifold: a converged reduced-chain cycle
/// whose invariance residual exceeds kManifoldValidityLimit (order 12 on the brake: 2e4 and
/// amplitudes of metres) becomes Status::Diverged, "outside the centre manifold's validity";
/// every other result is returned unchanged. compute_limit_cycle applies it to its result.
[[nodiscard]] LimitCycleResult check_manifold_validity(LimitCycleResult r);

}  // namespace whirl
