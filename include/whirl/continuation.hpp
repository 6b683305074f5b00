#pragma once
/// \file continuation.hpp
/// Continuation of the limit-cycle branch in a parameter p (method.md section 12:
/// "continuation of the limit-cycle branch in p ... with stability of the cycles
/// (Floquet multipliers)"): full-system AFT harmonic balance (eqs. 61-66) followed
/// by pseudo-arclength continuation, so that folds are passed, with the Floquet
/// multipliers of every cycle (floquet.hpp) and the location of folds,
/// period-doubling and Neimark-Sacker points by bisection.
///
/// Layers:
///  - `ParametrizedSystem`: a family y' = f(y; p) (a FirstOrderSystem whose p can
///    be changed); `ModelFamily` adapts a Model and one of its parameters.
///  - `continue_branch()`: the core, on any family, from a given starting cycle.
///  - `continue_limit_cycle()`: on a Model, from its Hopf point to to_factor * p0
///    (the `whirl branch` command).
///
/// Pseudo-arclength (Keller): unknowns X = (z, p), z = [vec(V); w] of
/// HarmonicBalanceProblem; equations R(z; p) = 0 (harmonic balance and phase
/// condition) and <t_k, X - X_k>_W = ds, t_k the unit tangent at the last point (refined
/// on the corrector's factorisation, so that a point costs one factorisation as a rule).
/// Weighted inner product <a, b>_W = sum_i W_i^2 a_i b_i with
///   W = 1 / (s_j sqrt(n)) on every Fourier coefficient of state j, s_j the
///       oscillation amplitude of state j at the last point (floored at
///       scale_floor times the largest amplitude of its scale group: displacements
///       and velocities are separate groups for a Model),
///   W = 1 / w_last on w,   W = 1 / parameter_scale on p (|p0| for a Model),
/// so that a step ds = 0.02 is a ~2 % relative change of the cycle's shape, of its
/// frequency or of p, whatever the units (the brake mixes 1e-5 m, 1e-2 m/s and p ~ 0.4).

#include <Eigen/Core>
#include <array>
#include <complex>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "whirl/centre_manifold.hpp"
#include "whirl/floquet.hpp"
#include "whirl/hopf.hpp"
#include "whirl/integrate.hpp"
#include "whirl/model.hpp"
#include "whirl/status.hpp"
#include "whirl/system.hpp"

namespace whirl {

/// A one-parameter family of autonomous systems y' = f(y; p). The harmonic
/// balance keeps a reference to this object, so set_parameter() must change what
/// rhs()/jacobian() compute. Not thread-safe (set_parameter mutates).
class ParametrizedSystem : public FirstOrderSystem {
 public:
  /// Make rhs()/jacobian() those of f(.; p).
  virtual void set_parameter(double p) = 0;
  /// The current p.
  [[nodiscard]] virtual double parameter() const = 0;
  /// Scale group of each state for the arclength weights (states of one group
  /// share an amplitude floor). Default: one group.
  [[nodiscard]] virtual std::vector<int> scale_groups() const;
  /// How many leading states are reported as amplitudes (the DOFs of a
  /// mechanical model). Default: all.
  [[nodiscard]] virtual Eigen::Index reported_states() const { return dimension(); }
};

/// A two-parameter family y' = f(y; p, q): a ParametrizedSystem in p whose second
/// parameter q can be changed too (the fold-of-cycles curve, fold_of_cycles.hpp).
class TwoParameterFamily : public ParametrizedSystem {
 public:
  /// Make rhs()/jacobian() those of f(.; p, q).
  virtual void set_second_parameter(double q) = 0;
  /// The current q.
  [[nodiscard]] virtual double second_parameter() const = 0;
};

/// A Model with one base parameter free (and optionally a second): the state-space
/// system y = (q, q') (StateSpaceSystem) rebuilt by Model::set + assemble at every change.
class ModelFamily final : public TwoParameterFamily {
 public:
  /// Throws std::invalid_argument if the model has no such parameter (or second parameter).
  ModelFamily(Model model, std::string parameter, std::string second = {});
  [[nodiscard]] Eigen::Index dimension() const override { return system_->dimension(); }
  void rhs(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::VectorXd> dydt) const override {
    system_->rhs(y, dydt);
  }
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& y, Eigen::Ref<Eigen::MatrixXd> jac) const override {
    system_->jacobian(y, jac);
  }
  [[nodiscard]] std::optional<LinearSplit> linear_split() const override { return system_->linear_split(); }
  void set_parameter(double p) override;
  [[nodiscard]] double parameter() const override { return value_; }
  /// Throws std::logic_error when the family was made without a second parameter.
  void set_second_parameter(double q) override;
  [[nodiscard]] double second_parameter() const override { return second_value_; }
  /// Displacements are group 0, velocities group 1.
  [[nodiscard]] std::vector<int> scale_groups() const override;
  /// The DOFs (the first half of the state).
  [[nodiscard]] Eigen::Index reported_states() const override { return system_->dimension() / 2; }
  [[nodiscard]] const Model& model() const { return model_; }
  [[nodiscard]] const StateSpaceSystem& system() const { return *system_; }

 private:
  Model model_;
  std::string name_, second_;
  double value_ = 0.0, second_value_ = 0.0;
  std::unique_ptr<StateSpaceSystem> system_;
  /// The two systems assembled before, with their values of the parameter: a central
  /// difference in p (p + h, p - h, then p) returns to p without assembling again.
  std::array<std::pair<double, std::unique_ptr<StateSpaceSystem>>, 2> recent_;
};

struct BranchPoint;

/// H of the full-system harmonic balance on a branch unless told otherwise: on the
/// bundled brake the period-doubling points move by 1 % / 3 % from H = 7 to H = 21
/// but by < 0.1 % from H = 15 to H = 21 (the cycle is strongly non-linear above 1.1 mu0).
/// Against AUTO-07p on the same equations (scripts/reference/auto07p/RESULTS.md), H = 15
/// leaves up to 1.6e-3 on the 20-bar period doublings and 5.6 % on a multiplier far
/// outside the circle (1.95 for 1.85); H = 25 agrees to 5e-6 and 1e-5.
inline constexpr int kDefaultBranchHarmonics = 25;

/// Options of continue_branch() / continue_limit_cycle() (inline defaults; validate()).
struct ContinuationOptions {
  // ---- model level (continue_limit_cycle) ----
  std::string parameter = "mu";  ///< the continuation parameter (a base parameter of the model)
  /// The window of the branch in factors of p0 (p0 the Hopf point): the branch is
  /// followed while from_factor * p0 <= p <= to_factor * p0 (for p0 > 0; the bounds
  /// swap for p0 < 0). A subcritical branch first runs below p0, to its fold.
  double from_factor = 0.5;
  double to_factor = 1.5;
  /// The first cycle sits where the normal form (the first Lyapunov coefficient
  /// c1 of the centre manifold, method.md section 12) puts the cycle whose parameter
  /// is start_offset * |p0| away from p0 (below p0 if subcritical), its amplitude
  /// capped so that the frequency shift Im(c1) r^2 stays below start_offset * w0;
  /// the branch then leaves the Hopf point in the sense in which the cycle grows.
  double start_offset = 0.005;
  /// Check points: factors of p0 at which the cycle is compared with the full
  /// time integration (and with the reduced chain if compare_reduced). Each must lie in
  /// [from_factor, to_factor].
  std::vector<double> check_factors{1.05, 1.1};
  bool compare_reduced = true;  ///< at the check points, also run the paper's reduced chain
  /// Factors of p0 at which every cycle of the branch is solved exactly
  /// (BranchResult::cycles; the limit-cycle command's `cycles`).
  std::vector<double> cycle_factors;

  // ---- core (continue_branch) ----
  int harmonics = kDefaultBranchHarmonics;  ///< H of the full-system harmonic balance
  int time_samples = 0;   ///< AFT samples N (0: default_time_samples(H))
  double initial_step = 0.02;  ///< first arclength step (weighted norm, see the file comment)
  double min_step = 1e-5;      ///< below this the continuation gives up (status Diverged)
  double max_step = 0.05;      ///< step ceiling; bounds what a step can jump over
  int max_points = 400;        ///< budget of branch points (status MaxIterations when hit)
  /// Step control on the Floquet multipliers (close bifurcations must not fall inside
  /// one step): a step is halved when the modulus of a multiplier (> 0.5) changes by
  /// more than this, or by more than its distance to the unit circle where that
  /// exceeds a tenth of this (steps shrink near a crossing, so a crossing and its
  /// return cannot both fall inside one step unless the excursion is shallower than
  /// ~max_multiplier_step / 20), or when its chord crosses the unit circle twice.
  double max_multiplier_step = 0.15;
  int max_newton_iterations = 10;    ///< corrector iterations before the step is halved
  /// Step adaptation: ds *= sqrt(target / iterations), in [1/2, 2]. The corrector's chord
  /// iterations are 4 to 5 at any small step, so a target of 4 kept ds near initial_step
  /// (docs/method.md section 12).
  int target_newton_iterations = 5;
  /// Corrector converged when the weighted step norm ||dX||_W <= newton_tolerance
  /// and the relative HB residual ||R_hb|| / ||D(w) V|| <= 1e3 newton_tolerance.
  double newton_tolerance = 1e-10;
  /// Amplitude floor of the weights, relative to the group's largest: a state below 1 % of
  /// the motion is measured against 1 % of it, so that its own relative changes do not set
  /// the step (docs/method.md section 12; 1e-3 took twice the points on the FE brake).
  double scale_floor = 1e-2;
  double parameter_scale = 0.0;  ///< W on p is 1 / parameter_scale; 0: |p_start| (1 if p_start = 0)
  /// The branch stops (status Converged) when the oscillation amplitude falls below
  /// this fraction of the starting one (it has returned to the equilibrium).
  double min_relative_amplitude = 1e-3;
  bool floquet = true;  ///< compute the Floquet multipliers of every point
  /// With floquet: also along the branch (its stability, its bifurcations, the step control
  /// on the multipliers); false: only for the cycles at cycle_factors, which is all that
  /// `limit-cycle` reports (the march then costs a fraction: Floquet dominates it).
  bool floquet_along = true;
  /// How: Collocation (along the HB cycle, default), Monodromy (integration from
  /// y(0), a check) or Hill (cheap for small n, less robust).
  FloquetMethod floquet_method = FloquetMethod::Collocation;
  FloquetOptions floquet_options{};
  bool locate_bifurcations = true;  ///< refine every detected bifurcation by bisection
  /// Bisection stops when the bracket in p is below bifurcation_tolerance * |p|
  /// (for a fold: when the tangent's p-component is below it, p being stationary there).
  double bifurcation_tolerance = 1e-4;
  int max_bisections = 40;  ///< per bifurcation
  /// Check points of continue_branch(), absolute parameter values (continue_limit_cycle
  /// fills them from check_factors).
  std::vector<double> check_values;
  /// Values of continue_branch() at which every cycle of the branch is solved exactly
  /// (continue_limit_cycle fills them from cycle_factors).
  std::vector<double> cycle_values;
  double check_perturbation = 0.02;  ///< the integration starts on the cycle with its oscillation scaled by 1 + this
  /// Integration of the check points (method, tolerances, settling); t_start_s,
  /// t_end_s, sample_dt_s and monitor are set from the cycle (check_periods,
  /// check_samples_per_period, the reported states).
  IntegrationOptions check_integration = default_check_integration();
  double check_periods = 4000;        ///< integration budget, in periods of the cycle
  int check_samples_per_period = 128;  ///< output sampling of the check integration
  /// Called after every accepted branch point (e.g. a progress line).
  std::function<void(const BranchPoint&)> progress;

  /// Tight Adaptive integration with settling at 1e-6 relative change per period.
  static IntegrationOptions default_check_integration();
  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// One cycle of the branch.
struct BranchPoint {
  double value = 0.0;          ///< p
  double omega_rad_s = 0.0;    ///< w
  double frequency_hz = 0.0;   ///< w / (2 pi)
  double period_s = 0.0;       ///< 2 pi / w
  double arclength = 0.0;      ///< cumulative weighted arclength from the first point
  Eigen::MatrixXd coefficients;  ///< n x (2H+1) Fourier coefficients of the state (eq. 61)
  Eigen::VectorXd half_peak_to_peak;  ///< per reported state (DOF), from 256 samples of the HB cycle
  Eigen::VectorXd mean;        ///< a_0 of the reported states
  /// Unit tangent (weighted norm) in (z, p): its last entry dp/ds decides folds.
  double tangent_parameter = 0.0;
  int newton_iterations = 0;   ///< corrector iterations
  double relative_residual = 0.0;  ///< ||R_hb|| / ||D(w) V||
  bool floquet_computed = false;
  Eigen::VectorXcd multipliers;    ///< Floquet multipliers, decreasing modulus
  Eigen::VectorXd floquet_moduli;  ///< their moduli
  Eigen::Index trivial_index = -1; ///< index of the trivial multiplier
  double trivial_error = 0.0;      ///< |trivial multiplier - 1| (accuracy check)
  bool stable = false;             ///< every non-trivial modulus < 1 - stability_tolerance
  /// Non-trivial multipliers with modulus >= 1 - stability_tolerance.
  int unstable_count = 0;
  /// How the cycle is unstable: "" (stable), or the kinds of its multipliers outside
  /// the unit circle joined by '+': "fold" (real > 1), "period-doubling" (real < -1),
  /// "torus" (a complex pair).
  std::string instability;
  /// y(0) of the cycle (t = 0 of the Fourier series), the start of the monodromy integration.
  [[nodiscard]] Eigen::VectorXd initial_state() const;
};

/// A bifurcation of the cycle located on the branch.
struct Bifurcation {
  std::string type;            ///< "fold", "period-doubling" or "neimark-sacker"
  double value = 0.0;          ///< p at the bifurcation
  double frequency_hz = 0.0;   ///< of the cycle there
  Eigen::VectorXd half_peak_to_peak;  ///< of the cycle there
  std::complex<double> multiplier{0.0, 0.0};  ///< the critical multiplier (PD, NS), at the located point
  std::size_t after_point = 0; ///< lies between points[after_point] and points[after_point + 1]
  bool located = false;        ///< refined to the tolerance (else: the bracket's estimate)
  int bisections = 0;          ///< refinement steps
  double bracket = 0.0;        ///< final bracket width in p (relative to |p|)
  Eigen::MatrixXd coefficients;  ///< the cycle there (the last one solved; points[after_point]'s if none)
  double omega_rad_s = 0.0;
};

/// A branch cycle compared with the full time integration (and the reduced chain).
struct BranchCheck {
  double value = 0.0;                     ///< p
  Status status = Status::NotFound;       ///< of the integration (Converged: settled)
  std::string message;
  Eigen::VectorXd branch_half_peak_to_peak;       ///< HB cycle solved at exactly p
  Eigen::VectorXd integration_half_peak_to_peak;  ///< settled time integration
  double branch_frequency_hz = 0.0, integration_frequency_hz = 0.0;
  /// max over the significant states (amplitude >= 1e-3 of the largest) of
  /// |integration - branch| / branch.
  double max_relative_difference = 0.0;
  std::optional<Eigen::VectorXd> reduced_half_peak_to_peak;  ///< the paper's chain at p (model level)
  double reduced_max_relative_difference = 0.0;              ///< same measure, reduced vs branch
  double wall_s = 0.0;
};

/// A cycle of the branch solved at exactly one of the cycle values.
struct BranchCycle {
  double value = 0.0;           ///< p
  std::size_t after_point = 0;  ///< lies between points[after_point] and points[after_point + 1]
  BranchPoint cycle;            ///< with its Floquet multipliers
};

/// The branch and what was found on it.
struct BranchResult {
  /// Converged: reached the end of the range (or returned to the equilibrium);
  /// MaxIterations: max_points reached; Diverged: the step collapsed below
  /// min_step; NotFound / others: the start failed (message).
  Status status = Status::InvalidInput;
  std::string message;
  std::string parameter;
  double critical_value = 0.0;  ///< p0 (model level; 0 for the core)
  std::vector<std::string> dof_names;  ///< names of the reported states
  std::vector<BranchPoint> points;
  std::vector<Bifurcation> bifurcations;
  std::vector<BranchCheck> checks;
  /// Every cycle at each cycle value, in the order met along the branch from its start.
  std::vector<BranchCycle> cycles;
  /// Model level: the first Lyapunov coefficient at p0 (order-2 centre manifold) and
  /// "supercritical" / "subcritical" (the sense in which the branch leaves the Hopf point).
  std::optional<LyapunovCoefficient> lyapunov;
  std::string criticality;
  int harmonics = 0;
  int rejected_steps = 0;       ///< corrector failures (step halved)
  int newton_iterations = 0;    ///< total corrector iterations, branch and bisections
  /// Newton matrices factorised, and of those the dense ones (BorderedNewtonMatrix:
  /// the rest were condensed onto the non-linear inputs).
  int factorisations = 0;
  int dense_factorisations = 0;
  int floquet_evaluations = 0;
  double max_trivial_error = 0.0;  ///< worst |trivial multiplier - 1| on the branch
  std::map<std::string, double> timings_s;  ///< "start_s", "branch_s", "floquet_s", "bisection_s", "checks_s", "total_s"
  [[nodiscard]] bool ok() const { return status == Status::Converged; }
  /// A table of the points (p, f, largest amplitude, stability), the bifurcations and the checks.
  [[nodiscard]] std::string report() const;
};

/// Where the core starts: a converged (or nearly) cycle of the family at p = value.
struct BranchStart {
  double value = 0.0;             ///< p of the starting cycle
  Eigen::MatrixXd coefficients;   ///< n x (2H'+1), padded/truncated to H
  double omega_rad_s = 0.0;       ///< w
  /// Initial sense of p: +1 increasing, -1 decreasing, 0 the sense in which the
  /// oscillation grows (away from the equilibrium).
  double direction = 1.0;
  /// Coordinate whose b_1 is pinned by the phase condition; -1: the state with the
  /// largest first-harmonic amplitude of the starting coefficients.
  Eigen::Index phase_coordinate = -1;
};

/// Pseudo-arclength continuation of the cycle branch of `family` from `start`,
/// while lower <= p <= upper (the last point is solved at exactly the bound it
/// crosses). The start is first converged at fixed p by solve_harmonic_balance.
/// Throws std::invalid_argument on invalid options, lower >= upper, a start
/// outside [lower, upper] or of the wrong size.
[[nodiscard]] BranchResult continue_branch(ParametrizedSystem& family, const BranchStart& start, double lower,
                                           double upper, const ContinuationOptions& options = {});

/// The cycle of `family` at exactly p = start.value (no continuation): the damped
/// corrector of continue_branch from start, with H = options.harmonics and, if
/// options.floquet, its multipliers. nullopt when Newton does not converge.
[[nodiscard]] std::optional<BranchPoint> solve_cycle(ParametrizedSystem& family, const BranchStart& start,
                                                     const ContinuationOptions& options);

/// `whirl branch`: find the Hopf point p0 of `model` in options.parameter (find_hopf,
/// or `hopf` when given), the first cycle from the normal form (hopf_branch_start),
/// then continue_branch() on [from_factor p0, to_factor p0] with check points at
/// check_factors * p0 and cycles solved at cycle_factors * p0. Super- and subcritical
/// Hopf points alike; a failed start gives its status.
[[nodiscard]] BranchResult continue_limit_cycle(const Model& model, const ContinuationOptions& options = {},
                                                const std::optional<HopfResult>& hopf = std::nullopt);

/// The first cycle of the branch born at the Hopf point `hopf` of `model` (method.md
/// section 12): the order-2 centre manifold at p0 gives c1 and the lift; with the
/// growth rate sigma = d sigma/dp (p - p0), the normal-form cycle r^2 = -sigma / Re c1
/// at |p - p0| = start_offset |p0| (p < p0 when Re c1 > 0), lifted to all states
/// (n x (2H+1) coefficients about x0(p0)); direction 0 (grow). Also returns c1 (lyapunov).
struct HopfBranchStart {
  BranchStart start;
  std::optional<LyapunovCoefficient> lyapunov;
  Status status = Status::InvalidInput;
  std::string message;
};
[[nodiscard]] HopfBranchStart hopf_branch_start(const Model& model, const HopfResult& hopf, int harmonics,
                                                double start_offset);

}  // namespace whirl
