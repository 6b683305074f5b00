#pragma once
/// \file sparse_integrate.hpp
/// Time integration of a sparse model (docs/fe-models.md "Sparse time integration"):
///
///     M q'' + C q' + K q = F + f_nl(q),   M symmetric positive definite, not diagonal,
///
/// by SUNDIALS IDA (variable-order BDF, orders 1-5) on the implicit first-order form
/// F(t, y, y') = [q' - v; M v' + C v + K q - F - f_nl(q)] = 0, y = (q, v), with the
/// sparse Jacobian dF/dy + cj dF/dy' = [[cj I, -I], [K_t(q), cj M + C]] (CSC) factorised
/// by KLU. Only the recorded DOFs are sampled; the settling test, the envelope and the
/// cycle measurement are those of `integrate` (integrate.hpp), on the recorded DOFs.

#include <Eigen/Core>
#include <vector>

#include "whirl/integrate.hpp"
#include "whirl/sparse_system.hpp"

namespace whirl {

/// Options of integrate_sparse.
struct SparseIntegrationOptions {
  /// Time span, sample_dt_s, rtol, atol (of the displacements, m or rad), initial_step_s,
  /// max_step_s, max_steps, the settling test, measure_periods, max_output_points,
  /// divergence_bound, progress: as for integrate. `monitor` indexes `dofs` (empty: all
  /// of them); method, adaptive_table and step_s are not used.
  IntegrationOptions integration;
  /// The recorded DOFs (indices into q, distinct): the samples, the envelope and the
  /// cycle measurement cover their displacements only. Not empty.
  std::vector<Eigen::Index> dofs;
  /// The absolute tolerance of the velocities is integration.atol times this angular
  /// frequency (1/s), so that q and v = omega q are controlled alike. 0 = automatic:
  /// 2 pi / (200 sample_dt_s), the frequency sampled 200 times per period.
  double velocity_scale_per_s = 0.0;
  /// Throws std::invalid_argument naming the offending field; `dofs_count` is the model's N.
  void validate(Eigen::Index dofs_count) const;
};

/// Integrates the sparse model from y0 = (q(t_start), q'(t_start)) (2 N entries); the
/// initial accelerations are consistent: q''(0) = M^-1 (F + f_nl(q0) - C v0 - K q0)
/// (sparse LDL^T of M). The result is that of `integrate` with its components the
/// recorded DOFs: sample_states column k and components[k] are q[dofs[k]]; final_state
/// is the whole state (q, v) at t_final_s; method is Implicit; rhs_evaluations counts
/// the residual evaluations and jacobian_evaluations the sparse Jacobians. A non-finite
/// state or a divergence_bound crossed gives Status::Diverged with the component and
/// time; an IDA failure gives Diverged (Singular for KLU) with the IDA flag name.
/// Throws std::invalid_argument if the options are invalid or y0 has the wrong size.
[[nodiscard]] IntegrationResult integrate_sparse(const SparseSystem& system, const Eigen::VectorXd& y0,
                                                 const SparseIntegrationOptions& options);

}  // namespace whirl
