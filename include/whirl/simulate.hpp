#pragma once
/// \file simulate.hpp
/// The reference: integration of the full non-linear model in time to a settled
/// limit cycle (docs/method.md section 11, paper section 4 and Figs 11-12), reported in
/// physical terms: per-DOF half peak-to-peak amplitude and mean offset about the
/// equilibrium, frequency, growth rate, and whether the discs stay in contact.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "whirl/integrate.hpp"
#include "whirl/model.hpp"
#include "whirl/sparse_eigen.hpp"
#include "whirl/status.hpp"

namespace whirl {

/// Options of simulate (inline defaults; validate() throws std::invalid_argument).
struct SimulationOptions {
  /// Run at factor * p0, p0 the Hopf value of `parameter` (computed first). Unset:
  /// run at the model's current parameter values.
  std::optional<double> factor;
  std::string parameter = "mu";
  /// Start: the equilibrium plus a perturbation along the least stable mode whose
  /// largest displacement component is `perturbation` times max(|q0|_inf, 1e-3).
  double perturbation = 1e-2;
  std::optional<Eigen::VectorXd> initial_state;  ///< or a full state (q, q') given by the user
  /// Integration settings; t_end_s defaults to 14 s (the paper's run) and
  /// sample_dt_s, when 0, to 1/200 of the linear period of the least stable mode;
  /// the RK4 step, when 0, to min(sample_dt_s, 1 / max |lambda|) over the eigenvalues
  /// of the linearisation (stable and resolving the fastest mode).
  IntegrationOptions integration = default_integration();
  int cycle_samples = 400;  ///< samples of the final period for the contact check
  /// simulate_sparse: the DOFs recorded (indices into q). Empty = the DOFs the contact
  /// elements read plus the largest displacement component of the least stable mode.
  std::vector<Eigen::Index> record_dofs;
  static IntegrationOptions default_integration();
  void validate() const;
};

/// The settled limit cycle (or why there is none).
struct SimulationResult {
  Status status = Status::InvalidInput;
  std::string message;
  bool settled = false;
  std::string parameter;
  double value = 0.0;                 ///< the parameter value simulated (e.g. mu)
  std::optional<double> critical_value;  ///< p0 when factor was given
  double frequency_hz = 0.0;
  std::vector<std::string> dof_names;  ///< every DOF (simulate) or the recorded ones (simulate_sparse)
  Eigen::VectorXd equilibrium;        ///< q0 at `value`
  Eigen::VectorXd half_peak_to_peak;  ///< per DOF, over the last periods
  Eigen::VectorXd mean_offset;        ///< per DOF: time mean minus q0
  std::optional<double> growth_rate_per_s;  ///< of the transient envelope
  double linear_growth_rate_per_s = 0.0;    ///< Re(lambda) of the least stable mode at `value`
  double min_contact_stress_pa = 0.0;  ///< over the annulus and the final period
  double static_contact_stress_pa = 0.0;  ///< mean contact stress at the equilibrium
  bool contact_lost = false;          ///< the stress went negative somewhere (the model assumes permanent contact)
  IntegrationResult integration;      ///< the run itself (time history, steps, wall time)
  [[nodiscard]] std::string report() const;
};

/// Integrate the model from its equilibrium to a settled limit cycle.
[[nodiscard]] SimulationResult simulate(Model model, const SimulationOptions& options);

/// The same run on the model's sparse form (docs/fe-models.md "Sparse time integration"):
/// the Hopf point of find_hopf(model, ho, band) when options.factor is set, the sparse
/// equilibrium, the least stable mode of the band (sparse analyse_stability), then
/// integrate_sparse (IDA + KLU) recording options.record_dofs. dof_names, equilibrium,
/// half_peak_to_peak and mean_offset are those of the recorded DOFs; the contact check
/// records the contact DOFs over one more period. integration.method is "implicit".
[[nodiscard]] SimulationResult simulate_sparse(Model model, const SimulationOptions& options, const BandOptions& band);

}  // namespace whirl
