#pragma once
/// \file integrate.hpp
/// Time integration of the full system y' = f(y) to a settled limit cycle, the
/// reference every reduced method is judged against (docs/method.md section 11; the
/// paper integrates with fixed-step fourth-order Runge-Kutta, section 4, Figs 11-12).
///
/// One free function, `integrate(system, y0, options)`, with three methods:
/// classic RK4 (fixed step, the paper's), ARKODE ERKStep (explicit embedded
/// Runge-Kutta, error controlled) and CVODE BDF (implicit, dense Newton with the
/// system's analytic Jacobian) for stiff cases. The state is recorded at uniform
/// times; the envelope of the oscillation is monitored per period and the run
/// stops once the cycle has settled; the limit-cycle amplitude, mean and period
/// are then measured over the last whole periods.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "whirl/status.hpp"
#include "whirl/system.hpp"

namespace whirl {

/// The time-stepping scheme of `integrate`.
enum class IntegrationMethod {
  Rk4,       ///< classic fourth-order Runge-Kutta, fixed step `step_s` (the paper's method)
  Adaptive,  ///< ARKODE ERKStep, explicit embedded Runge-Kutta with error control (rtol/atol)
  Implicit,  ///< CVODE BDF (orders 1-5), dense Newton with the analytic jacobian() (stiff systems)
};

/// "rk4", "adaptive", "implicit" (the spelling of the CLI and of JSON output).
[[nodiscard]] std::string_view to_string(IntegrationMethod method) noexcept;

/// Inverse of to_string(IntegrationMethod); throws std::invalid_argument naming
/// the accepted spellings for anything else.
[[nodiscard]] IntegrationMethod parse_integration_method(std::string_view name);

/// The explicit Butcher table used by IntegrationMethod::Adaptive (ARKODE names
/// stages_embedding_order). Verner and Fehlberg are passed to ARKODE with one
/// appended first-same-as-last stage: SUNDIALS <= 6.6.2 wrongly treats tables with
/// c_s = 1 as FSAL (llnl/sundials #311), which drops Verner 8(5)6 to order ~3.
/// Samples between steps come from the quintic Hermite interpolant through the
/// last three accepted states and derivatives (one extra f evaluation per step).
enum class AdaptiveTable {
  Verner65,         ///< ARKODE_VERNER_8_5_6: order 6, embedded 5, 8 stages (default)
  DormandPrince54,  ///< ARKODE_DORMAND_PRINCE_7_4_5: order 5, embedded 4, 7 stages (FSAL)
  Fehlberg78,       ///< ARKODE_FEHLBERG_13_7_8: order 8, embedded 7, 13 stages
};

/// "verner65", "dopri54", "fehlberg78".
[[nodiscard]] std::string_view to_string(AdaptiveTable table) noexcept;

/// Inverse of to_string(AdaptiveTable); throws std::invalid_argument otherwise.
[[nodiscard]] AdaptiveTable parse_adaptive_table(std::string_view name);

/// Progress report: called with the current time and t_end (seconds of model
/// time), at most once per `IntegrationOptions::progress_interval_s` of wall time.
using IntegrationProgress = std::function<void(double t_s, double t_end_s)>;

/// Options of `integrate`. Every field has a usable default except the time span
/// and sampling, which depend on the system (set t_end_s and sample_dt_s).
struct IntegrationOptions {
  IntegrationMethod method = IntegrationMethod::Adaptive;  ///< time-stepping scheme
  AdaptiveTable adaptive_table = AdaptiveTable::Verner65;  ///< Butcher table of the Adaptive method

  double t_start_s = 0.0;  ///< initial time (s); y(t_start_s) = y0
  double t_end_s = 1.0;    ///< final time (s); the run stops earlier once settled (stop_when_settled)

  /// Rk4: the fixed step (s). 0 = use sample_dt_s. The last step is shortened to end on t_end_s.
  double step_s = 0.0;
  /// Time between recorded samples (s); pass ~100-200 samples per expected period so
  /// that peaks are resolved. 0 = step_s for Rk4, (t_end_s - t_start_s) / 1e5 otherwise.
  double sample_dt_s = 0.0;

  double rtol = 1e-8;          ///< Adaptive/Implicit: relative tolerance (> 0)
  double atol = 1e-12;         ///< Adaptive/Implicit: absolute tolerance (>= 0), in state units
  double initial_step_s = 0.0; ///< Adaptive/Implicit: first step (s); 0 = the integrator's estimate
  double max_step_s = 0.0;     ///< Adaptive/Implicit: step ceiling (s); 0 = none
  /// Total step budget of the run (Status::MaxIterations when hit); a run whose mean step
  /// after 10,000 steps projects beyond it to t_end_s stops then (a collapsed step size).
  long max_steps = 100'000'000;

  /// Components whose envelope decides settling (and among which the reference
  /// component of the period measurement is chosen). Empty = all components.
  std::vector<Eigen::Index> monitor;
  bool stop_when_settled = true;  ///< stop at the first time the cycle is settled (else run to t_end_s)
  /// Relative change of the per-period half peak-to-peak amplitude below which a
  /// period counts as settled (docs/method.md section 11). See IntegrationResult::settled.
  double settle_tolerance = 1e-4;
  int settle_periods = 8;  ///< consecutive settled periods required (>= 2)
  /// A monitored component takes part in the settling test only if its amplitude is
  /// above amplitude_floor times the largest monitored amplitude (relative, in [0, 1)) ...
  double amplitude_floor = 1e-3;
  /// ... and above this absolute amplitude (state units; >= 0).
  double amplitude_floor_abs = 0.0;

  int measure_periods = 5;  ///< whole periods over which the cycle is measured at the end (>= 1)
  /// Samples kept in IntegrationResult::sample_times / sample_states (uniformly
  /// decimated by powers of two); 0 = keep none. The cycle measurement always uses
  /// full sampling resolution.
  Eigen::Index max_output_points = 20000;

  /// |y_i| beyond this bound (state units) stops the run with Status::Diverged.
  /// 0 = automatic: 1e6 * max(1, |y0|_inf). Finite-time blow-up of a cubic system
  /// crosses any such bound within a few steps; a non-finite value always diverges.
  double divergence_bound = 0.0;

  IntegrationProgress progress;      ///< optional progress callback (empty = none)
  double progress_interval_s = 0.25; ///< minimum wall time between progress calls (s)

  /// Throws std::invalid_argument naming the offending field and its value if an
  /// option is out of range; `dimension` (the system's n) bounds the monitor indices.
  void validate(Eigen::Index dimension) const;
};

/// Limit-cycle measurement of one state component over the last whole periods.
struct ComponentCycle {
  double maximum = 0.0;            ///< largest value (parabolic refinement of the sampled peak)
  double minimum = 0.0;            ///< smallest value (parabolic refinement of the sampled trough)
  double mean = 0.0;               ///< time average over the whole measured periods
  double half_peak_to_peak = 0.0;  ///< (maximum - minimum) / 2: the limit-cycle amplitude (docs/method.md 10)
};

/// What `integrate` did and what it measured.
struct IntegrationResult {
  /// Converged: the cycle settled (or, with stop_when_settled = false, t_end_s was
  /// reached). MaxIterations: t_end_s or max_steps reached before settling.
  /// NotFound: no sustained oscillation (none detected, or its amplitude was
  /// decaying at the end: the equilibrium is stable). Diverged: non-finite value,
  /// divergence_bound exceeded, or the integrator failed (step-size collapse, repeated
  /// error-test or Newton failures; the SUNDIALS flag name is in the message).
  /// Singular: the CVODE linear solver failed. InvalidInput: y0 is not finite.
  Status status = Status::InvalidInput;
  std::string message;  ///< one line: why it stopped, where, with which numbers
  /// True when, over the last settle_periods periods of the reference segmentation,
  /// every active monitored component (amplitude above the floors) had a relative
  /// per-period change of its half peak-to-peak amplitude below settle_tolerance,
  /// and the geometric extrapolation of a monotone residual drift was below it too.
  bool settled = false;
  IntegrationMethod method = IntegrationMethod::Adaptive;  ///< the method used

  double t_final_s = 0.0;       ///< time at which the run stopped (s)
  Eigen::VectorXd final_state;  ///< y(t_final_s); always finite (last good state on divergence)

  Eigen::VectorXd sample_times;   ///< uniform sample times (s), decimated to <= max_output_points
  Eigen::MatrixXd sample_states;  ///< row k = y(sample_times[k]); columns = components

  long steps = 0;                 ///< accepted integrator steps
  long rhs_evaluations = 0;       ///< calls of system.rhs (all of them: stages, dense output, Newton)
  long jacobian_evaluations = 0;  ///< calls of system.jacobian (Implicit only)
  double wall_s = 0.0;            ///< wall-clock time of the run (s)

  // ---- limit-cycle measurement over the last `measured_periods` whole periods ----
  bool cycle_measured = false;     ///< true if at least one whole period was available
  int measured_periods = 0;        ///< whole periods used (<= options.measure_periods)
  Eigen::Index reference_component = -1;  ///< monitored component with the largest amplitude (sets the period)
  double period_s = 0.0;           ///< T: mean spacing of the up-crossings of the mean of the reference (s)
  double frequency_hz = 0.0;       ///< 1 / period_s
  std::vector<ComponentCycle> components;  ///< per state component (all n), empty if !cycle_measured

  /// Growth rate of the transient (1/s): slope of the least-squares fit of
  /// ln(a_k) against t_k, a_k the per-period half peak-to-peak amplitude of the
  /// reference component and t_k the middle of period k, over the periods of the
  /// growing phase (from the second recorded period up to the last one whose
  /// amplitude is below 0.2 times the final amplitude; >= 3 periods). For a
  /// linearly unstable equilibrium this estimates Re(lambda) of the unstable pair.
  /// If the amplitude decays, the fit over all recorded periods (negative rate).
  /// Empty when too few periods qualify (e.g. the run started on the cycle).
  std::optional<double> growth_rate_per_s;

  /// Per-period envelope of the reference component: middle time of each period (s) ...
  std::vector<double> envelope_times_s;
  /// ... and its half peak-to-peak amplitude over that period (state units).
  std::vector<double> envelope_amplitude;
  /// Relative change of the reference amplitude over the last period (0 if unknown).
  double last_relative_change = 0.0;

  /// A few lines: status, time, steps, and the cycle (period, amplitude of the reference).
  [[nodiscard]] std::string report() const;
};

/// Integrates y' = f(y) from y(t_start_s) = y0 (docs/method.md section 11).
///
/// Records y at uniform times sample_dt_s (dense output of the integrator), tracks
/// the per-period envelope of the monitored components and stops once the cycle
/// has settled (when stop_when_settled), at t_end_s, on divergence or on integrator
/// failure; then measures the cycle over the last whole periods. Throws
/// std::invalid_argument if the options are invalid (IntegrationOptions::validate)
/// or y0 does not have system.dimension() entries; a non-finite y0 gives
/// Status::InvalidInput. Exceptions thrown by the system propagate.
[[nodiscard]] IntegrationResult integrate(const FirstOrderSystem& system, const Eigen::VectorXd& y0,
                                          const IntegrationOptions& options);

}  // namespace whirl
