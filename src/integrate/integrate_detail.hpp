#pragma once
/// \file integrate_detail.hpp
/// Internals of whirl::integrate shared by the drivers (RK4, ARKODE, CVODE, and IDA
/// of integrate_sparse): the uniform-sample monitor (envelope, settling, decimated
/// output, cycle measurement), the run bookkeeping (divergence, step budget,
/// progress) and the frame of a run (checks of y0, the final status and message).

#include <Eigen/Core>
#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "whirl/integrate.hpp"

namespace whirl::detail {

/// The sample interval in force: sample_dt_s, else the RK4 step, else 1e-5 of the span.
[[nodiscard]] double effective_sample_dt(const IntegrationOptions& options);

/// What the monitor says after a sample.
enum class SampleAction { Continue, Settled };

/// Consumes the uniform samples y(t_start + k dt), k = 0, 1, ..., tracks the
/// per-period envelope of the monitored components and decides settling.
class CycleMonitor {
 public:
  CycleMonitor(const IntegrationOptions& options, Eigen::Index dimension, double sample_dt_s);

  /// Time of the next sample to push (s).
  [[nodiscard]] double next_time() const noexcept { return next_time_; }
  /// True once every sample up to t_end has been pushed.
  [[nodiscard]] bool exhausted() const noexcept { return k_ > k_last_; }

  /// Push y(next_time()); y has `dimension` entries.
  SampleAction push(const double* y);

  /// True if the settling test has passed.
  [[nodiscard]] bool settled() const noexcept { return settled_; }

  /// Fills the sample, envelope and cycle-measurement fields of `result` and, if
  /// the run ended without settling, refines status/message (decay -> NotFound).
  void finish(IntegrationResult& result) const;

 private:
  struct Track {
    Eigen::Index index = 0;
    double v1 = 0.0, v2 = 0.0;  // the previous two samples
    // own Schmitt trigger on up-crossings of the running centre
    bool crossed_once = false;
    bool armed = false;
    double center = 0.0, hysteresis = 0.0;
    double own_max = 0.0, own_min = 0.0;
    double own_amplitude = 0.0;
    // extremes inside the current reference period
    double seg_max = 0.0, seg_min = 0.0;
  };

  /// The cycle over the last whole periods of the reference component, at full resolution.
  void measure_cycle(IntegrationResult& result) const;
  void close_reference_period(double t_cross);
  void open_reference_period(double t_cross, const double* y);
  bool settle_test();
  void trim_buffer();

  const IntegrationOptions& options_;
  Eigen::Index n_;
  double dt_;
  double t_start_;
  long k_ = 0;       // index of the next sample
  long k_last_ = 0;  // index of the last sample (<= t_end)
  double next_time_ = 0.0;
  bool settled_ = false;

  std::vector<Track> tracks_;
  std::size_t reference_ = 0;  // position in tracks_
  bool period_open_ = false;
  double period_start_ = 0.0;

  // per-period records of the current reference segmentation
  std::vector<double> period_start_s_, period_end_s_;
  std::vector<double> period_amplitudes_;  // tracks_.size() per period
  double last_relative_change_ = 0.0;

  // full-resolution buffer of recent samples (row-major, n_ per row)
  std::vector<double> buffer_;
  long buffer_first_k_ = 0;

  // decimated output
  std::vector<double> out_t_;
  std::vector<double> out_y_;
  long out_stride_ = 1;
};

/// Bookkeeping common to the drivers. `dimension` is the size of the state y, which
/// the divergence check and y_good cover; the monitor takes samples of
/// `monitor_dimension` entries (the recorded components; all of y for integrate).
struct Run {
  Run(const IntegrationOptions& options, Eigen::Index dimension, double sample_dt_s, double bound,
      Eigen::Index monitor_dimension);

  const IntegrationOptions& options;
  CycleMonitor monitor;
  Eigen::Index n;
  double bound;

  Status status = Status::Converged;
  std::string message;
  bool stopped = false;
  double t_good = 0.0;          // last accepted, checked time
  Eigen::VectorXd y_good;       // state at t_good
  long steps = 0;
  long rhs_evaluations = 0;
  long jacobian_evaluations = 0;

  /// Checks an accepted state; on failure sets Diverged with a message and returns false.
  bool check_state(double t, const double* y, const char* what) { return check(t, y, what, true); }
  /// Like check_state but only for finiteness (for derivatives, which the bound does not limit).
  bool check_finite(double t, const double* y, const char* what) { return check(t, y, what, false); }
  /// Records the accepted step end (t, y) and handles the step budget and progress.
  /// Returns false if the run must stop (budget).
  bool accept_step(double t, const double* y);
  /// Called after a push returned Settled, with the full state y at the sample time.
  void settle_at(double t, const double* y);

 private:
  bool check(double t, const double* y, const char* what, bool bounded);
  std::chrono::steady_clock::time_point last_progress_;
};

/// The frame of a run: validates nothing (the caller did), checks y0 against the
/// divergence bound, pushes `first_sample` (the monitored components of y0), calls
/// `driver`, then fills the result (final state, counters, cycle measurement,
/// status and message) and the wall time.
[[nodiscard]] IntegrationResult run_integration(const IntegrationOptions& options, const Eigen::VectorXd& y0,
                                                const Eigen::VectorXd& first_sample,
                                                const std::function<void(Run&)>& driver);

/// The drivers: advance from y0 until the monitor is exhausted or the run stops.
void run_rk4(const FirstOrderSystem& system, const Eigen::VectorXd& y0, double step_s, Run& run);
void run_erk(const FirstOrderSystem& system, const Eigen::VectorXd& y0, Run& run);
void run_cvode(const FirstOrderSystem& system, const Eigen::VectorXd& y0, Run& run);

}  // namespace whirl::detail
